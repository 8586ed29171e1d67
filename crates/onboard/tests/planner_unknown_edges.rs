//! The escape planner on lidar-like obstacles whose far edges are partly
//! unknown (cut by the sensor's range), and whose track ids change from scan to
//! scan: the side is chosen once it is sure to clear soonest, or after
//! `decide_within_s`; the escape in force survives a change of track id.

mod planner_support;

use escapefield_onboard::perception::{ObstacleShape, SurfacePoint, TrackedObstacle};
use escapefield_onboard::planner::escape::EscapeParams;
use escapefield_onboard::planner::{
    EscapeCase, EscapePlanner, PlanInput, PlanOutput, Planner, PlannerContext, Side, Status,
};
use escapefield_onboard::types::Setpoint;
use glam::DVec3;
use planner_support::*;

/// A face across the path at x = `face_x`, y from -11 to 8, z from 5 to 12 (a
/// lidar's points every 0.5 m): its right end (y = -11) seen, its left end
/// and its top cut (the obstacle may go on beyond them). With `top_known`
/// the top row is a seen edge instead.
fn face(id: u64, face_x: f64, top_known: bool) -> TrackedObstacle {
    let mut pts = Vec::new();
    for iy in 0..=38 {
        for iz in 0..=14 {
            let y = -11.0 + 0.5 * iy as f64;
            let z = 5.0 + 0.5 * iz as f64;
            let cut = iy == 38 || (iz == 14 && !top_known);
            pts.push(SurfacePoint {
                pos_m: DVec3::new(face_x, y, z),
                cut,
            });
        }
    }
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Points(pts),
        vel_mps: DVec3::ZERO,
    }
}

/// A planner for the drone at (x, 0, 10) flying +x at `speed_mps`, the GME 5 m ahead.
struct Flight {
    planner: EscapePlanner,
    speed_mps: f64,
}

impl Flight {
    fn new(ctx: &PlannerContext, speed_mps: f64) -> Self {
        let mut planner = EscapePlanner::new(ctx, EscapeParams::default());
        let vel = DVec3::new(speed_mps, 0.0, 0.0);
        planner.activate(
            0.0,
            &Setpoint {
                vel_mps: vel,
                yaw_rad: None,
            },
            &state(0.0, DVec3::new(0.0, 0.0, 10.0), vel),
        );
        Flight { planner, speed_mps }
    }

    fn step(&mut self, t_s: f64, x: f64, obstacles: &[TrackedObstacle]) -> PlanOutput {
        let vel = DVec3::new(self.speed_mps, 0.0, 0.0);
        let pos = DVec3::new(x, 0.0, 10.0);
        let gme = gme_at(t_s, DVec3::new(x + 5.0, 0.0, 0.0), vel);
        self.planner.plan(&PlanInput {
            t_s,
            vehicle: &state(t_s, pos, vel),
            gme: &gme,
            obstacles,
        })
    }
}

#[test]
fn with_only_the_right_end_known_the_planner_waits_for_the_top_braking() {
    // 30 m before the face at 15 m/s. Right: 11 + 1.4 = 12.4 m at 5 m/s, 2.98 s
    // (5 m/s^2); the top, cut 2 m above the drone, could take as little as
    // (2 + 1.4) / 3 + 0.5 = 1.63 s: not decided. The drone could not stop within
    // the 28.7 m left from 15 m/s (at 3 m/s^2 after 0.5 s: 11.7 m/s), so it brakes.
    // The track id changes every scan (the wait goes on with the nearest view).
    let ctx = PlannerContext::default();
    let mut f = Flight::new(&ctx, 15.0);
    for k in 0..19u64 {
        // 0 to 0.9 s, the drone held at x = 70
        let out = f.step(0.05 * k as f64, 70.0, &[face(1 + k / 2, 100.0, false)]);
        assert_eq!(out.escape_case, EscapeCase::None, "t {}", 0.05 * k as f64);
        assert_eq!(out.status, Status::Braking);
    }
    // After decide_within_s (1 s) with the top still unknown: the best known side.
    let out = f.step(1.0, 70.0, &[face(11, 100.0, false)]);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert_eq!(out.escape_side, Side::Right);
}

#[test]
fn once_the_top_is_seen_it_is_taken_when_it_clears_soonest() {
    // As above, the top seen 2 m above the drone after 0.3 s: over (3.4 m at
    // 3 m/s, 1.63 s) beats right (2.98 s).
    let ctx = PlannerContext::default();
    let mut f = Flight::new(&ctx, 15.0);
    for k in 0..6 {
        let out = f.step(0.05 * k as f64, 70.0, &[face(1, 100.0, false)]);
        assert_eq!(out.escape_case, EscapeCase::None);
    }
    let out = f.step(0.3, 70.0, &[face(1, 100.0, true)]);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert_eq!(out.escape_side, Side::Over);
}

#[test]
fn a_known_side_that_no_unknown_one_can_beat_is_taken_at_once() {
    // The same face with its right end 1.5 m off the path (a 2.9 m side-step,
    // 1.08 s): neither the top (1.63 s at least) nor the left can be quicker.
    let ctx = PlannerContext::default();
    let mut f = Flight::new(&ctx, 15.0);
    let obs = [face(1, 100.0, false)];
    let shifted: Vec<TrackedObstacle> = obs
        .iter()
        .map(|o| match &o.shape {
            ObstacleShape::Points(p) => TrackedObstacle {
                shape: ObstacleShape::Points(
                    p.iter()
                        .map(|s| SurfacePoint {
                            pos_m: s.pos_m + DVec3::new(0.0, 9.5, 0.0),
                            cut: s.cut,
                        })
                        .collect(),
                ),
                ..o.clone()
            },
            ObstacleShape::Exact(_) => o.clone(),
        })
        .collect();
    let out = f.step(0.0, 70.0, &shifted);
    assert_eq!(out.escape_case, EscapeCase::HeadOn);
    assert_eq!(out.escape_side, Side::Right);
}

#[test]
fn the_escape_in_force_survives_a_new_track_id() {
    // The lidar's tracker may give the same surface a new id from one scan to
    // the next; the escape goes on with the view nearest to where its view was.
    // Here the right side is taken after the 1 s wait (the top still unknown):
    // a view taken for a new obstacle would have to wait again, and an escape
    // whose view is lost is forgotten after forget_after_s (1 s).
    let ctx = PlannerContext::default();
    let mut f = Flight::new(&ctx, 15.0);
    for k in 0..=20 {
        f.step(0.05 * k as f64, 70.0, &[face(1, 100.0, false)]);
    }
    for k in 1..30u64 {
        let t = 1.0 + 0.05 * k as f64;
        let out = f.step(t, 70.0 + 0.5 * k as f64, &[face(100 + k, 100.0, false)]);
        assert_eq!(out.escape_case, EscapeCase::HeadOn, "k {k}");
        assert_eq!(out.escape_side, Side::Right, "k {k}");
    }
}
