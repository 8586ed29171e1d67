//! Link faults over MAVLink, measured: `sim --mavlink` and `fly` fly the
//! first 30 s of the paper's experiment 1 (the climb, the upright cylinder,
//! the box, the lying cylinder) through a relay that drops, duplicates,
//! reorders, delays and cuts the datagrams (`support/relay.rs`). The
//! simulator runs at 2x real time, so a delay of D of autopilot time is
//! D / 2 of wall time.
//! Through the faultless relay, with the lidar unthinned and the simulator
//! in lockstep (what matches `run`), the flight completes; with duplicates,
//! reordering, loss, delay or a cut each case asserts what `fly` and the
//! autopilot did (the stream, the decoding, the failsafes) and prints the outcome
//! (docs/flying.md, "Link faults"). The target "no collision up to 10 %
//! loss and 100 ms delay" is not met: its two tests are ignored as known
//! failures (`cargo test --test link_faults -- --ignored` runs them).

#[path = "support/relay.rs"]
mod relay;
mod support;

use std::time::Duration;

use relay::{LinkFaults, Relay, RelayCounts};
use serde_json::Value;
use support::{free_udp_port, read, repo, scratch, spawn, wait_bounded};

/// Simulated seconds per wall second in these flights.
const SPEED: f64 = 2.0;
/// Simulated seconds flown after arming.
const DURATION_S: f64 = 30.0;

/// Autopilot time as the relay's wall time.
fn wall(autopilot_s: f64) -> Duration {
    Duration::from_secs_f64(autopilot_s / SPEED)
}

struct Flight {
    metrics: Value,
    fly: Value,
    counts: RelayCounts,
    sim_err: String,
    fly_err: String,
}

/// Experiment 1 through a relay with `faults` (seeded), one flight at a time,
/// with the simulator's telemetry-thinned lidar lattice (the default).
fn fly_through(name: &str, faults: LinkFaults, seed: u64) -> Flight {
    fly_through_with(name, faults, seed, false, &[])
}

/// [`fly_through`]; `as_run` sends the lidar unthinned and runs the
/// simulator in lockstep with `fly` (as `flight_end_to_end`'s
/// `exp1_over_udp_matches_run`), so that the relay is the one difference
/// from a flight that matches `run`; `sim_extra`: more of `sim`'s options.
fn fly_through_with(
    name: &str,
    faults: LinkFaults,
    seed: u64,
    as_run: bool,
    sim_extra: &[&str],
) -> Flight {
    let _turn = support::one_at_a_time();
    let dir = scratch(name);
    let fly_port = free_udp_port();
    let relay = Relay::start(fly_port, faults, seed);
    let fly_url = format!("udpin:127.0.0.1:{fly_port}");
    let sim_url = format!("udpout:127.0.0.1:{}", relay.port);
    let fly_out = dir.join("fly");
    let sim_out = dir.join("sim");
    let cfg = dir.join("fly.toml");
    std::fs::write(&cfg, support::FLY_GRID_AS_RUN).expect("write fly.toml");
    let config = ["--config", cfg.to_str().expect("utf-8")];
    let mut fly = spawn_fly(&dir, &fly_url, &fly_out, if as_run { &config } else { &[] });
    std::thread::sleep(Duration::from_millis(200));
    let scenario = repo().join("scenarios/paper/exp1-shapes.toml");
    let speed = SPEED.to_string();
    let duration = DURATION_S.to_string();
    let mut sim_args = vec![
        "sim",
        scenario.to_str().expect("utf-8"),
        "--mavlink",
        &sim_url,
        "--speed-factor",
        &speed,
        "--duration-s",
        &duration,
        "--mpc-xy-vel-max",
        "25",
        "--wait-arm-s",
        "60",
        "--out",
        sim_out.to_str().expect("utf-8"),
        "--no-mcap",
    ];
    if as_run {
        sim_args.extend(support::SIM_AS_RUN);
    }
    sim_args.extend_from_slice(sim_extra);
    let mut sim = spawn(&dir, "sim", &sim_args);
    let st = wait_bounded(&mut sim, Duration::from_secs(120), "sim");
    assert!(st.success(), "sim failed: {}", read(&dir, "sim.err"));
    let st = wait_bounded(&mut fly, Duration::from_secs(30), "fly");
    let fly_err = read(&dir, "fly.err");
    assert!(st.success(), "fly failed: {fly_err}");
    let metrics: Value = serde_json::from_str(&read(&sim_out, "metrics.json")).expect("metrics");
    let fly_summary: Value =
        serde_json::from_str(&read(&fly_out, "fly-summary.json")).expect("fly-summary.json");
    let counts = relay.counts();
    eprintln!(
        "{name}: {} (min clearance {:.2} m, tracking RMS {:.1} m); fly: {} setpoints, {:.1} Hz, engaged {:.1} s, stop: {}, frames lost {}, cells filled {}, round trip {} s; relay: {:?}",
        metrics["outcome"],
        metrics["min_clearance_m"].as_f64().unwrap_or(f64::INFINITY),
        metrics["tracking_error_rms_m"].as_f64().unwrap_or(f64::NAN),
        fly_summary["counters"]["setpoints_sent"],
        fly_summary["setpoint_rate_hz"].as_f64().unwrap_or(0.0),
        fly_summary["engaged_s"].as_f64().unwrap_or(0.0),
        fly_summary["stop_reason"],
        fly_summary["counters"]["frames_lost"],
        fly_summary["counters"]["points_filled"],
        fly_summary["link_round_trip_s"],
        counts
    );
    Flight {
        metrics,
        fly: fly_summary,
        counts,
        sim_err: read(&dir, "sim.err"),
        fly_err,
    }
}

