//! From the scenario file's on-board tables to the on-board code's own
//! types: the one place where `[drone]`, `[follow]` and `[planner.NAME]`
//! become [`VehicleLimits`], [`FollowConfig`] and a built planner (used by
//! the simulator and by `fly` alike).

use std::collections::BTreeMap;

use escapefield_onboard::pilot::{FailsafeConfig, PilotConfig, ShieldConfig};
use escapefield_onboard::planner::{build_planner, Planner, PlannerContext, PlannerKind};
use escapefield_onboard::types::{FollowConfig, VehicleLimits, YawMode};

use crate::{DroneCfg, FollowCfg, SensorKind, ShieldCfg, YawCfg};

/// The tables of a file that configure the on-board code.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OnboardTables {
    /// `[drone]`.
    pub drone: DroneCfg,
    /// `[follow]`.
    pub follow: FollowCfg,
    /// `[planner.NAME]` tables, by planner name.
    pub planner: BTreeMap<String, toml::Table>,
    /// `[shield]`.
    pub shield: ShieldCfg,
}

/// The range assumed for the braking guarantee where neither `[shield]` nor a
/// `[sensor]` gives one (`fly`): the default lidar's, m.
pub const DEFAULT_SENSOR_RANGE_M: f64 = 40.0;

/// ... and the scan period (10 Hz), s.
pub const DEFAULT_SCAN_PERIOD_S: f64 = 0.1;

/// The on-board limits of a `[drone]` table.
pub fn vehicle_limits(d: &DroneCfg) -> VehicleLimits {
    VehicleLimits {
        radius_m: d.radius_m,
        clearance_m: d.clearance_m,
        min_altitude_m: d.min_altitude_m,
        max_altitude_m: d.max_altitude_m,
        sideways_speed_mps: d.sideways_speed_mps,
        max_speed_mps: d.max_speed_mps,
        climb_speed_mps: d.climb_speed_mps,
        descent_speed_mps: d.descent_speed_mps,
        max_accel_mps2: d.max_accel_mps2,
        control_rate_hz: d.control_rate_hz,
    }
}

/// The on-board follow set-up of a `[follow]` table.
pub fn follow_config(f: &FollowCfg) -> FollowConfig {
    FollowConfig {
        offset_m: f.offset_m,
        climb_first: f.climb_first,
        yaw: match f.yaw {
            YawCfg::FaceGme => YawMode::FaceGme,
            YawCfg::Keep => YawMode::Keep,
        },
    }
}

impl OnboardTables {
    /// What every planner is built with.
    pub fn planner_context(&self) -> PlannerContext {
        PlannerContext {
            limits: vehicle_limits(&self.drone),
            follow: follow_config(&self.follow),
        }
    }

    /// The pilot's configuration with `failsafe`.
    pub fn pilot_config(&self, failsafe: FailsafeConfig) -> PilotConfig {
        let ctx = self.planner_context();
        let sh = &self.shield;
        PilotConfig {
            limits: ctx.limits,
            follow: ctx.follow,
            failsafe,
            shield: ShieldConfig {
                enabled: sh.enabled,
                range_speed: sh.range_speed,
                min_clearance_m: sh.min_clearance_m,
                reaction_s: sh.reaction_s,
                max_tilt_deg: self.drone.max_tilt_deg,
                brake_fraction: sh.brake_fraction,
                autopilot_accel_mps2: sh.autopilot_accel_mps2,
                sensor_range_m: sh.sensor_range_m.unwrap_or(DEFAULT_SENSOR_RANGE_M),
                scan_period_s: sh.scan_period_s.unwrap_or(DEFAULT_SCAN_PERIOD_S),
                velocity_gain_per_s: sh.velocity_gain_per_s,
            },
        }
    }

    /// The planner `kind` with the constants of its `[planner.NAME]` table
    /// if there is one; the error says which constant does not fit.
    pub fn planner_for(&self, kind: PlannerKind) -> Result<Box<dyn Planner>, String> {
        let overrides = self
            .planner
            .get(kind.name())
            .map(|t| toml::Value::Table(t.clone()));
        build_planner(kind, &self.planner_context(), overrides).map_err(|e| e.to_string())
    }
}

impl crate::Scenario {
    /// The scenario's on-board tables.
    pub fn onboard(&self) -> OnboardTables {
        let (sensor_range_m, scan_period_s) = match self.sensor.kind {
            // The oracle sees everywhere and is read every planner step.
            SensorKind::Oracle => (f64::INFINITY, 0.0),
            SensorKind::Lidar | SensorKind::Lidar2d => {
                (self.sensor.range_m, 1.0 / self.sensor.rate_hz)
            }
        };
        OnboardTables {
            drone: self.drone.clone(),
            follow: self.follow.clone(),
            planner: self.planner.clone(),
            shield: ShieldCfg {
                sensor_range_m: Some(self.shield.sensor_range_m.unwrap_or(sensor_range_m)),
                scan_period_s: Some(self.shield.scan_period_s.unwrap_or(scan_period_s)),
                ..self.shield
            },
        }
    }
}
