//! The braking guarantee (our addition, `[shield]`): never faster than the
//! vehicle can stop.
//!
//! Each step the planner's setpoint `u` is tested with a stopping manoeuvre:
//! the vehicle goes on at the velocity it has for `reaction_s` (its
//! reaction: sensing, control and attitude latency), then for one control
//! period moves its velocity toward `u` at no more than the braking
//! deceleration, then (the next step sends rest) brakes straight to rest at
//! that deceleration (horizontally `brake_fraction` of the tilt-limited
//! `g tan(max_tilt)`, or the autopilot's own limit if lower; vertically
//! [`VERTICAL_ACCEL_MPS2`]). The stopping path (three segments) must keep
//! the drone's sphere `min_clearance_m` clear of every perceived surface
//! point (of a mover, as it moves over that time: the path is taken in the
//! mover's frame), and, horizontally, within the sensor's range: space the
//! sensor has not shown to be free is taken as occupied. A drone already
//! nearer than that to a surface may not come nearer.
//!
//! When `u` fails, the setpoint sent is the nearest to `u` of the safe
//! candidates: `u` scaled down (by bisection), `u` turned horizontally by up
//! to 90° either way at full, 70 % and 40 % of its speed, `u` with its
//! component toward the nearest offending point removed (sliding along the
//! surface), `u` without its component along the vehicle's velocity, and
//! level moves of its own in eight directions at 2, 5 and 8 m/s (out of a
//! mover's way). Every candidate but rest is braked 0.1 s of flight at the
//! vehicle's speed longer (the model's error from one step to the next). A
//! vehicle already faster than the range allows
//! ([`ShieldConfig::max_speed_in_range_mps`]) may be sent any candidate no
//! faster than that speed (it slows to it) rather than only rest.
//!
//! When none is safe, a side-step kept while braking is tried (the
//! side-keeping stop: after the first period the vehicle flies toward what
//! the side-step asks across its velocity, as the autopilot's velocity loop
//! does, until its speed along the old way is gone, then rests): what the
//! planner asks across the velocity, the side-step kept from the last step,
//! and the planner's side at 2, 5 and 8 m/s; then, when the planner climbs,
//! its climb kept while braking (at its rate and at the vehicle's fastest),
//! only where the space above is seen (each cut point stands for a column up
//! from it). Then rest. When even rest fails (the vehicle is already too
//! fast or too near), the setpoint is 2 m/s away from the nearest threat, the
//! hardest brake the autopilot's velocity loop flies (for a mover a dodge:
//! 8 m/s across its relative velocity, the speed along it kept, the side held
//! from step to step), and the action says so. A drone already inside the
//! margin is sent out the same way unless the planner's setpoint leaves at
//! 0.5 m/s or more (at rest it would drift).
//!
//! With the guarantee off (the default for now), `range_speed` (on by
//! default) still holds the horizontal setpoint to that range speed,
//! corrected by the vehicle's own speed ([`range_speed_limited`]), so that
//! no planner flies faster than it can stop within what the sensor can show.

use glam::DVec3;
use serde::Deserialize;

use crate::geometry::{closest_on_segment, Geometry};
use crate::perception::{ObstacleShape, TrackedObstacle, MOVER_MIN_SPEED_MPS};
use crate::planner::VERTICAL_ACCEL_MPS2;
use crate::types::VehicleLimits;

/// Standard gravity, m/s².
const G_MPS2: f64 = 9.80665;
/// Bisection steps on the setpoint's scale (1/128 of it).
const BISECTION_STEPS: usize = 7;
/// Sample spacing along the stopping path against an exact shape, m.
const EXACT_SAMPLE_M: f64 = 0.25;
/// The braking of every setpoint but rest is taken this much flight at the
/// vehicle's speed longer: the model's error from one step to the next, s.
const PLAN_MARGIN_S: f64 = 0.1;
/// Inside the margin, the planner's setpoint goes out only if it leaves the
/// nearest threat at least this fast, m/s.
const INSIDE_LEAVE_MPS: f64 = 0.5;
/// The speed of the hardest brake's setpoint away from the surface, m/s.
const BACK_OFF_MPS: f64 = 2.0;
/// A scan's points sample a surface a beam spacing apart: a point this many
/// radians times its range away may have the surface that much nearer the
/// path (the default lidar's 1 deg azimuth step), rad.
const BEAM_GAP_RAD: f64 = 0.0175;
/// After the stop the drone is taken to wait this long where it stopped,
/// in the frame of each mover (a mover closing on the stopped drone is not
/// cleared by stopping), s.
const REST_WATCH_S: f64 = 2.0;
/// What the planner asks across the velocity counts as a side-step from
/// this on (one the guarantee may fly faster while braking), m/s.
const SIDE_STEP_MIN_MPS: f64 = 0.5;
/// Directions of the guarantee's own moves (evenly round the compass) ...
const DODGE_DIRECTIONS: usize = 8;
/// ... at these speeds, m/s; the last is the speed of the dodge out of a
/// mover's way when nothing is safe.
const DODGE_SPEEDS_MPS: [f64; 3] = [2.0, 5.0, 8.0];
/// The horizontal turns of the planner's setpoint the guarantee tries, deg.
const TURN_DEG: [f64; 8] = [5.0, 10.0, 15.0, 20.0, 30.0, 45.0, 60.0, 90.0];
/// ... each at these shares of its speed.
const TURN_SPEED_SHARES: [f64; 3] = [1.0, 0.7, 0.4];
/// A mover's points are looked at out to what it covers in this long, s ...
const MOVER_HORIZON_S: f64 = 8.0;
/// ... and no farther than this, m.
const MOVER_REACH_MAX_M: f64 = 100.0;
/// A dodge out of a mover's way keeps the last step's side while its
/// direction stays within this of the last one's (cosine of 45 deg).
const DODGE_KEEP_COS: f64 = std::f64::consts::FRAC_1_SQRT_2;
/// A dodge goes on this long while its mover's point looks still (a small
/// cluster's velocity estimate comes and goes from scan to scan), s.
const DODGE_HOLD_S: f64 = 0.5;
/// A point is left unmeasured against a stopping path's segments only when
/// its distance from the path's bounds exceeds the margin by this (far more
/// than the rounding of either distance), m.
const BOUNDS_SLACK_M: f64 = 1e-6;
/// The planner's climb counts from this on (one the guarantee may keep
/// while braking, where the space above is seen), m/s.
const CLIMB_MIN_MPS: f64 = 0.5;
/// A drone already inside the margin may keep its distance to within this, m
/// (sliding along a surface it is too near to).
const INSIDE_TOLERANCE_M: f64 = 0.05;

