//! Side choice and activation of the escape planner on the paper's shapes,
//! with exact geometry, one planner step at a time.

mod planner_support;

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::TrackedObstacle;
use escapefield_onboard::planner::escape::{side_step_time_s, EscapeParams};
use escapefield_onboard::planner::{
    EscapeCase, EscapePlanner, PlanInput, PlanOutput, Planner, PlannerContext, Side, Status,
};
use escapefield_onboard::types::Setpoint;
use glam::DVec3;
use planner_support::*;

/// One step of a fresh escape planner: the drone at `pos` flying +x at
/// `speed_mps`, the GME 5 m ahead at the same speed.
fn step(
    ctx: &PlannerContext,
    obstacles: &[TrackedObstacle],
    pos: DVec3,
    speed_mps: f64,
) -> PlanOutput {
    step_with(ctx, obstacles, pos, speed_mps, EscapeParams::default())
}

/// [`step`] with the constants `params`.
fn step_with(
    ctx: &PlannerContext,
    obstacles: &[TrackedObstacle],
    pos: DVec3,
    speed_mps: f64,
    params: EscapeParams,
) -> PlanOutput {
    let vel = DVec3::new(speed_mps, 0.0, 0.0);
    let mut p = EscapePlanner::new(ctx, params);
    p.activate(
        0.0,
        &Setpoint {
            vel_mps: vel,
            yaw_rad: None,
        },
        &state(0.0, pos, vel),
    );
    let gme = gme_at(0.0, DVec3::new(pos.x + 5.0, pos.y, 0.0), vel);
    p.plan(&PlanInput {
        t_s: 0.0,
        vehicle: &state(0.0, pos, vel),
        gme: &gme,
        obstacles,
    })
}

/// The largest distance (drone centre to the face at x = `face_x`, 0.25 m steps)
/// at which a fresh planner starts a head-on escape.
fn activation_gap_m(
    ctx: &PlannerContext,
    obstacles: &[TrackedObstacle],
    face_x: f64,
    speed_mps: f64,
) -> f64 {
    // The activation rule alone: the GME, 5 m ahead, is short of the face,
    // where the wait for the road (its own test below) would hold the side-step.
    let params = EscapeParams {
        wait_for_the_road: false,
        ..EscapeParams::default()
    };
    let mut gap = 100.0;
    while gap > 0.0 {
        let out = step_with(
            ctx,
            obstacles,
            DVec3::new(face_x - gap, 0.0, 10.0),
            speed_mps,
            params,
        );
        if out.escape_case == EscapeCase::HeadOn {
            return gap;
        }
        gap -= 0.25;
    }
    0.0
}

#[test]
fn exp1_box_is_side_stepped_to_the_right_without_altitude_change() {
    let ctx = PlannerContext::default();
    let obs = [tracked(1, exp1_box(), DVec3::ZERO)];
    // 25 m before the face at x = 125 at 10 m/s: inside the activation
    // distance (31.1 m, see below), not late: no braking.
    let out = step(&ctx, &obs, DVec3::new(100.0, 0.0, 10.0), 10.0);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert_eq!(out.escape_side, Side::Right);
    assert_eq!(out.status, Status::Escaping);
    let fs = out.forces.escape_mps.unwrap();
    // L = 4 + d0 1 + r 0.3 + margin 0.1 = 5.4 m: 5 (1 - e^(-1 * 5.4)) = 4.977 m/s toward -y.
    assert!((fs.y + 4.977).abs() < 1e-3, "{fs}");
    assert_eq!(fs.z, 0.0);
    // Gating: no sideways attraction while the horizontal escape acts.
    assert_eq!(out.forces.attract_mps.unwrap().y, 0.0);
}

