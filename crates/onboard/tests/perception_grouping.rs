//! `describe_with` on a wall across the road that meets a taller block
//! beside it (benchmark `mixed` seed 13 at 5 m/s, where the side-step round
//! the wall went into the block): drone at (0, 0, 14) travelling +x,
//! r_drone = 0.3 m, d0 = 1 m (w = 1.3 m). The wall's face is 20 m ahead,
//! 18.2 m tall, across y = -36 to 36; the block stands to the right
//! (y = -27 to -9) from 20 m behind to 17.8 m ahead, 46.7 m tall, 2.2 m short
//! of the wall (too narrow to pass: one view).

use escapefield_onboard::follow::FollowFrame;
use escapefield_onboard::geometry::Geometry;
use escapefield_onboard::perception::{
    describe_with, Grouping, ObstacleShape, ObstacleView, SurfacePoint, TrackedObstacle,
};
use glam::DVec3;

const R_DRONE: f64 = 0.3;
const D0: f64 = 1.0;
const DRONE: DVec3 = DVec3::new(0.0, 0.0, 14.0);
const WALL_TOP_M: f64 = 18.2;
const BLOCK_TOP_M: f64 = 46.7;

fn wall() -> Geometry {
    Geometry::Box {
        center_m: DVec3::new(22.25, 0.0, 0.5 * WALL_TOP_M),
        half_extents_m: DVec3::new(2.25, 36.0, 0.5 * WALL_TOP_M),
        yaw_rad: 0.0,
    }
}

fn block() -> Geometry {
    Geometry::Box {
        center_m: DVec3::new(-1.1, -18.0, 0.5 * BLOCK_TOP_M),
        half_extents_m: DVec3::new(18.9, 9.0, 0.5 * BLOCK_TOP_M),
        yaw_rad: 0.0,
    }
}

fn exact(id: u64, g: Geometry) -> TrackedObstacle {
    TrackedObstacle {
        id,
        t_s: 0.0,
        shape: ObstacleShape::Exact(g),
        vel_mps: DVec3::ZERO,
    }
}

/// The faces a lidar at the drone sees, every 0.5 m, as one cluster: the
/// wall's face (x = 20) and the block's face toward the road (y = -9).
fn one_cluster() -> TrackedObstacle {
    let mut pts = Vec::new();
    let steps = |lo: f64, hi: f64| {
        let n = ((hi - lo) / 0.5).round() as usize;
        (0..=n).map(move |i| lo + i as f64 * 0.5)
    };
    for y in steps(-36.0, 36.0) {
        for z in steps(0.5, WALL_TOP_M) {
            pts.push(DVec3::new(20.0, y, z));
        }
    }
    for x in steps(-20.0, 17.5) {
        for z in steps(0.5, BLOCK_TOP_M) {
            pts.push(DVec3::new(x, -9.0, z));
        }
    }
    TrackedObstacle {
        id: 7,
        t_s: 0.0,
        shape: ObstacleShape::Points(
            pts.into_iter()
                .map(|pos_m| SurfacePoint { pos_m, cut: false })
                .collect(),
        ),
        vel_mps: DVec3::ZERO,
    }
}

fn the_view(obstacles: &[TrackedObstacle], grouping: Grouping) -> ObstacleView {
    let views = describe_with(
        obstacles,
        DRONE,
        &FollowFrame::from_heading(0.0),
        R_DRONE,
        D0,
        grouping,
    );
    assert_eq!(views.len(), 1, "one view: {views:?}");
    views[0].clone()
}

const OURS: Grouping = Grouping {
    vertical_in_band: true,
    beside_blocks_side: true,
};

#[test]
fn a_block_beside_the_drone_that_meets_the_wall_ahead_is_no_way_past_and_the_wall_is_climbed_by_its_own_height(
) {
    for obstacles in [
        vec![exact(0, block()), exact(7, wall())],
        vec![one_cluster()],
    ] {
        let v = the_view(&obstacles, OURS);
        assert!((v.a_m - 20.0).abs() < 1e-9, "the wall is ahead: {}", v.a_m);
        assert_eq!(v.edges.right.offset_m, f64::INFINITY);
        assert_eq!(v.seen_edges.right.offset_m, f64::INFINITY);
        assert!((v.edges.left.offset_m - 36.0).abs() < 1e-9);
        assert!(
            (v.edges.over.offset_m - (WALL_TOP_M - DRONE.z)).abs() < 0.25,
            "{:?}",
            v.edges
        );

        // As before: the right's far edge is the farthest part's (the wall's
        // end, the block's far side) and the block's top is the group's.
        let v = the_view(&obstacles, Grouping::default());
        assert!((v.edges.right.offset_m - 36.0).abs() < 1e-9);
        assert!((v.edges.over.offset_m - (BLOCK_TOP_M - DRONE.z)).abs() < 0.25);
    }
}

#[test]
fn a_block_beside_the_road_but_farther_ahead_than_to_the_side_leaves_that_side_open() {
    // The block from 10 m ahead only, 9 m to the side: a side-step as fast
    // sideways as on gets past its near face before it is level with it.
    let moved = Geometry::Box {
        center_m: DVec3::new(13.9, -18.0, 0.5 * BLOCK_TOP_M),
        half_extents_m: DVec3::new(3.9, 9.0, 0.5 * BLOCK_TOP_M),
        yaw_rad: 0.0,
    };
    let v = the_view(&[exact(0, moved), exact(7, wall())], OURS);
    assert!(v.edges.right.offset_m.is_finite());
    assert!((v.edges.right.offset_m - 36.0).abs() < 1e-9);
}
