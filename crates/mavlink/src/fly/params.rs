//! The autopilot's own limits: `fly` reads them at start (PARAM_REQUEST_READ)
//! and flies with the smaller of the configuration's and the autopilot's, so
//! that the planner times its manoeuvres for the vehicle it has (PX4 clamps
//! offboard velocity setpoints at `MPC_XY_VEL_MAX`, ArduPilot's GUIDED at
//! `WPNAV_SPEED`).

use super::*;

/// Which limit of `[drone]` a parameter bounds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Limit {
    /// `drone.max_speed_mps`.
    MaxSpeed,
    /// `drone.climb_speed_mps`.
    ClimbSpeed,
    /// `drone.descent_speed_mps`.
    DescentSpeed,
    /// `drone.max_accel_mps2`.
    MaxAccel,
    /// `drone.max_tilt_deg`: the braking guarantee's tilt-limited braking.
    TiltDeg,
}

/// One autopilot parameter: its name, the factor to SI units (m/s, m/s^2,
/// deg), and the limit it bounds.
pub type LimitParam = (&'static str, f64, Limit);

/// PX4's parameters (SI units already).
pub const PX4_LIMITS: &[LimitParam] = &[
    ("MPC_XY_VEL_MAX", 1.0, Limit::MaxSpeed),
    ("MPC_Z_VEL_MAX_UP", 1.0, Limit::ClimbSpeed),
    ("MPC_Z_VEL_MAX_DN", 1.0, Limit::DescentSpeed),
    ("MPC_ACC_HOR", 1.0, Limit::MaxAccel),
    ("MPC_TILTMAX_AIR", 1.0, Limit::TiltDeg),
];

/// ArduPilot Copter's parameters (cm/s, cm/s^2, centidegrees).
pub const ARDUPILOT_LIMITS: &[LimitParam] = &[
    ("WPNAV_SPEED", 0.01, Limit::MaxSpeed),
    ("WPNAV_SPEED_UP", 0.01, Limit::ClimbSpeed),
    ("WPNAV_SPEED_DN", 0.01, Limit::DescentSpeed),
    ("WPNAV_ACCEL", 0.01, Limit::MaxAccel),
    ("ANGLE_MAX", 0.01, Limit::TiltDeg),
];

/// How long `fly` waits for the parameters before it flies with the
/// configuration's limits alone (and says so), s of wall clock.
pub const PARAMS_WAIT_S: f64 = 3.0;

/// The parameters of `firmware`.
pub fn limit_params(firmware: Firmware) -> &'static [LimitParam] {
    match firmware {
        Firmware::Px4 => PX4_LIMITS,
        Firmware::ArduPilot => ARDUPILOT_LIMITS,
    }
}