/// The braking guarantee's constants (`[shield]`).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ShieldConfig {
    /// On under every planner; off (the default for now, docs/method.md says
    /// why) flies the planner alone.
    pub enabled: bool,
    /// Clearance kept from every perceived surface beyond the drone's radius
    /// at the end of the stopping path, m.
    pub min_clearance_m: f64,
    /// The vehicle's reaction: how long it goes on at its velocity before a
    /// new setpoint acts (sensing, control and attitude latency), s.
    pub reaction_s: f64,
    /// Largest tilt the autopilot flies, deg (PX4 `MPC_TILTMAX_AIR`,
    /// ArduPilot `ANGLE_MAX`/100).
    pub max_tilt_deg: f64,
    /// Share of the tilt-limited deceleration `g tan(max_tilt)` counted on,
    /// dimensionless.
    pub brake_fraction: f64,
    /// A lower horizontal braking limit of the autopilot, m/s² (ArduPilot's
    /// `WPNAV_ACCEL`/100 in GUIDED velocity control; 0: none).
    pub autopilot_accel_mps2: f64,
    /// The range sensor's reach, m: the stopping path stays this much minus
    /// the drone's radius and clearance from the drone horizontally (infinite
    /// for the oracle; 0 or less: no range limit).
    pub sensor_range_m: f64,
    /// Time between range scans, s: what enters the range is seen up to this
    /// late, so the range counts as that much flight shorter.
    pub scan_period_s: f64,
    /// The autopilot's horizontal velocity gain, 1/s (PX4
    /// `MPC_XY_VEL_P_ACC`): below `decel / gain` the vehicle brakes at only
    /// `gain` times its speed.
    pub velocity_gain_per_s: f64,
    /// With the guarantee off, the horizontal setpoint is still held to the
    /// speed from which the vehicle stops within the sensor's range
    /// ([`ShieldConfig::max_speed_in_range_mps`], less twice the vehicle's
    /// excess over it; docs/method.md, "Never faster than the range
    /// allows"). `false`: the planner's speed as it asks (the paper's).
    pub range_speed: bool,
}

impl Default for ShieldConfig {
    /// Off; 0.5 m clearance; 0.2 s reaction; 45° tilt (PX4's default), 80 % of
    /// its 9.8 m/s² (7.8 m/s²); no autopilot limit; a 40 m lidar at 10 Hz;
    /// PX4's velocity gain `MPC_XY_VEL_P_ACC` = 1.8/s. Fitted to the
    /// simulated quadrotor's measured stops (example `stopping_distance`,
    /// docs/method.md): the model runs longer than the vehicle from 2 to
    /// 20 m/s.
    fn default() -> Self {
        ShieldConfig {
            enabled: false,
            min_clearance_m: 0.5,
            reaction_s: 0.2,
            max_tilt_deg: 45.0,
            brake_fraction: 0.8,
            autopilot_accel_mps2: 0.0,
            sensor_range_m: 40.0,
            scan_period_s: 0.1,
            velocity_gain_per_s: 1.8,
            range_speed: true,
        }
    }
}

impl ShieldConfig {
    /// The horizontal braking deceleration counted on, m/s² (at least 0.1).
    ///
    /// ```
    /// use escapefield_onboard::pilot::ShieldConfig;
    /// let c = ShieldConfig::default();
    /// assert!((c.brake_decel_mps2() - 0.8 * 9.80665).abs() < 1e-9);
    /// let ardu = ShieldConfig { autopilot_accel_mps2: 2.5, ..c };
    /// assert_eq!(ardu.brake_decel_mps2(), 2.5);
    /// ```
    pub fn brake_decel_mps2(&self) -> f64 {
        let tilt = self.max_tilt_deg.clamp(0.0, 89.0).to_radians();
        let mut a = finite_or(self.brake_fraction, 0.0).clamp(0.0, 1.0) * G_MPS2 * tilt.tan();
        if self.autopilot_accel_mps2.is_finite() && self.autopilot_accel_mps2 > 0.0 {
            a = a.min(self.autopilot_accel_mps2);
        }
        a.max(0.1)
    }

