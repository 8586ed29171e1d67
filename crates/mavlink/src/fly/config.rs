//! The `fly --config FILE` file (TOML): the on-board planner's and the
//! follow's keys as in scenario files (`[drone]`, `[follow]`,
//! `[planner.NAME]`, `[shield]`, read and checked by the scenario reader into
//! its typed tables), the pilot's `[failsafe]` table ([`FailsafeConfig`]), and the
//! bridge's own tables `[fly]`, `[mavlink]`, `[engage]` and
//! `[obstacle_3d]`, read by serde. Every key has a default; see
//! `docs/flying.md`. Every error names the file, the line and the key.

use std::path::Path;

use escapefield_onboard::pilot::{FailsafeConfig, Pilot};
use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
use escapefield_onboard::types::{FollowConfig, VehicleLimits};
use escapefield_scenario::OnboardTables;
use serde::Deserialize;

use crate::inputs::Grid3d;

/// A config file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file cannot be read.
    #[error("{file}: cannot read the config file: {source}")]
    Read {
        /// The file.
        file: String,
        /// The error.
        #[source]
        source: std::io::Error,
    },
    /// TOML or a bridge key is wrong.
    #[error("{file}:{line}:{column}: {message}")]
    Toml {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A `[drone]`, `[follow]` or `[planner.NAME]` key is wrong (as the scenario reader says).
    #[error(transparent)]
    Scenario(#[from] escapefield_scenario::ScenarioError),
    /// A value is out of range.
    #[error("{file}:{line}:{column}: key `{key}`: {message}")]
    Value {
        /// The file (or `--planner` for the command line).
        file: String,
        /// 1-based line (1 when the key is not in the file).
        line: usize,
        /// 1-based column.
        column: usize,
        /// The dotted key.
        key: String,
        /// What is wrong.
        message: String,
    },
}

/// `[fly]`: which planner flies.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FlySection {
    /// Planner name (`escapefield planners`; `NAME:bare` without the braking guarantee).
    pub planner: String,
}

impl Default for FlySection {
    fn default() -> Self {
        FlySection {
            planner: "escape".into(),
        }
    }
}

/// Which GME message to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GmeSource {
    /// FOLLOW_TARGET from anyone and GLOBAL_POSITION_INT from `gme_system_id`.
    Any,
    /// FOLLOW_TARGET only.
    FollowTarget,
    /// GLOBAL_POSITION_INT from `gme_system_id` only.
    GlobalPositionInt,
}

/// Which clock a GME report's or a range reading's time is taken from.
/// Another system's clock cannot be compared with the autopilot's without a
/// mapping, so the default is the arrival time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceTimestamps {
    /// The message's own timestamp when it is plausible on the autopilot's
    /// clock (at most 10 s old and 0.5 s ahead), else the arrival time.
    Auto,
    /// Always the message's timestamp (its sender shares the autopilot's clock).
    Message,
    /// Always the arrival time on the autopilot's clock.
    Arrival,
}

/// `[mavlink]`: ids and sources.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MavlinkSection {
    /// Our system id.
    pub system_id: u8,
    /// Our component id (191: MAV_COMP_ID_ONBOARD_COMPUTER).
    pub component_id: u8,
    /// The autopilot's system id; 0 takes the first PX4 or ArduPilot
    /// autopilot whose HEARTBEAT arrives.
    pub autopilot_system_id: u8,
    /// The autopilot's component id.
    pub autopilot_component_id: u8,
    /// System id of the GME's tracker (its GLOBAL_POSITION_INT is the GME).
    pub gme_system_id: u8,
    /// Which GME messages to use.
    pub gme_source: GmeSource,
    /// Which clock the GME fixes are on (default `arrival`).
    pub gme_timestamps: SourceTimestamps,
    /// Which clock the range data (OBSTACLE_DISTANCE `time_usec`,
    /// DISTANCE_SENSOR `time_boot_ms`) are on (default `arrival`).
    pub range_timestamps: SourceTimestamps,
    /// Ask the autopilot for LOCAL_POSITION_NED and ATTITUDE at 50 Hz
    /// (MAV_CMD_SET_MESSAGE_INTERVAL) when it is found.
    pub request_rates: bool,
}

