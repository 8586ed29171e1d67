//! From the parsed TOML document to a validated [`Scenario`]: one function per
//! table, each reading its keys with their defaults and bounds.

use std::collections::BTreeMap;

use glam::{DVec2, DVec3};
use toml::de::{DeTable, DeValue};
use toml::Spanned;

use crate::bounds::*;
use crate::error::ScenarioError;
use crate::geometry::distance_to_shape_m;
use crate::reader::{points_of, to_table, Bound, Source, Table};
use crate::types::*;

/// How close two points must be to count as the same point, m.
const SAME_POINT_TOL_M: f64 = 1e-6;

const TOP_KEYS: &[&str] = &[
    "name",
    "description",
    "duration_s",
    "seed",
    "world",
    "drone",
    "follow",
    "sensor",
    "wind",
    "gme",
    "obstacle",
    "planner",
    "shield",
];
const SHIELD_KEYS: &[&str] = &[
    "enabled",
    "range_speed",
    "min_clearance_m",
    "reaction_s",
    "brake_fraction",
    "autopilot_accel_mps2",
    "sensor_range_m",
    "scan_period_s",
    "velocity_gain_per_s",
];
const WORLD_KEYS: &[&str] = &["origin_lat_lon_alt"];
const DRONE_KEYS: &[&str] = &[
    "start",
    "dynamics",
    "radius_m",
    "min_altitude_m",
    "max_altitude_m",
    "clearance_m",
    "sideways_speed_mps",
    "max_speed_mps",
    "climb_speed_mps",
    "descent_speed_mps",
    "max_accel_mps2",
    "max_tilt_deg",
    "control_rate_hz",
];
const FOLLOW_KEYS: &[&str] = &[
    "offset_m",
    "report_period_s",
    "report_latency_s",
    "report_loss",
    "report_noise_m",
    "report_latency_jitter_s",
    "outlier_fraction",
    "outlier_m",
    "report_outages_s",
    "climb_first",
    "yaw",
];
const SENSOR_KEYS: &[&str] = &[
    "kind",
    "range_m",
    "rate_hz",
    "azimuth_fov_deg",
    "azimuth_step_deg",
    "elevation_deg",
    "elevation_step_deg",
    "noise_std_m",
    "dropout",
    "mount",
    "outages_s",
];
const WIND_KEYS: &[&str] = &["mean_mps", "gust_std_mps"];
const GME_KEYS: &[&str] = &[
    "start",
    "path",
    "speed_mps",
    "speed_profile",
    "max_accel_mps2",
    "turn_radius_m",
];
const OBSTACLE_KEYS: &[&str] = &[
    "shape",
    "center",
    "radius_m",
    "length_m",
    "axis",
    "size_m",
    "yaw_deg",
    "velocity_mps",
    "path",
    "speed_mps",
];
const CYLINDER_KEYS: &[&str] = &["radius_m", "length_m", "axis"];
const BOX_KEYS: &[&str] = &["size_m", "yaw_deg"];
const SPHERE_KEYS: &[&str] = &["radius_m"];
const SHAPE_KEYS: &[&str] = &["radius_m", "length_m", "axis", "size_m", "yaw_deg"];

/// Every coordinate of a position, m.
const COORD: Bound = Bound::Closed(-MAX_COORD_M, MAX_COORD_M);
/// Every size of an obstacle, m.
const SIZE: Bound = Bound::PositiveMax(MAX_OBSTACLE_SIZE_M);