    /// The highest steady speed from which the stopping path fits in the
    /// sensor's range with a drone of `radius_m` steered every
    /// `control_period_s`, m/s (infinite without a range limit).
    ///
    /// ```
    /// use escapefield_onboard::pilot::ShieldConfig;
    /// let v = ShieldConfig::default().max_speed_in_range_mps(0.3, 0.05);
    /// assert!(v > 15.0 && v < 25.0, "{v}");
    /// ```
    pub fn max_speed_in_range_mps(&self, radius_m: f64, control_period_s: f64) -> f64 {
        let room = self.sensor_range_m * (1.0 - BEAM_GAP_RAD) - radius_m - self.min_clearance_m;
        if !(self.sensor_range_m.is_finite() && self.sensor_range_m > 0.0) {
            return f64::INFINITY;
        }
        if room <= 0.0 {
            return 0.0;
        }
        // The largest v with v tau + stop(v) <= room, at a steady speed (the
        // reaction, the control period, a scan period and a control period
        // late, and the planning margin flown at v).
        let tau = self.reaction_s.max(0.0)
            + 2.0 * control_period_s.max(0.0)
            + self.scan_period_s.max(0.0)
            + PLAN_MARGIN_S;
        let (mut lo, mut hi) = (0.0, 200.0);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if mid * tau + self.stop_distance_m(mid) <= room {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// [`Self::max_speed_in_range_mps`] for a drone with `limits` (its
    /// radius) steered every `dt_s` (s), each taken as 0 when not finite or
    /// negative, the period also at most 1 s; m/s.
    ///
    /// ```
    /// use escapefield_onboard::pilot::ShieldConfig;
    /// use escapefield_onboard::types::VehicleLimits;
    /// let c = ShieldConfig::default();
    /// let lim = VehicleLimits::default();
    /// assert_eq!(c.range_speed_for(&lim, 0.05), c.max_speed_in_range_mps(0.3, 0.05));
    /// ```
    pub fn range_speed_for(&self, limits: &VehicleLimits, dt_s: f64) -> f64 {
        self.max_speed_in_range_mps(
            finite_or(limits.radius_m, 0.0).max(0.0),
            finite_or(dt_s, 0.05).clamp(0.0, 1.0),
        )
    }

    /// How far the vehicle runs braking from `speed_mps` to rest, m: at the
    /// braking deceleration down to `decel / velocity_gain_per_s`, then
    /// slowing as the autopilot's velocity loop does, at `gain` times its
    /// speed.
    ///
    /// ```
    /// use escapefield_onboard::pilot::ShieldConfig;
    /// let c = ShieldConfig { velocity_gain_per_s: 2.0, brake_fraction: 1.0, max_tilt_deg: 45.0, ..ShieldConfig::default() };
    /// let a = c.brake_decel_mps2();
    /// assert!((c.stop_distance_m(1.0) - 0.5).abs() < 1e-9);          // 1 m/s / 2 per s
    /// let v = 20.0;
    /// let vc = a / 2.0;
    /// assert!((c.stop_distance_m(v) - ((v * v - vc * vc) / (2.0 * a) + vc / 2.0)).abs() < 1e-9);
    /// ```
    pub fn stop_distance_m(&self, speed_mps: f64) -> f64 {
        let (v, a) = (speed_mps.abs(), self.brake_decel_mps2());
        let k = self.gain_per_s();
        let vc = a / k;
        if v <= vc {
            v / k
        } else {
            (v * v - vc * vc) / (2.0 * a) + vc / k
        }
    }

    /// How long the braking of [`Self::stop_distance_m`] takes to bring the
    /// vehicle within 14 % of rest (two velocity-loop time constants below
    /// `decel / gain`), s.
    pub fn stop_time_s(&self, speed_mps: f64) -> f64 {
        let (v, a) = (speed_mps.abs(), self.brake_decel_mps2());
        let k = self.gain_per_s();
        let vc = a / k;
        ((v - vc).max(0.0) / a) + 2.0 / k
    }

    /// The velocity gain, at least 0.1/s.
    fn gain_per_s(&self) -> f64 {
        finite_or(self.velocity_gain_per_s, 1.0).max(0.1)
    }
}

/// What the guarantee did to one setpoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ShieldAction {
    /// Off, or nothing to do: the planner's setpoint went out as it was.
    #[default]
    Passed,
    /// The setpoint was limited to one the vehicle can stop from.
    Limited,
    /// Not even rest keeps the margin (too fast or too near already, or a
    /// mover closing): the setpoint backs away from the nearest threat.
    CannotStop,
    /// With the guarantee off, the horizontal setpoint was held to the speed
    /// from which the vehicle stops within the sensor's range
    /// ([`ShieldConfig::range_speed`]).
    RangeSpeed,
}

impl ShieldAction {
    /// The lower-case name used in logs and files.
    ///
    /// ```
    /// use escapefield_onboard::pilot::ShieldAction;
    /// assert_eq!(ShieldAction::CannotStop.as_str(), "cannot-stop");
    /// ```
    pub fn as_str(&self) -> &'static str {
        match self {
            ShieldAction::Passed => "",
            ShieldAction::Limited => "limited",
            ShieldAction::CannotStop => "cannot-stop",
            ShieldAction::RangeSpeed => "range-speed",
        }
    }
}

/// Gain of the range speed's correction by the vehicle's own speed,
/// dimensionless (as the escape's braking cap, `brake_excess_gain`): a
/// vehicle short of the range speed may be sent this many times its
/// shortfall above it, so that it speeds up at its usual rate; one over it
/// is sent this many times its excess below it.
const RANGE_EXCESS_GAIN: f64 = 2.0;

/// `wanted_mps` with its horizontal part no faster than the range speed
/// `range_mps` (m/s) corrected by the vehicle's own horizontal speed
/// (`vel_mps`): at most `range + gain (range - |v|)`, never below zero.
/// Direction and vertical part are kept.
///
/// ```
/// use escapefield_onboard::pilot::range_speed_limited;
/// use glam::DVec3;
/// // Flying at the range speed: the setpoint is held to it.
/// let (u, _) = range_speed_limited(DVec3::new(25.0, 0.0, 1.0), DVec3::new(20.0, 0.0, 0.0), 20.0);
/// assert!((u.x - 20.0).abs() < 1e-9 && u.z == 1.0);
/// // Well below it: the setpoint goes out as it was.
/// let v = DVec3::new(25.0, 0.0, 0.0);
/// assert_eq!(range_speed_limited(v, DVec3::new(5.0, 0.0, 0.0), 20.0).0, v);
/// ```
pub fn range_speed_limited(
    wanted_mps: DVec3,
    vel_mps: DVec3,
    range_mps: f64,
) -> (DVec3, ShieldAction) {
    // `hypot`, not `length`: no overflow for a setpoint near f64's limit.
    let v_h = if vel_mps.is_finite() {
        vel_mps.x.hypot(vel_mps.y)
    } else {
        0.0
    };
    let cap = (range_mps + RANGE_EXCESS_GAIN * (range_mps - v_h)).max(0.0);
    let h = wanted_mps.x.hypot(wanted_mps.y);
    if !(wanted_mps.is_finite() && cap.is_finite() && h > cap) {
        return (wanted_mps, ShieldAction::Passed);
    }
    let k = cap / h;
    (
        DVec3::new(wanted_mps.x * k, wanted_mps.y * k, wanted_mps.z),
        ShieldAction::RangeSpeed,
    )
}

/// The braking guarantee: its constants, its scratch space and the one thing
/// it keeps from one step to the next (the side-step it last kept).
#[derive(Debug, Clone, PartialEq)]
pub struct Shield {
    cfg: ShieldConfig,
    /// The drone's radius plus the clearance, m (set each step).
    keep_m: f64,
    /// How much longer the braking of a setpoint other than rest is taken,
    /// m (set each step: [`PLAN_MARGIN_S`] of flight at the vehicle's speed).
    margin_m: f64,
    /// The control period, s (set each step).
    dt_s: f64,
    /// The drone's position and velocity this step, m and m/s.
    p0: DVec3,
    v0: DVec3,
    /// How far the stop of rest reaches horizontally this step, m.
    rest_far_m: f64,
    /// The highest steady speed whose stop fits in the sensor's range this
    /// step, m/s ([`ShieldConfig::max_speed_in_range_mps`]).
    range_speed_mps: f64,
    /// The last range speed worked out and the radius and control period
    /// (their bits) it was worked out for: the same each step of a flight,
    /// so its bisection runs once.
    range_memo: Option<(u64, u64, f64)>,
    /// The side-step last sent as a side-keeping stop, m/s: offered again
    /// the next step, so that a brake begun round a face goes on round it
    /// whatever the planner asks next.
    kept_side_mps: Option<DVec3>,
    /// The dodge out of a mover's way sent the last step, if one was: the
    /// next dodge keeps its side.
    kept_dodge: Option<Dodge>,
    /// Surface points near enough to matter this step (scratch).
    near: Vec<Near>,
    /// The exact shapes (the oracle) this step and their velocities (scratch).
    exact: Vec<(Geometry, DVec3)>,
    /// Cut points near enough to matter this step (scratch), m.
    cut_near: Vec<DVec3>,
}

