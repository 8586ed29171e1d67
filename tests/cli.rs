//! The command line: `run` writes its files; bad scenario files are refused
//! with the file, line and key, and nothing is written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use escapefield_onboard::planner::PlannerKind;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_escapefield"))
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("tmp dir");
    d
}

fn run_file(dir: &Path, text: &str) -> (Output, PathBuf) {
    let file = dir.join("bad.toml");
    std::fs::write(&file, text).expect("write scenario");
    let out = dir.join("out");
    let o = bin()
        .args(["run", file.to_str().expect("utf-8 path"), "--out"])
        .arg(&out)
        .output()
        .expect("run escapefield");
    (o, out)
}

/// `escapefield run FILE --planner PLANNER --out OUT`.
fn run_planner(file: &Path, planner: &str, out: &Path) -> Output {
    bin()
        .args([
            "run",
            file.to_str().expect("utf-8 path"),
            "--planner",
            planner,
            "--out",
        ])
        .arg(out)
        .output()
        .expect("run escapefield")
}

const GOOD_HEAD: &str =
    "name = \"t\"\nduration_s = 5.0\n[gme]\npath = [[5.0, 0.0], [100.0, 0.0]]\n";

/// Each kind of bad file: (what, file text, line expected in the message, key expected in it).
fn bad_files() -> Vec<(&'static str, String, usize, &'static str)> {
    vec![
        (
            "unknown key",
            format!("{GOOD_HEAD}[drone]\nradius = 0.3\n"),
            6,
            "radius",
        ),
        (
            "wrong type",
            format!("{GOOD_HEAD}[drone]\nradius_m = \"big\"\n"),
            6,
            "radius_m",
        ),
        (
            "NaN",
            format!("{GOOD_HEAD}[drone]\nclearance_m = nan\n"),
            6,
            "clearance_m",
        ),
        (
            "infinite number",
            format!("{GOOD_HEAD}[drone]\nmax_speed_mps = inf\n"),
            6,
            "max_speed_mps",
        ),
        (
            "negative size",
            format!("{GOOD_HEAD}[[obstacle]]\nshape = \"sphere\"\ncenter = [50.0, 0.0, 10.0]\nradius_m = -1.0\n"),
            8,
            "radius_m",
        ),
        (
            "zero axis",
            format!("{GOOD_HEAD}[[obstacle]]\nshape = \"cylinder\"\ncenter = [50.0, 0.0, 10.0]\nradius_m = 1.0\nlength_m = 4.0\naxis = [0.0, 0.0, 0.0]\n"),
            10,
            "axis",
        ),
        (
            "obstacle containing the start",
            format!("{GOOD_HEAD}[[obstacle]]\nshape = \"box\"\ncenter = [0.0, 0.0, 0.0]\nsize_m = [4.0, 4.0, 4.0]\n"),
            7,
            "center",
        ),
        (
            "GME path of one point",
            "name = \"t\"\n[gme]\npath = [[5.0, 0.0]]\n".to_string(),
            3,
            "path",
        ),
    ]
}

#[test]
fn each_kind_of_bad_scenario_file_gives_its_own_clear_error_and_no_output() {
    let dir = tmp_dir("bad-files");
    for (what, text, line, key) in bad_files() {
        let (o, out) = run_file(&dir, &text);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{what}: accepted");
        assert!(err.contains("bad.toml"), "{what}: no file name in: {err}");
        assert!(
            err.contains(&format!("bad.toml:{line}:")),
            "{what}: line {line} not in: {err}"
        );
        assert!(err.contains(key), "{what}: key `{key}` not in: {err}");
        assert!(!out.exists(), "{what}: output written");
    }
}