/// Reads and validates the whole document.
pub(crate) fn scenario(
    src: &Source<'_>,
    doc: &Spanned<DeTable<'_>>,
) -> Result<Scenario, ScenarioError> {
    crate::reader::refuse_non_finite(src, doc.get_ref(), "")?;
    let root = Table::new(src, doc.get_ref(), String::new(), doc.span(), TOP_KEYS)?;
    let defaults = (
        DroneCfg::default(),
        FollowCfg::default(),
        SensorCfg::default(),
    );

    let name = root.opt_str("name")?.ok_or_else(|| root.missing("name"))?;
    if name.trim().is_empty() {
        return Err(root.error("name", "must not be empty"));
    }
    if name.contains(['/', '\\'])
        || name.chars().any(char::is_control)
        || name == "."
        || name == ".."
    {
        return Err(root.error(
            "name",
            format!(
                "names an output folder: no path separators or control characters, got \"{name}\""
            ),
        ));
    }
    let description = root.opt_str("description")?.unwrap_or("").to_string();
    let duration_s = root.num("duration_s", 60.0, Bound::PositiveMax(MAX_DURATION_S))?;
    let seed = root.u64("seed", 1)?;

    let world = match root.sub("world", WORLD_KEYS)? {
        Some(t) => world(&t)?,
        None => WorldCfg::default(),
    };
    let drone = match root.sub("drone", DRONE_KEYS)? {
        Some(t) => drone(&t)?,
        None => defaults.0,
    };
    let follow = match root.sub("follow", FOLLOW_KEYS)? {
        Some(t) => follow(&t)?,
        None => defaults.1,
    };
    let sensor = match root.sub("sensor", SENSOR_KEYS)? {
        Some(t) => sensor(&t)?,
        None => defaults.2,
    };
    let wind = match root.sub("wind", WIND_KEYS)? {
        Some(t) => wind(&t)?,
        None => WindCfg::default(),
    };
    let gme = match root.sub("gme", GME_KEYS)? {
        Some(t) => gme(&t)?,
        None => return Err(root.missing("gme.path")),
    };
    let obstacles = obstacles(&root, &drone)?;
    let planner = planners(&root)?;
    let shield = match root.sub("shield", SHIELD_KEYS)? {
        Some(t) => shield(&t)?,
        None => ShieldCfg::default(),
    };
    check_planner_tables(
        &root,
        &crate::OnboardTables {
            drone: drone.clone(),
            follow: follow.clone(),
            planner: planner.clone(),
            shield,
        },
    )?;

    let s = Scenario {
        name: name.to_string(),
        description,
        duration_s,
        seed,
        world,
        drone,
        follow,
        sensor,
        wind,
        gme,
        obstacles,
        planner,
        shield,
    };
    budget(&root, &s)?;
    Ok(s)
}

/// Whether the file gives the dotted key `table.key` (a key of the root when
/// `table` is empty).
fn given(root: &Table<'_, '_>, table: &str, key: &str) -> bool {
    if table.is_empty() {
        return root.has(key);
    }
    matches!(root.entry(table), Some((_, v)) if matches!(v.get_ref(), DeValue::Table(t) if t.contains_key(key)))
}

/// An error at the first of the dotted keys `candidates` (table, key) that the
/// file gives, else at the top of the file naming the first candidate.
fn error_at(root: &Table<'_, '_>, candidates: &[(&str, &str)], message: String) -> ScenarioError {
    for &(table, key) in candidates {
        if !given(root, table, key) {
            continue;
        }
        if table.is_empty() {
            return root.error(key, message);
        }
        if let Some((_, v)) = root.entry(table) {
            if let DeValue::Table(t) = v.get_ref() {
                if let Some((k, _)) = t.get_key_value(key) {
                    return root
                        .src
                        .error(&k.span(), &format!("{table}.{key}"), message);
                }
            }
        }
    }
    let (table, key) = candidates.first().copied().unwrap_or(("", ""));
    let dotted = crate::reader::join(table, key);
    root.src.error(&(0..0), &dotted, message)
}

