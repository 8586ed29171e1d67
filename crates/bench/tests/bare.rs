//! `bench --shield --planners escape,escape:bare`: the plain name flies under
//! the braking guarantee, `NAME:bare` flies the planner alone in the same
//! sweep, as a sweep without `--shield` flies it.

use std::path::{Path, PathBuf};

use escapefield_bench::evaluate::RunRecord;
use escapefield_bench::{run_bench, BenchOptions};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("escapefield-bare-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// `walls` seed 0 at 15 m/s: a low wall, then two narrow tall ones; the
/// guarantee brakes for the first (the planner's climb over it is decided
/// 33 m out at 17 m/s), so that its run differs from the planner's alone.
fn sweep(out: &Path, planners: &[&str], shield: bool) -> BenchOptions {
    BenchOptions {
        family: "walls".to_string(),
        seeds: 1,
        first_seed: 0,
        planners: Some(planners.iter().map(|p| p.to_string()).collect()),
        speeds: vec![15.0],
        out: out.to_path_buf(),
        jobs: Some(2),
        quiet: true,
        shard: None,
        shield,
        faults: vec![escapefield_bench::faults::FaultProfile::Nominal],
    }
}

/// What a run did, without its timings.
fn flight(r: &RunRecord) -> (String, Option<f64>, Option<f64>, Option<f64>) {
    (
        format!("{:?}", r.outcome),
        r.min_clearance_m,
        r.path_length_m,
        r.collision_s,
    )
}

#[test]
fn a_bare_planner_beside_the_shielded_one_flies_as_a_sweep_without_the_guarantee() {
    let both_dir = temp_dir("both");
    let both = run_bench(&sweep(&both_dir, &["escape", "escape:bare"], true)).expect("bench");
    let alone_dir = temp_dir("alone");
    let alone = run_bench(&sweep(&alone_dir, &["escape"], false)).expect("bench");

    let of = |recs: &[RunRecord], name: &str| {
        recs.iter()
            .find(|r| r.planner == name)
            .cloned()
            .unwrap_or_else(|| panic!("no run of {name}"))
    };
    let shielded = of(&both.records, "escape");
    let bare = of(&both.records, "escape:bare");
    let unshielded = of(&alone.records, "escape");
    // The bare run is the planner alone, to the bit ...
    assert_eq!(flight(&bare), flight(&unshielded));
    // ... and the guarantee changed the shielded one (it brakes for the wall).
    assert_ne!(flight(&shielded), flight(&bare));
    // Each has its own summary row and its own label.
    let labels: Vec<String> = both.rows.iter().map(|r| r.label()).collect();
    assert!(labels.iter().any(|l| l == "escape"), "{labels:?}");
    assert!(labels.iter().any(|l| l == "escape:bare"), "{labels:?}");
    let summary = std::fs::read_to_string(both_dir.join("summary.md")).expect("summary.md");
    assert!(summary.contains("escape:bare"), "{summary}");
    let _ = std::fs::remove_dir_all(&both_dir);
    let _ = std::fs::remove_dir_all(&alone_dir);
}
