//! The passage of a group ([`Passage`]): the benchmark's `pairs` seed 103
//! at 20 m/s, two upright cylinders of radius 9.5 m either side of the road
//! (centres at y = -10.6 and 10.6, 2.18 m apart: too narrow to pass keeping
//! d0, so one view), seen from a drone 30 m before them travelling +x,
//! r_drone = 0.3 m, d0 = 1 m.

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{
    describe, ObstacleShape, ObstacleView, Passage, SurfacePoint, TrackedObstacle,
};
use glam::DVec3;

const R_DRONE: f64 = 0.3;
const D0: f64 = 1.0;

fn cylinder(id: u64, y_m: f64, radius_m: f64) -> TrackedObstacle {
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Exact(Geometry::Cylinder {
            center_m: DVec3::new(130.0, y_m, 27.4),
            axis: DVec3::Z,
            radius_m,
            half_length_m: 27.4,
        }),
        vel_mps: DVec3::ZERO,
    }
}

/// The cylinder's surface at 9 to 11 m height every 5 degrees of the half
/// facing the drone, as a lidar cluster; `cut` marks every point.
fn cluster(id: u64, y_m: f64, radius_m: f64, cut: bool) -> TrackedObstacle {
    let mut pts = Vec::new();
    for k in 0..=36 {
        let a = std::f64::consts::FRAC_PI_2 + k as f64 * 5f64.to_radians();
        for z in [9.0, 10.0, 11.0] {
            let pos_m = DVec3::new(130.0 + radius_m * a.cos(), y_m + radius_m * a.sin(), z);
            pts.push(SurfacePoint { pos_m, cut });
        }
    }
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Points(pts),
        vel_mps: DVec3::ZERO,
    }
}

fn views_from(obstacles: &[TrackedObstacle], drone_y_m: f64) -> Vec<ObstacleView> {
    describe(
        obstacles,
        DVec3::new(100.0, drone_y_m, 10.0),
        &FollowFrame::from_heading(0.0),
        R_DRONE,
        D0,
    )
}

fn assert_near(p: Passage, right_m: f64, left_m: f64) {
    assert!(
        (p.right_m - right_m).abs() < 1e-6 && (p.left_m - left_m).abs() < 1e-6,
        "{p:?}"
    );
}

#[test]
fn the_passage_of_a_pair_lies_between_its_members_inner_faces_from_where_the_drone_is() {
    let pair = [cylinder(0, -10.6, 9.5), cylinder(1, 10.6, 9.5)];
    let v = views_from(&pair, 0.0);
    assert_eq!(v.len(), 1, "one group: {v:?}");
    let p = v[0].passage.expect("a passage");
    assert_near(p, -1.1, 1.1);
    assert!((p.width_m() - 2.2).abs() < 1e-6 && p.middle_m().abs() < 1e-9);
    // From 0.5 m to the left of the road: the same walls, 0.5 m nearer on the right.
    let p = views_from(&pair, 0.5)[0].passage.expect("a passage");
    assert_near(p, -1.6, 0.6);
    assert!((p.middle_m() + 0.5).abs() < 1e-6);
}

#[test]
fn a_single_obstacle_and_a_pair_far_enough_apart_to_pass_have_no_passage() {
    assert_eq!(views_from(&[cylinder(0, -10.6, 9.5)], 0.0)[0].passage, None);
    // 4.2 m apart: two views (the drone passes between them keeping d0).
    let v = views_from(&[cylinder(0, -10.6, 8.5), cylinder(1, 10.6, 8.5)], 0.0);
    assert_eq!(v.len(), 2);
    assert!(v.iter().all(|v| v.passage.is_none()));
}

#[test]
fn lidar_clusters_give_the_passage_of_their_points_and_none_where_an_inner_face_is_cut() {
    let pair = [cluster(0, -10.6, 9.5, false), cluster(1, 10.6, 9.5, false)];
    let v = views_from(&pair, 0.0);
    assert_eq!(v.len(), 1, "one group: {v:?}");
    // The innermost points are those facing the other member, at 90 degrees.
    assert_near(v[0].passage.expect("a passage"), -1.1, 1.1);
    let pair = [cluster(0, -10.6, 9.5, false), cluster(1, 10.6, 9.5, true)];
    assert_eq!(views_from(&pair, 0.0)[0].passage, None);
}
