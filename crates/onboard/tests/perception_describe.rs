//! `describe` on the paper's scenes with exact geometry (the oracle sensor):
//! drone at (x, 0, 10) travelling +x, r_drone = 0.3 m, d0 = 1 m.

use std::f64::consts::FRAC_PI_2;

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{
    describe, ExactObstacle, ObstacleView, Perception, PerceptionConfig,
};
use glam::DVec3;

const R_DRONE: f64 = 0.3;
const D0: f64 = 1.0;

fn exact_views(drone_x: f64, shapes: &[(Geometry, DVec3)]) -> Vec<ObstacleView> {
    let mut p = Perception::new(PerceptionConfig::default());
    let obstacles: Vec<ExactObstacle> = shapes
        .iter()
        .enumerate()
        .map(|(i, &(geometry, vel_mps))| ExactObstacle {
            id: i as u64,
            geometry,
            vel_mps,
        })
        .collect();
    p.update_exact(0.0, &obstacles);
    describe(
        p.obstacles(),
        DVec3::new(drone_x, 0.0, 10.0),
        &FollowFrame::from_heading(0.0),
        R_DRONE,
        D0,
    )
}

fn still(g: Geometry) -> (Geometry, DVec3) {
    (g, DVec3::ZERO)
}

fn exp1_box() -> Geometry {
    Geometry::Box {
        center_m: DVec3::new(137.5, 3.0, 7.5),
        half_extents_m: DVec3::new(12.5, 7.0, 7.5),
        yaw_rad: 0.0,
    }
}

fn lying_cylinder() -> Geometry {
    Geometry::Cylinder {
        center_m: DVec3::new(250.0, 0.0, 10.0),
        axis: DVec3::Y,
        radius_m: 5.0,
        half_length_m: 12.0,
    }
}

