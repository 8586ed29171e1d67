//! The simulated autopilot's sensor messages read back by `fly`'s decoders:
//! a lidar scan sent as OBSTACLE_DISTANCE sectors or OBSTACLE_DISTANCE_3D
//! points comes back as the same beams in the world frame.

use std::f64::consts::FRAC_PI_2;

use escapefield_mavlink::frames::world_from_body;
use escapefield_mavlink::inputs::*;
use escapefield_onboard::perception::{LidarBeam, LidarScan};
use escapefield_sitl::sensors::{obstacle_distance, obstacle_distance_3d, thin_scan, Thinning};
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::*;

fn ring(distances_cm: &[(usize, u16)], frame: MavFrame) -> OBSTACLE_DISTANCE_DATA {
    let mut d = [4001u16; 72];
    for &(i, cm) in distances_cm {
        d[i] = cm;
    }
    OBSTACLE_DISTANCE_DATA {
        time_usec: 2_500_000,
        distances: d,
        min_distance: 10,
        max_distance: 4000,
        sensor_type: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        increment: 5,
        increment_f: 5.0,
        angle_offset: 0.0,
        frame,
    }
}

fn pose(yaw_ned: f64) -> Pose {
    Pose {
        t_s: 2.5,
        pos_m: DVec3::new(100.0, 50.0, 10.0),
        world_from_body: world_from_body(0.0, 0.0, yaw_ned),
    }
}

#[test]
fn obstacle_distance_sectors_become_a_ring_in_the_world() {
    // Facing east (NED yaw 90 deg): 10 m in sector 0 (the nose) is 10 m
    // east; 4 m in sector 18 (90 deg clockwise, the right side) is 4 m south.
    let m = ring(&[(0, 1000), (18, 400)], MavFrame::MAV_FRAME_BODY_FRD);
    let r = decode_obstacle_distance(&m, 2.5).expect("decodes");
    assert_eq!(r.ranges_m.len(), 72);
    assert!(
        r.ranges_m[1].is_infinite(),
        "max_distance + 1 is no obstacle"
    );
    let scan = r.to_scan(&pose(FRAC_PI_2));
    assert_eq!(
        (scan.azimuth_count, scan.ring_count, scan.azimuth_wraps),
        (72, 1, true)
    );
    assert_eq!(scan.max_range_m, 40.0);
    let hit = |i: usize| scan.origin_m + scan.beams[i].dir_world * scan.beams[i].range_m;
    assert!(
        (hit(0) - DVec3::new(110.0, 50.0, 10.0)).length() < 1e-9,
        "{:?}",
        hit(0)
    );
    assert!(
        (hit(18) - DVec3::new(100.0, 46.0, 10.0)).length() < 1e-9,
        "{:?}",
        hit(18)
    );
    // In MAV_FRAME_LOCAL_NED the sectors start at north whatever the yaw.
    let m = ring(&[(0, 1000)], MavFrame::MAV_FRAME_LOCAL_NED);
    let scan = decode_obstacle_distance(&m, 2.5)
        .expect("decodes")
        .to_scan(&pose(2.0));
    let p = scan.origin_m + scan.beams[0].dir_world * scan.beams[0].range_m;
    assert!((p - DVec3::new(100.0, 60.0, 10.0)).length() < 1e-9, "{p:?}");
    // Unused sectors (UINT16_MAX) at the end shorten the ring; other frames are refused.
    let mut m = ring(&[], MavFrame::MAV_FRAME_BODY_FRD);
    m.distances[36..].fill(u16::MAX);
    assert_eq!(
        decode_obstacle_distance(&m, 0.0)
            .expect("decodes")
            .ranges_m
            .len(),
        36
    );
    let m = ring(&[], MavFrame::MAV_FRAME_LOCAL_ENU);
    assert_eq!(decode_obstacle_distance(&m, 0.0), Err(Reject::Frame));
    // The sim's encoder and this decoder agree: a beam 12.34 m to the left comes back there.
    let mut beams: Vec<LidarBeam> = (0..360)
        .map(|k| {
            let a = f64::from(k).to_radians();
            LidarBeam {
                dir_world: DVec3::new(a.cos(), a.sin(), 0.0),
                range_m: f64::INFINITY,
            }
        })
        .collect();
    beams[90].range_m = 12.34;
    let scan = LidarScan {
        t_s: 1.0,
        origin_m: DVec3::new(0.0, 0.0, 10.0),
        max_range_m: 40.0,
        azimuth_count: 360,
        ring_count: 1,
        azimuth_wraps: true,
        beams,
    };
    let MavMessage::OBSTACLE_DISTANCE(m) = obstacle_distance(&scan, DQuat::IDENTITY, 1_000_000)
    else {
        panic!("not an OBSTACLE_DISTANCE");
    };
    assert_eq!(
        m.distances[54], 1234,
        "90 deg left is sector 54 (270 deg clockwise)"
    );
    assert_eq!(m.distances.iter().filter(|&&d| d != 4001).count(), 1);
    let back = decode_obstacle_distance(&m, 1.0).expect("decodes");
    assert!((back.angles_rad[54].rem_euclid(std::f64::consts::TAU) - FRAC_PI_2).abs() < 1e-9);
    assert_eq!(back.ranges_m[54], 12.34);
}

