//! Hand-made logs whose metrics are known.
#![allow(dead_code)]

use escapefield_onboard::planner::{EscapeCase, Forces, Side, Status};
use escapefield_scenario::Scenario;
use escapefield_sim::log::{LogRow, RunLog};
use escapefield_world::obstacles::World;
use glam::DVec3;

/// Planner step, s.
pub const DT_S: f64 = 0.05;
/// GME speed along +x, m/s.
pub const GME_SPEED_MPS: f64 = 10.0;

/// A scenario with the GME driving east from x = 5 m and the given obstacle tables.
pub fn scenario(obstacles_toml: &str) -> Scenario {
    let text = format!(
        "name = \"test\"\nduration_s = 60.0\n[drone]\nstart = [5.0, 0.0, 0.0]\n[gme]\npath = [[5.0, 0.0], [2000.0, 0.0]]\n{obstacles_toml}"
    );
    escapefield_scenario::parse_str(&text, "test.toml").expect("test scenario parses")
}

/// The GME at time t: (position, follow point) with the default offset 10 m up.
pub fn gme_at(t_s: f64) -> (DVec3, DVec3) {
    let g = DVec3::new(5.0 + GME_SPEED_MPS * t_s, 0.0, 0.0);
    (g, g + DVec3::new(0.0, 0.0, 10.0))
}

/// A log of `n` rows at `DT_S` whose drone is at `pos(t)` with velocity `vel(t)`.
pub fn log_of(
    sc: Scenario,
    n: usize,
    pos: impl Fn(f64) -> DVec3,
    vel: impl Fn(f64) -> DVec3,
) -> RunLog {
    let world = World::new(&sc);
    let rows: Vec<LogRow> = (0..n)
        .map(|k| {
            let t_s = k as f64 * DT_S;
            let (g, f) = gme_at(t_s);
            let p = pos(t_s);
            let v = vel(t_s);
            let mut w = world.clone();
            w.set_time(t_s);
            LogRow {
                t_s,
                pos_m: p,
                vel_mps: v,
                yaw_rad: 0.0,
                cmd_vel_mps: v,
                forces: Forces {
                    attract_mps: Some(v),
                    repulse_mps: None,
                    escape_mps: None,
                },
                escape_case: EscapeCase::None,
                escape_side: Side::None,
                status: Status::Following,
                shield: Default::default(),
                gme_pos_m: g,
                gme_vel_mps: DVec3::new(GME_SPEED_MPS, 0.0, 0.0),
                gme_heading_rad: 0.0,
                follow_m: f,
                clearance_m: w
                    .clearance(p, sc.drone.radius_m)
                    .map_or(f64::INFINITY, |c| c.0),
                planner_step_us: k as f64,
                planner_cpu_us: k as f64,
            }
        })
        .collect();
    let end_s = rows.last().map_or(0.0, |r| r.t_s);
    RunLog {
        scenario: sc,
        planner: "test".to_string(),
        rows,
        collision: None,
        divergence: None,
        end_s,
        recording: None,
    }
}

/// A drone exactly on its follow point for 60 s (1201 rows), no obstacles.
pub fn straight_log() -> RunLog {
    log_of(
        scenario(""),
        1201,
        |t| gme_at(t).1,
        |_| DVec3::new(GME_SPEED_MPS, 0.0, 0.0),
    )
}

/// A box at x 90..110 m, y -2..4 m, z 0..15 m: the follow track (y = 0, z = 10) goes through it.
pub const BOX_TOML: &str =
    "[[obstacle]]\nshape = \"box\"\ncenter = [100.0, 1.0, 7.5]\nsize_m = [20.0, 6.0, 15.0]\n";

/// Sideways position and velocity of the side-step: 0, down at -2.5 m/s
/// from t = 5.5 s (x = 60 m) to -5 m at 7.5 s (x = 80 m), held to 11.5 s
/// (x = 120 m), back at +2.5 m/s by 13.5 s (x = 140 m).
pub fn side_step_y(t: f64) -> (f64, f64) {
    if t < 5.5 {
        (0.0, 0.0)
    } else if t < 7.5 {
        (-2.5 * (t - 5.5), -2.5)
    } else if t < 11.5 {
        (-5.0, 0.0)
    } else if t < 13.5 {
        (-5.0 + 2.5 * (t - 11.5), 2.5)
    } else {
        (0.0, 0.0)
    }
}

/// The side-step of 5 m to the right around [`BOX_TOML`], 20 s.
pub fn side_step_log() -> RunLog {
    log_of(
        scenario(BOX_TOML),
        401,
        |t| gme_at(t).1 + DVec3::new(0.0, side_step_y(t).0, 0.0),
        |t| DVec3::new(GME_SPEED_MPS, side_step_y(t).1, 0.0),
    )
}
