//! Robustness: whatever comes in (NaN/inf ranges and directions, empty or
//! inconsistent scans, NaN vehicle states, junk GME reports), nothing panics
//! and nothing that comes out is NaN.

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::gme::{GmeEstimator, GmeEstimatorConfig, GmeReport};
use escapefield_onboard::perception::{
    describe, ExactObstacle, LidarBeam, LidarScan, ObstacleShape, ObstacleView, Perception,
    PerceptionConfig, TrackedObstacle,
};
use escapefield_onboard::types::VehicleState;
use glam::DVec3;
use proptest::prelude::*;

/// Mostly ordinary values, sometimes the nasty ones.
fn wild(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => lo..hi,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-1.0),
        1 => Just(1e300),
    ]
}

fn wild_vec(lo: f64, hi: f64) -> impl Strategy<Value = DVec3> {
    (wild(lo, hi), wild(lo, hi), wild(lo, hi)).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

fn beam() -> impl Strategy<Value = LidarBeam> {
    // Directions mostly unit, ranges anything.
    (
        prop_oneof![
            8 => (-3.2f64..3.2, -0.8f64..0.8).prop_map(|(az, el)| DVec3::new(
                el.cos() * az.cos(),
                el.cos() * az.sin(),
                el.sin()
            )),
            1 => wild_vec(-1.0, 1.0),
        ],
        wild(0.0, 50.0),
    )
        .prop_map(|(dir_world, range_m)| LidarBeam { dir_world, range_m })
}

fn scan() -> impl Strategy<Value = LidarScan> {
    (
        wild(0.0, 10.0),
        wild_vec(-20.0, 20.0),
        wild(1.0, 60.0),
        0usize..40,
        0usize..6,
        any::<bool>(),
        prop::collection::vec(beam(), 0..200),
    )
        .prop_map(
            |(t_s, origin_m, max_range_m, azimuth_count, ring_count, azimuth_wraps, beams)| {
                LidarScan {
                    t_s,
                    origin_m,
                    max_range_m,
                    azimuth_count,
                    ring_count,
                    azimuth_wraps,
                    beams,
                }
            },
        )
}

fn vehicle() -> impl Strategy<Value = VehicleState> {
    (
        wild(0.0, 10.0),
        wild_vec(-20.0, 20.0),
        wild_vec(-20.0, 20.0),
    )
        .prop_map(|(t_s, pos_m, vel_mps)| VehicleState {
            t_s,
            pos_m,
            vel_mps,
            yaw_rad: 0.0,
        })
}

fn geometry() -> impl Strategy<Value = Geometry> {
    prop_oneof![
        (wild_vec(-30.0, 30.0), wild(0.0, 5.0))
            .prop_map(|(center_m, radius_m)| Geometry::Sphere { center_m, radius_m }),
        (
            wild_vec(-30.0, 30.0),
            wild_vec(-1.0, 1.0),
            wild(0.0, 5.0),
            wild(0.0, 5.0)
        )
            .prop_map(
                |(center_m, axis, radius_m, half_length_m)| Geometry::Cylinder {
                    center_m,
                    axis,
                    radius_m,
                    half_length_m
                }
            ),
        (wild_vec(-30.0, 30.0), wild_vec(0.0, 5.0), wild(-4.0, 4.0)).prop_map(
            |(center_m, half_extents_m, yaw_rad)| Geometry::Box {
                center_m,
                half_extents_m,
                yaw_rad
            }
        ),
    ]
}

fn check_obstacles(obs: &[TrackedObstacle]) -> Result<(), TestCaseError> {
    for o in obs {
        prop_assert!(o.t_s.is_finite());
        prop_assert!(o.vel_mps.is_finite());
        if let ObstacleShape::Points(pts) = &o.shape {
            prop_assert!(!pts.is_empty());
            for p in pts {
                prop_assert!(p.pos_m.is_finite());
            }
        }
    }
    Ok(())
}

fn check_views(views: &[ObstacleView]) -> Result<(), TestCaseError> {
    for v in views {
        prop_assert!(v.nearest_m.is_finite());
        prop_assert!(v.d1_m.is_finite() && v.d1_m >= 0.0);
        prop_assert!(!v.beta1_rad.is_nan());
        prop_assert!(!v.a_m.is_nan() && v.a_m >= 0.0);
        for e in [v.edges.left, v.edges.right, v.edges.over, v.edges.under] {
            prop_assert!(!e.offset_m.is_nan() && !e.alpha_rad.is_nan());
        }
        prop_assert!(v.vel_mps.is_finite());
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn any_scan_gives_finite_obstacles_and_views(
        s1 in scan(),
        s2 in scan(),
        v in vehicle(),
        drone in wild_vec(-20.0, 20.0),
        heading in wild(-4.0, 4.0),
    ) {
        let mut p = Perception::new(PerceptionConfig::default());
        p.update_scan(&s1, &v);
        check_obstacles(p.obstacles())?;
        p.update_scan(&s2, &v);
        check_obstacles(p.obstacles())?;
        let views = describe(p.obstacles(), drone, &FollowFrame::from_heading(heading), 0.3, 1.0);
        check_views(&views)?;
        for o in p.obstacles() {
            let q = o.predicted(s2.t_s + 0.5);
            check_obstacles(std::slice::from_ref(&q))?;
            prop_assert!(!o.support(DVec3::X).0.is_nan());
        }
    }

    #[test]
    fn any_exact_obstacles_give_finite_views(
        shapes in prop::collection::vec((geometry(), wild_vec(-5.0, 5.0)), 0..6),
        drone in wild_vec(-20.0, 20.0),
        heading in -4.0f64..4.0,
        t in wild(0.0, 10.0),
    ) {
        let obstacles: Vec<ExactObstacle> = shapes
            .iter()
            .enumerate()
            .map(|(i, &(geometry, vel_mps))| ExactObstacle { id: i as u64, geometry, vel_mps })
            .collect();
        let mut p = Perception::new(PerceptionConfig::default());
        p.update_exact(t, &obstacles);
        check_obstacles(p.obstacles())?;
        let views = describe(p.obstacles(), drone, &FollowFrame::from_heading(heading), 0.3, 1.0);
        check_views(&views)?;
    }

    #[test]
    fn any_gme_reports_give_a_finite_estimate(
        reports in prop::collection::vec((wild(0.0, 30.0), wild_vec(-100.0, 100.0)), 0..40),
        t in wild(0.0, 40.0),
    ) {
        let mut est = GmeEstimator::new(GmeEstimatorConfig::default());
        for (t_s, pos_m) in reports {
            est.push(GmeReport { t_s, pos_m });
        }
        let e = est.estimate(t);
        prop_assert!(e.t_s.is_finite() && e.pos_m.is_finite() && e.vel_mps.is_finite());
        prop_assert!(e.heading_rad.is_finite() && e.age_s.is_finite());
    }
}

#[test]
fn empty_and_all_max_range_scans_see_nothing() {
    let mut p = Perception::new(PerceptionConfig::default());
    let v = VehicleState {
        t_s: 0.0,
        pos_m: DVec3::new(0.0, 0.0, 10.0),
        vel_mps: DVec3::ZERO,
        yaw_rad: 0.0,
    };
    let empty = LidarScan {
        t_s: 0.0,
        origin_m: v.pos_m,
        max_range_m: 40.0,
        azimuth_count: 360,
        ring_count: 31,
        azimuth_wraps: true,
        beams: Vec::new(),
    };
    p.update_scan(&empty, &v);
    assert!(p.obstacles().is_empty());
    let beams = (0..360 * 31)
        .map(|k| {
            let az = (k % 360) as f64 * 1f64.to_radians();
            LidarBeam {
                dir_world: DVec3::new(az.cos(), az.sin(), 0.0),
                range_m: if k % 2 == 0 { f64::INFINITY } else { 40.0001 },
            }
        })
        .collect();
    p.update_scan(
        &LidarScan {
            beams,
            ..empty.clone()
        },
        &v,
    );
    assert!(p.obstacles().is_empty(), "beyond the range is no return");
}
