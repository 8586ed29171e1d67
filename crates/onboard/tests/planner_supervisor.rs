//! What every planner shares: climb-first, the GME-stale hold, yaw, the
//! altitude band, and the hand-over without a step in the setpoint.

mod planner_support;

use escapefield_onboard::gme::GmeEstimate;
use escapefield_onboard::planner::{
    PlanInput, PlanOutput, Planner, PlannerContext, PlannerKind, Status,
};
use escapefield_onboard::types::{Setpoint, VehicleState, YawMode};
use glam::DVec3;
use planner_support::*;

fn plan(p: &mut dyn Planner, t: f64, v: &VehicleState, g: &GmeEstimate) -> PlanOutput {
    p.plan(&PlanInput {
        t_s: t,
        vehicle: v,
        gme: g,
        obstacles: &[],
    })
}

#[test]
fn climbs_straight_up_first_then_follows() {
    let ctx = PlannerContext::default();
    for &kind in PlannerKind::ALL {
        let mut p = planner(kind, &ctx);
        p.activate(0.0, &Setpoint::HOLD, &state(0.0, DVec3::ZERO, DVec3::ZERO));
        let g = gme_at(0.0, DVec3::new(40.0, 0.0, 0.0), DVec3::new(10.0, 0.0, 0.0));
        // On the ground: climb; 20 cycles ramp the setpoint to 3 m/s at 3 m/s^2.
        let mut out = plan(p.as_mut(), 0.0, &state(0.0, DVec3::ZERO, DVec3::ZERO), &g);
        for k in 1..=20 {
            out = plan(
                p.as_mut(),
                k as f64 * 0.05,
                &state(0.0, DVec3::new(0.0, 0.0, 2.0), DVec3::ZERO),
                &g,
            );
        }
        assert_eq!(out.status, Status::Climbing, "{kind}");
        assert!((out.setpoint.vel_mps.z - 3.0).abs() < 1e-9, "{kind}");
        assert!(out.setpoint.vel_mps.truncate().length() < 1e-9, "{kind}");
        // Within 0.5 m of the 10 m minimum: the climb is over.
        let out = plan(
            p.as_mut(),
            1.1,
            &state(1.1, DVec3::new(0.0, 0.0, 9.6), DVec3::ZERO),
            &g,
        );
        assert_ne!(out.status, Status::Climbing, "{kind}");
        assert!(out.setpoint.vel_mps.x > 0.0, "{kind}");
    }
}

#[test]
fn a_stale_gme_holds_the_point_where_it_went_stale() {
    let ctx = PlannerContext::default();
    for &kind in PlannerKind::ALL {
        let mut p = planner(kind, &ctx);
        let here = DVec3::new(50.0, 3.0, 12.0);
        p.activate(0.0, &Setpoint::HOLD, &state(0.0, here, DVec3::ZERO));
        let mut g = gme_at(0.0, DVec3::new(60.0, 0.0, 0.0), DVec3::new(10.0, 0.0, 0.0));
        g.stale = true;
        let out = plan(p.as_mut(), 0.0, &state(0.0, here, DVec3::ZERO), &g);
        assert_eq!(out.status, Status::GmeStale, "{kind}");
        assert_eq!(out.setpoint.vel_mps, DVec3::ZERO, "{kind}");
        // Blown 2 m east: pulled back west at 1 m/s per m (after the rate limiter: 0.25 m/s a cycle).
        let mut out = out;
        for k in 1..=20 {
            out = plan(
                p.as_mut(),
                k as f64 * 0.05,
                &state(0.0, here + DVec3::new(2.0, 0.0, 0.0), DVec3::ZERO),
                &g,
            );
        }
        assert_eq!(out.status, Status::GmeStale);
        assert!(
            (out.setpoint.vel_mps.x + 2.0).abs() < 1e-9,
            "{kind}: {}",
            out.setpoint.vel_mps
        );
        // No report ever (invalid): the same hold.
        let mut q = planner(kind, &ctx);
        g.valid = false;
        g.stale = false;
        let out = plan(q.as_mut(), 0.0, &state(0.0, here, DVec3::ZERO), &g);
        assert_eq!(out.status, Status::GmeStale, "{kind}");
    }
}

