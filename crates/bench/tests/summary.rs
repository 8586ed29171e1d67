//! The summary's rates add up, and `run_bench` writes what the command line promises.

use escapefield_bench::evaluate::{Outcome, RunRecord};
use escapefield_bench::stats::StepHistogram;
use escapefield_bench::summary::{row_of, summarize};
use escapefield_bench::{run_bench, BenchOptions};
use escapefield_eval::compute_metrics;
use escapefield_onboard::planner::PlannerKind;

fn record(outcome: Outcome, excluded: bool, clearance: f64, excess: Option<f64>) -> RunRecord {
    let (mut steps, mut cpu_steps) = (StepHistogram::default(), StepHistogram::default());
    for us in [50.0, 60.0, 70.0, 900.0] {
        steps.add(us);
        // The same steps' CPU time: less than their wall time.
        cpu_steps.add(us / 2.0);
    }
    RunRecord {
        planner: "escape".into(),
        faults: "nominal".into(),
        family: "walls".into(),
        seed: 0,
        speed_mps: 10.0,
        outcome,
        excluded,
        min_clearance_m: Some(clearance),
        collision_s: None,
        collision_with: None,
        collision_cause: None,
        failsafe_misses: 0,
        path_length_m: excess.map(|e| 300.0 + e),
        path_excess_m: excess,
        path_excess_per_encounter_m: excess.map(|e| e / 2.0),
        encounters: 2,
        jerk_rms_mps3: 1.0,
        oscillations: 2,
        planner_step_us_p99: 900.0,
        sim_s: 60.0,
        wall_s: 0.1,
        scenario_file: None,
        steps,
        cpu_steps,
    }
}

#[test]
fn rates_add_up_and_excluded_runs_are_counted_apart() {
    // 10 runs: 6 successes, 2 collisions, 1 GME lost, 1 in a scene set apart.
    let mut runs = Vec::new();
    for k in 0..6 {
        runs.push(record(
            Outcome::Success,
            false,
            1.0 + 0.1 * k as f64,
            Some(2.0 * k as f64),
        ));
    }
    runs.push(record(Outcome::Collision, false, -0.1, None));
    runs.push(record(Outcome::Collision, false, 0.0, None));
    runs.push(record(Outcome::GmeLost, false, 1.5, None));
    runs.push(record(Outcome::GmeLost, true, 1.5, None));
    let refs: Vec<&RunRecord> = runs.iter().collect();
    let row = row_of("escape", "walls", 10.0, &refs);
    assert_eq!(row.runs, 10);
    assert_eq!(row.excluded_runs, 1);
    assert_eq!(row.counted_runs, 9);
    assert_eq!(
        row.successes + row.collisions + row.gme_lost_runs,
        row.counted_runs
    );
    assert_eq!(
        (row.successes, row.collisions, row.gme_lost_runs),
        (6, 2, 1)
    );
    let total =
        row.success_rate.unwrap() + row.collision_rate.unwrap() + row.gme_lost_rate.unwrap();
    assert!((total - 1.0).abs() < 1e-12);
    assert!((row.success_rate.unwrap() - 6.0 / 9.0).abs() < 1e-12);
    assert!((row.excluded_rate.unwrap() - 0.1).abs() < 1e-12);
    // path excess over the successes only: per encounter 0, 1, 2, 3, 4, 5 m -> median 2.5 m
    assert!((row.path_excess_m_median.unwrap() - 2.5).abs() < 1e-12);
    assert!((row.path_excess_total_m_median.unwrap() - 5.0).abs() < 1e-12);
    // clearance over the 9 counted runs: sorted -0.1, 0, 1.0 ... 1.5; the 5th percentile
    // lies 0.4 of the way from -0.1 to 0 (rank 0.05 x 8 = 0.4)
    assert!((row.min_clearance_m_p05.unwrap() - (-0.06)).abs() < 1e-12);
    // pooled step times: 40 steps, p99 in the 900 us bin (within 5 %)
    let p99 = row.planner_step_us_p99.unwrap();
    assert!((p99 - 900.0).abs() < 45.0, "{p99}");
    // and their CPU times, pooled apart: median in the 30 us bin, the
    // largest in the 450 us one
    let cpu_median = row.planner_cpu_us_median.unwrap();
    let cpu_max = row.planner_cpu_us_max.unwrap();
    assert!((cpu_median - 30.0).abs() < 1.5, "{cpu_median}");
    assert!((cpu_max - 450.0).abs() < 22.5, "{cpu_max}");
}

#[test]
fn a_row_without_counted_runs_has_no_rates() {
    let runs = [record(Outcome::Success, true, 1.0, Some(1.0))];
    let refs: Vec<&RunRecord> = runs.iter().collect();
    let row = row_of("cp", "walls", 5.0, &refs);
    assert_eq!((row.runs, row.counted_runs, row.excluded_runs), (1, 0, 1));
    assert_eq!(row.success_rate, None);
    assert_eq!(row.path_excess_m_median, None);
}

