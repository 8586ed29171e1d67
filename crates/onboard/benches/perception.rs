//! `Perception::update_scan` + `describe` on the default 360 x 31 lidar scan
//! (1 deg x 3 deg, +-45 deg, 40 m) of the paper's scenes, and `describe` on
//! the exact geometry (the oracle), from the drone at (x, 0, 10) flying +x.

#[path = "../tests/perception_util/scan.rs"]
mod scan;

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{describe, ExactObstacle, Perception, PerceptionConfig};
use glam::DVec3;
use scan::{aligned_box, upright_cylinder, vehicle, Pattern};

/// The obstacles of the paper's experiment 1.
fn experiment_1() -> Vec<Geometry> {
    vec![
        upright_cylinder(DVec3::new(60.0, 11.5, 0.0), 10.0, 15.0),
        aligned_box(DVec3::new(137.5, 3.0, 7.5), DVec3::new(25.0, 14.0, 15.0)),
        Geometry::Cylinder {
            center_m: DVec3::new(250.0, 0.0, 10.0),
            axis: DVec3::Y,
            radius_m: 5.0,
            half_length_m: 12.0,
        },
        upright_cylinder(DVec3::new(350.0, -11.5, 0.0), 10.0, 20.0),
        upright_cylinder(DVec3::new(350.0, 11.5, 0.0), 10.0, 20.0),
    ]
}

fn bench(c: &mut Criterion) {
    let shapes = experiment_1();
    let frame = FollowFrame::from_heading(0.0);
    // Scenes: the box 25 m ahead, the lying cylinder 30 m ahead, the pair
    // 30 m ahead, and a close pass 1.3 m beside the box's face.
    let scenes = [
        ("box_ahead", DVec3::new(100.0, 0.0, 10.0)),
        ("lying_cylinder_ahead", DVec3::new(220.0, 0.0, 10.0)),
        ("pair_ahead", DVec3::new(320.0, 0.0, 10.0)),
        ("beside_box", DVec3::new(137.5, -5.3, 10.0)),
    ];
    for (name, drone) in scenes {
        let mut scans: Vec<_> = (0..2)
            .map(|k| {
                let t = 0.1 * k as f64;
                let pos = drone + DVec3::X * (t * 10.0);
                (scan::scan(&Pattern::DEFAULT, t, pos, &shapes), pos)
            })
            .collect();
        let mut p = Perception::new(PerceptionConfig::default());
        let mut k = 0usize;
        c.bench_function(&format!("update_scan+describe/{name}"), |b| {
            b.iter(|| {
                // Alternate two scans 0.1 s apart so that tracking has work to do.
                let (s, pos) = &mut scans[k % 2];
                s.t_s = 0.1 * k as f64;
                k += 1;
                p.update_scan(black_box(s), &vehicle(s.t_s, *pos, DVec3::X * 10.0));
                black_box(describe(p.obstacles(), *pos, &frame, 0.3, 1.0))
            })
        });
        let s = scans[0].0.clone();
        let mut p = Perception::new(PerceptionConfig::default());
        c.bench_function(&format!("update_scan/{name}"), |b| {
            b.iter(|| p.update_scan(black_box(&s), &vehicle(0.0, drone, DVec3::ZERO)))
        });
    }
    // Cost against points per scan: a wall 200 m wide and 40 m tall ahead,
    // nearer and nearer, so that more and more of the scan's beams meet one
    // face (the name gives the beams with a return, of 11,160).
    for dist_m in [39.0, 30.0, 20.0, 10.0, 5.0, 2.5] {
        let (s, drone, returns) = scan::wall_ahead(dist_m);
        let mut p = Perception::new(PerceptionConfig::default());
        c.bench_function(
            &format!("update_scan/wall_{dist_m}m_{returns}_returns"),
            |b| b.iter(|| p.update_scan(black_box(&s), &vehicle(0.0, drone, DVec3::ZERO))),
        );
    }
    let exact: Vec<ExactObstacle> = shapes
        .iter()
        .enumerate()
        .map(|(i, &geometry)| ExactObstacle {
            id: i as u64,
            geometry,
            vel_mps: DVec3::ZERO,
        })
        .collect();
    let mut p = Perception::new(PerceptionConfig::default());
    c.bench_function("update_exact+describe/experiment_1", |b| {
        b.iter(|| {
            p.update_exact(0.0, black_box(&exact));
            black_box(describe(
                p.obstacles(),
                DVec3::new(100.0, 0.0, 10.0),
                &frame,
                0.3,
                1.0,
            ))
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