/// Refuses a scenario whose run would exceed one of the budget limits of
/// [`crate::bounds`], at the key that drives it.
fn budget(root: &Table<'_, '_>, s: &Scenario) -> Result<(), ScenarioError> {
    let e = estimate(s);
    if e.log_rows > MAX_LOG_ROWS {
        // the rate drives it when it is above its default, else the duration
        let keys: &[(&str, &str)] = if s.drone.control_rate_hz > DroneCfg::default().control_rate_hz
        {
            &[("drone", "control_rate_hz"), ("", "duration_s")]
        } else {
            &[("", "duration_s"), ("drone", "control_rate_hz")]
        };
        return Err(error_at(
            root,
            keys,
            format!(
                "the run would log {} rows (duration_s x control_rate_hz), about {} MB; the limit is {MAX_LOG_ROWS} rows (about {} MB)",
                e.log_rows,
                e.log_rows.saturating_mul(BYTES_PER_LOG_ROW) / 1_000_000,
                MAX_LOG_ROWS * BYTES_PER_LOG_ROW / 1_000_000
            ),
        ));
    }
    if e.beams_per_scan > MAX_BEAMS_PER_SCAN {
        let d = SensorCfg::default();
        let az = s.sensor.azimuth_step_deg / d.azimuth_step_deg;
        let el = s.sensor.elevation_step_deg / d.elevation_step_deg;
        let keys: &[(&str, &str)] = if el < az {
            &[
                ("sensor", "elevation_step_deg"),
                ("sensor", "azimuth_step_deg"),
            ]
        } else {
            &[
                ("sensor", "azimuth_step_deg"),
                ("sensor", "elevation_step_deg"),
            ]
        };
        return Err(error_at(
            root,
            keys,
            format!(
                "the lidar would cast {} beams per scan; the limit is {MAX_BEAMS_PER_SCAN} (the densest lidars have 128 x 2048)",
                e.beams_per_scan
            ),
        ));
    }
    if e.beams_total > MAX_BEAMS_PER_RUN {
        return Err(error_at(
            root,
            &[("sensor", "rate_hz"), ("", "duration_s")],
            format!(
                "the run would cast {} lidar beams ({} scans of {}); the limit is {MAX_BEAMS_PER_RUN} beams (about ten minutes of ray casting)",
                e.beams_total, e.scans, e.beams_per_scan
            ),
        ));
    }
    if e.obstacle_checks > MAX_OBSTACLE_CHECKS {
        return Err(error_at(
            root,
            &[("", "duration_s"), ("", "obstacle")],
            format!(
                "the run would make {} obstacle checks ({} physics steps x {} obstacles); the limit is {MAX_OBSTACLE_CHECKS} (about ten minutes)",
                e.obstacle_checks,
                e.physics_steps,
                s.obstacles.len()
            ),
        ));
    }
    Ok(())
}

fn world(t: &Table<'_, '_>) -> Result<WorldCfg, ScenarioError> {
    let d = WorldCfg::default();
    let Some(v) = t.opt_numbers::<3>("origin_lat_lon_alt", Bound::Any)? else {
        return Ok(d);
    };
    if !(-90.0..=90.0).contains(&v[0]) {
        return Err(t.error(
            "origin_lat_lon_alt",
            format!("latitude must be in [-90, 90] deg, got {}", v[0]),
        ));
    }
    if !(-180.0..=180.0).contains(&v[1]) {
        return Err(t.error(
            "origin_lat_lon_alt",
            format!("longitude must be in [-180, 180] deg, got {}", v[1]),
        ));
    }
    let (lo, hi) = ORIGIN_ALT_RANGE_M;
    if !(lo..=hi).contains(&v[2]) {
        return Err(t.error(
            "origin_lat_lon_alt",
            format!("altitude must be in [{lo}, {hi}] m, got {}", v[2]),
        ));
    }
    Ok(WorldCfg {
        origin_lat_lon_alt: v,
    })
}

fn wind(t: &Table<'_, '_>) -> Result<WindCfg, ScenarioError> {
    let mean_mps = t.vec3(
        "mean_mps",
        DVec3::ZERO,
        Bound::Closed(-MAX_WIND_MPS, MAX_WIND_MPS),
    )?;
    if mean_mps.length() > MAX_WIND_MPS {
        return Err(t.error(
            "mean_mps",
            format!(
                "the wind speed must be at most {MAX_WIND_MPS} m/s, got {} m/s",
                mean_mps.length()
            ),
        ));
    }
    Ok(WindCfg {
        mean_mps,
        gust_std_mps: t.num("gust_std_mps", 0.0, Bound::NonNegativeMax(MAX_GUST_STD_MPS))?,
    })
}

