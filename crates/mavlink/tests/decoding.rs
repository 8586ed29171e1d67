//! MAVLink framing and the decoding of messages into the on-board inputs:
//! frames in and out, malformed input counted, OBSTACLE_DISTANCE and
//! OBSTACLE_DISTANCE_3D into lidar scans in the world frame, DISTANCE_SENSOR
//! into obstacles, FOLLOW_TARGET and GLOBAL_POSITION_INT into local GME fixes,
//! the config file.

use std::f64::consts::FRAC_PI_2;

use escapefield_mavlink::codec::{Decoder, Encoder};
use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::frames::world_from_body;
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::inputs::*;
use escapefield_mavlink::sim::sensors::{
    obstacle_distance, obstacle_distance_3d, thin_scan, Thinning,
};
use escapefield_onboard::perception::{LidarBeam, LidarScan, ObstacleShape};
use glam::{DQuat, DVec3};
use mavlink::dialects::ardupilotmega::*;
use mavlink::MavlinkVersion;

fn attitude(t: u32) -> MavMessage {
    MavMessage::ATTITUDE(ATTITUDE_DATA {
        time_boot_ms: t,
        roll: 0.1,
        pitch: -0.2,
        yaw: 1.5,
        rollspeed: 0.0,
        pitchspeed: 0.0,
        yawspeed: 0.0,
    })
}