#[test]
fn run_writes_metrics_trajectory_and_figures() {
    let dir = tmp_dir("run-ok");
    let file = dir.join("ok.toml");
    std::fs::write(
        &file,
        format!("{GOOD_HEAD}[drone]\ndynamics = \"point-mass\"\n[sensor]\nkind = \"oracle\"\n"),
    )
    .expect("write");
    let out = dir.join("out");
    let o = run_planner(&file, "follow", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "metrics.json",
        "trajectory.csv",
        "top.svg",
        "side.svg",
        "3d.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("read"))
            .expect("json");
    assert_eq!(m["collided"], serde_json::Value::Bool(false));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).expect("csv");
    assert!(csv.starts_with("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,cmd_vx_mps"));
}

#[test]
fn planners_lists_every_planner() {
    let o = bin().arg("planners").output().expect("run");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let listed: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    // every planner of the registry, once each, in its order ...
    let registry: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
    assert_eq!(listed, registry, "listed:\n{text}");
    // ... which are the six of docs/interfaces.md, each with its description
    assert_eq!(
        listed,
        ["escape", "follow", "dapf", "apf", "bendyruler", "cp"],
        "listed:\n{text}"
    );
    for k in PlannerKind::ALL {
        assert!(
            text.lines()
                .any(|l| l.starts_with(k.name()) && l.contains(k.description())),
            "{} without its description in:\n{text}",
            k.name()
        );
    }
}

#[test]
fn an_unknown_planner_is_refused() {
    let o = bin()
        .args([
            "run",
            "scenarios/paper/exp1-shapes.toml",
            "--planner",
            "nope",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run");
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nope"));
}

#[test]
fn the_same_scenario_and_seed_run_twice_give_identical_trajectory_csv() {
    let dir = tmp_dir("determinism");
    let file = dir.join("noisy.toml");
    std::fs::write(
        &file,
        format!(
            "{GOOD_HEAD}[follow]\nreport_noise_m = 0.5\nreport_loss = 0.2\n[sensor]\nnoise_std_m = 0.05\ndropout = 0.1\n[wind]\ngust_std_mps = 1.5\n[[obstacle]]\nshape = \"sphere\"\ncenter = [40.0, 0.0, 10.0]\nradius_m = 1.0\nvelocity_mps = [-2.0, 0.0, 0.0]\n"
        ),
    )
    .expect("write");
    let mut csvs = Vec::new();
    for k in 0..2 {
        let out = dir.join(format!("out{k}"));
        let o = bin()
            .args(["run", file.to_str().expect("utf-8"), "--out"])
            .arg(&out)
            .output()
            .expect("run");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        csvs.push(std::fs::read(out.join("trajectory.csv")).expect("csv"));
    }
    assert!(csvs[0].len() > 1000);
    assert!(
        csvs[0] == csvs[1],
        "trajectory.csv differs between two runs"
    );
}

#[test]
fn paper_runs_from_any_directory_with_its_built_in_scenarios() {
    // An installed binary, called from a folder with no `scenarios/` in it.
    let dir = tmp_dir("paper-anywhere");
    let out = bin()
        .current_dir(&dir)
        .args(["paper", "--out", "report"])
        .output()
        .expect("run paper");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.join("report/report.html").is_file());
    assert!(String::from_utf8_lossy(&out.stdout).contains("claims reproduced"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn run_takes_a_bare_planner_name_and_refuses_an_unknown_suffix() {
    let dir = tmp_dir("run-bare");
    let file = dir.join("bare.toml");
    std::fs::write(
        &file,
        format!(
            "{GOOD_HEAD}[drone]\ndynamics = \"point-mass\"\n[sensor]\nkind = \"oracle\"\n[shield]\nenabled = true\n"
        ),
    )
    .expect("write");
    let out = dir.join("out");
    let o = run_planner(&file, "escape:bare", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).expect("read"))
            .expect("json");
    assert_eq!(m["planner"], "escape:bare");
    let o = run_planner(&file, "escape:shielded", &dir.join("out2"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("unknown planner `escape:shielded`")
            && err.contains(":bare"),
        "{err}"
    );
    assert!(!dir.join("out2").exists());
}
