//! Writing a [`Scenario`] back to TOML that [`crate::parse_str`] reads back
//! equal (for replaying generated scenes).

use std::fmt::Write as _;

use glam::{DVec2, DVec3};

use crate::types::*;

/// A float as TOML, exactly: Rust's shortest round-trip form (`5.0`, `1e-7`).
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn v2(v: DVec2) -> String {
    format!("[{}, {}]", num(v.x), num(v.y))
}

fn v3(v: DVec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// Writes `s` as a complete scenario file (every key, defaults included).
///
/// `parse_str(&to_toml_string(&s), ..)` gives back a scenario equal to `s`
/// (obstacle `line`s aside, which [`ObstacleCfg`]'s equality ignores) as long
/// as `s` itself is valid.
pub fn to_toml_string(s: &Scenario) -> String {
    let mut out = String::new();
    // `write!` to a String cannot fail; the results are ignored on purpose.
    let o = &mut out;
    let _ = writeln!(o, "name = {}", string(&s.name));
    let _ = writeln!(o, "description = {}", string(&s.description));
    let _ = writeln!(o, "duration_s = {}", num(s.duration_s));
    let _ = writeln!(o, "seed = {}", s.seed);

    let w = &s.world.origin_lat_lon_alt;
    let _ = writeln!(
        o,
        "\n[world]\norigin_lat_lon_alt = [{}, {}, {}]",
        num(w[0]),
        num(w[1]),
        num(w[2])
    );

    let d = &s.drone;
    let dynamics = match d.dynamics {
        Dynamics::Quadrotor => "quadrotor",
        Dynamics::PointMass => "point-mass",
    };
    let _ = writeln!(
        o,
        "\n[drone]\nstart = {}\ndynamics = \"{dynamics}\"",
        v3(d.start)
    );
    for (k, x) in [
        ("radius_m", d.radius_m),
        ("min_altitude_m", d.min_altitude_m),
        ("max_altitude_m", d.max_altitude_m),
        ("clearance_m", d.clearance_m),
        ("sideways_speed_mps", d.sideways_speed_mps),
        ("max_speed_mps", d.max_speed_mps),
        ("climb_speed_mps", d.climb_speed_mps),
        ("descent_speed_mps", d.descent_speed_mps),
        ("max_accel_mps2", d.max_accel_mps2),
        ("max_tilt_deg", d.max_tilt_deg),
        ("control_rate_hz", d.control_rate_hz),
    ] {
        let _ = writeln!(o, "{k} = {}", num(x));
    }

    let f = &s.follow;
    let yaw = match f.yaw {
        YawCfg::FaceGme => "face-gme",
        YawCfg::Keep => "keep",
    };
    let _ = writeln!(o, "\n[follow]\noffset_m = {}", v3(f.offset_m));
    for (k, x) in [
        ("report_period_s", f.report_period_s),
        ("report_latency_s", f.report_latency_s),
        ("report_loss", f.report_loss),
        ("report_noise_m", f.report_noise_m),
        ("report_latency_jitter_s", f.report_latency_jitter_s),
        ("outlier_fraction", f.outlier_fraction),
        ("outlier_m", f.outlier_m),
    ] {
        let _ = writeln!(o, "{k} = {}", num(x));
    }
    if !f.report_outages_s.is_empty() {
        let _ = writeln!(o, "report_outages_s = {}", windows(&f.report_outages_s));
    }
    let _ = writeln!(o, "climb_first = {}\nyaw = \"{yaw}\"", f.climb_first);

    let sh = &s.shield;
    let _ = writeln!(
        o,
        "\n[shield]\nenabled = {}\nrange_speed = {}",
        sh.enabled, sh.range_speed
    );
    for (k, x) in [
        ("min_clearance_m", sh.min_clearance_m),
        ("reaction_s", sh.reaction_s),
        ("brake_fraction", sh.brake_fraction),
        ("autopilot_accel_mps2", sh.autopilot_accel_mps2),
        ("velocity_gain_per_s", sh.velocity_gain_per_s),
    ] {
        let _ = writeln!(o, "{k} = {}", num(x));
    }
    if let Some(r) = sh.sensor_range_m {
        let _ = writeln!(o, "sensor_range_m = {}", num(r));
    }
    if let Some(r) = sh.scan_period_s {
        let _ = writeln!(o, "scan_period_s = {}", num(r));
    }

    let n = &s.sensor;
    let kind = match n.kind {
        SensorKind::Lidar => "lidar",
        SensorKind::Lidar2d => "lidar2d",
        SensorKind::Oracle => "oracle",
    };
    let _ = writeln!(o, "\n[sensor]\nkind = \"{kind}\"");
    for (k, x) in [
        ("range_m", n.range_m),
        ("rate_hz", n.rate_hz),
        ("azimuth_fov_deg", n.azimuth_fov_deg),
        ("azimuth_step_deg", n.azimuth_step_deg),
    ] {
        let _ = writeln!(o, "{k} = {}", num(x));
    }
    let _ = writeln!(
        o,
        "elevation_deg = [{}, {}]",
        num(n.elevation_deg[0]),
        num(n.elevation_deg[1])
    );
    for (k, x) in [
        ("elevation_step_deg", n.elevation_step_deg),
        ("noise_std_m", n.noise_std_m),
        ("dropout", n.dropout),
    ] {
        let _ = writeln!(o, "{k} = {}", num(x));
    }
    if let Some(mount) = n.mount {
        let mount = match mount {
            SensorMount::Body => "body",
            SensorMount::Level => "level",
        };
        let _ = writeln!(o, "mount = \"{mount}\"");
    }
    if !n.outages_s.is_empty() {
        let _ = writeln!(o, "outages_s = {}", windows(&n.outages_s));
    }

    let _ = writeln!(
        o,
        "\n[wind]\nmean_mps = {}\ngust_std_mps = {}",
        v3(s.wind.mean_mps),
        num(s.wind.gust_std_mps)
    );

    let g = &s.gme;
    let path: Vec<String> = g.path.iter().map(|p| v2(*p)).collect();
    let start = v3(g.start.extend(0.0));
    let _ = writeln!(o, "\n[gme]\nstart = {start}\npath = [{}]", path.join(", "));
    match &g.speed {
        GmeSpeed::Constant(v) => {
            let _ = writeln!(o, "speed_mps = {}", num(*v));
        }
        GmeSpeed::Profile(points) => {
            let p: Vec<String> = points
                .iter()
                .map(|(t, v)| format!("[{}, {}]", num(*t), num(*v)))
                .collect();
            let _ = writeln!(o, "speed_profile = [{}]", p.join(", "));
        }
    }
    let _ = writeln!(
        o,
        "max_accel_mps2 = {}\nturn_radius_m = {}",
        num(g.max_accel_mps2),
        num(g.turn_radius_m)
    );

    for ob in &s.obstacles {
        write_obstacle(o, ob);
    }

    if !s.planner.is_empty() {
        let mut planner = toml::Table::new();
        for (name, table) in &s.planner {
            planner.insert(name.clone(), toml::Value::Table(table.clone()));
        }
        let mut root = toml::Table::new();
        root.insert("planner".into(), toml::Value::Table(planner));
        let _ = write!(o, "\n{root}");
    }
    out
}

fn write_obstacle(o: &mut String, ob: &ObstacleCfg) {
    match ob.shape {
        ShapeCfg::Cylinder {
            center,
            radius_m,
            length_m,
            axis,
        } => {
            let _ = writeln!(
                o,
                "\n[[obstacle]]\nshape = \"cylinder\"\ncenter = {}\nradius_m = {}\nlength_m = {}\naxis = {}",
                v3(center),
                num(radius_m),
                num(length_m),
                v3(axis)
            );
        }
        ShapeCfg::Box {
            center,
            size_m,
            yaw_deg,
        } => {
            let _ = writeln!(
                o,
                "\n[[obstacle]]\nshape = \"box\"\ncenter = {}\nsize_m = {}\nyaw_deg = {}",
                v3(center),
                v3(size_m),
                num(yaw_deg)
            );
        }
        ShapeCfg::Sphere { center, radius_m } => {
            let _ = writeln!(
                o,
                "\n[[obstacle]]\nshape = \"sphere\"\ncenter = {}\nradius_m = {}",
                v3(center),
                num(radius_m)
            );
        }
    }
    match &ob.motion {
        MotionCfg::Still => {}
        MotionCfg::Velocity(v) => {
            let _ = writeln!(o, "velocity_mps = {}", v3(*v));
        }
        MotionCfg::Path { points, speed_mps } => {
            let p: Vec<String> = points.iter().map(|p| v3(*p)).collect();
            let _ = writeln!(
                o,
                "path = [{}]\nspeed_mps = {}",
                p.join(", "),
                num(*speed_mps)
            );
        }
    }
}

/// A list of time windows as TOML: `[[t0, t1], ...]`.
fn windows(list: &[[f64; 2]]) -> String {
    let items: Vec<String> = list
        .iter()
        .map(|w| format!("[{}, {}]", num(w[0]), num(w[1])))
        .collect();
    format!("[{}]", items.join(", "))
}