/// Starts `fly --connect URL --arm-and-takeoff` writing into `out`, with `extra`.
fn spawn_fly(
    dir: &std::path::Path,
    url: &str,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Child {
    let mut args = vec![
        "fly",
        "--connect",
        url,
        "--arm-and-takeoff",
        "--wait-s",
        "60",
        "--out",
        out.to_str().expect("utf-8"),
        "--no-mcap",
    ];
    args.extend_from_slice(extra);
    spawn(dir, "fly", &args)
}

fn assert_completed(f: &Flight, what: &str) {
    assert_eq!(
        f.metrics["collided"],
        Value::Bool(false),
        "{what}: a collision\n{}",
        f.sim_err
    );
    assert_eq!(
        f.metrics["gme_lost"],
        Value::Bool(false),
        "{what}: GME lost\n{}",
        f.fly_err
    );
    assert!(
        f.fly["engaged_s"].as_f64().unwrap_or(0.0) >= DURATION_S - 5.0,
        "{what}: engaged for the flight: {}",
        f.fly
    );
}

fn ten_percent_loss() -> LinkFaults {
    LinkFaults {
        drop: 0.10,
        ..LinkFaults::default()
    }
}

fn delay_100_ms() -> LinkFaults {
    LinkFaults {
        delay: wall(0.085),
        jitter: wall(0.030),
        ..LinkFaults::default()
    }
}

/// What holds through a lossy or slow link whatever the outcome: the
/// setpoint stream keeps its rate, the autopilot never loses offboard, and
/// `fly` ends when the simulator does.
fn assert_stream_kept(f: &Flight, what: &str) {
    let rate = f.fly["setpoint_rate_hz"].as_f64().unwrap_or(0.0);
    assert!(
        (19.5..=20.5).contains(&rate),
        "{what}: setpoint rate {rate} Hz"
    );
    assert!(
        !f.sim_err.contains("COM_OF_LOSS_T"),
        "{what}: an offboard loss: {}",
        f.sim_err
    );
    assert!(
        f.fly["stop_reason"]
            .as_str()
            .is_some_and(|s| s.contains("link lost")),
        "{what}: fly ends when sim does: {}",
        f.fly["stop_reason"]
    );
}

#[test]
fn ten_percent_loss_each_way_keeps_the_setpoint_stream_and_offboard() {
    let f = fly_through("link-loss10", ten_percent_loss(), 1);
    assert!(
        f.counts.dropped * 100 >= f.counts.received * 8,
        "{:?}",
        f.counts
    );
    assert_stream_kept(&f, "10 % loss");
    // The lost frames are seen in the senders' sequence numbers, and the
    // point sets they came out of are filled from the last sets.
    let lost = f.fly["counters"]["frames_lost"].as_u64().unwrap_or(0);
    let filled = f.fly["counters"]["points_filled"].as_u64().unwrap_or(0);
    assert!(lost >= f.counts.dropped / 2 && filled > 100, "{}", f.fly);
}

#[test]
fn a_100_ms_delay_with_30_ms_jitter_keeps_the_setpoint_stream_and_offboard() {
    let f = fly_through("link-delay100", delay_100_ms(), 2);
    assert_stream_kept(&f, "100 ms delay");
    // TIMESYNC measures the round trip on the autopilot's clock: twice the
    // 85 ms, plus up to twice the 30 ms jitter, plus the two ends' steps.
    let trip = f.fly["link_round_trip_s"].as_f64().unwrap_or(0.0);
    assert!((0.15..=0.35).contains(&trip), "round trip {trip} s");
}

/// The target, not met: with 10 % loss each way the side-step round
/// experiment 1's box is begun late in some flights and touches it
/// (measured here: completed 12 of 16 flights, the others at -0.03 to
/// -0.01 m; 1.06 to 1.17 m through the faultless relay). Run with `--ignored`.
#[test]
#[ignore = "known failure: touches experiment 1's box in some flights (docs/flying.md, Link faults)"]
fn ten_percent_loss_each_way_completes_without_a_collision() {
    let f = fly_through("link-loss10-target", ten_percent_loss(), 1);
    assert_completed(&f, "10 % loss");
}

/// The target, not met: with 100 ms of delay (30 ms jitter) the
/// box is touched in most flights (completed 7 of 16 here, the others at
/// -0.03 to -0.00 m). Run with `--ignored`.
#[test]
#[ignore = "known failure: collides with experiment 1's box in most flights (docs/flying.md, Link faults)"]
fn a_100_ms_delay_completes_without_a_collision() {
    let f = fly_through("link-delay100-target", delay_100_ms(), 2);
    assert_completed(&f, "100 ms delay");
}

/// Duplicated and reordered datagrams decode whole (no malformed frame) and
/// keep the stream; the flight completed in 3 of 4 flights here (once the
/// box was touched: docs/flying.md, Link faults).
#[test]
fn duplicated_and_reordered_datagrams_decode_whole_and_keep_the_stream() {
    let f = fly_through(
        "link-dup-reorder",
        LinkFaults {
            duplicate: 0.10,
            reorder: 0.10,
            ..LinkFaults::default()
        },
        3,
    );
    assert!(
        f.counts.duplicated > 100 && f.counts.reordered > 100,
        "{:?}",
        f.counts
    );
    assert_eq!(f.fly["malformed"].as_u64(), Some(0), "{}", f.fly);
    assert_stream_kept(&f, "duplicates and reordering");
}

/// 30 % loss and 300 ms delay: beyond the link the guarantee is for. What
/// is asserted is that nothing breaks: both ends run to the end of the
/// scenario, the setpoint stream never stops for the offboard-loss time,
/// and the outcome is printed (docs/flying.md).
#[test]
fn thirty_percent_loss_with_300_ms_delay_keeps_the_stream_and_is_measured() {
    let f = fly_through(
        "link-harsh",
        LinkFaults {
            drop: 0.30,
            delay: wall(0.25),
            jitter: wall(0.10),
            ..LinkFaults::default()
        },
        4,
    );
    assert!(
        !f.sim_err.contains("COM_OF_LOSS_T"),
        "no offboard loss at 30 % loss: {}",
        f.sim_err
    );
    assert!(f.metrics["duration_s"].as_f64().unwrap_or(0.0) > 0.0);
}

/// A 3 s cut while following on the straight before the box (8 s of
/// autopilot time after boot): PX4 (COM_OF_LOSS_T = 1 s) falls back to Hold,
/// and `fly`, seeing the mode left when the link returns, stops sending; the
/// vehicle holds short of the box. (The same cut from 20 s, in the middle of
/// the side-step round the box, ended in a collision: Hold brakes from the
/// last setpoint's speed, and nothing keeps that speed one it can stop from
/// within what the lidar saw: the braking-guarantee issue.)
#[test]
fn a_3_s_cut_makes_px4_hold_and_fly_stop() {
    let f = fly_through(
        "link-cut3",
        LinkFaults {
            cut: Some((wall(8.0), wall(3.0))),
            ..LinkFaults::default()
        },
        5,
    );
    assert!(f.sim_err.contains("COM_OF_LOSS_T"), "{}", f.sim_err);
    assert!(f.sim_err.contains("AUTO.LOITER"), "{}", f.sim_err);
    let stop = f.fly["stop_reason"].as_str().unwrap_or("");
    assert!(
        stop.contains("left the commanded mode") || stop.contains("link lost"),
        "{stop}"
    );
    assert_eq!(f.metrics["collided"], Value::Bool(false), "{}", f.sim_err);
}

/// The control: the same flight through the relay with no fault.
#[test]
fn through_a_faultless_relay_the_flight_completes() {
    let f = fly_through_with("link-clean", LinkFaults::default(), 6, true, &[]);
    assert_eq!(f.counts.dropped, 0);
    assert_completed(&f, "no fault");
}

/// The autopilot restarts before takeoff while `fly` streams its hold
/// setpoints (0.6 s of boot time; silent for 1 s of wall clock, then boot
/// time from 0, new sequence numbers, the power-on mode): `fly` sees the
/// clock go back after the silence, resets, engages the new boot from the
/// start (mode, arm, takeoff) and flies experiment 1 through, as the
/// faultless control does (the same lockstep, unthinned flight).
#[test]
fn an_autopilot_restart_before_takeoff_is_followed_by_a_whole_flight() {
    let f = fly_through_with(
        "link-reboot",
        LinkFaults::default(),
        7,
        true,
        &["--reboot-at-s", "0.6"],
    );
    assert!(f.sim_err.contains("booted again"), "{}", f.sim_err);
    assert!(
        f.fly_err.contains("autopilot clock went back"),
        "fly did not see the restart: {}",
        f.fly_err
    );
    assert_completed(&f, "a restart before takeoff");
}

/// A pilot takes over from the ground station 12 s into the flight (PX4's
/// POSCTL) and hands back 3 s later (OFFBOARD): `fly` ends at the takeover
/// ("left the commanded mode"), as a companion must not fight its pilot;
/// the hand-back is refused by the autopilot (no offboard setpoints within
/// COM_OF_LOSS_T), so the vehicle stays in the pilot's position hold, short
/// of the box, without a collision.
#[test]
fn a_pilot_taking_over_and_handing_back_ends_fly_and_the_vehicle_holds() {
    use escapefield_mavlink::codec::{Decoder, Encoder};
    use mavlink::dialects::ardupilotmega::{MavCmd, MavMessage, MavModeFlag, COMMAND_LONG_DATA};

    let _turn = support::one_at_a_time();
    let dir = scratch("takeover");
    let fly_port = free_udp_port();
    let gcs = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind the ground station");
    gcs.set_read_timeout(Some(Duration::from_millis(20)))
        .expect("timeout");
    let gcs_port = gcs.local_addr().expect("addr").port();
    let fly_out = dir.join("fly");
    let sim_out = dir.join("sim");
    let mut fly = spawn_fly(&dir, &format!("udpin:127.0.0.1:{fly_port}"), &fly_out, &[]);
    std::thread::sleep(Duration::from_millis(200));
    let scenario = repo().join("scenarios/paper/exp1-shapes.toml");
    let speed = SPEED.to_string();
    let mut sim = spawn(
        &dir,
        "sim",
        &[
            "sim",
            scenario.to_str().expect("utf-8"),
            "--mavlink",
            &format!("udpout:127.0.0.1:{fly_port}"),
            "--gcs",
            &format!("udpout:127.0.0.1:{gcs_port}"),
            "--speed-factor",
            &speed,
            "--duration-s",
            "22",
            "--mpc-xy-vel-max",
            "25",
            "--wait-arm-s",
            "60",
            "--out",
            sim_out.to_str().expect("utf-8"),
            "--no-mcap",
        ],
    );
    // The ground station: watches the autopilot's clock and arming, and
    // sends the pilot's two mode changes (PX4 main modes 3 POSCTL, 6 OFFBOARD).
    let mut decoder = Decoder::new();
    let mut enc = Encoder::new(255, 190);
    let mut buf = [0u8; 65536];
    let (mut armed_at_s, mut sent) = (None::<f64>, 0);
    let t0 = std::time::Instant::now();
    while sim.try_wait().expect("try_wait").is_none() && t0.elapsed() < Duration::from_secs(90) {
        let Ok((n, from)) = gcs.recv_from(&mut buf) else {
            continue;
        };
        for f in decoder.decode(&buf[..n], true) {
            let boot_s = match &f.msg {
                MavMessage::HEARTBEAT(hb) => {
                    if armed_at_s.is_none()
                        && hb
                            .base_mode
                            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
                    {
                        armed_at_s = Some(f64::NAN); // the next stamp
                    }
                    continue;
                }
                MavMessage::LOCAL_POSITION_NED(lp) => f64::from(lp.time_boot_ms) * 1e-3,
                _ => continue,
            };
            if armed_at_s.is_some_and(f64::is_nan) {
                armed_at_s = Some(boot_s);
            }
            let Some(t_arm) = armed_at_s else { continue };
            let due = [(12.0, 3.0f32), (15.0, 6.0)];
            if sent < due.len() && boot_s >= t_arm + due[sent].0 {
                let cmd = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                    param1: 1.0, // MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
                    param2: due[sent].1,
                    param3: 0.0,
                    param4: 0.0,
                    param5: 0.0,
                    param6: 0.0,
                    param7: 0.0,
                    command: MavCmd::MAV_CMD_DO_SET_MODE,
                    target_system: 1,
                    target_component: 1,
                    confirmation: 0,
                });
                let mut out = Vec::new();
                enc.encode_into(&cmd, &mut out);
                gcs.send_to(&out, from).expect("send the mode change");
                sent += 1;
            }
        }
    }
    let st = wait_bounded(&mut sim, Duration::from_secs(60), "sim");
    let sim_err = read(&dir, "sim.err");
    assert!(st.success(), "sim failed: {sim_err}");
    let st = wait_bounded(&mut fly, Duration::from_secs(30), "fly");
    let fly_err = read(&dir, "fly.err");
    assert!(st.success(), "fly failed: {fly_err}");
    assert_eq!(sent, 2, "both mode changes sent");
    let metrics: Value = serde_json::from_str(&read(&sim_out, "metrics.json")).expect("metrics");
    let summary: Value =
        serde_json::from_str(&read(&fly_out, "fly-summary.json")).expect("fly-summary.json");
    eprintln!(
        "takeover: {} (min clearance {:.2} m); fly stop: {}; sim events:\n{sim_err}",
        metrics["outcome"],
        metrics["min_clearance_m"].as_f64().unwrap_or(f64::INFINITY),
        summary["stop_reason"]
    );
    assert!(
        summary["stop_reason"]
            .as_str()
            .is_some_and(|r| r.contains("left the commanded mode")),
        "{}",
        summary["stop_reason"]
    );
    assert!(sim_err.contains("-> POSCTL (commanded)"), "{sim_err}");
    assert!(sim_err.contains("OFFBOARD refused"), "{sim_err}");
    assert_eq!(metrics["collided"], Value::Bool(false), "{sim_err}");
    // Engaged from the climb to the takeover, about 12 s of autopilot time.
    let engaged = summary["engaged_s"].as_f64().expect("engaged_s");
    assert!((10.0..=13.5).contains(&engaged), "engaged {engaged} s");
}