#[test]
fn obstacle_distance_3d_points_rebuild_the_lidar_beams() {
    // A 3-D lidar (1 deg x 3 deg, -45..45 deg) at 10 m facing a wall at x = 20 m,
    // the vehicle yawed 30 deg (ENU) and pitched: the points go out in body
    // FRD and come back on the same beams.
    let q = DQuat::from_rotation_z(30f64.to_radians()) * DQuat::from_rotation_y(-0.1);
    let origin = DVec3::new(0.0, 0.0, 10.0);
    let mut beams = Vec::new();
    for ring in 0..31 {
        let el = (-45.0 + 3.0 * f64::from(ring)).to_radians();
        for az in 0..360 {
            let a = f64::from(az).to_radians();
            let dir = q * DVec3::new(el.cos() * a.cos(), el.cos() * a.sin(), el.sin());
            let mut r = if dir.x > 1e-9 {
                20.0 / dir.x
            } else {
                f64::INFINITY
            };
            if dir.z < 0.0 {
                r = r.min(origin.z / -dir.z);
            }
            beams.push(LidarBeam {
                dir_world: dir,
                range_m: if r <= 40.0 { r } else { f64::INFINITY },
            });
        }
    }
    let scan = LidarScan {
        t_s: 3.0,
        origin_m: origin,
        max_range_m: 40.0,
        azimuth_count: 360,
        ring_count: 31,
        azimuth_wraps: true,
        beams,
    };
    let full = Thinning {
        azimuth_stride: 1,
        ring_stride: 1,
        max_points: 0,
    };
    let pts = thin_scan(&scan, q, &full);
    let msgs = obstacle_distance_3d(&pts, 40.0, 3000);
    let wall_beams = scan
        .beams
        .iter()
        .filter(|b| b.range_m.is_finite() && (origin + b.dir_world * b.range_m).z >= 0.3)
        .count();
    assert!(
        msgs.len() >= wall_beams && wall_beams > 1000,
        "{} messages for {wall_beams} wall returns",
        msgs.len()
    );
    let mut asm = CloudAssembler::default();
    for m in &msgs {
        let MavMessage::OBSTACLE_DISTANCE_3D(p) = m else {
            panic!("not 3-D")
        };
        assert_eq!(p.frame, MavFrame::MAV_FRAME_BODY_FRD);
        asm.push(p, None).expect("taken");
    }
    assert!(
        asm.take().is_none(),
        "not complete before a state of its time"
    );
    asm.on_state(3.0);
    let cloud = asm.take().expect("complete");
    let grid = Grid3d::from_degrees(1.0, [-45.0, 45.0], 3.0);
    let pose = Pose {
        t_s: 3.0,
        pos_m: origin,
        world_from_body: q,
    };
    let rebuilt = cloud.to_scan(&pose, &grid);
    assert_eq!((rebuilt.azimuth_count, rebuilt.ring_count), (360, 31));
    let mut compared = 0;
    for (a, b) in scan.beams.iter().zip(&rebuilt.beams) {
        assert!(
            (a.dir_world - b.dir_world).length() < 1e-5,
            "beam directions"
        );
        let p = origin + a.dir_world * a.range_m;
        if a.range_m.is_finite() && p.z >= 0.3 {
            assert!(
                (a.range_m - b.range_m).abs() < 1e-4,
                "{} vs {}",
                a.range_m,
                b.range_m
            );
            compared += 1;
        }
    }
    assert_eq!(compared, wall_beams);
    // Thinned to the default lattice (every second beam) and a cap: at most the cap.
    let thin = Thinning {
        azimuth_stride: 2,
        ring_stride: 2,
        max_points: 200,
    };
    assert_eq!(thin_scan(&scan, q, &thin).len(), 200);
    // An empty scan is one marker point that says "scanned, nothing seen".
    let marker = obstacle_distance_3d(&[], 40.0, 3100);
    assert_eq!(marker.len(), 1);
    let MavMessage::OBSTACLE_DISTANCE_3D(p) = &marker[0] else {
        panic!("3-D")
    };
    asm.push(p, None).expect("taken");
    asm.on_state(3.1);
    let empty = asm.take().expect("an empty set");
    assert!(empty.points_body_m.is_empty() && (empty.t_s - 3.1).abs() < 1e-12);
    assert_eq!(asm.out_of_range, 1);
}