fn drone(t: &Table<'_, '_>) -> Result<DroneCfg, ScenarioError> {
    let d = DroneCfg::default();
    let start = t.vec3("start", d.start, Bound::Closed(-MAX_COORD_M, MAX_COORD_M))?;
    if start.z < 0.0 {
        return Err(t.error(
            "start",
            format!("must not be below the ground (z >= 0), got z = {}", start.z),
        ));
    }
    let cfg = DroneCfg {
        start,
        dynamics: t.choice(
            "dynamics",
            &[
                ("quadrotor", Dynamics::Quadrotor),
                ("point-mass", Dynamics::PointMass),
            ],
            d.dynamics,
        )?,
        radius_m: t.num(
            "radius_m",
            d.radius_m,
            Bound::PositiveMax(MAX_DRONE_RADIUS_M),
        )?,
        min_altitude_m: t.num(
            "min_altitude_m",
            d.min_altitude_m,
            Bound::NonNegativeMax(MAX_ALTITUDE_M),
        )?,
        max_altitude_m: t.num(
            "max_altitude_m",
            d.max_altitude_m,
            Bound::PositiveMax(MAX_ALTITUDE_M),
        )?,
        clearance_m: t.num(
            "clearance_m",
            d.clearance_m,
            Bound::PositiveMax(MAX_CLEARANCE_M),
        )?,
        sideways_speed_mps: t.num(
            "sideways_speed_mps",
            d.sideways_speed_mps,
            Bound::PositiveMax(MAX_DRONE_SPEED_MPS),
        )?,
        max_speed_mps: t.num(
            "max_speed_mps",
            d.max_speed_mps,
            Bound::PositiveMax(MAX_DRONE_SPEED_MPS),
        )?,
        climb_speed_mps: t.num(
            "climb_speed_mps",
            d.climb_speed_mps,
            Bound::PositiveMax(MAX_VERTICAL_SPEED_MPS),
        )?,
        descent_speed_mps: t.num(
            "descent_speed_mps",
            d.descent_speed_mps,
            Bound::PositiveMax(MAX_VERTICAL_SPEED_MPS),
        )?,
        max_accel_mps2: t.num(
            "max_accel_mps2",
            d.max_accel_mps2,
            Bound::PositiveMax(MAX_DRONE_ACCEL_MPS2),
        )?,
        max_tilt_deg: t.num("max_tilt_deg", d.max_tilt_deg, Bound::Open(0.0, 90.0))?,
        control_rate_hz: t.num(
            "control_rate_hz",
            d.control_rate_hz,
            Bound::Closed(CONTROL_RATE_HZ.0, CONTROL_RATE_HZ.1),
        )?,
    };
    if cfg.min_altitude_m > cfg.max_altitude_m {
        let key = if t.has("min_altitude_m") {
            "min_altitude_m"
        } else {
            "max_altitude_m"
        };
        return Err(t.error(
            key,
            format!(
                "min_altitude_m ({}) must not exceed max_altitude_m ({})",
                cfg.min_altitude_m, cfg.max_altitude_m
            ),
        ));
    }
    Ok(cfg)
}

fn shield(t: &Table<'_, '_>) -> Result<ShieldCfg, ScenarioError> {
    let d = ShieldCfg::default();
    let sensor_range_m = t.opt_num("sensor_range_m", Bound::PositiveMax(10_000.0))?;
    Ok(ShieldCfg {
        enabled: t.boolean("enabled", d.enabled)?,
        range_speed: t.boolean("range_speed", d.range_speed)?,
        min_clearance_m: t.num(
            "min_clearance_m",
            d.min_clearance_m,
            Bound::NonNegativeMax(20.0),
        )?,
        reaction_s: t.num("reaction_s", d.reaction_s, Bound::NonNegativeMax(5.0))?,
        brake_fraction: t.num(
            "brake_fraction",
            d.brake_fraction,
            Bound::OpenClosed(0.0, 1.0),
        )?,
        autopilot_accel_mps2: t.num(
            "autopilot_accel_mps2",
            d.autopilot_accel_mps2,
            Bound::NonNegativeMax(100.0),
        )?,
        sensor_range_m,
        scan_period_s: t.opt_num("scan_period_s", Bound::NonNegativeMax(10.0))?,
        velocity_gain_per_s: t.num(
            "velocity_gain_per_s",
            d.velocity_gain_per_s,
            Bound::OpenClosed(0.0, 100.0),
        )?,
    })
}

fn follow(t: &Table<'_, '_>) -> Result<FollowCfg, ScenarioError> {
    let d = FollowCfg::default();
    Ok(FollowCfg {
        offset_m: t.vec3(
            "offset_m",
            d.offset_m,
            Bound::Closed(-MAX_FOLLOW_OFFSET_M, MAX_FOLLOW_OFFSET_M),
        )?,
        report_period_s: t.num(
            "report_period_s",
            d.report_period_s,
            Bound::Closed(REPORT_PERIOD_S.0, REPORT_PERIOD_S.1),
        )?,
        report_latency_s: t.num(
            "report_latency_s",
            d.report_latency_s,
            Bound::NonNegativeMax(MAX_REPORT_LATENCY_S),
        )?,
        report_loss: t.num("report_loss", d.report_loss, Bound::Probability)?,
        report_noise_m: t.num(
            "report_noise_m",
            d.report_noise_m,
            Bound::NonNegativeMax(MAX_REPORT_NOISE_M),
        )?,
        report_latency_jitter_s: t.num(
            "report_latency_jitter_s",
            d.report_latency_jitter_s,
            Bound::NonNegativeMax(MAX_REPORT_LATENCY_S),
        )?,
        outlier_fraction: t.num("outlier_fraction", d.outlier_fraction, Bound::Probability)?,
        outlier_m: t.num(
            "outlier_m",
            d.outlier_m,
            Bound::NonNegativeMax(MAX_OUTLIER_M),
        )?,
        report_outages_s: windows(t, "report_outages_s")?,
        climb_first: t.boolean("climb_first", d.climb_first)?,
        yaw: t.choice(
            "yaw",
            &[("face-gme", YawCfg::FaceGme), ("keep", YawCfg::Keep)],
            d.yaw,
        )?,
    })
}

