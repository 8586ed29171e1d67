//! `bench --shard K/N` and `bench merge`: three shards of a small sweep,
//! merged in shuffled order, give the unsharded run's results; a missing or
//! doubled part is refused.

use escapefield_bench::faults::FaultProfile;
use std::path::{Path, PathBuf};

use escapefield_bench::shard::{merge_parts, Shard};
use escapefield_bench::{run_bench, BenchOptions};

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("escapefield-shards-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn sweep(out: &Path, shard: Option<Shard>) -> BenchOptions {
    BenchOptions {
        family: "forest,walls".to_string(),
        seeds: 3,
        first_seed: 7,
        planners: Some(vec!["follow".to_string(), "apf".to_string()]),
        speeds: vec![5.0, 10.0],
        out: out.to_path_buf(),
        jobs: Some(2),
        quiet: true,
        shard,
        shield: false,
        // Two profiles, so that the parts and the merge carry the faults too.
        faults: vec![FaultProfile::Nominal, FaultProfile::Harsh],
    }
}

/// `runs.csv` without the timing columns (the planner step's p99 and the wall time).
fn runs_without_timings(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("runs.csv")).expect("runs.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let skip: Vec<usize> = ["planner_step_us_p99", "wall_s"]
        .iter()
        .map(|c| header.iter().position(|h| h == c).expect("column"))
        .collect();
    lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !skip.contains(i))
                .map(|(_, c)| c)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

#[test]
fn three_shards_merged_in_any_order_equal_the_unsharded_run_and_bad_parts_are_refused() {
    let whole = temp_dir("whole");
    run_bench(&sweep(&whole, None)).expect("unsharded");
    let parts: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let dir = temp_dir(&format!("part{k}"));
            let r = run_bench(&sweep(&dir, Some(Shard { index: k, count: 3 }))).expect("shard");
            // 2 families x 3 seeds x 2 speeds x 2 fault profiles x 2 planners
            // = 48 runs, 16 per part
            assert_eq!(r.records.len(), 16);
            dir
        })
        .collect();
    let merged = temp_dir("merged");
    let order = [parts[2].clone(), parts[0].clone(), parts[1].clone()];
    let report = merge_parts(&order, &merged, true).expect("merge");
    assert_eq!(report.records.len(), 48);
    assert_eq!(runs_without_timings(&merged), runs_without_timings(&whole));
    for f in [
        "summary.json",
        "summary.md",
        "failures.json",
        "success_vs_speed.svg",
    ] {
        assert!(merged.join(f).is_file(), "{f}");
    }
    // The success rates of every row agree.
    let rates = |d: &Path| -> Vec<(String, String, String, f64, Option<f64>)> {
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).expect("json"))
                .expect("json");
        v.as_array()
            .expect("rows")
            .iter()
            .map(|r| {
                (
                    r["family"].as_str().unwrap_or("").to_string(),
                    r["planner"].as_str().unwrap_or("").to_string(),
                    r["faults"].as_str().unwrap_or("").to_string(),
                    r["speed_mps"].as_f64().unwrap_or(0.0),
                    r["success_rate"].as_f64(),
                )
            })
            .collect()
    };
    assert_eq!(rates(&merged), rates(&whole));
    assert_eq!(
        rates(&whole).iter().filter(|r| r.2 == "harsh").count(),
        8,
        "rows of each profile: 2 families x 2 planners x 2 speeds"
    );

    let missing = merge_parts(&parts[..2], &temp_dir("m2"), true).expect_err("a part missing");
    assert!(missing.to_string().contains("missing"), "{missing}");
    let doubled = merge_parts(
        &[
            parts[0].clone(),
            parts[1].clone(),
            parts[1].clone(),
            parts[2].clone(),
        ],
        &temp_dir("m3"),
        true,
    )
    .expect_err("a part twice");
    assert!(doubled.to_string().contains("twice"), "{doubled}");
    let other = temp_dir("other");
    let mut o = sweep(&other, Some(Shard { index: 1, count: 3 }));
    o.seeds = 2;
    run_bench(&o).expect("other sweep");
    let mixed = merge_parts(
        &[other, parts[1].clone(), parts[2].clone()],
        &temp_dir("m4"),
        true,
    )
    .expect_err("another sweep");
    assert!(mixed.to_string().contains("another sweep"), "{mixed}");
    let not_a_part =
        merge_parts(std::slice::from_ref(&whole), &temp_dir("m5"), true).expect_err("no part.json");
    assert!(not_a_part.to_string().contains("part.json"), "{not_a_part}");
}
