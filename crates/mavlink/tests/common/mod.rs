//! Helpers shared by `fly`'s integration tests: a free loopback port, `fly`
//! in a thread of the test process against a scripted autopilot
//! ([`mock`]), its events.

#![allow(dead_code)]

use std::time::{Duration, Instant};

/// A UDP port on 127.0.0.1 that was free a moment ago.
pub fn free_udp_port() -> u16 {
    let s = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind 127.0.0.1:0");
    s.local_addr().expect("local addr").port()
}

pub mod mock;

use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::fly::{fly, FlyOptions, FlyOutcome};

/// `fly` in a thread of the test process, on `udpin:127.0.0.1:PORT`, with config `text`.
pub fn start_fly(
    port: u16,
    text: &str,
    arm_and_takeoff: bool,
) -> std::thread::JoinHandle<FlyOutcome> {
    start_fly_with(
        text,
        FlyOptions {
            connect: format!("udpin:127.0.0.1:{port}"),
            arm_and_takeoff,
            ..FlyOptions::default()
        },
    )
}

/// `fly` in a thread of the test process with config `text` and `args`
/// (quiet, and waiting at most 20 s for the autopilot).
pub fn start_fly_with(text: &str, mut args: FlyOptions) -> std::thread::JoinHandle<FlyOutcome> {
    let cfg = FlyConfig::parse_str(text, "test.toml").expect("test config");
    args.wait_s = 20.0;
    args.quiet = true;
    let h = std::thread::spawn(move || fly(&cfg, &args).expect("fly runs"));
    // Let it bind before the mock talks.
    std::thread::sleep(Duration::from_millis(100));
    h
}

/// Joins the `fly` thread, waiting at most `limit` while `keep_alive` runs
/// (e.g. stepping the mock); panics if it does not end.
pub fn join_fly(
    h: std::thread::JoinHandle<FlyOutcome>,
    limit: Duration,
    mut keep_alive: impl FnMut(),
) -> FlyOutcome {
    let t0 = Instant::now();
    while !h.is_finished() {
        assert!(t0.elapsed() < limit, "fly did not stop within {limit:?}");
        keep_alive();
    }
    h.join().expect("fly thread")
}

/// The first event of `outcome` whose text contains `needle`: (autopilot time s, text).
pub fn event(outcome: &FlyOutcome, needle: &str) -> Option<(f64, String)> {
    outcome
        .summary
        .events
        .iter()
        .find(|(_, e)| e.contains(needle))
        .cloned()
}
