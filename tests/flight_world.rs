//! `escapefield world`: our world around a vehicle that someone else's
//! simulator flies. Here `sim --mavlink --vehicle-only` plays the real
//! autopilot with its own simulator (PX4 SIH, ArduPilot SITL): a vehicle
//! with no obstacles, no range data and no GME, streaming its telemetry on
//! a second (ground-station) link; `world` reads the pose from that link
//! and sends the scenario's lidar and the GME's reports to `fly`.

mod support;

use std::time::Duration;

use serde_json::Value;

use support::{free_udp_port, read, repo, scratch, spawn, wait_bounded};

/// Starts `world SCENARIO --mavlink MAVLINK --out OUT` with `extra`.
fn spawn_world(
    dir: &std::path::Path,
    scenario: &str,
    mavlink: &str,
    out: &std::path::Path,
    extra: &[&str],
) -> std::process::Child {
    let out = out.to_str().expect("utf-8 path");
    let mut args = vec!["world", scenario, "--mavlink", mavlink, "--out", out];
    args.extend_from_slice(extra);
    spawn(dir, "world", &args)
}

fn metrics(dir: &std::path::Path) -> Value {
    serde_json::from_str(&read(dir, "metrics.json")).expect("metrics.json")
}

/// Experiment 1 flown by `fly` on the vehicle-only autopilot, its world
/// (the five obstacles, the GME, the lidar) supplied by `world`: the two
/// obstacles across the track are avoided, nothing is hit, and the
/// autopilot's own simulation saw no obstacle at all, so the avoidance was
/// done on `world`'s data.
#[test]
fn exp1_around_a_vehicle_only_autopilot_is_avoided_on_the_worlds_data() {
    let _turn = support::one_at_a_time();
    let dir = scratch("world-exp1");
    let scenario = repo().join("scenarios/paper/exp1-shapes.toml");
    let scenario = scenario.to_str().expect("utf-8 path");
    let cfg = dir.join("fly.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[failsafe]\nlink_lost_s = 1.0\n",
            support::FLY_GRID_AS_RUN
        ),
    )
    .expect("write fly.toml");
    let fly_port = free_udp_port();
    let gcs_port = free_udp_port();
    let (fly_out, world_out, sim_out) = (dir.join("fly"), dir.join("world"), dir.join("sim"));
    let fly_in = format!("udpin:127.0.0.1:{fly_port}");
    let fly_to = format!("udpout:127.0.0.1:{fly_port}");
    let gcs_in = format!("udpin:127.0.0.1:{gcs_port}");
    let gcs_to = format!("udpout:127.0.0.1:{gcs_port}");
    let mut fly = spawn(
        &dir,
        "fly",
        &[
            "fly",
            "--connect",
            &fly_in,
            "--wait-s",
            "60",
            "--config",
            cfg.to_str().expect("utf-8 path"),
            "--out",
            fly_out.to_str().expect("utf-8 path"),
            "--arm-and-takeoff",
        ],
    );
    let mut world = spawn_world(
        &dir,
        scenario,
        &gcs_in,
        &world_out,
        &[
            "--companion",
            &fly_to,
            "--wait-arm-s",
            "60",
            "--points-azimuth-stride",
            "1",
            "--points-ring-stride",
            "1",
            "--points-per-second",
            "0",
        ],
    );
    std::thread::sleep(Duration::from_millis(300));
    let mut sim = spawn(
        &dir,
        "sim",
        &[
            "sim",
            scenario,
            "--mavlink",
            &fly_to,
            "--gcs",
            &gcs_to,
            "--vehicle-only",
            "--out",
            sim_out.to_str().expect("utf-8 path"),
            "--speed-factor",
            "10",
            "--lockstep",
            "--mpc-xy-vel-max",
            "25",
            // Longer than the scenario, so that `world` flies it to its end.
            "--duration-s",
            "55",
            "--wait-arm-s",
            "60",
        ],
    );
    let st = wait_bounded(&mut sim, Duration::from_secs(120), "sim");
    assert!(st.success(), "sim failed: {}", read(&dir, "sim.err"));
    let st = wait_bounded(&mut world, Duration::from_secs(30), "world");
    let world_err = read(&dir, "world.err");
    assert!(st.success(), "world failed: {world_err}");
    let st = wait_bounded(&mut fly, Duration::from_secs(30), "fly");
    assert!(st.success(), "fly failed: {}", read(&dir, "fly.err"));

    let w = metrics(&world_out);
    let s = metrics(&sim_out);
    let fly_summary: Value =
        serde_json::from_str(&read(&fly_out, "fly-summary.json")).expect("fly-summary.json");
    eprintln!(
        "world: completed {}, min clearance {}, tracking RMS {}, obstacles {}",
        w["completed"], w["min_clearance_m"], w["tracking_error_rms_m"], w["obstacles"]
    );
    assert_eq!(w["completed"], Value::Bool(true), "{world_err}");
    assert_eq!(w["collided"], Value::Bool(false), "{world_err}");
    assert_eq!(w["duration_s"].as_f64(), Some(50.0), "flown to its end");
    let obstacles = w["obstacles"].as_array().expect("obstacles");
    assert_eq!(obstacles.len(), 5, "the scenario's obstacles are world's");
    let blocking: Vec<&Value> = obstacles
        .iter()
        .filter(|o| o["blocks_track"] == Value::Bool(true))
        .collect();
    assert_eq!(blocking.len(), 2, "{obstacles:?}");
    for o in &blocking {
        assert!(
            o["side"].as_str().is_some_and(|side| side != "none"),
            "a blocking obstacle passed on a side: {o}"
        );
        assert!(
            o["min_clearance_m"].as_f64().expect("clearance") > 0.5,
            "{o}"
        );
    }
    // The autopilot's own simulation had nothing in it: the avoidance was
    // done on what `world` sent.
    assert_eq!(s["obstacles"].as_array().map(Vec::len), Some(0), "{s}");
    let c = &fly_summary["counters"];
    assert!(c["scans_3d"].as_u64().unwrap_or(0) > 400, "{fly_summary}");
    assert!(
        c["gme_reports"].as_u64().unwrap_or(0) > 100,
        "{fly_summary}"
    );
    // The autopilot (its second link) and fly (the range data) both heard world.
    assert!(
        read(&dir, "sim.err").contains("component 158 connected"),
        "{}",
        read(&dir, "sim.err")
    );
    assert!(world_err.contains("starts (t = 0)"), "{world_err}");
}

