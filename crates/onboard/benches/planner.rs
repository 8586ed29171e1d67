//! Benchmarks: the force computation alone, and a full planner step with the
//! exp-1 scene as exact obstacles (perception's `describe` included).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::gme::GmeEstimate;
use escapefield_onboard::perception::{Edge, ObstacleShape, SideEdges, TrackedObstacle};
use escapefield_onboard::planner::escape::{choose_side, head_on_mps, side_step_time_s};
use escapefield_onboard::planner::{
    attraction, build_planner, repulsion_magnitude_mps, AttractionGains, Gates, PlanInput,
    PlannerContext, PlannerKind, RelativeState, RepulsionParams,
};
use escapefield_onboard::types::{FollowConfig, Setpoint, VehicleLimits, VehicleState};
use glam::DVec3;
use serde::de::value::{Error, UnitDeserializer};

fn gme() -> GmeEstimate {
    GmeEstimate {
        t_s: 0.0,
        valid: true,
        pos_m: DVec3::new(115.0, 0.0, 0.0),
        vel_mps: DVec3::new(10.0, 0.0, 0.0),
        heading_rad: 0.0,
        age_s: 0.0,
        stale: false,
    }
}

fn drone() -> VehicleState {
    VehicleState {
        t_s: 0.0,
        pos_m: DVec3::new(100.0, 0.0, 10.0),
        vel_mps: DVec3::new(10.0, 0.0, 0.0),
        yaw_rad: 0.0,
    }
}

/// The exp-1 scene as exact tracked obstacles.
fn exp1() -> Vec<TrackedObstacle> {
    let upright = |x: f64, y: f64, r: f64, h: f64| Geometry::Cylinder {
        center_m: DVec3::new(x, y, h / 2.0),
        axis: DVec3::Z,
        radius_m: r,
        half_length_m: h / 2.0,
    };
    let shapes = [
        upright(60.0, 11.5, 10.0, 15.0),
        Geometry::Box {
            center_m: DVec3::new(137.5, 3.0, 7.5),
            half_extents_m: DVec3::new(12.5, 7.0, 7.5),
            yaw_rad: 0.0,
        },
        Geometry::Cylinder {
            center_m: DVec3::new(250.0, 0.0, 10.0),
            axis: DVec3::Y,
            radius_m: 5.0,
            half_length_m: 12.0,
        },
        upright(350.0, -11.5, 10.0, 20.0),
        upright(350.0, 11.5, 10.0, 20.0),
    ];
    shapes
        .iter()
        .enumerate()
        .map(|(i, g)| TrackedObstacle {
            id: i as u64,
            t_s: 0.0,
            shape: ObstacleShape::Exact(*g),
            vel_mps: DVec3::ZERO,
        })
        .collect()
}

fn forces(c: &mut Criterion) {
    let limits = VehicleLimits::default();
    let rel = RelativeState::new(&gme(), &drone(), &FollowConfig::default());
    let gains = AttractionGains::default();
    let rep = RepulsionParams::default();
    let e = |o: f64| Edge {
        offset_m: o,
        alpha_rad: 0.0,
    };
    let edges = SideEdges {
        left: e(10.0),
        right: e(4.0),
        over: e(5.0),
        under: e(f64::INFINITY),
    };
    c.bench_function("forces: Eq. 1 + Eq. 2 + Eq. 3 head-on + side choice", |b| {
        b.iter(|| {
            let fa = attraction(
                black_box(&rel),
                &gains,
                Gates {
                    perp: true,
                    z: false,
                },
            );
            let fr = repulsion_magnitude_mps(black_box(0.6), 1.0, 3.0, &rep);
            let side = choose_side(black_box(&edges), 10.0, &limits, 0.1);
            let t = side_step_time_s(black_box(5.4), 0.0, 5.0, 5.0);
            let fs = head_on_mps(black_box(5.4), 5.0, 0.5);
            black_box((fa, fr, side, t, fs))
        })
    });
}

fn plan_steps(c: &mut Criterion) {
    let ctx = PlannerContext::default();
    let obstacles = exp1();
    // Only what a 40 m sensor sees from x = 100: the box (and nothing else).
    let seen: Vec<TrackedObstacle> = obstacles
        .iter()
        .filter(|o| o.distance(drone().pos_m) <= 40.0)
        .cloned()
        .collect();
    for &kind in PlannerKind::ALL {
        for (label, obs) in [
            ("exp-1 box in range", &seen),
            ("whole exp-1 scene", &obstacles),
        ] {
            let mut p = match build_planner(kind, &ctx, None::<UnitDeserializer<Error>>) {
                Ok(p) => p,
                Err(e) => panic!("{e}"),
            };
            let v = drone();
            p.activate(0.0, &Setpoint::HOLD, &v);
            let g = gme();
            c.bench_function(&format!("plan step: {kind}, {label}"), |b| {
                b.iter(|| {
                    black_box(p.plan(&PlanInput {
                        t_s: 0.0,
                        vehicle: black_box(&v),
                        gme: &g,
                        obstacles: obs,
                    }))
                })
            });
        }
    }
}

criterion_group!(benches, forces, plan_steps);
criterion_main!(benches);