#[test]
fn exp1_lying_cylinder_is_passed_over() {
    let ctx = PlannerContext::default();
    let obs = [tracked(3, exp1_lying_cylinder(), DVec3::ZERO)];
    // 25 m before its curved face at x = 245.
    let out = step(&ctx, &obs, DVec3::new(220.0, 0.0, 10.0), 10.0);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert_eq!(out.escape_side, Side::Over);
    let fs = out.forces.escape_mps.unwrap();
    // Over: 5 + 1.4 = 6.4 m at 3 m/s beats sideways 12 + 1.4 = 13.4 m at 5 m/s.
    // Eq. 3 gives 3 (1 - e^(-1 * 6.4)) = 2.995 m/s up, but the climb to within
    // d0/4 of the goal (6.05 m) is due in (25 - 1.3) / 10 = 2.37 s, which even
    // 3 m/s from level flight (3 m/s^2, lag 0.5 s) does not make: the force is
    // the whole climb speed. No braking yet: from 10 m/s the drone can still stop
    // within the 23.7 m left (at 0.6 x 5 m/s^2 after 0.5 s it could from 10.5 m/s).
    assert!((fs.z - 3.0).abs() < 1e-12 && fs.y == 0.0, "{fs}");
    assert_eq!(out.status, Status::Escaping);
}

#[test]
fn symmetric_pairs_give_no_escape_and_no_repulsion() {
    let ctx = PlannerContext::default();
    // Exp. 1: r 10 at y = +-11.5 (1.5 m from the path, 1.2 m from the sphere);
    // section IV-B: r 5 at y = +-7 (2 m).
    let pairs = [
        (
            350.0,
            [
                tracked(4, upright_cylinder(350.0, -11.5, 10.0, 20.0), DVec3::ZERO),
                tracked(5, upright_cylinder(350.0, 11.5, 10.0, 20.0), DVec3::ZERO),
            ],
        ),
        (
            50.0,
            [
                tracked(1, upright_cylinder(50.0, -7.0, 5.0, 15.0), DVec3::ZERO),
                tracked(2, upright_cylinder(50.0, 7.0, 5.0, 15.0), DVec3::ZERO),
            ],
        ),
    ];
    for (centre_x, obs) in &pairs {
        for k in -40..=40 {
            let x = centre_x + k as f64;
            for speed in [5.0, 10.0, 20.0] {
                let out = step(&ctx, obs, DVec3::new(x, 0.0, 10.0), speed);
                assert_eq!(out.escape_case, EscapeCase::None, "x {x} v {speed}");
                assert_eq!(out.forces.repulse_mps, Some(DVec3::ZERO), "x {x}");
                assert_eq!(out.status, Status::Following);
            }
        }
    }
}

/// `repulsion_to_the_middle`: between two walls of a street canyon, 0.1 m
/// from the left one's surface and 2.4 m from the right one's, the emergency
/// repulsion pushes right no faster than stops the drone half-way between
/// them ((2.4 - 0.1) / 2 = 1.15 m, after the 0.5 s lag at 3 m/s^2:
/// 1.52 m/s); the paper's sum pushes at 7.9 m/s, which carries the drone
/// across into the right wall.
#[test]
fn between_two_walls_the_repulsion_pushes_to_the_middle_not_into_the_other_wall() {
    let ctx = PlannerContext::default();
    let r = ctx.limits.radius_m;
    let walls = [
        // Left face at y = r + 0.1, right face at y = -(r + 2.4), 200 m long.
        tracked(
            1,
            ground_box(50.0, r + 0.1 + 5.0, DVec3::new(200.0, 10.0, 30.0)),
            DVec3::ZERO,
        ),
        tracked(
            2,
            ground_box(50.0, -(r + 2.4) - 5.0, DVec3::new(200.0, 10.0, 30.0)),
            DVec3::ZERO,
        ),
    ];
    let pos = DVec3::new(0.0, 0.0, 10.0);
    let repulse_y = |params: EscapeParams| {
        let out = step_with(&ctx, &walls, pos, 5.0, params);
        out.forces.repulse_mps.expect("repulsion").y
    };
    let to_middle = repulse_y(EscapeParams {
        repulsion_to_the_middle: true,
        ..EscapeParams::default()
    });
    assert!((-1.6..=-1.4).contains(&to_middle), "{to_middle:.2} m/s");
    // Off by default: the paper's sum.
    let paper = repulse_y(EscapeParams::default());
    assert!(paper < -7.0, "{paper:.2} m/s");
}

