//! Property tests: whatever comes in (NaN, infinities, huge values, empty and
//! degenerate obstacles, surface points at the drone's centre), every planner
//! gives a finite setpoint within the vehicle's limits, and finite forces.

mod planner_support;

use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::gme::GmeEstimate;
use escapefield_onboard::perception::{ObstacleShape, SurfacePoint, TrackedObstacle};
use escapefield_onboard::planner::{PlanInput, PlanOutput, PlannerContext, PlannerKind};
use escapefield_onboard::types::{Setpoint, VehicleState};
use glam::DVec3;
use planner_support::planner;
use proptest::prelude::*;
use proptest::test_runner::RngSeed;

/// Numbers that break naive code, and ordinary ones.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -200.0..200.0f64,
        1 => Just(0.0),
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(1e300),
        1 => Just(-1e300),
        1 => Just(1e-300),
    ]
}

fn vec3() -> impl Strategy<Value = DVec3> {
    (wild(), wild(), wild()).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// Mostly sensible positions near the scene, sometimes wild.
fn pos() -> impl Strategy<Value = DVec3> {
    prop_oneof![
        3 => (-50.0..150.0f64, -30.0..30.0f64, 0.0..40.0f64).prop_map(|(x, y, z)| DVec3::new(x, y, z)),
        1 => vec3(),
    ]
}

fn vehicle() -> impl Strategy<Value = VehicleState> {
    (wild(), pos(), vec3(), wild()).prop_map(|(t_s, pos_m, vel_mps, yaw_rad)| VehicleState {
        t_s,
        pos_m,
        vel_mps,
        yaw_rad,
    })
}

fn gme() -> impl Strategy<Value = GmeEstimate> {
    (any::<bool>(), any::<bool>(), pos(), vec3(), wild(), wild()).prop_map(
        |(valid, stale, pos_m, vel_mps, heading_rad, age_s)| GmeEstimate {
            t_s: 0.0,
            valid,
            pos_m,
            vel_mps,
            heading_rad,
            age_s,
            stale,
        },
    )
}

fn geometry() -> impl Strategy<Value = Geometry> {
    prop_oneof![
        (pos(), wild()).prop_map(|(center_m, radius_m)| Geometry::Sphere { center_m, radius_m }),
        (pos(), vec3(), wild(), wild()).prop_map(|(center_m, axis, radius_m, half_length_m)| {
            Geometry::Cylinder {
                center_m,
                axis,
                radius_m,
                half_length_m,
            }
        }),
        (pos(), vec3(), wild()).prop_map(|(center_m, half_extents_m, yaw_rad)| Geometry::Box {
            center_m,
            half_extents_m,
            yaw_rad,
        }),
    ]
}

/// An obstacle description; `at_drone` points are put at the drone's centre later.
#[derive(Debug, Clone)]
enum Shape {
    Exact(Geometry),
    Points(Vec<(DVec3, bool, bool)>),
}

fn shape() -> impl Strategy<Value = Shape> {
    prop_oneof![
        geometry().prop_map(Shape::Exact),
        prop::collection::vec((pos(), any::<bool>(), any::<bool>()), 0..8).prop_map(Shape::Points),
    ]
}

fn obstacles() -> impl Strategy<Value = Vec<(u64, Shape, DVec3)>> {
    prop::collection::vec((0u64..4, shape(), vec3()), 0..5)
}

fn materialise(list: &[(u64, Shape, DVec3)], drone_m: DVec3) -> Vec<TrackedObstacle> {
    list.iter()
        .map(|(id, s, vel)| TrackedObstacle {
            id: *id,
            t_s: 0.0,
            vel_mps: *vel,
            shape: match s {
                Shape::Exact(g) => ObstacleShape::Exact(*g),
                Shape::Points(pts) => ObstacleShape::Points(
                    pts.iter()
                        .map(|&(p, cut, at_drone)| SurfacePoint {
                            pos_m: if at_drone { drone_m } else { p },
                            cut,
                        })
                        .collect(),
                ),
            },
        })
        .collect()
}

fn check(ctx: &PlannerContext, out: &PlanOutput) -> Result<(), TestCaseError> {
    let v = out.setpoint.vel_mps;
    let lim = &ctx.limits;
    prop_assert!(v.is_finite(), "setpoint {v}");
    prop_assert!(
        v.truncate().length() <= lim.max_speed_mps + 1e-9,
        "horizontal {v}"
    );
    prop_assert!(
        v.z <= lim.climb_speed_mps + 1e-9 && v.z >= -lim.descent_speed_mps - 1e-9,
        "vertical {v}"
    );
    prop_assert!(out.setpoint.yaw_rad.is_none_or(f64::is_finite));
    for f in [
        out.forces.attract_mps,
        out.forces.repulse_mps,
        out.forces.escape_mps,
    ]
    .into_iter()
    .flatten()
    {
        prop_assert!(f.is_finite(), "force {f}");
    }
    Ok(())
}

type Cycle = (VehicleState, GmeEstimate, Vec<(u64, Shape, DVec3)>);

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: RngSeed::Fixed(20_240_601),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_setpoint_is_finite_and_within_limits(
        last in vec3(),
        cycles in prop::collection::vec((vehicle(), gme(), obstacles()), 1..6),
        zero_clearance in any::<bool>(),
    ) {
        let mut ctx = PlannerContext::default();
        if zero_clearance {
            ctx.limits.clearance_m = 0.0;
        }
        for &kind in PlannerKind::ALL {
            let mut p = planner(kind, &ctx);
            let first: &Cycle = &cycles[0];
            p.activate(0.0, &Setpoint { vel_mps: last, yaw_rad: Some(f64::NAN) }, &first.0);
            for (k, (vehicle, gme, obs)) in cycles.iter().enumerate() {
                let tracked = materialise(obs, vehicle.pos_m);
                let out = p.plan(&PlanInput {
                    t_s: k as f64 * 0.05,
                    vehicle,
                    gme,
                    obstacles: &tracked,
                });
                check(&ctx, &out)?;
            }
        }
    }
}