fn sensor(t: &Table<'_, '_>) -> Result<SensorCfg, ScenarioError> {
    let d = SensorCfg::default();
    let elevation_deg = t
        .opt_numbers::<2>("elevation_deg", Bound::Closed(-90.0, 90.0))?
        .unwrap_or(d.elevation_deg);
    if elevation_deg[0] > elevation_deg[1] {
        return Err(t.error(
            "elevation_deg",
            format!(
                "the lowest elevation ({}) must not exceed the highest ({})",
                elevation_deg[0], elevation_deg[1]
            ),
        ));
    }
    Ok(SensorCfg {
        kind: t.choice(
            "kind",
            &[
                ("lidar", SensorKind::Lidar),
                ("lidar2d", SensorKind::Lidar2d),
                ("oracle", SensorKind::Oracle),
            ],
            d.kind,
        )?,
        range_m: t.num("range_m", d.range_m, Bound::PositiveMax(MAX_SENSOR_RANGE_M))?,
        rate_hz: t.num(
            "rate_hz",
            d.rate_hz,
            Bound::Closed(SENSOR_RATE_HZ.0, SENSOR_RATE_HZ.1),
        )?,
        azimuth_fov_deg: t.num(
            "azimuth_fov_deg",
            d.azimuth_fov_deg,
            Bound::OpenClosed(0.0, 360.0),
        )?,
        azimuth_step_deg: t.num(
            "azimuth_step_deg",
            d.azimuth_step_deg,
            Bound::Closed(MIN_BEAM_STEP_DEG, 360.0),
        )?,
        elevation_deg,
        elevation_step_deg: t.num(
            "elevation_step_deg",
            d.elevation_step_deg,
            Bound::Closed(MIN_BEAM_STEP_DEG, 180.0),
        )?,
        noise_std_m: t.num(
            "noise_std_m",
            d.noise_std_m,
            Bound::NonNegativeMax(MAX_RANGE_NOISE_M),
        )?,
        dropout: t.num("dropout", d.dropout, Bound::Probability)?,
        mount: if t.has("mount") {
            Some(t.choice(
                "mount",
                &[("body", SensorMount::Body), ("level", SensorMount::Level)],
                SensorMount::Body,
            )?)
        } else {
            None
        },
        outages_s: windows(t, "outages_s")?,
    })
}

/// A list of time windows `[[t0, t1], ...]`, s: each within the longest
/// run, `t0 < t1`; absent: none.
fn windows(t: &Table<'_, '_>, name: &str) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let Some((span, arr)) = t.opt_array(name)? else {
        return Ok(Vec::new());
    };
    let key = t.key(name);
    let list = points_of::<2>(
        t.src,
        &span,
        &key,
        arr,
        (0, MAX_FAULT_WINDOWS),
        Bound::NonNegativeMax(MAX_DURATION_S),
    )?;
    for (i, w) in list.iter().enumerate() {
        if w[0] >= w[1] {
            return Err(t.src.error(
                &arr[i].span(),
                &format!("{key}[{i}]"),
                format!(
                    "a window [start, end] must end after it starts, got [{}, {}]",
                    w[0], w[1]
                ),
            ));
        }
    }
    Ok(list)
}

