//! Interoperability with MAVLink implementations we did not write, from
//! PyPI: pymavlink (ardupilotmega dialect) decodes everything `sim` sends
//! and drives `fly` as a scripted autopilot; MAVSDK (`mavsdk` 3.17.4 and its
//! bundled `mavsdk_server`) connects to `sim` as to an autopilot.
//!
//! The packages go into a virtual environment under `target/`
//! (`target/mavlink-interop-venv`), made once and reused. Where it cannot be
//! made (no python3, or pip cannot reach PyPI) each test prints a loud
//! `SKIPPED:` line (past the test harness's capture) and returns: skipped,
//! never a pass of what was not run.

mod support;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::Duration;

use support::{free_udp_port, read, scratch, spawn, wait_bounded};

/// What pip installs.
const PACKAGES: &[&str] = &["pymavlink==2.4.50", "mavsdk==3.17.4"];

/// The venv, made once per test binary: its python, or why it cannot be had.
fn venv_python() -> Result<PathBuf, String> {
    static VENV: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    VENV.get_or_init(make_venv).clone()
}

fn make_venv() -> Result<PathBuf, String> {
    let target = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .parent()
        .map(Path::to_path_buf)
        .ok_or("no target dir")?;
    let dir = target.join("mavlink-interop-venv");
    let python = dir.join("bin/python");
    let marker = dir.join(".escapefield-packages");
    let wanted = PACKAGES.join(" ");
    if python.exists() && std::fs::read_to_string(&marker).ok().as_deref() == Some(wanted.as_str())
    {
        return Ok(python);
    }
    let t0 = std::time::Instant::now();
    let st = Command::new("python3")
        .args(["-m", "venv", "--clear"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| format!("python3 cannot be run: {e}"))?;
    if !st.status.success() {
        return Err(format!(
            "python3 -m venv failed: {}",
            String::from_utf8_lossy(&st.stderr).trim()
        ));
    }
    let out = Command::new(&python)
        .args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--no-input",
            "-q",
            "--timeout",
            "30",
        ])
        .args(PACKAGES)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .output()
        .map_err(|e| format!("pip cannot be run: {e}"))?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(3).collect();
        return Err(format!(
            "pip could not install {wanted} from PyPI: {}",
            tail.into_iter().rev().collect::<Vec<_>>().join(" | ")
        ));
    }
    std::fs::write(&marker, &wanted).map_err(|e| e.to_string())?;
    let _ = writeln!(
        std::io::stderr(),
        "interop: made {} with {wanted} in {:.0} s",
        dir.display(),
        t0.elapsed().as_secs_f64()
    );
    Ok(python)
}

/// One interop test at a time: each runs real-time peers whose rates are
/// checked on the wall clock, so they must not compete for the machine's cores.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());
    LOCK.lock().unwrap_or_else(|e| e.into_inner())
}

/// The venv's python, or `None` after a loud SKIPPED line.
fn python_or_skip(test: &str) -> Option<PathBuf> {
    match venv_python() {
        Ok(p) => Some(p),
        Err(why) => {
            // Straight to the process's stderr and stdout, past libtest's capture.
            let line = format!("\n!!!!!!!! SKIPPED: {test}: {why} !!!!!!!!\n");
            let _ = std::io::stderr().write_all(line.as_bytes());
            let _ = std::io::stdout().write_all(line.as_bytes());
            None
        }
    }
}

fn script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/python")
        .join(name)
}

fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
        .to_string_lossy()
        .into_owned()
}

/// Runs a python script (bounded), returns its JSON line; panics with its output if it failed.
fn run_python(
    python: &Path,
    dir: &Path,
    name: &str,
    args: &[String],
    limit: Duration,
) -> serde_json::Value {
    let out = std::fs::File::create(dir.join(format!("{name}.out"))).expect("out");
    let err = std::fs::File::create(dir.join(format!("{name}.err"))).expect("err");
    let mut child = Command::new(python)
        .arg(script(name))
        .args(args)
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .expect("spawn python");
    let st = wait_bounded(&mut child, limit, name);
    let stdout = read(dir, &format!("{name}.out"));
    let stderr = read(dir, &format!("{name}.err"));
    assert!(st.success(), "{name} failed:\n{stdout}\n{stderr}");
    let line = stdout.lines().last().unwrap_or("");
    serde_json::from_str(line)
        .unwrap_or_else(|e| panic!("{name}: no JSON ({e}):\n{stdout}\n{stderr}"))
}