/// An ArduCopter-like autopilot whose pilot takes off, and whose telemetry
/// stops 6 s into the scenario: `world` says that the scenario was not
/// flown to its end, exits with a failure, and writes what was flown.
#[test]
fn ardupilot_state_that_stops_early_fails_the_world_run_and_keeps_its_outputs() {
    let _turn = support::one_at_a_time();
    let dir = scratch("world-cut");
    let scenario = repo().join("scenarios/paper/exp1-shapes.toml");
    let scenario = scenario.to_str().expect("utf-8 path");
    let port = free_udp_port();
    let world_out = dir.join("world");
    let gcs_in = format!("udpin:127.0.0.1:{port}");
    let gcs_to = format!("udpout:127.0.0.1:{port}");
    let mut world = spawn_world(
        &dir,
        scenario,
        &gcs_in,
        &world_out,
        &["--wait-arm-s", "30", "--state-timeout-s", "1"],
    );
    std::thread::sleep(Duration::from_millis(300));
    let sim_out = dir.join("sim");
    let mut sim = spawn(
        &dir,
        "sim",
        &[
            "sim",
            scenario,
            "--mavlink",
            &gcs_to,
            "--vehicle-only",
            "--firmware",
            "ardupilot",
            "--pilot-takeoff-m",
            "10",
            "--duration-s",
            "6",
            "--speed-factor",
            "4",
            "--out",
            sim_out.to_str().expect("utf-8 path"),
            "--wait-arm-s",
            "30",
        ],
    );
    let st = wait_bounded(&mut sim, Duration::from_secs(60), "sim");
    assert!(st.success(), "sim failed: {}", read(&dir, "sim.err"));
    let st = wait_bounded(&mut world, Duration::from_secs(30), "world");
    let err = read(&dir, "world.err");
    assert!(!st.success(), "a run cut short is a failure: {err}");
    assert!(err.contains("not flown to its end"), "{err}");
    let w = metrics(&world_out);
    let flown = w["duration_s"].as_f64().expect("duration");
    assert!((5.0..=6.5).contains(&flown), "what was flown: {flown} s");
    assert!(
        err.contains("MAV_AUTOPILOT_ARDUPILOTMEGA"),
        "heard as ArduPilot: {err}"
    );
}

/// With nothing on the link, `world` gives up after `--wait-arm-s` with a
/// message naming the system it waited for, and writes nothing.
#[test]
fn with_no_autopilot_world_gives_up_naming_what_it_waited_for() {
    let dir = scratch("world-none");
    let scenario = repo().join("scenarios/paper/exp1-shapes.toml");
    let port = free_udp_port();
    let out = dir.join("world");
    let mut world = spawn_world(
        &dir,
        scenario.to_str().expect("utf-8 path"),
        &format!("udpin:127.0.0.1:{port}"),
        &out,
        &["--wait-arm-s", "1"],
    );
    let st = wait_bounded(&mut world, Duration::from_secs(20), "world");
    assert!(!st.success());
    let err = read(&dir, "world.err");
    assert!(err.contains("no autopilot of system 1"), "{err}");
    assert!(!out.exists(), "nothing written");
}