fn gme(t: &Table<'_, '_>) -> Result<GmeCfg, ScenarioError> {
    let d = GmeCfg::default();
    let (span, arr) = t.opt_array("path")?.ok_or_else(|| t.missing("path"))?;
    let path: Vec<DVec2> = points_of::<2>(
        t.src,
        &span,
        &t.key("path"),
        arr,
        (2, MAX_PATH_POINTS),
        Bound::Closed(-MAX_COORD_M, MAX_COORD_M),
    )?
    .into_iter()
    .map(DVec2::from_array)
    .collect();
    if path
        .windows(2)
        .all(|w| w[0].distance(w[1]) <= SAME_POINT_TOL_M)
    {
        return Err(t.error("path", "all points are the same: the path has no length"));
    }
    let start = match gme_start(t)? {
        Some(s) if s.distance(path[0]) > SAME_POINT_TOL_M => {
            return Err(t.error(
                "start",
                format!(
                    "must lie on the first path point [{}, {}], got [{}, {}]",
                    path[0].x, path[0].y, s.x, s.y
                ),
            ))
        }
        _ => path[0],
    };
    let constant = t.opt_num("speed_mps", Bound::OpenClosed(0.0, MAX_GME_SPEED_MPS))?;
    let speed = match t.opt_array("speed_profile")? {
        Some((span, arr)) => {
            let key = t.key("speed_profile");
            let points = points_of::<2>(t.src, &span, &key, arr, (1, MAX_PATH_POINTS), Bound::Any)?;
            for (i, p) in points.iter().enumerate() {
                let item_span = arr[i].span();
                let item_key = format!("{key}[{i}]");
                if p[0] < 0.0 {
                    return Err(t.src.error(
                        &item_span,
                        &item_key,
                        format!("time must not be negative, got {}", p[0]),
                    ));
                }
                if p[0] > MAX_DURATION_S {
                    return Err(t.src.error(
                        &item_span,
                        &item_key,
                        format!(
                            "time must be at most {MAX_DURATION_S} s (the longest run), got {}",
                            p[0]
                        ),
                    ));
                }
                if i > 0 && p[0] <= points[i - 1][0] {
                    return Err(t.src.error(
                        &item_span,
                        &item_key,
                        format!(
                            "times must increase strictly, got {} after {}",
                            p[0],
                            points[i - 1][0]
                        ),
                    ));
                }
                if let Some(msg) = Bound::OpenClosed(0.0, MAX_GME_SPEED_MPS).violation(p[1], " m/s")
                {
                    return Err(t.src.error(&item_span, &item_key, format!("speed {msg}")));
                }
            }
            GmeSpeed::Profile(points.into_iter().map(|p| (p[0], p[1])).collect())
        }
        None => GmeSpeed::Constant(constant.unwrap_or(10.0)),
    };
    Ok(GmeCfg {
        start,
        path,
        speed,
        max_accel_mps2: t.num(
            "max_accel_mps2",
            d.max_accel_mps2,
            Bound::PositiveMax(MAX_GME_ACCEL_MPS2),
        )?,
        turn_radius_m: t.num(
            "turn_radius_m",
            d.turn_radius_m,
            Bound::NonNegativeMax(MAX_TURN_RADIUS_M),
        )?,
    })
}

/// `gme.start`: `[x, y]` or, as the documented example writes it, `[x, y, 0]`.
fn gme_start(t: &Table<'_, '_>) -> Result<Option<DVec2>, ScenarioError> {
    let Some((span, arr)) = t.opt_array("start")? else {
        return Ok(None);
    };
    let key = t.key("start");
    if arr.len() == 3 {
        let p = crate::reader::numbers_of::<3>(t.src, &span, &key, arr, COORD)?;
        if p[2] != 0.0 {
            return Err(t.error(
                "start",
                format!("the GME drives on the ground: z must be 0, got {}", p[2]),
            ));
        }
        return Ok(Some(DVec2::new(p[0], p[1])));
    }
    if arr.len() != 2 {
        return Err(t.error(
            "start",
            format!("expected [x, y] or [x, y, 0], got {} items", arr.len()),
        ));
    }
    crate::reader::numbers_of::<2>(t.src, &span, &key, arr, COORD)
        .map(|p| Some(DVec2::from_array(p)))
}

fn obstacles(root: &Table<'_, '_>, drone: &DroneCfg) -> Result<Vec<ObstacleCfg>, ScenarioError> {
    let Some((span, arr)) = root.opt_array("obstacle")? else {
        return Ok(Vec::new());
    };
    if arr.len() > MAX_OBSTACLES {
        return Err(root.src.error(
            &span,
            "obstacle",
            format!(
                "{} obstacles; at most {MAX_OBSTACLES} are allowed (the bounds of every key: docs/scenario-bounds.md)",
                arr.len()
            ),
        ));
    }
    let mut out = Vec::with_capacity(arr.len());
    for (i, item) in arr.iter().enumerate() {
        let path = format!("obstacle[{i}]");
        let DeValue::Table(table) = item.get_ref() else {
            return Err(root
                .src
                .error(&span, &path, "expected a table ([[obstacle]])"));
        };
        let t = Table::new(root.src, table, path, item.span(), OBSTACLE_KEYS)?;
        let o = obstacle(&t)?;
        let dist_m = distance_to_shape_m(&o.shape, drone.start);
        if dist_m <= drone.radius_m {
            return Err(t.error(
                "center",
                format!(
                    "the obstacle contains the drone's start [{}, {}, {}] (its surface is {dist_m:.3} m from it, \
                     within the drone's radius {} m)",
                    drone.start.x, drone.start.y, drone.start.z, drone.radius_m
                ),
            ));
        }
        out.push(o);
    }
    Ok(out)
}