fn upright(x: f64, y: f64, r: f64, h: f64) -> Geometry {
    Geometry::Cylinder {
        center_m: DVec3::new(x, y, 0.5 * h),
        axis: DVec3::Z,
        radius_m: r,
        half_length_m: 0.5 * h,
    }
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn box_of_experiment_1_from_25_m_before_its_face() {
    let v = exact_views(100.0, &[still(exp1_box())]);
    assert_eq!(v.len(), 1);
    let v = &v[0];
    assert!(close(v.a_m, 25.0, 1e-9), "a {}", v.a_m);
    assert!(close(v.d1_m, 25.0, 1e-9));
    assert!(close(v.beta1_rad, 0.0, 1e-9));
    assert!(close(v.edges.right.offset_m, 4.0, 1e-9), "edge at y = -4");
    assert!(close(v.edges.left.offset_m, 10.0, 1e-9), "edge at y = 10");
    assert!(close(v.edges.over.offset_m, 5.0, 1e-9), "top at z = 15");
    assert_eq!(
        v.edges.under.offset_m,
        f64::INFINITY,
        "stands on the ground"
    );
    // The paper's side choice: the smallest alpha is the right edge.
    assert!(close(v.edges.right.alpha_rad, 4f64.atan2(25.0), 1e-9));
    assert!(close(v.edges.over.alpha_rad, 5f64.atan2(25.0), 1e-9));
    assert!(v.edges.right.alpha_rad < v.edges.over.alpha_rad);
    assert!(v.edges.over.alpha_rad < v.edges.left.alpha_rad);
}

#[test]
fn lying_cylinder_of_experiment_1_from_220_m() {
    let v = exact_views(220.0, &[still(lying_cylinder())]);
    let v = &v[0];
    assert!(close(v.a_m, 25.0, 1e-9), "a {}", v.a_m);
    assert!(close(v.edges.over.offset_m, 5.0, 1e-9));
    assert!(close(v.edges.left.offset_m, 12.0, 1e-9));
    assert!(close(v.edges.right.offset_m, 12.0, 1e-9));
    // The top line is nearest the drone at x = 250, 30 m ahead.
    assert!(close(v.edges.over.alpha_rad, 5f64.atan2(30.0), 1e-9));
    // Its bottom is at z = 5, 2.6 m clear of the ground, so not blocked: 5 m down.
    assert!(close(v.edges.under.offset_m, 5.0, 1e-9));
}

#[test]
fn symmetric_pair_of_experiment_1_gives_two_views_off_the_corridor() {
    let pair = [
        still(upright(350.0, -11.5, 10.0, 20.0)),
        still(upright(350.0, 11.5, 10.0, 20.0)),
    ];
    let v = exact_views(320.0, &pair);
    assert_eq!(v.len(), 2, "gap 3 m > 2 (d0 + r) = 2.6 m");
    for view in &v {
        assert_eq!(
            view.a_m,
            f64::INFINITY,
            "surface 1.5 m from the path > 1.3 m"
        );
        assert_eq!(view.members.len(), 1);
    }
    // Abeam at x = 350: nearest surface 1.5 m to each side.
    let abeam = exact_views(350.0, &pair);
    assert_eq!(abeam.len(), 2);
    for view in &abeam {
        assert!(close(view.d1_m, 1.5, 1e-9), "d1 {}", view.d1_m);
        assert!(close(view.beta1_rad.abs(), FRAC_PI_2, 1e-9));
        assert_eq!(view.a_m, f64::INFINITY);
    }
    assert!(abeam.iter().any(|v| v.beta1_rad > 0.0) && abeam.iter().any(|v| v.beta1_rad < 0.0));
}

#[test]
fn pair_with_a_2_m_gap_is_one_view_that_blocks_the_corridor() {
    let pair = [
        still(upright(350.0, -11.0, 10.0, 20.0)),
        still(upright(350.0, 11.0, 10.0, 20.0)),
    ];
    let v = exact_views(320.0, &pair);
    assert_eq!(v.len(), 1, "gap 2 m < 2.6 m");
    let v = &v[0];
    assert_eq!(v.members, vec![0, 1]);
    assert!(v.a_m.is_finite());
    // Both members reach 1 m from the path, into the corridor (|y| <= 1.3), whose
    // edge meets the circles at x = 350 - sqrt(10^2 - 9.7^2) = 347.57.
    assert!(
        close(v.a_m, 30.0 - (100.0f64 - 9.7 * 9.7).sqrt(), 1e-9),
        "a {}",
        v.a_m
    );
    // The group's far edges: 21 m to each side.
    assert!(close(v.edges.left.offset_m, 21.0, 1e-9));
    assert!(close(v.edges.right.offset_m, 21.0, 1e-9));
}

#[test]
fn cylinder_1_of_experiment_1_passes_1_5_m_from_the_path() {
    let v = exact_views(30.0, &[still(upright(60.0, 11.5, 10.0, 15.0))]);
    assert_eq!(v[0].a_m, f64::INFINITY);
    assert!(v[0].beta1_rad > 0.0, "on the left");
    let right = v[0].edges.right.offset_m;
    assert!(
        close(right, -1.5, 1e-9),
        "does not reach right of the path: {right}"
    );
}

#[test]
fn transitive_grouping_of_three_in_a_row() {
    // Spheres r 1 along y, 2 m gaps: one group of three.
    let row: Vec<_> = [-4.0, 0.0, 4.0]
        .iter()
        .map(|&y| {
            still(Geometry::Sphere {
                center_m: DVec3::new(50.0, y, 10.0),
                radius_m: 1.0,
            })
        })
        .collect();
    let v = exact_views(0.0, &row);
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].members, vec![0, 1, 2]);
    assert!(close(v[0].edges.left.offset_m, 5.0, 1e-9));
    assert!(close(v[0].a_m, 49.0, 1e-9));
}

#[test]
fn intruder_sphere_is_in_the_corridor_and_keeps_its_velocity() {
    let v = exact_views(
        100.0,
        &[(
            Geometry::Sphere {
                center_m: DVec3::new(150.0, 0.0, 10.0),
                radius_m: 0.5,
            },
            DVec3::new(-3.0, 0.0, 0.0),
        )],
    );
    assert!(close(v[0].a_m, 49.5, 1e-9));
    assert_eq!(v[0].vel_mps, DVec3::new(-3.0, 0.0, 0.0));
    // A group takes the fastest member's velocity.
    let v = exact_views(
        100.0,
        &[
            (
                Geometry::Sphere {
                    center_m: DVec3::new(150.0, -5.0, 10.0),
                    radius_m: 0.5,
                },
                DVec3::new(-3.0, 0.0, 0.0),
            ),
            // 0.5 m from the sphere: one group.
            still(exp1_box().translated(DVec3::new(13.5, 0.0, 0.0))),
        ],
    );
    assert_eq!(v.len(), 1);
    assert_eq!(v[0].vel_mps, DVec3::new(-3.0, 0.0, 0.0));
}