#[test]
fn the_first_setpoint_continues_the_one_handed_over() {
    let ctx = PlannerContext::default();
    for &kind in PlannerKind::ALL {
        let mut p = planner(kind, &ctx);
        let here = DVec3::new(0.0, 0.0, 10.0);
        let last = Setpoint {
            vel_mps: DVec3::new(0.0, 8.0, -1.0),
            yaw_rad: Some(1.0),
        };
        p.activate(3.0, &last, &state(3.0, here, last.vel_mps));
        // The GME far ahead: the planner wants +x at full speed.
        let g = gme_at(3.0, DVec3::new(300.0, 0.0, 0.0), DVec3::new(20.0, 0.0, 0.0));
        let out = plan(p.as_mut(), 3.0, &state(3.0, here, last.vel_mps), &g);
        let d = out.setpoint.vel_mps - last.vel_mps;
        // At most 5 m/s^2 / 20 Hz = 0.25 m/s per horizontal axis (0.5 slowing down),
        // 3 m/s^2 / 20 Hz = 0.15 m/s vertically.
        assert!(
            d.x.abs() <= 0.25 + 1e-12 && d.y.abs() <= 0.5 + 1e-12,
            "{kind}: {d}"
        );
        assert!(d.z.abs() <= 0.15 + 1e-12, "{kind}: {d}");
    }
}

#[test]
fn faces_the_gme_and_right_above_it_its_direction_of_travel() {
    let ctx = PlannerContext::default();
    let mut p = planner(PlannerKind::Escape, &ctx);
    let here = DVec3::new(0.0, 0.0, 10.0);
    let g = gme_at(0.0, DVec3::new(10.0, 10.0, 0.0), DVec3::new(10.0, 0.0, 0.0));
    let out = plan(p.as_mut(), 0.0, &state(0.0, here, DVec3::ZERO), &g);
    let yaw = out.setpoint.yaw_rad.unwrap_or(f64::NAN);
    assert!((yaw - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
    // 1 m from the GME horizontally (the bearing ill-defined): its heading,
    // east (the GME drives at 10 m/s along x).
    let g = gme_at(0.05, DVec3::new(1.0, 0.0, 0.0), DVec3::new(10.0, 0.0, 0.0));
    let out = plan(p.as_mut(), 0.05, &state(0.05, here, DVec3::ZERO), &g);
    assert_eq!(out.setpoint.yaw_rad, Some(g.heading_rad));
    assert!(g.heading_rad.abs() < 1e-12);
    // yaw = "keep": no yaw command.
    let mut ctx = PlannerContext::default();
    ctx.follow.yaw = YawMode::Keep;
    let mut p = planner(PlannerKind::Escape, &ctx);
    let out = plan(p.as_mut(), 0.0, &state(0.0, here, DVec3::ZERO), &g);
    assert_eq!(out.setpoint.yaw_rad, None);
}

#[test]
fn never_commands_below_the_minimum_altitude_after_the_climb_nor_above_the_ceiling() {
    for &kind in PlannerKind::ALL {
        // A follow point at 4 m (below the 10 m minimum) and one at 200 m (above the 120 m ceiling).
        for (up_m, z_m) in [(4.0, 10.3), (200.0, 119.5)] {
            let mut ctx = PlannerContext::default();
            ctx.follow.offset_m = DVec3::new(0.0, 0.0, up_m);
            let mut p = planner(kind, &ctx);
            let here = DVec3::new(0.0, 0.0, z_m);
            p.activate(0.0, &Setpoint::HOLD, &state(0.0, here, DVec3::ZERO));
            let g = gme_at(0.0, DVec3::ZERO, DVec3::ZERO);
            for k in 0..60 {
                let out = plan(
                    p.as_mut(),
                    k as f64 * 0.05,
                    &state(0.0, here, DVec3::ZERO),
                    &g,
                );
                let vz = out.setpoint.vel_mps.z;
                // The band: vertical speed toward a bound at most 1/s times the distance to it.
                assert!(vz >= -(z_m - 10.0) - 1e-9, "{kind}: vz {vz} at {z_m}");
                assert!(vz <= (120.0 - z_m) + 1e-9, "{kind}: vz {vz} at {z_m}");
            }
        }
    }
}