impl Default for MavlinkSection {
    fn default() -> Self {
        MavlinkSection {
            system_id: 1,
            component_id: crate::modes::COMP_ID_ONBOARD_COMPUTER,
            autopilot_system_id: 0,
            autopilot_component_id: crate::modes::COMP_ID_AUTOPILOT,
            gme_system_id: 2,
            gme_source: GmeSource::Any,
            gme_timestamps: SourceTimestamps::Arrival,
            range_timestamps: SourceTimestamps::Arrival,
            request_rates: true,
        }
    }
}

/// `[engage]`: how the bridge takes control.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EngageSection {
    /// Setpoints are streamed this long before OFFBOARD or GUIDED is asked
    /// for, s (autopilot clock; PX4 needs them first).
    pub stream_before_mode_s: f64,
    /// A mode, arming or takeoff request is repeated after this long, s (autopilot clock).
    pub retry_s: f64,
    /// Requests sent before giving up.
    pub attempts: u32,
    /// Without `--arm-and-takeoff`: engage only once the vehicle is armed
    /// and at least this high above home (or says it is in the air), m.
    pub min_height_m: f64,
}

impl Default for EngageSection {
    fn default() -> Self {
        EngageSection {
            stream_before_mode_s: 1.0,
            retry_s: 1.0,
            attempts: 5,
            min_height_m: 2.0,
        }
    }
}

/// `[obstacle_3d]`: the beam grid OBSTACLE_DISTANCE_3D points are binned
/// into (body frame, full circle); it must match what the sender keeps of
/// its lidar (`sim`'s default: every second beam of the default 1 deg x 3 deg lidar).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Obstacle3dSection {
    /// Azimuth step, deg.
    pub azimuth_step_deg: f64,
    /// Lowest and highest ring, deg.
    pub elevation_deg: [f64; 2],
    /// Elevation step, deg.
    pub elevation_step_deg: f64,
    /// A point set from which frames were lost on the link fills its empty
    /// cells with the points of the sets up to this old, s (0: off, the
    /// empty cells are free; docs/flying.md, "Link faults").
    pub fill_lost_s: f64,
}

impl Default for Obstacle3dSection {
    fn default() -> Self {
        Obstacle3dSection {
            azimuth_step_deg: 2.0,
            elevation_deg: [-45.0, 45.0],
            elevation_step_deg: 6.0,
            fill_lost_s: 0.3,
        }
    }
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct FileShape {
    #[serde(default)]
    fly: FlySection,
    #[serde(default)]
    mavlink: MavlinkSection,
    #[serde(default)]
    engage: EngageSection,
    #[serde(default)]
    failsafe: FailsafeConfig,
    #[serde(default)]
    obstacle_3d: Obstacle3dSection,
    // Read by the scenario reader; present here so that serde's
    // unknown-key check lets them pass.
    #[serde(default, rename = "drone")]
    _drone: Option<toml::Value>,
    #[serde(default, rename = "follow")]
    _follow: Option<toml::Value>,
    #[serde(default, rename = "planner")]
    _planner: Option<toml::Value>,
    #[serde(default, rename = "shield")]
    _shield: Option<toml::Value>,
}

/// Tables of the config that are not the scenario reader's.
const BRIDGE_TABLES: &[&str] = &["fly", "mavlink", "engage", "failsafe", "obstacle_3d"];

/// The whole `fly` configuration.
#[derive(Debug, Clone)]
pub struct FlyConfig {
    /// The planner that flies (bare: without the braking guarantee).
    pub planner: PlannerChoice,
    /// The `[drone]`, `[follow]` and `[planner.NAME]` tables: what the
    /// planner is built from.
    pub onboard: OnboardTables,
    /// `[mavlink]`.
    pub mavlink: MavlinkSection,
    /// `[engage]`.
    pub engage: EngageSection,
    /// `[failsafe]`: the pilot's failsafes.
    pub failsafe: FailsafeConfig,
    /// `[obstacle_3d]`.
    pub obstacle_3d: Obstacle3dSection,
}

impl FlyConfig {
    /// The configuration of an empty file: every default.
    pub fn defaults() -> Result<FlyConfig, ConfigError> {
        FlyConfig::parse_str("", "(defaults)")
    }