/// A surface point near the stopping paths, with its obstacle's velocity.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Near {
    pos_m: DVec3,
    vel_mps: DVec3,
    /// Its distance from the drone now, m.
    now_m: f64,
    /// Its obstacle: the index in the step's obstacle list.
    owner: usize,
}

/// A dodge out of a mover's way: its horizontal direction (unit), the
/// direction of the mover's relative velocity (unit, along which the
/// drone's speed is kept) and how long it has gone on with no mover seen, s.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dodge {
    dir: glam::DVec2,
    along: glam::DVec2,
    held_s: f64,
}

impl Dodge {
    /// Its setpoint for a drone moving at `v0_mps`: `speed_mps` along `dir`,
    /// the drone's speed along `along` kept, level, m/s.
    fn setpoint_mps(&self, v0_mps: DVec3, speed_mps: f64) -> DVec3 {
        let d = self.dir * speed_mps + self.along * v0_mps.truncate().dot(self.along);
        DVec3::new(d.x, d.y, 0.0)
    }
}

/// The surface point a stopping path comes nearest to, and its obstacle.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Worst {
    pos_m: DVec3,
    vel_mps: DVec3,
    owner: Owner,
}

/// The obstacle of a surface point: perceived points (the index in the
/// step's obstacle list) or an exact shape (its centre, m).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Owner {
    Points(usize),
    Exact(DVec3),
}

/// The most corners a stopping path has: the start, the reaction, the
/// control period, up to [`KEEP_SIDE_CORNERS`] and the end of a
/// side-keeping brake, the rest, and the wait at rest.
const MAX_CORNERS: usize = 6 + KEEP_SIDE_CORNERS;
/// Corners recorded along the brake of a side-keeping stop.
const KEEP_SIDE_CORNERS: usize = 10;
/// The integration step of a side-keeping stop, s.
const KEEP_SIDE_STEP_S: f64 = 0.05;
/// A side-keeping stop's brake ends when the speed along the way the vehicle
/// was going is down to this, m/s ...
const KEEP_SIDE_DONE_MPS: f64 = 0.2;
/// ... or after this long, s.
const KEEP_SIDE_MAX_S: f64 = 8.0;

/// One stopping path: corners and the times they are reached, from the
/// drone now to rest.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StopPath {
    corners: [(DVec3, f64); MAX_CORNERS],
    /// How many of `corners` are in use (at least 2).
    n: usize,
}

impl StopPath {
    /// A path through `corners` (at least 2, at most [`MAX_CORNERS`]).
    fn through(corners: &[(DVec3, f64)]) -> Self {
        let mut s = StopPath {
            corners: [(DVec3::ZERO, 0.0); MAX_CORNERS],
            n: corners.len().min(MAX_CORNERS),
        };
        s.corners[..s.n].copy_from_slice(&corners[..s.n]);
        s
    }

    /// The corners in use.
    fn used(&self) -> &[(DVec3, f64)] {
        &self.corners[..self.n]
    }

    /// The last corner: where the vehicle waits at rest, m, and when, s.
    fn last(&self) -> (DVec3, f64) {
        self.corners[self.n - 1]
    }

    /// The last corner: where the vehicle comes to rest, m.
    fn end(&self) -> DVec3 {
        self.last().0
    }

    /// The farthest horizontal distance of a corner from the first, m.
    fn horizontal_reach_m(&self) -> f64 {
        let p0 = self.corners[0].0.truncate();
        self.used()
            .iter()
            .map(|(p, _)| (p.truncate() - p0).length())
            .fold(0.0, f64::max)
    }

    /// The bounds of its corners (and so of the whole path), m.
    fn bounds_m(&self) -> (DVec3, DVec3) {
        self.used().iter().fold(
            (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), (p, _)| (lo.min(*p), hi.max(*p)),
        )
    }

    /// Its length, m.
    fn length_m(&self) -> f64 {
        self.used()
            .windows(2)
            .map(|w| (w[1].0 - w[0].0).length())
            .sum()
    }

    /// The least distance from `q_m` to the path taken in the frame of a
    /// point moving at `vel_mps` from `q_m` now, m.
    fn distance_m(&self, q_m: DVec3, vel_mps: DVec3) -> f64 {
        let at = |k: usize| self.corners[k].0 - vel_mps * self.corners[k].1;
        let mut d = f64::INFINITY;
        for k in 0..self.n - 1 {
            d = d.min(seg_dist(q_m, at(k), at(k + 1)));
        }
        d
    }
}

impl Shield {
    /// A guarantee with the constants `cfg`.
    pub fn new(cfg: ShieldConfig) -> Self {
        Shield {
            cfg,
            keep_m: 0.0,
            margin_m: 0.0,
            dt_s: 0.05,
            p0: DVec3::ZERO,
            v0: DVec3::ZERO,
            rest_far_m: 0.0,
            range_speed_mps: f64::INFINITY,
            range_memo: None,
            kept_side_mps: None,
            kept_dodge: None,
            near: Vec::new(),
            exact: Vec::new(),
            cut_near: Vec::new(),
        }
    }

    /// [`ShieldConfig::range_speed_for`], worked out again only when the
    /// radius or the period changed, m/s.
    fn range_speed(&mut self, limits: &VehicleLimits, dt_s: f64) -> f64 {
        let key = (limits.radius_m.to_bits(), dt_s.to_bits());
        match self.range_memo {
            Some((r, d, v)) if (r, d) == key => v,
            _ => {
                let v = self.cfg.range_speed_for(limits, dt_s);
                self.range_memo = Some((key.0, key.1, v));
                v
            }
        }
    }

    /// Its constants.
    pub fn config(&self) -> &ShieldConfig {
        &self.cfg
    }

