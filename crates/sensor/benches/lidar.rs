//! Cost of one lidar scan and of one physics step's world queries among the
//! obstacles of the paper's experiment 1 (`paper-experiments.md`).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use escapefield_scenario::{MotionCfg, ObstacleCfg, SensorCfg, ShapeCfg};
use escapefield_sensor::{oracle_obstacles, Lidar};
use escapefield_world::obstacles::World;
use glam::{DQuat, DVec3};

/// Experiment 1: two upright cylinders of a pair, a single upright cylinder,
/// the "bridge" box and the lying cylinder (geometric centres).
fn experiment_1() -> World {
    let cyl = |center: DVec3, radius_m: f64, length_m: f64, axis: DVec3| ShapeCfg::Cylinder {
        center,
        radius_m,
        length_m,
        axis,
    };
    let shapes = [
        cyl(DVec3::new(60.0, 11.5, 7.5), 10.0, 15.0, DVec3::Z),
        ShapeCfg::Box {
            center: DVec3::new(137.5, 3.0, 7.5),
            size_m: DVec3::new(25.0, 14.0, 15.0),
            yaw_deg: 0.0,
        },
        cyl(DVec3::new(250.0, 0.0, 10.0), 5.0, 24.0, DVec3::Y),
        cyl(DVec3::new(350.0, -11.5, 10.0), 10.0, 20.0, DVec3::Z),
        cyl(DVec3::new(350.0, 11.5, 10.0), 10.0, 20.0, DVec3::Z),
    ];
    let cfgs: Vec<ObstacleCfg> = shapes
        .into_iter()
        .enumerate()
        .map(|(i, shape)| ObstacleCfg {
            shape,
            motion: MotionCfg::Still,
            line: i + 1,
        })
        .collect();
    World::from_obstacles(&cfgs)
}

fn bench_scans(c: &mut Criterion) {
    let world = experiment_1();
    let cfg = SensorCfg::default();
    let mut lidar = Lidar::new(&cfg, 1);
    let beams = lidar.layout().beam_count() as u64;
    let attitude = DQuat::from_rotation_z(0.1);
    let mut group = c.benchmark_group("lidar_scan_360x31");
    group.throughput(Throughput::Elements(beams));
    // (name, drone position): 12.5 m before the box; between the pair of
    // cylinders; 20 m before the lying cylinder; in the open (ground only).
    for (name, pos) in [
        ("before_box", DVec3::new(112.5, 0.0, 10.0)),
        ("between_pair", DVec3::new(350.0, 0.0, 10.0)),
        ("before_lying_cylinder", DVec3::new(230.0, 0.0, 10.0)),
        ("open", DVec3::new(-100.0, 0.0, 10.0)),
    ] {
        let mut scan = lidar.scan(&world, 0.0, pos, attitude);
        group.bench_function(name, |b| {
            b.iter(|| {
                lidar.scan_into(&mut scan, &world, 0.0, black_box(pos), attitude);
                black_box(scan.beams.len())
            })
        });
    }
    group.finish();

    let cfg2d = SensorCfg {
        kind: escapefield_scenario::SensorKind::Lidar2d,
        ..SensorCfg::default()
    };
    let mut lidar2d = Lidar::new(&cfg2d, 1);
    let pos = DVec3::new(112.5, 0.0, 10.0);
    let mut scan = lidar2d.scan(&world, 0.0, pos, attitude);
    c.bench_function("lidar2d_scan_360_before_box", |b| {
        b.iter(|| {
            lidar2d.scan_into(&mut scan, &world, 0.0, black_box(pos), attitude);
            black_box(scan.beams.len())
        })
    });
}

fn bench_world_queries(c: &mut Criterion) {
    let world = experiment_1();
    // One 2 ms physics step at 10 m/s, 12.5 m before the box.
    let p0 = DVec3::new(112.5, 0.0, 10.0);
    let p1 = p0 + DVec3::new(0.02, 0.0, 0.0);
    let radius = 0.3;
    c.bench_function("world_step_sweep_and_clearance", |b| {
        b.iter(|| {
            let hit = world.sweep(black_box(p0), black_box(p1), radius);
            let clear = world.clearance(black_box(p1), radius);
            black_box((hit, clear))
        })
    });
    c.bench_function("world_sweep", |b| {
        b.iter(|| black_box(world.sweep(black_box(p0), black_box(p1), radius)))
    });
    c.bench_function("world_clearance", |b| {
        b.iter(|| black_box(world.clearance(black_box(p1), radius)))
    });
    let dir = DVec3::new(1.0, -0.1, 0.05).normalize();
    c.bench_function("world_cast_ray_bvh_hit_box", |b| {
        b.iter(|| black_box(world.cast_ray(black_box(p0), black_box(dir), 40.0)))
    });
    c.bench_function("world_cast_ray_bvh_miss", |b| {
        b.iter(|| black_box(world.cast_ray(black_box(p0), black_box(-dir), 40.0)))
    });
    c.bench_function("oracle_obstacles", |b| {
        b.iter(|| black_box(oracle_obstacles(&world, black_box(p0), 40.0)))
    });
}

criterion_group!(benches, bench_scans, bench_world_queries);
criterion_main!(benches);