#[test]
fn head_on_intruder_is_side_stepped_horizontally() {
    let ctx = PlannerContext::default();
    // A drone-sized sphere (r 0.5) 14 m ahead at 10 m altitude, flying at us at 3 m/s;
    // we fly at 5 m/s: closing at 8 m/s. Side-step 0.5 + 1.4 = 1.9 m: sqrt(2 * 1.9 / 5)
    // + 1.5 = 2.37 s, so due within 8 * 2.37 + 0.3 = 19.3 m at 8 m/s, 12.2 m at 5 m/s.
    let s = Geometry::Sphere {
        center_m: DVec3::new(114.5, 0.0, 10.0),
        radius_m: 0.5,
    };
    let obs = [tracked(9, s, DVec3::new(-3.0, 0.0, 0.0))];
    let out = step(&ctx, &obs, DVec3::new(100.0, 0.0, 10.0), 5.0);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert!(
        matches!(out.escape_side, Side::Left | Side::Right),
        "{}",
        out.escape_side
    );
    // At the same distance a still sphere (closing at 5 m/s) is not yet due:
    // the relative velocity sets the activation.
    let still = [tracked(9, s, DVec3::ZERO)];
    let out = step(&ctx, &still, DVec3::new(100.0, 0.0, 10.0), 5.0);
    assert_eq!(out.escape_case, EscapeCase::None);
}

#[test]
fn a_box_on_the_ground_is_never_passed_under() {
    let ctx = PlannerContext::default();
    // Boxes on the ground, 200 m wide (sides are long), of heights from 10.5 to
    // 60 m, seen by a drone at altitudes from 10 to 50 m flying at 10 m/s.
    for h in [10.5, 12.0, 20.0, 35.0, 60.0] {
        let b = ground_box(100.0, 0.0, DVec3::new(10.0, 200.0, h));
        let obs = [tracked(1, b, DVec3::ZERO)];
        for z in [10.0, 20.0, 30.0, 50.0] {
            if z >= h + 1.3 {
                continue; // not in the corridor
            }
            let out = step(&ctx, &obs, DVec3::new(80.0, 0.0, z), 10.0);
            assert_ne!(out.escape_side, Side::Under, "h {h} z {z}");
            assert_eq!(out.escape_case, EscapeCase::HeadOn, "h {h} z {z}");
        }
    }
}

#[test]
fn a_floating_slab_is_passed_under_only_above_the_minimum_altitude() {
    // A slab 200 m wide from z = 28.5 up to 80 m: the drone at z = 30 has
    // 1.5 + 1.4 = 2.9 m to go down (2.43 s at 1.5 m/s), 51.4 m up, 101.4 m sideways.
    let slab = Geometry::Box {
        center_m: DVec3::new(100.0, 0.0, 54.25),
        half_extents_m: DVec3::new(5.0, 100.0, 25.75),
        yaw_rad: 0.0,
    };
    let obs = [tracked(1, slab, DVec3::ZERO)];
    let mut ctx = PlannerContext::default();
    let out = step(&ctx, &obs, DVec3::new(80.0, 0.0, 30.0), 10.0);
    assert_eq!(out.escape_side, Side::Under);
    // With the minimum altitude at 28 m, under would break it (30 - 2.9 = 27.1 m);
    ctx.limits.min_altitude_m = 28.0;
    let out = step(&ctx, &obs, DVec3::new(80.0, 0.0, 30.0), 10.0);
    // Then over (51.4 m at 3 m/s) clears sooner than a side (101.4 m at 5 m/s).
    assert_eq!(out.escape_side, Side::Over);
}