#[test]
fn summarize_makes_one_row_per_planner_family_and_speed() {
    let mut runs = Vec::new();
    for (p, f, v) in [
        ("escape", "walls", 5.0),
        ("escape", "walls", 10.0),
        ("cp", "walls", 5.0),
        ("cp", "pairs", 5.0),
    ] {
        for _ in 0..3 {
            let mut r = record(Outcome::Success, false, 1.0, Some(1.0));
            r.planner = p.into();
            r.family = f.into();
            r.speed_mps = v;
            runs.push(r);
        }
    }
    let rows = summarize(&runs, &["walls", "pairs"], &["escape", "cp"]);
    assert_eq!(rows.len(), 4);
    assert!(rows.iter().all(|r| r.runs == 3));
    assert_eq!(rows[0].planner, "escape");
    assert_eq!(rows[3].family, "pairs");
}

#[test]
fn run_bench_writes_the_summary_and_replayable_failures() {
    let out = std::env::temp_dir().join(format!("escapefield-bench-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let args = BenchOptions {
        family: "intruders".into(),
        seeds: 2,
        planners: Some(vec!["escape".into(), "follow".into()]),
        speeds: vec![20.0],
        out: out.clone(),
        jobs: Some(2),
        quiet: true,
        ..BenchOptions::default()
    };
    let report = run_bench(&args).unwrap();
    assert_eq!(report.records.len(), 4);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let rows = json.as_array().unwrap();
    assert_eq!(rows.len(), 2); // escape and follow, one family, one speed
    for row in rows {
        for key in [
            "planner",
            "family",
            "speed_mps",
            "runs",
            "success_rate",
            "collision_rate",
            "gme_lost_rate",
            "min_clearance_m_p05",
            "path_excess_m_median",
            "jerk_rms_mps3_median",
            "oscillations_median",
            "planner_step_us_p99",
        ] {
            assert!(row.get(key).is_some(), "missing {key}");
        }
        let n = row["counted_runs"].as_u64().unwrap();
        let sum = row["successes"].as_u64().unwrap()
            + row["collisions"].as_u64().unwrap()
            + row["gme_lost_runs"].as_u64().unwrap();
        assert_eq!(sum, n);
        assert_eq!(
            n + row["excluded_runs"].as_u64().unwrap(),
            row["runs"].as_u64().unwrap()
        );
    }
    // Every failed run has its scenario file, which reads back and, flown
    // again, fails the same way. `follow` (no avoidance) at 20 m/s into the
    // intruders fails at least once, so that this is checked at all.
    let failures: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("failures.json")).unwrap()).unwrap();
    let failed: Vec<&RunRecord> = report
        .records
        .iter()
        .filter(|r| r.outcome != Outcome::Success)
        .collect();
    assert!(
        failed.iter().any(|r| r.planner == "follow"),
        "no failed run to replay: {:?}",
        report
            .records
            .iter()
            .map(|r| (&r.planner, r.seed, r.outcome))
            .collect::<Vec<_>>()
    );
    assert_eq!(failures.as_array().unwrap().len(), failed.len());
    for r in failed {
        let file = out.join(r.scenario_file.as_ref().unwrap());
        let sc = escapefield_scenario::load(&file).unwrap();
        assert_eq!(sc.seed, r.seed);
        let kind = PlannerKind::from_name(&r.planner).unwrap();
        let m = compute_metrics(&escapefield_sim::run(&sc, kind).unwrap());
        let replayed = if m.collided {
            Outcome::Collision
        } else if m.gme_lost {
            Outcome::GmeLost
        } else {
            Outcome::Success
        };
        assert_eq!(
            replayed,
            r.outcome,
            "{} seed {}: replayed {}",
            r.planner,
            r.seed,
            file.display()
        );
        assert_eq!(m.first_collision_s, r.collision_s, "{}", file.display());
    }
    for f in [
        "summary.md",
        "runs.csv",
        "success_vs_speed.svg",
        "clearance.png",
        "examples/intruders.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn diverged_runs_are_a_failure_of_their_own_kind_counted_in_no_rate() {
    let mut runs: Vec<RunRecord> = (0..3)
        .map(|_| record(Outcome::Success, false, 2.0, Some(1.0)))
        .collect();
    runs.push(record(Outcome::Collision, false, 0.0, None));
    runs.push(record(Outcome::Diverged, false, 1.0, None));
    runs.push(record(Outcome::Diverged, true, 1.0, None));
    let refs: Vec<&RunRecord> = runs.iter().collect();
    let row = row_of("escape", "walls", 10.0, &refs);
    assert_eq!(row.diverged_runs, 2);
    assert_eq!(row.excluded_runs, 0);
    assert_eq!((row.counted_runs, row.successes, row.collisions), (4, 3, 1));
    assert_eq!(
        row.counted_runs + row.excluded_runs + row.diverged_runs,
        row.runs
    );
    assert!((row.collision_rate.unwrap() - 0.25).abs() < 1e-12);
    assert_eq!(Outcome::Diverged.as_str(), "diverged");
}
