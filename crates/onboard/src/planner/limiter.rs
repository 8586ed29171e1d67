//! The setpoint rate limiter every planner's output goes through (PX4-like
//! acceleration limiting of velocity setpoints): each horizontal component of the
//! setpoint, along and across a heading (the GME's), changes by at most
//! `max_accel_mps2 / control_rate_hz` per cycle, the vertical one by at most
//! [`VERTICAL_ACCEL_MPS2`]` / control_rate_hz`. Each axis is limited on its own,
//! as PX4 smooths each axis of a velocity setpoint (`VelocitySmoothing` per axis),
//! so that braking along the heading does not starve the side-step of
//! acceleration, nor the reverse. It makes a hand-over
//! ([`crate::planner::Planner::activate`]) continuous, and keeps the vehicle within
//! the acceleration the planner's timing counts on.

use glam::DVec3;

/// A horizontal setpoint component that slows toward zero may change this many
/// times faster than `max_accel_mps2` allows; the vehicle's own limit then
/// decides (a quadrotor at 45 degrees of tilt manages about 9.8 m/s^2). PX4
/// likewise brakes harder (`MPC_ACC_HOR_MAX`, 5 m/s^2) than it speeds up
/// (`MPC_ACC_HOR`, 3 m/s^2). At 20 m/s a stop at 5 m/s^2 takes 40 m, the whole
/// default lidar range.
pub const BRAKE_ACCEL_FACTOR: f64 = 2.0;

/// One axis: the change from `last` toward `target`, at most `max` per cycle,
/// or `brake` while slowing toward zero (never past zero by more than `max`).
fn axis_step(last: f64, target: f64, max: f64, brake: f64) -> f64 {
    let d = target - last;
    if d * last < 0.0 {
        let d = d.clamp(-brake, brake);
        let new = last + d;
        if new * last < 0.0 {
            new.clamp(-max, max)
        } else {
            new
        }
    } else {
        last + d.clamp(-max, max)
    }
}

/// Vertical acceleration of the setpoint, m/s^2 (PX4 `MPC_ACC_DOWN_MAX` default 3;
/// `MPC_ACC_UP_MAX` is 4, the lower of the two is taken for both directions).
pub const VERTICAL_ACCEL_MPS2: f64 = 3.0;

/// Rate limiter of velocity setpoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SetpointLimiter {
    /// Horizontal change per cycle and axis, m/s.
    max_step_h_mps: f64,
    /// Vertical change per cycle, m/s.
    max_step_z_mps: f64,
    /// The last setpoint given out, m/s (`None` before the first).
    last_mps: Option<DVec3>,
}

impl SetpointLimiter {
    /// A limiter for a horizontal acceleration `max_accel_mps2`, m/s^2, at `rate_hz` cycles per second.
    /// Non-positive or non-finite values fall back to 5 m/s^2 and 20 Hz.
    pub fn new(max_accel_mps2: f64, rate_hz: f64) -> Self {
        let accel = if max_accel_mps2.is_finite() && max_accel_mps2 > 0.0 {
            max_accel_mps2
        } else {
            5.0
        };
        let rate = if rate_hz.is_finite() && rate_hz > 0.0 {
            rate_hz
        } else {
            20.0
        };
        SetpointLimiter {
            max_step_h_mps: accel / rate,
            max_step_z_mps: VERTICAL_ACCEL_MPS2 / rate,
            last_mps: None,
        }
    }

    /// Starts from `vel_mps` (the setpoint in force), m/s; non-finite components count as 0.
    pub fn reset(&mut self, vel_mps: DVec3) {
        let fin = |x: f64| if x.is_finite() { x } else { 0.0 };
        self.last_mps = Some(DVec3::new(fin(vel_mps.x), fin(vel_mps.y), fin(vel_mps.z)));
    }

