//! The `fly --config FILE` file (TOML): the on-board planner's and the
//! follow's keys as in scenario files (`[drone]`, `[follow]`,
//! `[planner.NAME]`, read and checked by the scenario reader), and the
//! bridge's own tables `[fly]`, `[mavlink]`, `[engage]`, `[failsafe]` and
//! `[obstacle_3d]`. Every key has a default; see `docs/flying.md`.

use std::path::Path;

use escapefield_onboard::planner::PlannerKind;
use escapefield_onboard::types::{FollowConfig, VehicleLimits};
use escapefield_scenario::Scenario;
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
    #[error("{file}: {message}")]
    Toml {
        /// The file.
        file: String,
        /// What is wrong, with its line and column.
        message: String,
    },
    /// A `[drone]`, `[follow]` or `[planner.NAME]` key is wrong (as the scenario reader says).
    #[error(transparent)]
    Scenario(#[from] escapefield_scenario::ScenarioError),
    /// The planner's constants do not fit.
    #[error(transparent)]
    Planner(#[from] escapefield_sim::SimError),
    /// A value is out of range.
    #[error("{file}: key `{key}`: {message}")]
    Value {
        /// The file.
        file: String,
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
    /// Planner name (`escape`, `follow`, `dapf`, `apf`).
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

/// Which clock a GME report's fix time is taken from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GmeTimestamps {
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
    /// Which clock the GME fixes are on.
    pub gme_timestamps: GmeTimestamps,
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
            gme_timestamps: GmeTimestamps::Auto,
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

/// `[failsafe]`: when the bridge stops following.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FailsafeSection {
    /// No GME report for this long: hold position at altitude, s.
    pub gme_stale_s: f64,
    /// No obstacle data for this long: brake to zero horizontal velocity, s.
    pub obstacle_stale_s: f64,
    /// No autopilot HEARTBEAT for this long (wall clock): the link is lost, stop, s.
    pub link_lost_s: f64,
    /// No LOCAL_POSITION_NED for this long (wall clock): send zero velocity, s.
    pub state_stale_s: f64,
    /// Gain of the position and altitude holds, 1/s.
    pub hold_gain_per_s: f64,
    /// Horizontal speed limit of the position hold, m/s.
    pub hold_max_speed_mps: f64,
}

impl Default for FailsafeSection {
    fn default() -> Self {
        FailsafeSection {
            gme_stale_s: 3.0,
            obstacle_stale_s: 0.5,
            link_lost_s: 3.0,
            state_stale_s: 0.5,
            hold_gain_per_s: 1.0,
            hold_max_speed_mps: 3.0,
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
}

impl Default for Obstacle3dSection {
    fn default() -> Self {
        Obstacle3dSection {
            azimuth_step_deg: 2.0,
            elevation_deg: [-45.0, 45.0],
            elevation_step_deg: 6.0,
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
    failsafe: FailsafeSection,
    #[serde(default)]
    obstacle_3d: Obstacle3dSection,
    #[serde(default)]
    drone: Option<toml::Value>,
    #[serde(default)]
    follow: Option<toml::Value>,
    #[serde(default)]
    planner: Option<toml::Value>,
}

/// Tables of the config that belong to the bridge, not to the scenario reader.
const BRIDGE_TABLES: &[&str] = &["fly", "mavlink", "engage", "failsafe", "obstacle_3d"];

/// The whole `fly` configuration.
#[derive(Debug, Clone)]
pub struct FlyConfig {
    /// The planner that flies.
    pub planner: PlannerKind,
    /// A scenario holding the `[drone]`, `[follow]` and `[planner.NAME]`
    /// tables (the rest at its defaults): what the planner is built from.
    pub scenario: Scenario,
    /// `[mavlink]`.
    pub mavlink: MavlinkSection,
    /// `[engage]`.
    pub engage: EngageSection,
    /// `[failsafe]`.
    pub failsafe: FailsafeSection,
    /// `[obstacle_3d]`.
    pub obstacle_3d: Obstacle3dSection,
}

/// The scenario text of the config: `name` and a GME path added, the bridge's
/// tables blanked line for line (so that line numbers stay those of the file).
fn scenario_text(text: &str) -> String {
    let mut out = String::from("name = \"fly-config\"\n");
    let mut blank = false;
    for line in text.lines() {
        let t = line.trim_start();
        if let Some(h) = t.strip_prefix('[') {
            let name = h
                .trim_start_matches('[')
                .split([']', '.'])
                .next()
                .unwrap_or("")
                .trim();
            blank = BRIDGE_TABLES.contains(&name);
        }
        if !blank {
            out.push_str(line);
        }
        out.push('\n');
    }
    out.push_str("[gme]\npath = [[0.0, 0.0], [1.0, 0.0]]\n");
    out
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
        let shape: FileShape = toml::from_str(text).map_err(|e| {
            let (line, col) = e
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
                message: format!("{line}:{col}: {}", e.message()),
            }
        })?;
        let scenario =
            escapefield_scenario::parse_str(&scenario_text(text), file).map_err(|mut e| {
                e.line = e.line.saturating_sub(1).max(1);
                e
            })?;
        let planner =
            PlannerKind::from_name(&shape.fly.planner).ok_or_else(|| ConfigError::Value {
                file: file.to_string(),
                key: "fly.planner".into(),
                message: format!(
                    "unknown planner `{}` (known: {})",
                    shape.fly.planner,
                    PlannerKind::ALL
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        // The planner's constants are checked now, not in flight.
        escapefield_sim::make_planner(&scenario, planner)?;
        let positive = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::Value {
                    file: file.to_string(),
                    key: key.to_string(),
                    message: format!("must be positive, got {v}"),
                })
            }
        };
        let f = &shape.failsafe;
        positive("failsafe.gme_stale_s", f.gme_stale_s)?;
        positive("failsafe.obstacle_stale_s", f.obstacle_stale_s)?;
        positive("failsafe.link_lost_s", f.link_lost_s)?;
        positive("failsafe.state_stale_s", f.state_stale_s)?;
        positive("failsafe.hold_gain_per_s", f.hold_gain_per_s)?;
        positive("failsafe.hold_max_speed_mps", f.hold_max_speed_mps)?;
        let e = &shape.engage;
        positive("engage.stream_before_mode_s", e.stream_before_mode_s)?;
        positive("engage.retry_s", e.retry_s)?;
        positive("engage.attempts", f64::from(e.attempts))?;
        if !(e.min_height_m.is_finite() && e.min_height_m >= 0.0) {
            return Err(ConfigError::Value {
                file: file.to_string(),
                key: "engage.min_height_m".into(),
                message: format!("must be zero or positive, got {}", e.min_height_m),
            });
        }
        let o = &shape.obstacle_3d;
        positive("obstacle_3d.azimuth_step_deg", o.azimuth_step_deg)?;
        positive("obstacle_3d.elevation_step_deg", o.elevation_step_deg)?;
        if !o
            .elevation_deg
            .iter()
            .all(|x| x.is_finite() && x.abs() <= 90.0)
        {
            return Err(ConfigError::Value {
                file: file.to_string(),
                key: "obstacle_3d.elevation_deg".into(),
                message: format!("must lie within [-90, 90], got {:?}", o.elevation_deg),
            });
        }
        let _ = (&shape.drone, &shape.follow, &shape.planner);
        Ok(FlyConfig {
            planner,
            scenario,
            mavlink: shape.mavlink,
            engage: shape.engage,
            failsafe: shape.failsafe,
            obstacle_3d: shape.obstacle_3d,
        })
    }

    /// The vehicle's limits (`[drone]`).
    pub fn limits(&self) -> VehicleLimits {
        escapefield_sim::vehicle_limits(&self.scenario)
    }

    /// The follow set-up (`[follow]`).
    pub fn follow(&self) -> FollowConfig {
        escapefield_sim::follow_config(&self.scenario)
    }

    /// The 3-D binning grid (`[obstacle_3d]`).
    pub fn grid_3d(&self) -> Grid3d {
        let o = &self.obstacle_3d;
        Grid3d::from_degrees(o.azimuth_step_deg, o.elevation_deg, o.elevation_step_deg)
    }
}