fn obstacle(t: &Table<'_, '_>) -> Result<ObstacleCfg, ScenarioError> {
    let kind = t.opt_str("shape")?.ok_or_else(|| t.missing("shape"))?;
    let own: &[&str] = match kind {
        "cylinder" => CYLINDER_KEYS,
        "box" => BOX_KEYS,
        "sphere" => SPHERE_KEYS,
        other => {
            return Err(t.error(
                "shape",
                format!("must be one of \"cylinder\", \"box\", \"sphere\", got \"{other}\""),
            ))
        }
    };
    if let Some(foreign) = SHAPE_KEYS.iter().find(|k| !own.contains(k) && t.has(k)) {
        return Err(t.error(
            foreign,
            format!(
                "is not a key of a {kind} (a {kind} takes: {})",
                own.join(", ")
            ),
        ));
    }
    let center = t.req_vec3("center", COORD)?;
    let shape = match kind {
        "cylinder" => {
            let axis = t.vec3(
                "axis",
                DVec3::Z,
                Bound::Closed(-MAX_AXIS_COMPONENT, MAX_AXIS_COMPONENT),
            )?;
            let len = axis.length();
            if len < 1e-9 {
                return Err(t.error("axis", "must be a non-zero vector"));
            }
            // an already unit axis is kept bit for bit, so that written files read back equal
            let axis = if (len - 1.0).abs() <= 1e-12 {
                axis
            } else {
                axis / len
            };
            ShapeCfg::Cylinder {
                center,
                radius_m: t.req_num("radius_m", SIZE)?,
                length_m: t.req_num("length_m", SIZE)?,
                axis,
            }
        }
        "box" => {
            let size = t
                .opt_numbers::<3>("size_m", SIZE)?
                .ok_or_else(|| t.missing("size_m"))?;
            ShapeCfg::Box {
                center,
                size_m: DVec3::from_array(size),
                yaw_deg: t.num("yaw_deg", 0.0, Bound::Closed(-MAX_YAW_DEG, MAX_YAW_DEG))?,
            }
        }
        _ => ShapeCfg::Sphere {
            center,
            radius_m: t.req_num("radius_m", SIZE)?,
        },
    };
    let velocity = t.opt_vec3(
        "velocity_mps",
        Bound::Closed(-MAX_OBSTACLE_SPEED_MPS, MAX_OBSTACLE_SPEED_MPS),
    )?;
    let motion = match t.opt_array("path")? {
        Some((span, arr)) => {
            if velocity.is_some() {
                return Err(t.error(
                    "velocity_mps",
                    "give either `velocity_mps` or `path`, not both",
                ));
            }
            let points: Vec<DVec3> = points_of::<3>(
                t.src,
                &span,
                &t.key("path"),
                arr,
                (2, MAX_PATH_POINTS),
                COORD,
            )?
            .into_iter()
            .map(DVec3::from_array)
            .collect();
            if points[0].distance(center) > SAME_POINT_TOL_M {
                return Err(t.error(
                    "path",
                    format!(
                        "the first path point [{}, {}, {}] must be the obstacle's center [{}, {}, {}]",
                        points[0].x, points[0].y, points[0].z, center.x, center.y, center.z
                    ),
                ));
            }
            MotionCfg::Path {
                points,
                speed_mps: t.num(
                    "speed_mps",
                    DEFAULT_OBSTACLE_SPEED_MPS,
                    Bound::PositiveMax(MAX_OBSTACLE_SPEED_MPS),
                )?,
            }
        }
        None => {
            if t.has("speed_mps") {
                return Err(t.error(
                    "speed_mps",
                    "only applies to an obstacle driven along a `path`",
                ));
            }
            match velocity {
                Some(v) => MotionCfg::Velocity(v),
                None => MotionCfg::Still,
            }
        }
    };
    Ok(ObstacleCfg {
        shape,
        motion,
        line: t.src.line_of(t.span.start),
    })
}