/// What `fly` knows of the autopilot's limits.
#[derive(Debug, Clone, Default)]
pub(super) struct AutopilotLimits {
    /// Values received, SI units, by parameter name.
    pub values: Vec<(&'static str, f64)>,
    /// When they were first asked for (wall clock).
    pub requested: Option<Instant>,
    /// Asked for a second time.
    pub retried: bool,
    /// Applied to the pilot (or given up on).
    pub applied: bool,
}

impl Fly<'_> {
    /// Asks the autopilot for its limits (once, then once more for the
    /// missing ones after 1 s).
    pub(super) fn request_limits(&mut self) {
        let Some(ap) = self.ap else { return };
        if self.ap_limits.applied || self.ap_limits.retried {
            return;
        }
        match self.ap_limits.requested {
            None => self.ap_limits.requested = Some(Instant::now()),
            Some(t) if t.elapsed() >= Duration::from_secs(1) => self.ap_limits.retried = true,
            Some(_) => return,
        }
        for (id, _, _) in limit_params(ap.firmware) {
            if self.ap_limits.values.iter().any(|(n, _)| n == id) {
                continue;
            }
            self.send(&MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                param_index: -1,
                target_system: ap.system_id,
                target_component: ap.component_id,
                param_id: (*id).into(),
            }));
        }
    }

    /// A PARAM_VALUE from the autopilot: kept if it is one of the limits.
    pub(super) fn param_value(&mut self, p: &PARAM_VALUE_DATA) {
        let Some(ap) = self.ap else { return };
        let name = p.param_id.to_str().unwrap_or("").trim_end_matches('\0');
        let Some(&(id, scale, _)) = limit_params(ap.firmware)
            .iter()
            .find(|(n, _, _)| *n == name)
        else {
            self.counters.unused += 1;
            return;
        };
        let v = f64::from(p.param_value) * scale;
        if v.is_finite() && v > 0.0 && !self.ap_limits.values.iter().any(|(n, _)| *n == id) {
            self.ap_limits.values.push((id, v));
        }
    }

    /// Once every limit is known (or [`PARAMS_WAIT_S`] passed): the smaller
    /// of the configuration's and the autopilot's, each lowered limit said
    /// with what to raise; the pilot rebuilt with them (before engaging).
    pub(super) fn maybe_apply_limits(&mut self) {
        let Some(ap) = self.ap else { return };
        if self.ap_limits.applied {
            return;
        }
        let params = limit_params(ap.firmware);
        let all = params
            .iter()
            .all(|(n, _, _)| self.ap_limits.values.iter().any(|(m, _)| m == n));
        let waited = self
            .ap_limits
            .requested
            .is_some_and(|t| t.elapsed().as_secs_f64() >= PARAMS_WAIT_S);
        if !all && !waited {
            return;
        }
        self.ap_limits.applied = true;
        if !all {
            let missing: Vec<&str> = params
                .iter()
                .map(|(n, _, _)| *n)
                .filter(|n| !self.ap_limits.values.iter().any(|(m, _)| m == n))
                .collect();
            self.event(format!(
                "warning: the autopilot did not report {} within {PARAMS_WAIT_S} s: flying with the configuration's limits for those",
                missing.join(", ")
            ));
        }
        let mut drone = self.cfg.onboard.drone.clone();
        let mut shield = self.cfg.onboard.shield;
        for &(id, v) in &self.ap_limits.values.clone() {
            let Some(&(_, _, limit)) = params.iter().find(|(n, _, _)| *n == id) else {
                continue;
            };
            let (key, slot): (&str, &mut f64) = match limit {
                Limit::MaxSpeed => ("drone.max_speed_mps", &mut drone.max_speed_mps),
                Limit::ClimbSpeed => ("drone.climb_speed_mps", &mut drone.climb_speed_mps),
                Limit::DescentSpeed => ("drone.descent_speed_mps", &mut drone.descent_speed_mps),
                Limit::MaxAccel => ("drone.max_accel_mps2", &mut drone.max_accel_mps2),
                Limit::TiltDeg => {
                    // The braking guarantee brakes at most at this tilt.
                    self.event(format!("the autopilot's {id} is {v:.1} deg"));
                    if drone.max_tilt_deg > v {
                        drone.max_tilt_deg = v;
                    }
                    continue;
                }
            };
            // ArduPilot's GUIDED velocity control accelerates and brakes at
            // WPNAV_ACCEL at most: the braking guarantee counts on no more.
            if limit == Limit::MaxAccel && ap.firmware == Firmware::ArduPilot {
                let own = shield.autopilot_accel_mps2;
                if own <= 0.0 || own > v {
                    shield.autopilot_accel_mps2 = v;
                }
            }
            if *slot > v {
                self.event(format!(
                    "warning: {key} = {} asks for more than the autopilot's {id} ({v:.2} SI): flying with {v:.2} (raise {id} to fly faster)",
                    *slot
                ));
                *slot = v;
            }
        }
        if !shield.enabled && shield.range_speed {
            let pilot = self
                .cfg
                .onboard_with(drone.clone(), shield)
                .pilot_config(self.cfg.failsafe);
            let v = pilot
                .shield
                .range_speed_for(&pilot.limits, pilot.limits.control_period_s());
            if v.is_finite() {
                self.event(format!(
                    "range speed: at most {v:.1} m/s horizontally, to stop within the {:.0} m sensor range braking at {:.2} m/s^2 ([shield] range_speed)",
                    pilot.shield.sensor_range_m,
                    pilot.shield.brake_decel_mps2()
                ));
            }
        }
        if shield.enabled {
            let brake = self
                .cfg
                .onboard_with(drone.clone(), shield)
                .pilot_config(self.cfg.failsafe)
                .shield
                .brake_decel_mps2();
            self.event(format!(
                "braking guarantee on: brakes at {brake:.2} m/s^2 (tilt {:.1} deg{})",
                drone.max_tilt_deg,
                if shield.autopilot_accel_mps2 > 0.0 {
                    format!(", autopilot limit {:.2} m/s^2", shield.autopilot_accel_mps2)
                } else {
                    String::new()
                }
            ));
        }
        match self
            .cfg
            .pilot_with_limits(self.planner_choice, drone, shield)
        {
            Ok(pilot) => self.pilot = pilot,
            Err(e) => self.event(format!("warning: the autopilot's limits not applied: {e}")),
        }
    }
}
