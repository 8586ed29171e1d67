//! Cost of one 2 ms physics step of each vehicle model, in hover and in fast flight.

use criterion::{criterion_group, criterion_main, Criterion};
use escapefield_vehicle::{
    PointMass, PointMassConfig, Quadrotor, QuadrotorConfig, VehicleModel, VelocityCommand,
};
use glam::DVec3;
use std::hint::black_box;

const DT_S: f64 = 0.002;

fn airborne_quad() -> Quadrotor {
    Quadrotor::new(QuadrotorConfig {
        start_m: DVec3::new(0.0, 0.0, 10.0),
        ..QuadrotorConfig::default()
    })
}

fn bench_step(c: &mut Criterion) {
    let hover = VelocityCommand::default();
    let fast = VelocityCommand {
        vel_mps: DVec3::new(20.0, 0.0, 0.0),
        yaw_rad: Some(0.5),
    };
    let wind = DVec3::new(2.0, -1.0, 0.0);

    let mut quad = airborne_quad();
    c.bench_function("quadrotor step (hover)", |b| {
        b.iter(|| quad.step(black_box(DT_S), black_box(&hover), black_box(wind)))
    });
    let mut quad = airborne_quad();
    c.bench_function("quadrotor step (20 m/s)", |b| {
        b.iter(|| quad.step(black_box(DT_S), black_box(&fast), black_box(wind)))
    });
    let mut pm = PointMass::new(PointMassConfig::default());
    c.bench_function("point mass step", |b| {
        b.iter(|| pm.step(black_box(DT_S), black_box(&fast), black_box(wind)))
    });
}

criterion_group!(benches, bench_step);
criterion_main!(benches);
