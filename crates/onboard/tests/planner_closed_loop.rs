//! The planners in a small kinematic closed loop (no simulator): a first-order
//! velocity response (tau 0.25 s) with an acceleration limit at 500 Hz, the
//! planner at 20 Hz, exact geometry within a 40 m sensing range, the GME driving
//! +x from (5, 0, 0) and reporting every 0.3 s. See `planner_support`.

mod planner_support;

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::planner::{EscapeCase, PlannerKind, Side, Status};
use glam::DVec3;
use planner_support::*;

fn run(kind: PlannerKind, setup: &LoopSetup) -> LoopRun {
    let mut p = planner(kind, &setup.ctx);
    run_loop(p.as_mut(), setup)
}

fn still(obstacles: Vec<Geometry>) -> Vec<MovingObstacle> {
    obstacles.into_iter().map(MovingObstacle::still).collect()
}

/// Reversals of a velocity component: sign changes with more than 0.3 m/s on
/// both sides (the `oscillations` metric of the run outputs).
fn reversals(values: impl Iterator<Item = f64>) -> usize {
    let mut last = 0.0f64;
    let mut n = 0;
    for v in values {
        if v.abs() > 0.3 {
            if last != 0.0 && v.signum() != last {
                n += 1;
            }
            last = v.signum();
        }
    }
    n
}

/// The clearance at the first head-on escape step with the drone in `[x0, x1]`, m.
fn turn_start_clearance_m(run: &LoopRun, x0: f64, x1: f64) -> Option<f64> {
    run.between(x0, x1)
        .find(|s| s.case == EscapeCase::HeadOn)
        .map(|s| s.clearance_m)
}

