//! Helpers shared by the integration tests: free loopback ports, the
//! bridge's binary, bounded waits for child processes.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// The bridge's own binary (`escapefield-mavlink fly|sim`).
pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_escapefield-mavlink")
}

/// A UDP port on 127.0.0.1 that was free a moment ago.
pub fn free_udp_port() -> u16 {
    let s = std::net::UdpSocket::bind("127.0.0.1:0").expect("bind 127.0.0.1:0");
    s.local_addr().expect("local addr").port()
}

/// A fresh scratch folder under the target dir, for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("mavlink-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

/// The repository root.
pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// Starts the bridge with `args`, stdout and stderr into files `dir/NAME.out` and `dir/NAME.err`.
pub fn spawn(dir: &Path, name: &str, args: &[&str]) -> Child {
    let out = std::fs::File::create(dir.join(format!("{name}.out"))).expect("create out");
    let err = std::fs::File::create(dir.join(format!("{name}.err"))).expect("create err");
    Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("spawn escapefield-mavlink")
}

/// Waits for `child` at most `limit`; kills it (and panics with `what`) past that.
pub fn wait_bounded(child: &mut Child, limit: Duration, what: &str) -> ExitStatus {
    let t0 = Instant::now();
    loop {
        if let Some(st) = child.try_wait().expect("try_wait") {
            return st;
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{what} did not finish within {limit:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// The text of `dir/NAME`.
pub fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_default()
}

pub mod mock;

use escapefield_mavlink::fly::config::FlyConfig;
use escapefield_mavlink::fly::{fly, FlyArgs, FlyOutcome};

/// `fly` in a thread of the test process, on `udpin:127.0.0.1:PORT`, with config `text`.
pub fn start_fly(
    port: u16,
    text: &str,
    arm_and_takeoff: bool,
) -> std::thread::JoinHandle<FlyOutcome> {
    let cfg = FlyConfig::parse_str(text, "test.toml").expect("test config");
    let args = FlyArgs {
        connect: format!("udpin:127.0.0.1:{port}"),
        config: None,
        arm_and_takeoff,
        planner: None,
        out: None,
        wait_s: 20.0,
        quiet: true,
    };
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
