//! MAVLink framing and the decoding of messages into the on-board inputs:
//! frames in and out, malformed input counted, DISTANCE_SENSOR into
//! obstacles (OBSTACLE_DISTANCE and OBSTACLE_DISTANCE_3D against the
//! simulated autopilot's encoder are in `escapefield-sitl`'s tests), FOLLOW_TARGET and GLOBAL_POSITION_INT into local GME fixes,
//! the config file.

use escapefield_mavlink::codec::{Decoder, Encoder};
use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::frames::world_from_body;
use escapefield_mavlink::geodetic::{LatLonAlt, LocalOrigin};
use escapefield_mavlink::inputs::*;
use escapefield_onboard::perception::ObstacleShape;
use glam::DVec3;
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

fn pose(yaw_ned: f64) -> Pose {
    Pose {
        t_s: 2.5,
        pos_m: DVec3::new(100.0, 50.0, 10.0),
        world_from_body: world_from_body(0.0, 0.0, yaw_ned),
    }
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
    let o = vertical_reading(&up, &pose(0.0), 0.0)
        .obstacle()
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
    assert!(vertical_reading(&down, &pose(0.0), 0.0)
        .obstacle()
        .is_none());
    // Down to a roof 3 m below: an obstacle at 7 m.
    let roof = decode_distance_sensor(&mk(
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
        300,
    ))
    .expect("roof");
    let o = vertical_reading(&roof, &pose(0.0), 0.0)
        .obstacle()
        .expect("a roof");
    let ObstacleShape::Points(p) = &o.shape else {
        panic!("points")
    };
    assert!((p[0].pos_m.z - 7.0).abs() < 1e-9);
    // PX4 SIH's home sits at z = +0.17 m and its downward readings end up
    // to about 1 m above it: the ground, not an obstacle under the drone.
    let sih = decode_distance_sensor(&mk(
        MavSensorOrientation::MAV_SENSOR_ROTATION_PITCH_270,
        893,
    ))
    .expect("sih ground");
    assert!(
        vertical_reading(&sih, &pose(0.0), 0.17)
            .obstacle()
            .is_none(),
        "an end point 1.07 m up, 0.9 m above home, is the ground"
    );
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
    // Each error names the file, the line and the key.
    for (bad, place, key) in [
        (
            "[mavlink]\n[failsafe]\nobstacle_stale_s = 0.0\n",
            "fly.toml:3:",
            "failsafe.obstacle_stale_s",
        ),
        (
            "\n[fly]\nplanner = \"nope\"\n",
            "fly.toml:3:",
            "fly.planner",
        ),
        (
            "[planner.escape]\nc9_per_m = 0.5\nno_such_constant = 1.0\n",
            "fly.toml:3:",
            "planner.escape.no_such_constant",
        ),
        ("[planner.nosuch]\n", "fly.toml:1:", "planner.nosuch"),
        (
            "[obstacle_3d]\nazimuth_step_deg = 1e-9\n",
            "fly.toml:2:",
            "obstacle_3d.azimuth_step_deg",
        ),
        (
            "[obstacle_3d]\nelevation_step_deg = 1e-9\n",
            "fly.toml:2:",
            "obstacle_3d.elevation_step_deg",
        ),
        (
            "[obstacle_3d]\n\nfill_lost_s = 5.0\n",
            "fly.toml:3:",
            "obstacle_3d.fill_lost_s",
        ),
        (
            "[obstacle_3d]\nfill_lost_s = -0.1\n",
            "fly.toml:2:",
            "obstacle_3d.fill_lost_s",
        ),
    ] {
        let e = FlyConfig::parse_str(bad, "fly.toml")
            .expect_err(bad)
            .to_string();
        assert!(e.contains(place) && e.contains(key), "{bad:?}: {e}");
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

#[test]
fn a_bare_planner_in_the_fly_config_flies_without_the_braking_guarantee() {
    use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
    let shielded = "[shield]\nenabled = true\n";
    let plain = FlyConfig::parse_str(&format!("[fly]\nplanner = \"apf\"\n{shielded}"), "fly.toml")
        .expect("plain name");
    assert_eq!(plain.planner, PlannerChoice::from(PlannerKind::Apf));
    assert!(
        plain
            .pilot(plain.planner)
            .expect("pilot")
            .config()
            .shield
            .enabled
    );
    let bare = FlyConfig::parse_str(
        &format!("[fly]\nplanner = \"apf:bare\"\n{shielded}"),
        "fly.toml",
    )
    .expect("bare name");
    assert_eq!(
        bare.planner,
        PlannerChoice {
            kind: PlannerKind::Apf,
            bare: true
        }
    );
    assert!(
        !bare
            .pilot(bare.planner)
            .expect("pilot")
            .config()
            .shield
            .enabled
    );
    // A suffix other than `:bare` is an unknown planner, at its line.
    let e = FlyConfig::parse_str("[fly]\n\nplanner = \"apf:shielded\"\n", "fly.toml")
        .expect_err("unknown suffix")
        .to_string();
    assert!(
        e.contains("fly.toml:3:") && e.contains("fly.planner"),
        "{e}"
    );
}