    /// Reads the config file at `path`.
    pub fn load(path: &Path) -> Result<FlyConfig, ConfigError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            file: file.clone(),
            source,
        })?;
        FlyConfig::parse_str(&text, &file)
    }

    /// Parses config `text`; `file` names it in errors.
    ///
    /// ```
    /// use escapefield_mavlink::fly::config::FlyConfig;
    /// let c = FlyConfig::parse_str("[drone]\nmin_altitude_m = 15.0\n[failsafe]\ngme_stale_s = 2.0\n", "fly.toml").unwrap();
    /// assert_eq!(c.limits().min_altitude_m, 15.0);
    /// assert_eq!(c.failsafe.gme_stale_s, 2.0);
    /// assert!(FlyConfig::parse_str("[failsafe]\ngme_stale = 2.0\n", "fly.toml").is_err());
    /// ```
    pub fn parse_str(text: &str, file: &str) -> Result<FlyConfig, ConfigError> {
        let onboard = escapefield_scenario::parse_onboard_str(text, file, BRIDGE_TABLES)?;
        let shape: FileShape = toml::from_str(text).map_err(|e| {
            let (line, column) = e
                .span()
                .map(|s| {
                    let before = &text[..s.start.min(text.len())];
                    (
                        before.matches('\n').count() + 1,
                        before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1,
                    )
                })
                .unwrap_or((1, 1));
            ConfigError::Toml {
                file: file.to_string(),
                line,
                column,
                message: e.message().to_string(),
            }
        })?;
        let value_error = |key: &str, message: String| {
            let (line, column) = escapefield_scenario::key_position(text, key).unwrap_or((1, 1));
            ConfigError::Value {
                file: file.to_string(),
                line,
                column,
                key: key.to_string(),
                message,
            }
        };
        let planner = PlannerChoice::from_name(&shape.fly.planner).ok_or_else(|| {
            value_error(
                "fly.planner",
                format!(
                    "unknown planner `{}` (known: {}, each also as NAME:bare)",
                    shape.fly.planner,
                    PlannerKind::ALL
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?;
        let within = |key: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v > lo && v <= hi {
                Ok(())
            } else {
                Err(value_error(
                    key,
                    format!("must be in ({lo}, {hi}], got {v}"),
                ))
            }
        };
        let f = &shape.failsafe;
        within("failsafe.gme_stale_s", f.gme_stale_s, 0.0, 60.0)?;
        within("failsafe.obstacle_stale_s", f.obstacle_stale_s, 0.0, 10.0)?;
        within("failsafe.link_lost_s", f.link_lost_s, 0.0, 60.0)?;
        within("failsafe.state_stale_s", f.state_stale_s, 0.0, 10.0)?;
        within("failsafe.hold_gain_per_s", f.hold_gain_per_s, 0.0, 10.0)?;
        within(
            "failsafe.hold_max_speed_mps",
            f.hold_max_speed_mps,
            0.0,
            25.0,
        )?;
        let e = &shape.engage;
        within(
            "engage.stream_before_mode_s",
            e.stream_before_mode_s,
            0.0,
            60.0,
        )?;
        within("engage.retry_s", e.retry_s, 0.0, 60.0)?;
        within("engage.attempts", f64::from(e.attempts), 0.0, 100.0)?;
        if !(e.min_height_m.is_finite() && (0.0..=1000.0).contains(&e.min_height_m)) {
            return Err(value_error(
                "engage.min_height_m",
                format!("must be in [0, 1000], got {}", e.min_height_m),
            ));
        }
        let o = &shape.obstacle_3d;
        // A real 3-D lidar resolves no finer than about 0.1 deg.
        if !(o.azimuth_step_deg.is_finite() && (0.1..=90.0).contains(&o.azimuth_step_deg)) {
            return Err(value_error(
                "obstacle_3d.azimuth_step_deg",
                format!("must be in [0.1, 90] deg, got {}", o.azimuth_step_deg),
            ));
        }
        if !(o.elevation_step_deg.is_finite() && (0.1..=90.0).contains(&o.elevation_step_deg)) {
            return Err(value_error(
                "obstacle_3d.elevation_step_deg",
                format!("must be in [0.1, 90] deg, got {}", o.elevation_step_deg),
            ));
        }
        // Longer than two seconds a held point is no longer where it was
        // seen (a mover), and a stale picture is worse than a gap.
        if !(o.fill_lost_s.is_finite() && (0.0..=2.0).contains(&o.fill_lost_s)) {
            return Err(value_error(
                "obstacle_3d.fill_lost_s",
                format!("must be in [0, 2] s, got {}", o.fill_lost_s),
            ));
        }
        if !o
            .elevation_deg
            .iter()
            .all(|x| x.is_finite() && x.abs() <= 90.0)
            || o.elevation_deg[0] > o.elevation_deg[1]
        {
            return Err(value_error(
                "obstacle_3d.elevation_deg",
                format!(
                    "must be [lowest, highest] within [-90, 90], got {:?}",
                    o.elevation_deg
                ),
            ));
        }
        let cfg = FlyConfig {
            planner,
            onboard,
            mavlink: shape.mavlink,
            engage: shape.engage,
            failsafe: shape.failsafe,
            obstacle_3d: shape.obstacle_3d,
        };
        // The planner's constants are checked now, not in flight.
        cfg.pilot(planner)?;
        Ok(cfg)
    }

    /// The pilot that flies `kind` with this configuration.
    pub fn pilot(&self, kind: impl Into<PlannerChoice>) -> Result<Pilot, ConfigError> {
        self.pilot_with_drone(kind.into(), self.onboard.drone.clone())
    }

    /// The pilot that flies `kind` with this configuration and the `[drone]`
    /// table `drone` (the configuration's, lowered to the autopilot's limits).
    pub fn pilot_with_drone(
        &self,
        kind: PlannerChoice,
        drone: escapefield_scenario::DroneCfg,
    ) -> Result<Pilot, ConfigError> {
        self.pilot_with_limits(kind, drone, self.onboard.shield)
    }

    /// The on-board tables with `drone` and `shield` in place of the
    /// configuration's.
    pub fn onboard_with(
        &self,
        drone: escapefield_scenario::DroneCfg,
        shield: escapefield_scenario::ShieldCfg,
    ) -> OnboardTables {
        OnboardTables {
            drone,
            shield,
            ..self.onboard.clone()
        }
    }

    /// The pilot that flies `kind` with this configuration, the `[drone]`
    /// table `drone` and the `[shield]` table `shield` (both lowered to the
    /// autopilot's limits).
    pub fn pilot_with_limits(
        &self,
        choice: PlannerChoice,
        drone: escapefield_scenario::DroneCfg,
        shield: escapefield_scenario::ShieldCfg,
    ) -> Result<Pilot, ConfigError> {
        let onboard = self.onboard_with(drone, shield);
        let kind = choice.kind;
        let planner = onboard
            .planner_for(kind)
            .map_err(|message| ConfigError::Value {
                file: "(config)".into(),
                line: 1,
                column: 1,
                key: format!("planner.{}", kind.name()),
                message,
            })?;
        let pilot_cfg = onboard.pilot_config(self.failsafe);
        Ok(Pilot::new(pilot_cfg.flown_as(choice), planner))
    }

    /// The vehicle's limits (`[drone]`).
    pub fn limits(&self) -> VehicleLimits {
        escapefield_scenario::vehicle_limits(&self.onboard.drone)
    }

    /// The follow set-up (`[follow]`).
    pub fn follow(&self) -> FollowConfig {
        escapefield_scenario::follow_config(&self.onboard.follow)
    }

    /// The 3-D binning grid (`[obstacle_3d]`).
    pub fn grid_3d(&self) -> Grid3d {
        let o = &self.obstacle_3d;
        Grid3d::from_degrees(o.azimuth_step_deg, o.elevation_deg, o.elevation_step_deg)
    }
}
