//! What `fly` does with frames lost on the link: a point set from which
//! frames were lost (a gap in its sender's sequence) fills its empty cells
//! from the last sets, seen from where the vehicle is now; a set without
//! loss is used as it came.

use escapefield_mavlink::inputs::{CloudAssembler, Grid3d, LossFill, Pose, RawCloud};
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::{MavDistanceSensor, MavFrame, OBSTACLE_DISTANCE_3D_DATA};

/// The default `[obstacle_3d]` grid: 2 deg x 6 deg, -45 to 45 deg.
fn grid() -> Grid3d {
    Grid3d::from_degrees(2.0, [-45.0, 45.0], 6.0)
}

fn pose(t_s: f64, x_m: f64) -> Pose {
    Pose {
        t_s,
        pos_m: DVec3::new(x_m, 0.0, 10.0),
        world_from_body: DQuat::IDENTITY,
    }
}

/// Points of a wall across the way at x = `wall_x_m` (world), every 1 m
/// from y = -10 to 10 at the vehicle's height, relative to a vehicle at `x_m`.
fn wall(wall_x_m: f64, x_m: f64) -> Vec<DVec3> {
    (-10..=10)
        .map(|y| DVec3::new(wall_x_m - x_m, f64::from(y), 0.0))
        .collect()
}

fn cloud(t_s: f64, points_body_m: Vec<DVec3>, lossy: bool) -> RawCloud {
    RawCloud {
        t_s,
        points_body_m,
        max_range_m: 40.0,
        lossy,
    }
}

/// The nearest return of the scan within 1 deg of body-frame azimuth
/// `az_deg` on the level ring, m (infinite: no return).
fn range_at(scan: &escapefield_onboard::perception::LidarScan, az_deg: f64) -> f64 {
    let want = DVec3::new(az_deg.to_radians().cos(), az_deg.to_radians().sin(), 0.0);
    scan.beams
        .iter()
        .filter(|b| b.dir_world.dot(want) > (1.0_f64).to_radians().cos())
        .map(|b| b.range_m)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_lossy_point_set_takes_its_empty_cells_from_the_last_set_seen_from_here() {
    let g = grid();
    let mut fill = LossFill::new(0.3);
    // A whole wall 30 m ahead (its right half, y <= 0, with a mover 10 m
    // nearer in front of it), then 0.1 s and 2 m later a set that lost the
    // wall's left half (y > 0) and in which the mover has gone.
    let mut seen: Vec<DVec3> = wall(130.0, 100.0)
        .into_iter()
        .filter(|p| p.y > 0.0)
        .collect();
    seen.extend(wall(120.0, 100.0).into_iter().filter(|p| p.y <= 0.0));
    let first = fill.scan(&cloud(1.0, seen, false), &pose(1.0, 100.0), &g);
    let left_deg = (5.0_f64 / 30.0).atan().to_degrees();
    assert!((range_at(&first, left_deg) - 30.4).abs() < 0.2);
    let half: Vec<DVec3> = wall(130.0, 102.0)
        .into_iter()
        .filter(|p| p.y <= 0.0)
        .collect();
    let second = fill.scan(&cloud(1.1, half.clone(), true), &pose(1.1, 102.0), &g);
    // The left half is there, at its range from the new place (28 m ahead).
    let left_now_deg = (5.0_f64 / 28.0).atan().to_degrees();
    let r = range_at(&second, left_now_deg);
    assert!((r - (28.0_f64.powi(2) + 25.0).sqrt()).abs() < 0.3, "{r}");
    assert!(fill.filled > 0);
    // The set's own cells keep their own points, not the nearer held ones.
    let right_now_deg = -(5.0_f64 / 28.0).atan().to_degrees();
    let r = range_at(&second, right_now_deg);
    assert!((r - (28.0_f64.powi(2) + 25.0).sqrt()).abs() < 0.3, "{r}");
    // The same set without loss: the left half is free.
    let mut plain = LossFill::new(0.3);
    plain.scan(
        &cloud(1.0, wall(130.0, 100.0), false),
        &pose(1.0, 100.0),
        &g,
    );
    let as_came = plain.scan(&cloud(1.1, half.clone(), false), &pose(1.1, 102.0), &g);
    assert!(range_at(&as_came, left_now_deg).is_infinite());
    assert_eq!(plain.filled, 0);
    // Off (0 s), or older than the hold: not filled either.
    for (hold_s, t_s) in [(0.0, 1.1), (0.3, 1.5)] {
        let mut f = LossFill::new(hold_s);
        f.scan(
            &cloud(1.0, wall(130.0, 100.0), false),
            &pose(1.0, 100.0),
            &g,
        );
        let s = f.scan(&cloud(t_s, half.clone(), true), &pose(t_s, 102.0), &g);
        assert!(
            range_at(&s, left_now_deg).is_infinite(),
            "hold {hold_s} at {t_s}"
        );
    }
}

#[test]
fn held_points_beyond_the_sensors_range_from_here_are_not_filled_in() {
    let g = grid();
    let mut fill = LossFill::new(0.3);
    // A post 39 m ahead and to the side, then the vehicle turned away:
    // seen from the new place it is 41 m off, beyond the 40 m range.
    fill.scan(
        &cloud(1.0, vec![DVec3::new(39.0, 0.0, 0.0)], false),
        &pose(1.0, 100.0),
        &g,
    );
    let s = fill.scan(&cloud(1.1, Vec::new(), true), &pose(1.1, 98.0), &g);
    assert!(s.beams.iter().all(|b| b.range_m.is_infinite()));
    assert_eq!(fill.filled, 0);
}

fn point(t_ms: u32, x_m: f32) -> OBSTACLE_DISTANCE_3D_DATA {
    OBSTACLE_DISTANCE_3D_DATA {
        time_boot_ms: t_ms,
        x: x_m,
        y: 0.0,
        z: 0.0,
        min_distance: 0.2,
        max_distance: 40.0,
        obstacle_id: u16::MAX,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        frame: MavFrame::MAV_FRAME_BODY_FRD,
    }
}

#[test]
fn a_loss_marks_the_set_being_gathered_and_the_next_one_lossy() {
    let mut asm = CloudAssembler::default();
    asm.push(&point(1000, 10.0), None).expect("taken");
    asm.on_state(1.0);
    let first = asm.take().expect("complete");
    assert!(!first.lossy, "no loss: as it came");
    asm.push(&point(1100, 10.0), None).expect("taken");
    asm.on_loss();
    asm.push(&point(1100, 11.0), None).expect("taken");
    asm.on_state(1.1);
    let second = asm.take().expect("complete");
    assert!(second.lossy && second.points_body_m.len() == 2);
    // Frames lost between two sets may have been the next set's first.
    asm.on_loss();
    asm.push(&point(1200, 10.0), None).expect("taken");
    asm.on_state(1.2);
    assert!(asm.take().expect("complete").lossy);
    asm.push(&point(1300, 10.0), None).expect("taken");
    asm.on_state(1.3);
    assert!(
        !asm.take().expect("complete").lossy,
        "one loss marks no later set"
    );
}
