//! The run stops at its first collision, which is reported, thin walls included.

mod common;

use escapefield_onboard::planner::PlannerKind;
use escapefield_scenario::{parse_str, Dynamics};
use escapefield_sim::log::CollisionWith;

/// A GME at 20 m/s and a follow point 40 m ahead of it: the drone catches up at
/// its 25 m/s limit and, with the `follow` planner (no avoidance), flies into a
/// 0.2 m thick wall across the road.
const THIN_WALL: &str = r#"
name = "thin-wall"
duration_s = 30.0
[drone]
max_speed_mps = 25.0
[follow]
offset_m = [40.0, 0.0, 10.0]
[sensor]
kind = "oracle"
[gme]
path = [[5.0, 0.0], [2000.0, 0.0]]
speed_mps = 20.0
[[obstacle]]
shape = "box"
center = [300.0, 0.0, 20.0]
size_m = [0.2, 100.0, 40.0]
"#;

#[test]
fn a_drone_flown_through_a_thin_wall_at_25_mps_is_reported_as_collided() {
    for dynamics in [Dynamics::PointMass, Dynamics::Quadrotor] {
        let mut s = parse_str(THIN_WALL, "thin-wall.toml").expect("scenario");
        s.drone.dynamics = dynamics;
        let log = escapefield_sim::run(&s, PlannerKind::Follow).expect("run");
        let c = log.collision.expect("the wall must be hit");
        assert_eq!(c.with, CollisionWith::Obstacle(0));
        // It hit the wall's near face, not somewhere behind it.
        assert!(
            (c.pos_m.x - (300.0 - 0.1 - s.drone.radius_m)).abs() < 0.05,
            "{c:?}"
        );
        // The speed at impact was well above 20 m/s.
        let last = log.rows.last().expect("rows");
        assert!(last.vel_mps.x > 20.0, "impact speed {}", last.vel_mps.x);
        // The run stopped there.
        assert!((log.end_s - c.t_s).abs() < 0.01);
    }
}