fn planners(root: &Table<'_, '_>) -> Result<BTreeMap<String, toml::Table>, ScenarioError> {
    let Some((ks, v)) = root.entry("planner") else {
        return Ok(BTreeMap::new());
    };
    let DeValue::Table(t) = v.get_ref() else {
        return Err(root.src.error(
            &ks,
            "planner",
            "expected a table of `[planner.NAME]` tables",
        ));
    };
    t.iter()
        .map(|(k, v)| {
            let key = format!("planner.{}", k.get_ref());
            match v.get_ref() {
                DeValue::Table(inner) => {
                    Ok((k.get_ref().to_string(), to_table(root.src, inner, &key)?))
                }
                _ => Err(root
                    .src
                    .error(&k.span(), &key, "expected a table (`[planner.NAME]`)")),
            }
        })
        .collect()
}

/// The on-board tables of a document that is not a whole scenario (`fly`'s
/// configuration): `[drone]`, `[follow]` and `[planner.NAME]`, read and
/// checked exactly as in a scenario file; the root may also hold the
/// `extra_tables` (the caller reads those), and nothing else.
pub(crate) fn onboard_tables(
    src: &Source<'_>,
    doc: &Spanned<DeTable<'_>>,
    extra_tables: &[&str],
) -> Result<crate::OnboardTables, ScenarioError> {
    crate::reader::refuse_non_finite(src, doc.get_ref(), "")?;
    let mut allowed: Vec<&str> = vec!["drone", "follow", "planner", "shield"];
    allowed.extend_from_slice(extra_tables);
    let root = Table::new(src, doc.get_ref(), String::new(), doc.span(), &allowed)?;
    let drone = match root.sub("drone", DRONE_KEYS)? {
        Some(t) => drone(&t)?,
        None => DroneCfg::default(),
    };
    let follow = match root.sub("follow", FOLLOW_KEYS)? {
        Some(t) => follow(&t)?,
        None => FollowCfg::default(),
    };
    let planner = planners(&root)?;
    let shield = match root.sub("shield", SHIELD_KEYS)? {
        Some(t) => shield(&t)?,
        None => ShieldCfg::default(),
    };
    let tables = crate::OnboardTables {
        drone,
        follow,
        planner,
        shield,
    };
    check_planner_tables(&root, &tables)?;
    Ok(tables)
}

/// Every `[planner.NAME]` table names a known planner and its keys fit that
/// planner's constants (known names, right types), with the error at the
/// key's line.
pub(crate) fn check_planner_tables(
    root: &Table<'_, '_>,
    tables: &crate::OnboardTables,
) -> Result<(), ScenarioError> {
    use escapefield_onboard::planner::PlannerKind;
    let Some((_, v)) = root.entry("planner") else {
        return Ok(());
    };
    let DeValue::Table(all) = v.get_ref() else {
        return Ok(());
    };
    for (name, spanned) in all.iter() {
        let name: &str = name.get_ref();
        let key = format!("planner.{name}");
        let Some(kind) = PlannerKind::from_name(name) else {
            let span = all.get_key_value(name).map_or(0..0, |(k, _)| k.span());
            return Err(root.src.error(
                &span,
                &key,
                format!(
                    "unknown planner `{name}` (known: {})",
                    PlannerKind::ALL
                        .iter()
                        .map(|k| k.name())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        };
        if let Err(message) = tables.planner_for(kind) {
            // The field the message names, if any, at its own line.
            let DeValue::Table(inner) = spanned.get_ref() else {
                continue;
            };
            let named = message
                .split_once("unknown field `")
                .and_then(|(_, rest)| rest.split('`').next())
                .map(str::to_string);
            let field = inner.iter().map(|(k, _)| k).find(|k| {
                let k: &str = k.get_ref();
                match &named {
                    Some(n) => n == k,
                    None => {
                        message.contains(&format!("key `{k}`"))
                            || message.contains(&format!("field `{k}`"))
                            || message.contains(&format!("in `{k}`"))
                    }
                }
            });
            let (span, key) = match field {
                Some(k) => (k.span(), format!("{key}.{}", k.get_ref())),
                None => (spanned.span(), key),
            };
            return Err(root.src.error(&span, &key, message));
        }
    }
    Ok(())
}
