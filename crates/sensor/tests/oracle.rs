//! The `oracle` sensor lists exactly the obstacles within range, exactly.

use escapefield_onboard::geometry::Geometry;
use escapefield_scenario::{MotionCfg, ObstacleCfg, ShapeCfg};
use escapefield_sensor::oracle_obstacles;
use escapefield_world::obstacles::World;
use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[test]
fn oracle_lists_exactly_the_spheres_within_range() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let spheres: Vec<(DVec3, f64, DVec3)> = (0..80)
        .map(|_| {
            (
                DVec3::new(
                    rng.random_range(-100.0..100.0),
                    rng.random_range(-100.0..100.0),
                    rng.random_range(0.0..30.0),
                ),
                rng.random_range(0.2..6.0),
                DVec3::new(rng.random_range(-3.0..3.0), 0.0, 0.0),
            )
        })
        .collect();
    let cfgs: Vec<ObstacleCfg> = spheres
        .iter()
        .enumerate()
        .map(|(i, &(center, radius_m, v))| ObstacleCfg {
            shape: ShapeCfg::Sphere { center, radius_m },
            motion: MotionCfg::Velocity(v),
            line: i + 1,
        })
        .collect();
    let mut world = World::from_obstacles(&cfgs);
    let t = 2.0;
    world.set_time(t);
    let mut listed = 0;
    for _ in 0..500 {
        let origin = DVec3::new(
            rng.random_range(-100.0..100.0),
            rng.random_range(-100.0..100.0),
            rng.random_range(0.0..30.0),
        );
        let got = oracle_obstacles(&world, origin, 40.0);
        let want: Vec<u64> = spheres
            .iter()
            .enumerate()
            .filter(|(_, &(c, r, v))| (c + v * t - origin).length() - r <= 40.0)
            .map(|(i, _)| i as u64)
            .collect();
        assert_eq!(got.iter().map(|o| o.id).collect::<Vec<_>>(), want);
        for o in &got {
            let (c, r, v) = spheres[o.id as usize];
            assert_eq!(o.vel_mps, v);
            match o.geometry {
                Geometry::Sphere { center_m, radius_m } => {
                    assert!((center_m - (c + v * t)).length() < 1e-12);
                    assert_eq!(radius_m, r);
                }
                g => panic!("sphere expected, got {g:?}"),
            }
        }
        listed += got.len();
    }
    assert!(listed > 1000, "{listed}");
}

#[test]
fn oracle_hands_over_boxes_and_cylinders_exactly() {
    let world = World::from_obstacles(&[
        ObstacleCfg {
            shape: ShapeCfg::Box {
                center: DVec3::new(137.5, 3.0, 7.5),
                size_m: DVec3::new(25.0, 14.0, 15.0),
                yaw_deg: 30.0,
            },
            motion: MotionCfg::Still,
            line: 1,
        },
        ObstacleCfg {
            shape: ShapeCfg::Cylinder {
                center: DVec3::new(250.0, 0.0, 10.0),
                radius_m: 5.0,
                length_m: 24.0,
                axis: DVec3::Y,
            },
            motion: MotionCfg::Still,
            line: 2,
        },
    ]);
    // 40 m before the lying cylinder's face (x = 245): only it is within 40 m
    // of (205, 0, 10); the box's far corner region is farther.
    let got = oracle_obstacles(&world, DVec3::new(205.0, 0.0, 10.0), 40.0);
    assert_eq!(got.len(), 1);
    assert_eq!(got[0].id, 1);
    assert_eq!(
        got[0].geometry,
        Geometry::Cylinder {
            center_m: DVec3::new(250.0, 0.0, 10.0),
            axis: DVec3::Y,
            radius_m: 5.0,
            half_length_m: 12.0,
        }
    );
    let got = oracle_obstacles(&world, DVec3::new(115.0, 0.0, 10.0), 40.0);
    assert_eq!(got.len(), 1);
    assert_eq!(
        got[0].geometry,
        Geometry::Box {
            center_m: DVec3::new(137.5, 3.0, 7.5),
            half_extents_m: DVec3::new(12.5, 7.0, 7.5),
            yaw_rad: 30f64.to_radians(),
        }
    );
    assert!(oracle_obstacles(&world, DVec3::new(0.0, 0.0, 10.0), 40.0).is_empty());
}