#[test]
fn yawed_box_corridor_entry_matches_sampling() {
    // A 10 x 4 x 20 box yawed 30 degrees, its near corner poking into the corridor.
    let g = Geometry::Box {
        center_m: DVec3::new(40.0, 4.0, 10.0),
        half_extents_m: DVec3::new(5.0, 2.0, 10.0),
        yaw_rad: 30f64.to_radians(),
    };
    let v = exact_views(0.0, &[still(g)]);
    // Brute force: the smallest x of the box's points with |y| <= 1.3 (|z - 10| <= 1.3 holds).
    let mut best = f64::INFINITY;
    let n = 400;
    for i in 0..=n {
        for j in 0..=n {
            let (u, w) = (
                i as f64 / n as f64 * 2.0 - 1.0,
                j as f64 / n as f64 * 2.0 - 1.0,
            );
            let (s, c) = 30f64.to_radians().sin_cos();
            let p = DVec3::new(
                40.0 + c * 5.0 * u - s * 2.0 * w,
                4.0 + s * 5.0 * u + c * 2.0 * w,
                10.0,
            );
            if p.y.abs() <= 1.3 {
                best = best.min(p.x);
            }
        }
    }
    assert!(best.is_finite());
    assert!(
        close(v[0].a_m, best, 0.05),
        "a {} vs sampled {}",
        v[0].a_m,
        best
    );
}

#[test]
fn tilted_cylinder_corridor_entry_by_ray_casting() {
    // A cylinder r 1 lying along the diagonal x = y, centre (30, 0, 10): the
    // path meets its surface where the distance to the axis is 1: x = 30 - sqrt(2).
    let g = Geometry::Cylinder {
        center_m: DVec3::new(30.0, 0.0, 10.0),
        axis: DVec3::new(1.0, 1.0, 0.0),
        radius_m: 1.0,
        half_length_m: 10.0,
    };
    let v = exact_views(0.0, &[still(g)]);
    // Rays 1.3 m to the side and above reach it earlier; never later than on the path.
    assert!(v[0].a_m <= 30.0 - 2f64.sqrt() + 1e-9, "a {}", v[0].a_m);
    assert!(v[0].a_m > 25.0, "a {}", v[0].a_m);
}

#[test]
fn nothing_behind_blocks() {
    let v = exact_views(200.0, &[still(exp1_box())]);
    assert_eq!(v[0].a_m, f64::INFINITY);
}

#[test]
fn drone_level_with_an_obstacle_in_the_corridor_has_a_zero() {
    // Flying 1 m beside the box's right face (y = -4): inside the corridor now.
    let v = exact_views_at(DVec3::new(140.0, -5.0, 10.0), &[still(exp1_box())]);
    assert_eq!(v[0].a_m, 0.0);
    assert!(close(v[0].d1_m, 1.0, 1e-9));
    assert!(v[0].beta1_rad > 0.0);
}

fn exact_views_at(drone_m: DVec3, shapes: &[(Geometry, DVec3)]) -> Vec<ObstacleView> {
    let mut p = Perception::new(PerceptionConfig::default());
    let obstacles: Vec<ExactObstacle> = shapes
        .iter()
        .enumerate()
        .map(|(i, &(geometry, vel_mps))| ExactObstacle {
            id: i as u64,
            geometry,
            vel_mps,
        })
        .collect();
    p.update_exact(0.0, &obstacles);
    describe(
        p.obstacles(),
        drone_m,
        &FollowFrame::from_heading(0.0),
        R_DRONE,
        D0,
    )
}

#[test]
fn invalid_exact_obstacles_are_dropped() {
    let mut p = Perception::new(PerceptionConfig::default());
    p.update_exact(
        0.0,
        &[
            ExactObstacle {
                id: 1,
                geometry: Geometry::Sphere {
                    center_m: DVec3::new(f64::NAN, 0.0, 0.0),
                    radius_m: 1.0,
                },
                vel_mps: DVec3::ZERO,
            },
            ExactObstacle {
                id: 2,
                geometry: Geometry::Sphere {
                    center_m: DVec3::ZERO,
                    radius_m: 1.0,
                },
                vel_mps: DVec3::new(f64::INFINITY, 0.0, 0.0),
            },
        ],
    );
    assert_eq!(p.obstacles().len(), 1);
    assert_eq!(p.obstacles()[0].vel_mps, DVec3::ZERO);
}