    /// Keeps the last setpoint within `max_lead_mps` of the vehicle's velocity
    /// `vel_mps` on each horizontal axis of the heading `heading_rad` (m/s, rad):
    /// a setpoint the vehicle cannot follow (it brakes or turns slower than the
    /// setpoint changes) is not wound up further. Non-finite input is ignored.
    ///
    /// ```
    /// use escapefield_onboard::planner::SetpointLimiter;
    /// use glam::DVec3;
    /// let mut lim = SetpointLimiter::new(5.0, 20.0);
    /// lim.reset(DVec3::new(2.0, 0.0, 0.0));      // the setpoint asks for 2 m/s,
    /// lim.follow_vehicle(DVec3::new(10.0, 0.0, 0.0), 0.0, 2.5); // the vehicle still flies 10
    /// let v = lim.step(DVec3::new(2.0, 0.0, 0.0));
    /// assert!((v.x - 7.0).abs() < 1e-12);         // 7.5, then slowing by 0.5
    /// ```
    pub fn follow_vehicle(&mut self, vel_mps: DVec3, heading_rad: f64, max_lead_mps: f64) {
        let (Some(last), true, true) =
            (self.last_mps, vel_mps.is_finite(), heading_rad.is_finite())
        else {
            return;
        };
        if max_lead_mps.is_nan() || max_lead_mps < 0.0 {
            return;
        }
        let (s, c) = heading_rad.sin_cos();
        let (e_par, e_perp) = (DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0));
        let lead = last - vel_mps;
        let par = lead.dot(e_par).clamp(-max_lead_mps, max_lead_mps);
        let perp = lead.dot(e_perp).clamp(-max_lead_mps, max_lead_mps);
        let h = vel_mps + e_par * par + e_perp * perp;
        self.last_mps = Some(DVec3::new(h.x, h.y, last.z));
    }

    /// Moves the last setpoint, on each horizontal axis of the heading
    /// `heading_rad`, toward the vehicle's velocity `vel_mps` where the wanted
    /// `target_mps` lies that way (m/s, rad): as far as the nearer of the two. A
    /// setpoint coming back to what the vehicle already does asks for less
    /// acceleration, so that change is not rate-limited (after a hard stop the
    /// setpoint, left below the vehicle, would otherwise go on braking it).
    /// Non-finite input is ignored.
    ///
    /// ```
    /// use escapefield_onboard::planner::SetpointLimiter;
    /// use glam::DVec3;
    /// let mut lim = SetpointLimiter::new(8.0, 20.0);
    /// lim.reset(DVec3::new(10.0, 0.0, 0.0));        // braking: the setpoint is at 10 m/s,
    /// lim.relax_toward(DVec3::new(16.0, 0.0, 0.0), 0.0, DVec3::new(20.0, 0.0, 0.0));
    /// let v = lim.step(DVec3::new(20.0, 0.0, 0.0)); // the vehicle still at 16, the wish 20:
    /// assert!((v.x - 16.4).abs() < 1e-12);           // back to 16 at once, then 8 m/s^2
    /// ```
    pub fn relax_toward(&mut self, vel_mps: DVec3, heading_rad: f64, target_mps: DVec3) {
        let (Some(last), true, true, true) = (
            self.last_mps,
            vel_mps.is_finite(),
            heading_rad.is_finite(),
            target_mps.is_finite(),
        ) else {
            return;
        };
        let (s, c) = heading_rad.sin_cos();
        let (e_par, e_perp) = (DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0));
        let relax = |l: f64, v: f64, t: f64| {
            if (t - l) * (v - l) > 0.0 {
                if (t - l).abs() <= (v - l).abs() {
                    t
                } else {
                    v
                }
            } else {
                l
            }
        };
        let par = relax(last.dot(e_par), vel_mps.dot(e_par), target_mps.dot(e_par));
        let perp = relax(
            last.dot(e_perp),
            vel_mps.dot(e_perp),
            target_mps.dot(e_perp),
        );
        let h = e_par * par + e_perp * perp;
        self.last_mps = Some(DVec3::new(h.x, h.y, last.z));
    }

    /// Whether a starting setpoint is set.
    pub fn is_started(&self) -> bool {
        self.last_mps.is_some()
    }

    /// The setpoint to give out for the wanted `target_mps`, m/s, limiting the
    /// world x and y components: at most one cycle's change from the last one
    /// (the first call passes `target_mps` through unless [`reset`](Self::reset) set a start).
    ///
    /// ```
    /// use escapefield_onboard::planner::SetpointLimiter;
    /// use glam::DVec3;
    /// let mut lim = SetpointLimiter::new(5.0, 20.0); // 0.25 m/s per cycle and axis
    /// lim.reset(DVec3::ZERO);
    /// let v = lim.step(DVec3::new(10.0, 0.1, 1.0));
    /// assert!((v.x - 0.25).abs() < 1e-12);  // 5 m/s^2 / 20 Hz
    /// assert!((v.y - 0.1).abs() < 1e-12);   // within the step: passed through
    /// assert!((v.z - 0.15).abs() < 1e-12);  // 3 m/s^2 / 20 Hz
    /// ```
    pub fn step(&mut self, target_mps: DVec3) -> DVec3 {
        self.step_with(target_mps, 0.0)
    }

    /// As [`step`](Self::step), limiting the components along and across the
    /// heading `heading_rad` (rad, counter-clockwise from east).
    ///
    /// ```
    /// use escapefield_onboard::planner::SetpointLimiter;
    /// use glam::DVec3;
    /// let mut lim = SetpointLimiter::new(5.0, 20.0);
    /// lim.reset(DVec3::new(20.0, 0.0, 0.0));
    /// // Slowing down: twice the rate (10 m/s^2 / 20 Hz); speeding up sideways: once.
    /// let v = lim.step_with(DVec3::new(0.0, -5.0, 0.0), 0.0);
    /// assert!((v.x - 19.5).abs() < 1e-12 && (v.y + 0.25).abs() < 1e-12);
    /// ```
    pub fn step_with(&mut self, target_mps: DVec3, heading_rad: f64) -> DVec3 {
        self.step_shaped(target_mps, heading_rad, 1.0)
    }

    /// As [`step_with`](Self::step_with), the component across the heading
    /// speeding up at `side_factor` times the usual rate (at least 1, at most
    /// [`BRAKE_ACCEL_FACTOR`]): an urgent side-step asks for the vehicle's own limit.
    ///
    /// ```
    /// use escapefield_onboard::planner::SetpointLimiter;
    /// use glam::DVec3;
    /// let mut lim = SetpointLimiter::new(8.0, 20.0);
    /// lim.reset(DVec3::new(20.0, 0.0, 0.0));
    /// let v = lim.step_shaped(DVec3::new(20.0, -10.0, 0.0), 0.0, 2.0);
    /// assert!((v.y + 0.8).abs() < 1e-12); // 2 x 8 m/s^2 / 20 Hz
    /// ```
    pub fn step_shaped(&mut self, target_mps: DVec3, heading_rad: f64, side_factor: f64) -> DVec3 {
        let max_h = self.max_step_h_mps;
        let side_factor = if side_factor.is_finite() {
            side_factor.clamp(1.0, BRAKE_ACCEL_FACTOR)
        } else {
            1.0
        };
        let heading = if heading_rad.is_finite() {
            heading_rad
        } else {
            0.0
        };
        let (s, c) = heading.sin_cos();
        let (e_par, e_perp) = (DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0));
        let out = match self.last_mps {
            None => target_mps,
            Some(last) => {
                let brake = self.max_step_h_mps * BRAKE_ACCEL_FACTOR;
                let par = axis_step(last.dot(e_par), target_mps.dot(e_par), max_h, brake);
                let perp = axis_step(
                    last.dot(e_perp),
                    target_mps.dot(e_perp),
                    max_h * side_factor,
                    brake,
                );
                let dz = (target_mps.z - last.z).clamp(-self.max_step_z_mps, self.max_step_z_mps);
                e_par * par + e_perp * perp + DVec3::Z * (last.z + dz)
            }
        };
        let out = if out.is_finite() { out } else { DVec3::ZERO };
        self.last_mps = Some(out);
        out
    }
}