#[test]
fn exp1_at_10_mps_box_right_cylinder_over_pair_straight() {
    let setup = LoopSetup::new(10.0, 42.0, still(exp1_scene()));
    let r = run(PlannerKind::Escape, &setup);
    assert!(!r.collided);
    assert!(
        r.min_clearance_m >= 0.8,
        "min clearance {}",
        r.min_clearance_m
    );
    let last = r.samples.last().map_or(0.0, |s| s.pos_m.x);
    assert!(last > 400.0, "reached x = {last}");

    // Cylinder 1 (1.5 m beside the path) and the symmetric pair: no change of path.
    for (x0, x1) in [(45.0, 75.0), (335.0, 365.0)] {
        assert!(r.between(x0, x1).all(|s| s.case == EscapeCase::None));
        assert!(r.between(x0, x1).all(|s| s.pos_m.y.abs() < 0.1));
    }

    // The box (x 125..150, y -4..10): passed on the right by 4.5 to 7 m, altitude within 0.5 m.
    let abeam: Vec<_> = r.between(125.0 - 1.3, 150.0 + 1.3).collect();
    let min_y = abeam
        .iter()
        .map(|s| s.pos_m.y)
        .fold(f64::INFINITY, f64::min);
    let max_y = abeam
        .iter()
        .map(|s| s.pos_m.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((-7.0..=-4.5).contains(&min_y), "box offset {min_y}");
    assert!(max_y < -4.0, "inside the box's y range at y = {max_y}");
    assert!(abeam.iter().all(|s| (s.pos_m.z - 10.0).abs() <= 0.5));
    assert!(r.between(100.0, 150.0).all(|s| s.side != Side::Left));

    // The lying cylinder (top at 15 m): passed over, no sideways change.
    let top: Vec<_> = r.between(248.0, 252.0).collect();
    assert!(!top.is_empty());
    assert!(top.iter().all(|s| s.pos_m.z >= 15.5), "over the top");
    assert!(r.between(240.0, 260.0).all(|s| s.pos_m.y.abs() < 0.5));

    // One clean side-step and return, one climb and descent: no oscillation.
    let after_climb = |s: &&Sample| s.pos_m.x > 1.0;
    let vy = reversals(r.samples.iter().filter(after_climb).map(|s| s.vel_mps.y));
    let vz = reversals(r.samples.iter().filter(after_climb).map(|s| s.vel_mps.z));
    assert!(vy <= 1, "sideways reversals {vy}");
    assert!(vz <= 2, "vertical reversals {vz}");
    println!(
        "exp1 10 m/s: min clearance {:.2} m, box offset {:.2} m, over-top altitude {:.2} m, reversals y {vy} z {vz}",
        r.min_clearance_m,
        -min_y,
        top.iter().map(|s| s.pos_m.z).fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn follow_alone_hits_the_exp1_box() {
    // The reference planner avoids nothing: what `escape` adds is the avoidance.
    let setup = LoopSetup::new(10.0, 42.0, still(exp1_scene()));
    let r = run(PlannerKind::Follow, &setup);
    assert!(r.collided);
    let at = r.samples.last().map_or(0.0, |s| s.pos_m.x);
    assert!((120.0..130.0).contains(&at), "hit at x = {at}");
}

#[test]
fn exp2_box_avoided_at_every_speed_turning_no_later_at_higher_speed() {
    let mut starts = Vec::new();
    for v in [5.0, 10.0, 15.0, 20.0] {
        let b = ground_box(137.5, 3.0, DVec3::new(25.0, 15.0, 15.0));
        let mut setup = LoopSetup::new(v, 200.0 / v + 8.0, still(vec![b]));
        // Seen 40 m out at up to 22 m/s (the drone catching up), the box leaves
        // under 2 s to brake and side-step 5.9 m at once: a vehicle limited to
        // 5 m/s^2 in all does not make it; an Iris at 45 degrees (9.8 m/s^2) does,
        // and the planner counts on 8 m/s^2 of it (as the paper's scenario files say).
        setup.accel_h_mps2 = 9.8;
        setup.ctx.limits.max_accel_mps2 = 8.0;
        let r = run(PlannerKind::Escape, &setup);
        assert!(!r.collided, "v {v}");
        assert!(r.min_clearance_m >= 0.8, "v {v}: {}", r.min_clearance_m);
        let start = turn_start_clearance_m(&r, 60.0, 125.0).unwrap_or(0.0);
        starts.push(start);
        // Side-stepped right past the edge at y = -4.5 (goal line -5.9), without a large overshoot.
        let min_y = r
            .between(124.0, 152.0)
            .map(|s| s.pos_m.y)
            .fold(f64::INFINITY, f64::min);
        println!("exp2 {v} m/s: largest offset {:.2} m", -min_y);
        assert!((-7.5..=-5.0).contains(&min_y), "v {v}: {min_y}");
    }
    println!("exp2 turn-start clearance at 5/10/15/20 m/s: {starts:?}");
    // At 5 m/s the face lies beyond the GME (it drives under the box), and the
    // side-step waits for the road until the drone could no longer stop short of
    // it with `road_wait_margin_m` (6 m) to spare: 5 * 0.5 + 5^2 / (2 * 0.6 * 8)
    // + d0 + 6 = 12.1 m out (the timed activation alone would start it about
    // 5 * 3.08 = 15.4 m out). From 10 m/s on (the drone closes at 15 to 23 m/s
    // while catching up, the GME already past the box) the 40 m sensing range
    // binds: the turn starts at first sight, on the first planner step within
    // range, which falls anywhere within one step's travel (23 m/s / 20 Hz =
    // 1.15 m) of 40 m.
    assert!((11.0..13.5).contains(&starts[0]), "{starts:?}");
    for w in starts.windows(2) {
        assert!(w[1] >= w[0] - 1.2, "{starts:?}");
    }
    assert!(starts[3] > 2.0 * starts[0], "{starts:?}");
}

#[test]
fn wide_wall_at_20_mps_is_passed_because_the_drone_slows() {
    // A wall 60 m wide and 40 m high across the path, seen only within 40 m.
    // The vehicle brakes like a quadrotor at 45 degrees of tilt (9.8 m/s^2): with
    // 5 m/s^2 a stop from 20 m/s takes the whole 40 m range.
    let wall = Geometry::Box {
        center_m: DVec3::new(300.0, 0.0, 20.0),
        half_extents_m: DVec3::new(1.0, 30.0, 20.0),
        yaw_rad: 0.0,
    };
    let mut setup = LoopSetup::new(20.0, 40.0, still(vec![wall]));
    setup.accel_h_mps2 = 9.8;
    setup.ctx.limits.max_accel_mps2 = 8.0;
    let r = run(PlannerKind::Escape, &setup);
    assert!(!r.collided);
    assert!(r.min_clearance_m >= 0.5, "{}", r.min_clearance_m);
    assert!(r.samples.iter().any(|s| s.status == Status::Braking));
    let slowest = r
        .between(280.0, 299.0)
        .map(|s| s.vel_mps.x)
        .fold(f64::INFINITY, f64::min);
    assert!(slowest < 2.0, "slowest {slowest}");
    let fastest_before = r
        .between(200.0, 255.0)
        .map(|s| s.vel_mps.x)
        .fold(0.0, f64::max);
    assert!(fastest_before > 20.0);
    let last = r.samples.last().map_or(DVec3::ZERO, |s| s.pos_m);
    assert!(last.x > 350.0, "past the wall: {last}");
    println!(
        "wall 20 m/s: min clearance {:.2} m, slowest {:.2} m/s, side-step to y = {:.1} m",
        r.min_clearance_m,
        slowest,
        r.samples
            .iter()
            .map(|s| s.pos_m.y)
            .fold(f64::INFINITY, f64::min)
    );
}

#[test]
fn head_on_intruder_is_side_stepped_at_constant_altitude() {
    // Experiment 3: another drone (sphere r 0.5) from (150, 0, 10) along -x at 3 m/s,
    // the GME at 5 m/s.
    let intruder = MovingObstacle {
        geometry: Geometry::Sphere {
            center_m: DVec3::new(150.0, 0.0, 10.0),
            radius_m: 0.5,
        },
        vel_mps: DVec3::new(-3.0, 0.0, 0.0),
    };
    let setup = LoopSetup::new(5.0, 30.0, vec![intruder]);
    let r = run(PlannerKind::Escape, &setup);
    assert!(!r.collided);
    assert!(r.min_clearance_m >= 0.8, "{}", r.min_clearance_m);
    let sides: Vec<Side> = r
        .samples
        .iter()
        .filter(|s| s.case == EscapeCase::HeadOn)
        .map(|s| s.side)
        .collect();
    assert!(!sides.is_empty());
    assert!(sides.iter().all(|s| matches!(s, Side::Left | Side::Right)));
    let after_climb = r.samples.iter().filter(|s| s.pos_m.x > 20.0);
    assert!(after_climb.clone().all(|s| (s.pos_m.z - 10.0).abs() <= 0.5));
    let off = after_climb.map(|s| s.pos_m.y.abs()).fold(0.0, f64::max);
    assert!((1.5..3.0).contains(&off), "side-step {off}");
}

#[test]
fn dapf_passes_the_section_ivb_scene_over_the_box() {
    // Section IV-B at 5 m/s: the pair (2 m each side) and the box; D-APF climbs.
    let obs = vec![
        upright_cylinder(50.0, -7.0, 5.0, 15.0),
        upright_cylinder(50.0, 7.0, 5.0, 15.0),
        exp1_box(),
    ];
    let setup = LoopSetup::new(5.0, 45.0, still(obs));
    let r = run(PlannerKind::Dapf, &setup);
    assert!(!r.collided);
    let climb = r
        .between(120.0, 155.0)
        .map(|s| s.pos_m.z)
        .fold(0.0, f64::max)
        - 10.0;
    assert!((5.3..14.0).contains(&climb), "climb {climb}");
    assert!(r.between(40.0, 60.0).all(|s| s.pos_m.y.abs() < 0.1));
    println!(
        "dapf IV-B: climbs {climb:.1} m over the box, min clearance {:.2} m",
        r.min_clearance_m
    );
}

#[test]
fn apf_goes_straight_through_the_symmetric_pair() {
    // The general APF between the section IV-B pair at 5 m/s: the lateral
    // repulsions cancel (the drone stays on y = 0) and the attraction wins.
    let obs = vec![
        upright_cylinder(50.0, -7.0, 5.0, 15.0),
        upright_cylinder(50.0, 7.0, 5.0, 15.0),
    ];
    let setup = LoopSetup::new(5.0, 25.0, still(obs));
    let r = run(PlannerKind::Apf, &setup);
    assert!(!r.collided);
    assert!(r.between(40.0, 60.0).all(|s| s.pos_m.y.abs() < 0.1));
    assert!(r.samples.last().map_or(0.0, |s| s.pos_m.x) > 100.0);
}
