//! The run stops at its first collision, which is reported: thin walls, and the ground after the climb.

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

#[test]
fn touching_the_ground_after_the_climb_is_a_collision_and_before_it_is_not() {
    let text = r#"
name = "ground"
duration_s = 60.0
[drone]
dynamics = "point-mass"
[sensor]
kind = "oracle"
[gme]
path = [[5.0, 0.0], [50.0, 0.0]]
"#;
    let s = parse_str(text, "ground.toml").expect("scenario");
    let mut sim = escapefield_sim::Simulation::new(&s);
    let hold = escapefield_vehicle::VelocityCommand {
        vel_mps: glam::DVec3::ZERO,
        yaw_rad: None,
    };
    // Sitting on the ground before the climb is no collision.
    for _ in 0..500 {
        assert!(sim.step(&hold).is_none(), "on the ground before the climb");
    }
    let up = escapefield_vehicle::VelocityCommand {
        vel_mps: glam::DVec3::new(0.0, 0.0, 3.0),
        yaw_rad: None,
    };
    while !sim.climbed() {
        assert!(sim.step(&up).is_none());
        assert!(sim.t_s() < 20.0, "never finished the climb");
    }
    let down = escapefield_vehicle::VelocityCommand {
        vel_mps: glam::DVec3::new(0.0, 0.0, -1.5),
        yaw_rad: None,
    };
    let hit = loop {
        if let Some(c) = sim.step(&down) {
            break c;
        }
        assert!(sim.t_s() < 60.0, "never touched the ground");
    };
    assert_eq!(hit.with, CollisionWith::Ground);
    // The collision sphere touches z = 0 when its centre is one radius up.
    assert!((hit.pos_m.z - s.drone.radius_m).abs() < 0.01, "{hit:?}");
    // And the simulation stops stepping there.
    let t = sim.t_s();
    assert!(sim.step(&down).is_none());
    assert_eq!(sim.t_s(), t);
}