#[test]
fn activation_distance_grows_with_closing_speed() {
    let ctx = PlannerContext::default();
    let obs = [tracked(1, exp1_box(), DVec3::ZERO)];
    let g5 = activation_gap_m(&ctx, &obs, 125.0, 5.0);
    let g20 = activation_gap_m(&ctx, &obs, 125.0, 20.0);
    // Time to side-step 5.4 m at 5 m/s from standing at 5 m/s^2, plus the 1.5 s margin:
    // 5.4/5 + 0.5 + 1.5 = 3.08 s; the face is reached by the sphere (r 0.3).
    let t = side_step_time_s(5.4, 0.0, 5.0, 5.0) + EscapeParams::default().activation_margin_s;
    assert!((t - 3.08).abs() < 1e-9);
    assert!((g5 - (5.0 * t + 0.3)).abs() <= 0.25, "g5 {g5}");
    assert!((g20 - (20.0 * t + 0.3)).abs() <= 0.25, "g20 {g20}");
    assert!(g20 > 3.9 * g5, "g5 {g5} g20 {g20}");
}

#[test]
fn a_due_side_step_for_a_face_beyond_the_gme_waits_while_a_stop_short_of_it_is_possible() {
    // The GME 5 m ahead of a drone at 10 m/s, the box's face beyond it: the
    // timed activation falls due 31.1 m out, the wait holds it until the drone
    // could no longer stop short with 6 m to spare: 10 * 0.5 + 10^2 / (2 * 0.6
    // * 5) + d0 + 6 = 28.7 m of clearance, the face 0.3 m farther.
    let ctx = PlannerContext::default();
    let obs = [tracked(1, exp1_box(), DVec3::ZERO)];
    let mut first = None;
    let mut gap = 40.0;
    while gap > 0.0 {
        let out = step(&ctx, &obs, DVec3::new(125.0 - gap, 0.0, 10.0), 10.0);
        if out.escape_case == EscapeCase::HeadOn {
            first = Some(gap);
            break;
        }
        gap -= 0.25;
    }
    let gap = first.unwrap_or(0.0);
    let expected = 10.0 * 0.5 + 100.0 / (2.0 * 0.6 * 5.0) + 1.0 + 6.0 + 0.3;
    assert!(
        (gap - expected).abs() <= 0.25,
        "{gap} (expected {expected:.2})"
    );
    // A step farther out it still waits.
    let out = step(&ctx, &obs, DVec3::new(125.0 - gap - 1.0, 0.0, 10.0), 10.0);
    assert_eq!(out.escape_case, EscapeCase::None);
}

#[test]
fn the_papers_literal_activation_starts_later() {
    // d1 <= a_m V_o / V_m with a_m = L = 5.4 m: 10.8 m at 10 m/s, where the timed rule
    // starts at 10 (5.4/5 + 0.5 + 1.5) + 0.3 = 31.1 m.
    let ctx = PlannerContext::default();
    let obs = [tracked(1, exp1_box(), DVec3::ZERO)];
    let params = EscapeParams {
        activation: escapefield_onboard::planner::escape::ActivationRule::Paper,
        wait_for_the_road: false,
        ..EscapeParams::default()
    };
    let mut first = None;
    for k in 0..400 {
        let gap = 40.0 - k as f64 * 0.1;
        let pos = DVec3::new(125.0 - gap, 0.0, 10.0);
        let vel = DVec3::new(10.0, 0.0, 0.0);
        let mut p = EscapePlanner::new(&ctx, params);
        let out = p.plan(&PlanInput {
            t_s: 0.0,
            vehicle: &state(0.0, pos, vel),
            gme: &gme_at(0.0, pos + DVec3::new(5.0, 0.0, -10.0), vel),
            obstacles: &obs,
        });
        if out.escape_case == EscapeCase::HeadOn {
            first = Some(gap);
            break;
        }
    }
    let gap = first.unwrap_or(0.0);
    assert!((gap - 10.8).abs() <= 0.11, "{gap}");
    let timed = activation_gap_m(&ctx, &obs, 125.0, 10.0);
    assert!((timed - 31.1).abs() <= 0.25, "{timed}");
}