    /// The setpoint velocity to send instead of the planner's `wanted_mps`
    /// (world frame, m/s) for a vehicle at `pos_m` moving at `vel_mps`, with
    /// the perceived `obstacles` and the vehicle's `limits`; every input
    /// finite (the pilot checks). `dt_s` is the control period.
    pub fn apply(
        &mut self,
        wanted_mps: DVec3,
        pos_m: DVec3,
        vel_mps: DVec3,
        obstacles: &[TrackedObstacle],
        limits: &VehicleLimits,
        dt_s: f64,
    ) -> (DVec3, ShieldAction) {
        if !self.cfg.enabled && self.cfg.range_speed {
            let range_mps = self.range_speed(limits, dt_s);
            return range_speed_limited(wanted_mps, vel_mps, range_mps);
        }
        if !(self.cfg.enabled && wanted_mps.is_finite() && pos_m.is_finite()) {
            return (wanted_mps, ShieldAction::Passed);
        }
        let vel = if vel_mps.is_finite() {
            vel_mps
        } else {
            DVec3::ZERO
        };
        let u = wanted_mps;
        self.dt_s = finite_or(dt_s, 0.05).clamp(0.0, 1.0);
        self.keep_m = finite_or(limits.radius_m, 0.0).max(0.0)
            + finite_or(self.cfg.min_clearance_m, 0.0).max(0.0);
        self.margin_m = PLAN_MARGIN_S * vel.length();
        (self.p0, self.v0) = (pos_m, vel);
        self.rest_far_m = self.path(DVec3::ZERO).horizontal_reach_m();
        self.range_speed_mps = self.range_speed(limits, self.dt_s);
        let kept = self.kept_side_mps.take();
        let mut dodge = None;
        let reach_m = self.reach_m(u) + self.keep_m + self.margin_m;
        self.collect(obstacles, reach_m);

        let (out, action) = if self.inside_margin() {
            // Inside the margin already: rest would only hold the drone
            // there, and a velocity loop at rest drifts. Out, at the planner's
            // setpoint if it leaves fast enough, else straight away.
            let (away, away_dodge) = self.back_off();
            let leaving = away
                .try_normalize()
                .is_some_and(|d| u.dot(d) >= INSIDE_LEAVE_MPS);
            if leaving && self.safe(u) {
                (u, ShieldAction::Passed)
            } else {
                dodge = away_dodge;
                (away, ShieldAction::Limited)
            }
        } else if self.safe(u) {
            (u, ShieldAction::Passed)
        } else {
            match self.nearest_safe(u) {
                Some(v) => (v, ShieldAction::Limited),
                // Braking keeps the margin itself, only not the extra one:
                // brake, keeping what the planner asks across the velocity
                // (a side-step goes on while the vehicle slows), or the
                // side-step kept from the last step, if that is safe.
                None => match self.first_safe_side_step(u, kept, obstacles, limits, reach_m) {
                    Some(c) => {
                        self.kept_side_mps = Some(c);
                        (c, ShieldAction::Limited)
                    }
                    None if self.safe_with(DVec3::ZERO, 0.0) => {
                        (DVec3::ZERO, ShieldAction::Limited)
                    }
                    None => {
                        let (away, away_dodge) = self.back_off();
                        dodge = away_dodge;
                        (away, ShieldAction::CannotStop)
                    }
                },
            }
        };
        self.kept_dodge = dodge;
        (out, action)
    }

    /// Whether some perceived surface is nearer than the margin now.
    fn inside_margin(&self) -> bool {
        self.near.iter().any(|n| n.now_m < self.keep_m)
            || self
                .exact
                .iter()
                .any(|(g, _)| g.distance(self.p0) < self.keep_m)
    }