#[test]
fn frames_round_trip_split_anywhere_and_junk_is_counted() {
    let mut enc = Encoder::new(1, 1);
    let msgs = [attitude(10), attitude(20), attitude(30)];
    let bytes: Vec<u8> = msgs.iter().flat_map(|m| enc.encode(m)).collect();
    // One datagram holding three frames.
    let mut d = Decoder::new();
    let frames = d.decode(&bytes, true);
    assert_eq!(frames.len(), 3);
    assert_eq!(frames[1].msg, msgs[1]);
    assert_eq!((frames[0].system_id, frames[0].component_id), (1, 1));
    assert_eq!((frames[0].sequence, frames[2].sequence), (0, 2));
    // A stream fed a byte at a time gives the same.
    let mut d = Decoder::new();
    let n: usize = bytes
        .iter()
        .map(|b| d.decode(std::slice::from_ref(b), false).len())
        .sum();
    assert_eq!(n, 3);
    assert_eq!(d.counters().malformed(), 0);
    // A datagram cut short: counted, no message.
    let mut d = Decoder::new();
    assert!(d.decode(&bytes[..20], true).is_empty());
    assert_eq!(d.counters().truncated, 1);
    // A flipped payload byte fails the checksum; the next frame still decodes.
    let mut bad = bytes.clone();
    bad[12] ^= 0x40;
    let mut d = Decoder::new();
    let frames = d.decode(&bad, true);
    assert_eq!(frames.len(), 2);
    assert_eq!(d.counters().bad_crc, 1);
    // Junk before a frame is skipped byte by byte.
    let mut d = Decoder::new();
    let mut j = vec![0x00, 0x55, 0xAA];
    j.extend_from_slice(&bytes);
    assert_eq!(d.decode(&j, true).len(), 3);
    assert_eq!(d.counters().skipped_bytes, 3);
    // A message id the dialect does not have: counted as unknown, skipped whole.
    let mut d = Decoder::new();
    let mut unknown = vec![0xFD, 2, 0, 0, 0, 9, 9, 0x30, 0xEA, 0x00, 1, 2, 0xAB, 0xCD];
    unknown.extend_from_slice(&bytes[..bytes.len() / 3]);
    assert_eq!(d.decode(&unknown, true).len(), 1);
    assert_eq!(d.counters().unknown_id, 1);
    // MAVLink 1 frames decode too.
    let mut v1 = Vec::new();
    mavlink::write_versioned_msg(
        &mut v1,
        MavlinkVersion::V1,
        mavlink::MavHeader {
            system_id: 7,
            component_id: 3,
            sequence: 9,
        },
        &attitude(40),
    )
    .expect("write v1");
    let f = Decoder::new().decode(&v1, true);
    assert_eq!(f.len(), 1);
    assert!(f[0].v1 && f[0].system_id == 7 && f[0].msg == attitude(40));
}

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
fn distance_sensors_up_and_down_become_obstacles_above_and_below() {
    let mk = |orientation, cm| DISTANCE_SENSOR_DATA {
        time_boot_ms: 2500,
        min_distance: 10,
        max_distance: 4000,
        current_distance: cm,
        mavtype: MavDistanceSensor::MAV_DISTANCE_SENSOR_LASER,
        id: 1,
        orientation,
        covariance: 255,
        horizontal_fov: 0.0,
        vertical_fov: 0.0,
        quaternion: [0.0; 4],
        signal_quality: 0,
    };
    let up = decode_distance_sensor(&mk(MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_90, 400))
        .expect("up");
    assert_eq!((up.facing, up.range_m, up.t_s), (Facing::Up, 4.0, 2.5));
    let o = vertical_reading(&up, &pose(0.0))
        .obstacle(0.3)
        .expect("a ceiling 4 m up");
    let ObstacleShape::Points(p) = &o.shape else {
        panic!("points")
    };
    assert_eq!(p.len(), 1);
    assert!((p[0].pos_m - DVec3::new(100.0, 50.0, 14.0)).length() < 1e-9 && p[0].cut);
    // Down to the ground (10 m below at 10 m altitude): no obstacle.
    let down = decode_distance_sensor(&mk(
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
        1000,
    ))
    .expect("down");
    assert!(vertical_reading(&down, &pose(0.0)).obstacle(0.3).is_none());
    // Down to a roof 3 m below: an obstacle at 7 m.
    let roof = decode_distance_sensor(&mk(
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
        300,
    ))
    .expect("roof");
    let o = vertical_reading(&roof, &pose(0.0))
        .obstacle(0.3)
        .expect("a roof");
    let ObstacleShape::Points(p) = &o.shape else {
        panic!("points")
    };
    assert!((p[0].pos_m.z - 7.0).abs() < 1e-9);
    // Beyond max_distance: nothing; forward-facing: not taken.
    let far = decode_distance_sensor(&mk(
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_90,
        4001,
    ))
    .expect("far");
    assert!(far.range_m.is_infinite());
    assert!(
        decode_distance_sensor(&mk(MavSensorOrientation::MAV_SENSOR_ROTATION_NONE, 400)).is_err()
    );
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

#[test]
fn gme_messages_become_local_fixes() {
    let origin = LocalOrigin::new(LatLonAlt {
        lat_deg: 47.397742,
        lon_deg: 8.545594,
        alt_m: 488.0,
    });
    let truth = DVec3::new(137.5, -20.25, 0.0);
    let g = origin.to_geodetic(truth);
    let (lat, lon) = g.lat_lon_e7();
    let ft = FOLLOW_TARGET_DATA {
        timestamp: 12_300,
        lat,
        lon,
        alt: 488.0,
        est_capabilities: 1,
        ..Default::default()
    };
    let fix = gme_from_follow_target(&ft, &origin).expect("a fix");
    assert!((fix.pos_m - truth).length() < 0.02, "{:?}", fix.pos_m);
    assert_eq!(fix.t_msg_s, 12.3);
    let gpi = GLOBAL_POSITION_INT_DATA {
        time_boot_ms: 12_600,
        lat,
        lon,
        alt: 488_000,
        ..Default::default()
    };
    let fix = gme_from_global_position(&gpi, &origin).expect("a fix");
    assert!((fix.pos_m - truth).length() < 0.02);
    assert_eq!(fix.t_msg_s, 12.6);
    // No position (0, 0) is no fix.
    assert!(gme_from_follow_target(&FOLLOW_TARGET_DATA::default(), &origin).is_none());
}

#[test]
fn config_keys_are_checked_with_their_place() {
    let c = FlyConfig::defaults().expect("defaults");
    assert_eq!(c.planner.name(), "escape");
    assert_eq!(
        (c.failsafe.gme_stale_s, c.failsafe.obstacle_stale_s),
        (3.0, 0.5)
    );
    assert_eq!(c.engage.stream_before_mode_s, 1.0);
    assert_eq!(c.limits().control_rate_hz, 20.0);
    let text = "[fly]\nplanner = \"dapf\"\n\n[follow]\noffset_m = [-5.0, 0.0, 12.0]\n[drone]\nmax_speed_mps = 15.0\n[planner.dapf]\n";
    let c = FlyConfig::parse_str(text, "fly.toml").expect("valid");
    assert_eq!(c.planner.name(), "dapf");
    assert_eq!(c.follow().offset_m, DVec3::new(-5.0, 0.0, 12.0));
    assert_eq!(c.limits().max_speed_mps, 15.0);
    // A bad [drone] value: the scenario reader's error, on the file's own line.
    let e = FlyConfig::parse_str(
        "[mavlink]\ngme_system_id = 3\n[drone]\nradius_m = -0.3\n",
        "fly.toml",
    )
    .expect_err("negative radius")
    .to_string();
    assert!(
        e.contains("fly.toml:4:") && e.contains("drone.radius_m"),
        "{e}"
    );
    // Unknown keys and tables, and bad values, are refused.
    for bad in [
        "[failsafe]\ngme_stale = 2.0\n",
        "[gme]\npath = [[0.0, 0.0], [1.0, 0.0]]\n",
        "[fly]\nplanner = \"nope\"\n",
        "[failsafe]\nobstacle_stale_s = 0.0\n",
        "[planner.escape]\nno_such_constant = 1.0\n",
    ] {
        assert!(
            FlyConfig::parse_str(bad, "fly.toml").is_err(),
            "accepted: {bad}"
        );
    }
}

#[test]
fn tcp_and_udp_links_carry_frames_both_ways() {
    use escapefield_mavlink::link::Link;
    use std::time::Duration;
    let mut enc = Encoder::new(1, 1);
    let frame = enc.encode(&attitude(77));
    for (server_url, client_url) in [
        ("tcpin:127.0.0.1:{p}", "tcpout:127.0.0.1:{p}"),
        ("udpin:127.0.0.1:{p}", "udpout:127.0.0.1:{p}"),
    ] {
        let port = if server_url.starts_with("tcp") {
            std::net::TcpListener::bind("127.0.0.1:0")
                .expect("tcp")
                .local_addr()
                .expect("addr")
                .port()
        } else {
            std::net::UdpSocket::bind("127.0.0.1:0")
                .expect("udp")
                .local_addr()
                .expect("addr")
                .port()
        };
        let mut server = Link::open(&server_url.replace("{p}", &port.to_string())).expect("server");
        let mut client = Link::open(&client_url.replace("{p}", &port.to_string())).expect("client");
        // The client speaks first (a UDP or TCP server learns its peer from it).
        let mut got = Vec::new();
        for _ in 0..200 {
            client.send(&frame);
            got.extend_from_slice(server.recv(Duration::from_millis(5)));
            if !got.is_empty() {
                break;
            }
        }
        let mut d = Decoder::new();
        let frames = d.decode(&got, server.is_datagram());
        assert!(
            !frames.is_empty() && frames[0].msg == attitude(77),
            "{server_url}: {got:?}"
        );
        assert!(server.has_peer());
        assert!(server.send(&frame), "{server_url}: reply");
        let mut back = Vec::new();
        for _ in 0..200 {
            back.extend_from_slice(client.recv(Duration::from_millis(5)));
            if back.len() >= frame.len() {
                break;
            }
        }
        assert_eq!(
            Decoder::new().decode(&back, client.is_datagram())[0].msg,
            attitude(77)
        );
    }
}