fn decode_sim(kind: &str, scenario: &str) {
    let Some(py) = python_or_skip(&format!("pymavlink decodes sim ({kind})")) else {
        return;
    };
    let dir = scratch(&format!("interop-decode-{kind}"));
    let port = free_udp_port();
    let mut sim = spawn(
        &dir,
        "sim",
        &[
            "sim",
            &data(scenario),
            "--mavlink",
            &format!("udpout:127.0.0.1:{port}"),
            "--speed-factor",
            "4",
            "--duration-s",
            "4",
            "--wait-arm-s",
            "60",
            "--out",
            dir.join("out").to_str().expect("utf-8"),
        ],
    );
    let res = run_python(
        &py,
        &dir,
        "decode_sim.py",
        &[port.to_string(), kind.to_string(), "3".to_string()],
        Duration::from_secs(90),
    );
    let st = wait_bounded(&mut sim, Duration::from_secs(60), "sim");
    assert!(st.success(), "sim: {}", read(&dir, "sim.err"));
    eprintln!("pymavlink saw from sim ({kind}): {}", res["counts"]);
    assert_eq!(res["bad_data"], 0);
}

#[test]
fn pymavlink_decodes_everything_sim_sends_with_a_3d_lidar() {
    let _one = one_at_a_time();
    decode_sim("3d", "near-3d.toml");
}

#[test]
fn pymavlink_decodes_everything_sim_sends_with_a_2d_lidar() {
    let _one = one_at_a_time();
    decode_sim("2d", "near-2d.toml");
}

#[test]
fn pymavlink_as_a_scripted_px4_drives_fly() {
    let _one = one_at_a_time();
    let Some(py) = python_or_skip("pymavlink drives fly") else {
        return;
    };
    let dir = scratch("interop-fly");
    let port = free_udp_port();
    let cfg = dir.join("fly.toml");
    std::fs::write(&cfg, "[failsafe]\nlink_lost_s = 2.0\n").expect("config");
    let mut fly = spawn(
        &dir,
        "fly",
        &[
            "fly",
            "--connect",
            &format!("udpin:127.0.0.1:{port}"),
            "--config",
            cfg.to_str().expect("utf-8"),
            "--wait-s",
            "30",
        ],
    );
    std::thread::sleep(Duration::from_millis(200));
    let res = run_python(
        &py,
        &dir,
        "scripted_autopilot.py",
        &[port.to_string()],
        Duration::from_secs(60),
    );
    let st = wait_bounded(&mut fly, Duration::from_secs(20), "fly");
    assert!(st.success(), "fly: {}", read(&dir, "fly.err"));
    assert!(
        read(&dir, "fly.out").contains("left the commanded mode"),
        "{}",
        read(&dir, "fly.out")
    );
    eprintln!("pymavlink checks of fly: {}", res["checks"]);
}

#[test]
fn mavsdk_connects_to_sim_reads_its_position_and_flies_it() {
    let _one = one_at_a_time();
    let Some(py) = python_or_skip("MAVSDK connects to sim") else {
        return;
    };
    let dir = scratch("interop-mavsdk");
    let port = free_udp_port();
    let grpc = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").expect("tcp port");
        l.local_addr().expect("addr").port()
    };
    let mut sim = spawn(
        &dir,
        "sim",
        &[
            "sim",
            &data("near-3d.toml"),
            "--mavlink",
            &format!("udpout:127.0.0.1:{port}"),
            "--speed-factor",
            "2",
            "--duration-s",
            "10",
            "--wait-arm-s",
            "60",
            "--out",
            dir.join("out").to_str().expect("utf-8"),
        ],
    );
    let res = run_python(
        &py,
        &dir,
        "mavsdk_sim.py",
        &[port.to_string(), grpc.to_string()],
        Duration::from_secs(100),
    );
    let st = wait_bounded(&mut sim, Duration::from_secs(60), "sim");
    assert!(st.success(), "sim: {}", read(&dir, "sim.err"));
    eprintln!("MAVSDK checks of sim: {}", res["checks"]);
}