    /// The surface point that the stopping path `s` comes nearest to
    /// relative to the margin kept from it (for an exact shape its point
    /// nearest the drone), with its obstacle. `None` with nothing perceived.
    fn worst_point(&self, s: &StopPath) -> Option<Worst> {
        let points = self.near.iter().map(|n| {
            let excess = s.distance_m(n.pos_m, n.vel_mps) - self.keep_from(n.now_m);
            (excess, n.pos_m, n.vel_mps, Owner::Points(n.owner))
        });
        let exact = self.exact.iter().map(|(g, vel)| {
            let end = s.end() - *vel * s.last().1;
            (
                g.distance(end) - self.keep_m,
                g.nearest_point(self.p0),
                *vel,
                Owner::Exact(g.center()),
            )
        });
        points
            .chain(exact)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, pos_m, vel_mps, owner)| Worst {
                pos_m,
                vel_mps,
                owner,
            })
    }

    /// The centre of `owner`: the mean of its points near enough to matter,
    /// or an exact shape's centre, m.
    fn centre_m(&self, owner: Owner) -> DVec3 {
        match owner {
            Owner::Points(owner) => {
                let (sum, count) = self
                    .near
                    .iter()
                    .filter(|n| n.owner == owner)
                    .fold((DVec3::ZERO, 0usize), |(sum, k), n| (sum + n.pos_m, k + 1));
                sum / count.max(1) as f64
            }
            Owner::Exact(centre_m) => centre_m,
        }
    }

    /// The hardest brake: away from the surface point the stopping path of
    /// rest comes nearest to (relative to the margin) at [`BACK_OFF_MPS`], so
    /// that the autopilot's velocity loop brakes at its limit instead of
    /// easing into the surface; for a mover's point, across its relative
    /// velocity at the fastest dodge speed (stopping does not keep clear of
    /// a mover), on the side of the mover's centre the drone is on, or, while
    /// the dodge's direction stays near the last step's, on the last step's
    /// side (a head-on mover's centre is nearly on the drone's line, and the
    /// side must not flip from step to step), and for up to [`DODGE_HOLD_S`]
    /// through points that look still; straight rest when there is no such
    /// point. Also the dodge, if it is one.
    fn back_off(&self) -> (DVec3, Option<Dodge>) {
        let (p0, v0) = (self.p0, self.v0);
        let dodge_mps = DODGE_SPEEDS_MPS[DODGE_SPEEDS_MPS.len() - 1];
        let Some(worst) = self.worst_point(&self.path(DVec3::ZERO)) else {
            return (DVec3::ZERO, None);
        };
        let (q, vel) = (worst.pos_m, worst.vel_mps);
        if vel.truncate().length() > MOVER_MIN_SPEED_MPS {
            let centre = self.centre_m(worst.owner);
            let rel = (vel - v0).truncate();
            let across = rel.perp().normalize_or_zero();
            let kept = self
                .kept_dodge
                .map(|last| last.dir.dot(across))
                .filter(|c| c.abs() >= DODGE_KEEP_COS);
            let side = match kept {
                Some(c) => c.signum(),
                None if (p0 - centre).truncate().dot(across) >= 0.0 => 1.0,
                None => -1.0,
            };
            // The velocity along the relative velocity is kept: the
            // autopilot's acceleration goes into the dodge, not into braking.
            let dodge = Dodge {
                dir: across * side,
                along: rel.normalize_or_zero(),
                held_s: 0.0,
            };
            let held = (dodge.dir != glam::DVec2::ZERO).then_some(dodge);
            return (dodge.setpoint_mps(v0, dodge_mps), held);
        }
        // The point looks still: a dodge under way goes on for a while (its
        // mover's velocity estimate may be gone for a scan).
        if let Some(last) = self.kept_dodge {
            let held_s = last.held_s + self.dt_s;
            if held_s <= DODGE_HOLD_S {
                let dodge = Dodge { held_s, ..last };
                return (dodge.setpoint_mps(v0, dodge_mps), Some(dodge));
            }
        }
        let away = (p0 - q)
            .try_normalize()
            .map_or(DVec3::ZERO, |away| away * BACK_OFF_MPS);
        (away, None)
    }

    /// The side-steps tried as side-keeping stops, in order: what `u` asks
    /// across the velocity, `kept`, and, when `u` asks at least
    /// [`SIDE_STEP_MIN_MPS`] across horizontally, the same direction at
    /// each of [`DODGE_SPEEDS_MPS`] faster than that (the planner's side-step
    /// ramps up its speed; braking hard, the vehicle needs more sideways to
    /// get round), m/s. Never faster up or down: above and below the lidar's
    /// rings what is free is not known (a climb over a face seen only up to
    /// the top ring was hit in the benchmark's `walls` at 20 m/s).
    fn side_steps(&self, u: DVec3, kept: Option<DVec3>) -> impl Iterator<Item = DVec3> {
        let across = across_velocity(u, self.v0);
        let h = across.truncate();
        let dir = (h.length() >= SIDE_STEP_MIN_MPS)
            .then(|| h.try_normalize())
            .flatten();
        let faster = DODGE_SPEEDS_MPS.into_iter().filter_map(move |speed| {
            let dir = dir?;
            (speed > h.length()).then(|| DVec3::new(dir.x * speed, dir.y * speed, across.z))
        });
        std::iter::once(across).chain(kept).chain(faster)
    }

    /// The safe setpoint nearest to `u` among: `u` scaled down (the largest
    /// safe scale), `u` turned horizontally by up to 90° either way at full,
    /// 70 % and 40 % of its speed, `u` sliding along the surface it comes
    /// nearest to, `u` without its component along the velocity, and level
    /// moves in eight directions at 2, 5 and 8 m/s; `None` when none is safe.
    fn nearest_safe(&self, u: DVec3) -> Option<DVec3> {
        let mut best = self.largest_safe(u);
        let mut best_d = best.map_or(f64::INFINITY, |b| (b - u).length());
        let mut offer = |c: DVec3, this: &Self| {
            let d = (c - u).length();
            if d < best_d && this.safe(c) {
                best = Some(c);
                best_d = d;
            }
        };
        if let Some(s) = self.slide_direction(u) {
            offer(s, self);
        }
        offer(across_velocity(u, self.v0), self);
        // Moves of their own, for when the planner's setpoint is nowhere near
        // a safe one (a mover closing on a drone at rest).
        for k in 0..DODGE_DIRECTIONS {
            let dir =
                glam::DVec2::from_angle(k as f64 * std::f64::consts::TAU / DODGE_DIRECTIONS as f64);
            for speed in DODGE_SPEEDS_MPS {
                offer(DVec3::new(dir.x * speed, dir.y * speed, 0.0), self);
            }
        }
        let h = u.truncate();
        if h.length() > 1e-6 {
            for deg in TURN_DEG {
                for sign in [1.0, -1.0] {
                    let r = glam::DVec2::from_angle(sign * deg.to_radians()).rotate(h);
                    for f in TURN_SPEED_SHARES {
                        offer(DVec3::new(r.x * f, r.y * f, u.z), self);
                    }
                }
            }
        }
        best
    }

    /// The largest `alpha` in [0, 1] (to 1/128) for which `alpha u` is
    /// safe, as that setpoint; `None` when not even rest is.
    fn largest_safe(&self, u: DVec3) -> Option<DVec3> {
        if !self.safe(DVec3::ZERO) {
            return None;
        }
        let (mut lo, mut hi) = (0.0, 1.0);
        for _ in 0..BISECTION_STEPS {
            let mid = 0.5 * (lo + hi);
            if self.safe(u * mid) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(u * lo)
    }

    /// `u` without its component toward the surface point its stopping path
    /// comes nearest to (relative to the margin), if it has one.
    fn slide_direction(&self, u: DVec3) -> Option<DVec3> {
        let q = self.worst_point(&self.path(u))?.pos_m;
        let n = (q - self.p0).try_normalize()?;
        let toward = u.dot(n);
        (toward > 0.0).then(|| u - n * toward)
    }

    /// The stopping path of the setpoint `u` (see the module documentation).
    fn path(&self, u: DVec3) -> StopPath {
        self.path_with(u, 0.0)
    }

    /// The reaction and the first control period toward `u`: the corners
    /// after each (position, m; time, s) and the velocity after the period, m/s.
    fn first_period(&self, u: DVec3) -> ((DVec3, f64), (DVec3, f64), DVec3) {
        let (p0, v0) = (self.p0, self.v0);
        let delay_s = finite_or(self.cfg.reaction_s, 0.0).max(0.0);
        let dt_s = self.dt_s;
        let a_h = self.cfg.brake_decel_mps2();
        let pa = p0 + v0 * delay_s;
        // Toward u for one period, at the braking limits per axis group.
        let dh = (u - v0).truncate().clamp_length_max(a_h * dt_s);
        let dz = (u.z - v0.z).clamp(-VERTICAL_ACCEL_MPS2 * dt_s, VERTICAL_ACCEL_MPS2 * dt_s);
        let v1 = v0 + DVec3::new(dh.x, dh.y, dz);
        let pb = pa + (v0 + v1) * (0.5 * dt_s);
        ((pa, delay_s), (pb, delay_s + dt_s), v1)
    }

    /// The straight brake to rest from `p_m` at `v_mps`, reached at `t_s`:
    /// where it ends, m, and when, s; `extra_m` lengthens it.
    fn brake_to_rest(&self, p_m: DVec3, v_mps: DVec3, t_s: f64, extra_m: f64) -> (DVec3, f64) {
        let vh = v_mps.truncate();
        let sh = vh.length();
        let stop_h = vh.normalize_or_zero() * (self.cfg.stop_distance_m(sh) + extra_m);
        let stop_z = v_mps.z * v_mps.z.abs() / (2.0 * VERTICAL_ACCEL_MPS2);
        let t_stop = self
            .cfg
            .stop_time_s(sh)
            .max(v_mps.z.abs() / VERTICAL_ACCEL_MPS2);
        (p_m + DVec3::new(stop_h.x, stop_h.y, stop_z), t_s + t_stop)
    }

    /// The stopping path of the setpoint `u`; `extra_m` lengthens the braking (the model's error).
    fn path_with(&self, u: DVec3, extra_m: f64) -> StopPath {
        let (a, b, v1) = self.first_period(u);
        let (pc, tc) = self.brake_to_rest(b.0, v1, b.1, extra_m);
        // At rest it waits for what moves: a mover still closing on the
        // stopped drone is not cleared by the stop.
        StopPath::through(&[(self.p0, 0.0), a, b, (pc, tc), (pc, tc + REST_WATCH_S)])
    }

    /// The stopping path of a side-step kept while braking: `u` for one
    /// control period, then what `u` asks across the way the vehicle then
    /// goes (its component along that way dropped), flown as the autopilot's
    /// velocity loop flies it (the velocity error times
    /// `velocity_gain_per_s`, at most the braking deceleration; vertically
    /// braking at [`VERTICAL_ACCEL_MPS2`]: no climb is counted on) until the
    /// speed along that way is gone, then rest. `extra_m` lengthens the last
    /// braking (the model's error).
    fn path_keeping_side(&self, u: DVec3, extra_m: f64) -> StopPath {
        self.path_keeping(u, extra_m, false)
    }

    /// [`Self::path_keeping_side`], also keeping `u`'s climb while it brakes
    /// when `climb` (the vertical speed flown toward `u.z`).
    fn path_keeping(&self, u: DVec3, extra_m: f64, climb: bool) -> StopPath {
        let (a, (pb, tb), v1) = self.first_period(u);
        let along = v1.truncate().normalize_or_zero();
        let uh = u.truncate();
        let target_h = uh - along * uh.dot(along).max(0.0);
        let a_h = self.cfg.brake_decel_mps2();
        let k = self.cfg.gain_per_s();
        let dz_max = VERTICAL_ACCEL_MPS2 * KEEP_SIDE_STEP_S;
        let target_z = if climb { u.z } else { 0.0 };
        let steps_max = (KEEP_SIDE_MAX_S / KEEP_SIDE_STEP_S) as usize;
        let expected = (self.cfg.stop_time_s(v1.truncate().length()) / KEEP_SIDE_STEP_S).ceil();
        let every = ((expected / KEEP_SIDE_CORNERS as f64).ceil() as usize).max(1);
        let mut corners = [(DVec3::ZERO, 0.0); MAX_CORNERS];
        corners[..3].copy_from_slice(&[(self.p0, 0.0), a, (pb, tb)]);
        let mut n = 3;
        let (mut p, mut v, mut t) = (pb, v1, tb);
        for i in 1..=steps_max {
            let vh = v.truncate();
            let dv_h = ((target_h - vh) * k).clamp_length_max(a_h) * KEEP_SIDE_STEP_S;
            let dv_z = (target_z - v.z).clamp(-dz_max, dz_max);
            let next = v + DVec3::new(dv_h.x, dv_h.y, dv_z);
            p += (v + next) * (0.5 * KEEP_SIDE_STEP_S);
            v = next;
            t += KEEP_SIDE_STEP_S;
            let done = v.truncate().dot(along) <= KEEP_SIDE_DONE_MPS;
            if (done || i % every == 0) && n < 3 + KEEP_SIDE_CORNERS {
                corners[n] = (p, t);
                n += 1;
            }
            if done {
                break;
            }
        }
        if corners[n - 1].0 != p {
            corners[n] = (p, t);
            n += 1;
        }
        let (pc, tc) = self.brake_to_rest(p, v, t, extra_m);
        corners[n] = (pc, tc);
        corners[n + 1] = (pc, tc + REST_WATCH_S);
        StopPath { corners, n: n + 2 }
    }

    /// How far any stopping path between rest and `u` reaches from `p0`, m.
    fn reach_m(&self, u: DVec3) -> f64 {
        self.path(u)
            .length_m()
            .max(self.path(DVec3::ZERO).length_m())
    }

    /// The first of [`Self::side_steps`] whose side-keeping stop keeps the
    /// margin itself, the surface points gathered again first if those stops
    /// reach farther than `collected_m` (the reach the points were gathered
    /// for); only when nothing else is safe, so the planner step's usual
    /// cost does not include them.
    fn first_safe_side_step(
        &mut self,
        u: DVec3,
        kept: Option<DVec3>,
        obstacles: &[TrackedObstacle],
        limits: &VehicleLimits,
        collected_m: f64,
    ) -> Option<DVec3> {
        let mut paths: Vec<(DVec3, StopPath, bool)> = self
            .side_steps(u, kept)
            .map(|c| (c, self.path_keeping_side(c, 0.0), false))
            .collect();
        // A climb the planner asks for, kept while braking: only where the
        // space above is seen (a cut point stands for a column up from it).
        // Its climb, and the vehicle's fastest (the planner's escape over a
        // face ramps its climb up), under the altitude band's top.
        if u.z >= CLIMB_MIN_MPS {
            let c = across_velocity(u, self.v0);
            let climb_max_mps = finite_or(limits.climb_speed_mps, 0.0).max(0.0);
            let top_m = finite_or(limits.max_altitude_m, f64::INFINITY);
            let faster = (climb_max_mps > c.z).then_some(climb_max_mps);
            for climb_mps in std::iter::once(c.z).chain(faster) {
                let c = DVec3::new(c.x, c.y, climb_mps);
                let s = self.path_keeping(c, 0.0, true);
                if s.used().iter().all(|(p, _)| p.z <= top_m) {
                    paths.push((c, s, true));
                }
            }
        }
        let reach_m = paths
            .iter()
            .map(|(_, s, _)| s.length_m() + self.keep_m + self.margin_m)
            .fold(collected_m, f64::max);
        if reach_m > collected_m {
            self.collect(obstacles, reach_m);
        }
        paths
            .into_iter()
            .find(|(c, s, climb)| self.safe_path(s, *c) && (!climb || self.clear_of_columns(s)))
            .map(|(c, _, _)| c)
    }

    /// The surface points within `reach_m` of the drone (a mover's, within
    /// what it covers over the longest stop as well), and every exact shape.
    fn collect(&mut self, obstacles: &[TrackedObstacle], reach_m: f64) {
        let p0 = self.p0;
        self.near.clear();
        self.cut_near.clear();
        self.exact.clear();
        for (owner, o) in obstacles.iter().enumerate() {
            let vel = finite_vec(o.vel_mps);
            let pts = match &o.shape {
                ObstacleShape::Points(pts) => pts,
                ObstacleShape::Exact(g) => {
                    self.exact.push((*g, vel));
                    continue;
                }
            };
            let r = reach_m + (vel.length() * MOVER_HORIZON_S).min(MOVER_REACH_MAX_M);
            let r2 = r * r;
            for q in pts {
                let d2 = (q.pos_m - p0).length_squared();
                if !(q.pos_m.is_finite() && d2 <= r2) {
                    continue;
                }
                if q.cut {
                    // Where the sensor's coverage ends, not a surface (kept
                    // apart, for the climbs).
                    self.cut_near.push(q.pos_m);
                } else {
                    self.near.push(Near {
                        pos_m: q.pos_m,
                        vel_mps: vel,
                        now_m: d2.sqrt(),
                        owner,
                    });
                }
            }
        }
    }

    /// Whether the stopping path of `u` keeps the margin and the range.
    fn safe(&self, u: DVec3) -> bool {
        self.safe_with(u, self.margin_m)
    }

    /// The margin to keep from a surface point now `now_m` away: the full
    /// margin widened by what a scan can miss between its beams at that
    /// range ([`BEAM_GAP_RAD`]), or (already inside it) no nearer than now, m.
    fn keep_from(&self, now_m: f64) -> f64 {
        (self.keep_m + BEAM_GAP_RAD * now_m)
            .min(now_m - INSIDE_TOLERANCE_M)
            .max(0.0)
    }

    /// [`Self::safe`] with the braking lengthened by `extra_m`.
    fn safe_with(&self, u: DVec3, extra_m: f64) -> bool {
        self.safe_path(&self.path_with(u, extra_m), u)
    }

    /// Whether the path `s` keeps the margin from the column up from each
    /// cut point (above the field of view, or beyond where it was hidden, the
    /// obstacle may go on up): no segment reaching within the margin of a
    /// cut point's height comes horizontally within the margin of it.
    fn clear_of_columns(&self, s: &StopPath) -> bool {
        let keep = self.keep_m;
        s.used().windows(2).all(|w| {
            let (a, b) = (w[0].0, w[1].0);
            let top_m = a.z.max(b.z);
            self.cut_near.iter().all(|q| {
                top_m < q.z - keep
                    || seg_dist(
                        q.truncate().extend(0.0),
                        a.truncate().extend(0.0),
                        b.truncate().extend(0.0),
                    ) >= keep
            })
        })
    }

    /// Whether the stopping path `s` of the setpoint `u` keeps the margin
    /// and the range.
    fn safe_path(&self, s: &StopPath, u: DVec3) -> bool {
        let range = self.cfg.sensor_range_m;
        if range.is_finite() && range > 0.0 {
            let far = s.horizontal_reach_m();
            // What enters the range is seen up to a scan and a step late.
            let late_m =
                self.v0.truncate().length() * (self.cfg.scan_period_s.max(0.0) + self.dt_s);
            // Rest always passes this test: the range bounds how far the
            // stop may reach beyond the shortest stop there is. A vehicle
            // already faster than the range allows may be sent any setpoint
            // no faster than that speed and than its own (it slows to it)
            // rather than only rest.
            let speed = u.truncate().length();
            let slowing = speed <= self.range_speed_mps.min(self.v0.truncate().length());
            if far + self.keep_m + BEAM_GAP_RAD * range + late_m > range
                && far > self.rest_far_m + 1e-9
                && !slowing
            {
                return false;
            }
        }
        // A still point farther than the margin from the path's bounds is
        // farther from the path itself: only the points near the bounds are
        // measured against its segments (the same answer, for a fraction of
        // the work when a large face is in view).
        let (lo, hi) = s.bounds_m();
        if self.near.iter().any(|n| {
            let keep = self.keep_from(n.now_m);
            if n.vel_mps == DVec3::ZERO {
                let gap_m = (lo - n.pos_m).max(n.pos_m - hi).max(DVec3::ZERO).length();
                if gap_m >= keep + BOUNDS_SLACK_M {
                    return false;
                }
            }
            s.distance_m(n.pos_m, n.vel_mps) < keep
        }) {
            return false;
        }
        for (g, vel) in &self.exact {
            let keep = self.keep_from(g.distance(self.p0));
            for w in s.used().windows(2) {
                let ((a, ta), (b, tb)) = (w[0], w[1]);
                let n = (((b - a).length() / EXACT_SAMPLE_M).ceil() as usize).clamp(1, 400);
                for i in 0..=n {
                    let f = i as f64 / n as f64;
                    let q = a + (b - a) * f - *vel * (ta + (tb - ta) * f);
                    if g.distance(q) < keep {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// `u` without its component along the velocity `v_mps` (what it asks
/// across the way the vehicle goes); `u` itself at rest.
fn across_velocity(u: DVec3, v_mps: DVec3) -> DVec3 {
    match v_mps.try_normalize() {
        Some(d) => u - d * u.dot(d).max(0.0),
        None => u,
    }
}

/// A non-finite vector as zero.
fn finite_vec(v: DVec3) -> DVec3 {
    if v.is_finite() {
        v
    } else {
        DVec3::ZERO
    }
}

/// Distance from `p` to the segment `a`-`b`, m.
fn seg_dist(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    (closest_on_segment(p, a, b).1 - p).length()
}

/// `x`, or `or` when it is not finite.
fn finite_or(x: f64, or: f64) -> f64 {
    if x.is_finite() {
        x
    } else {
        or
    }
}
