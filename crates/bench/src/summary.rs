//! The rows of `summary.json`, one per planner x family x speed, and
//! `summary.md`.
//!
//! Counting: `runs` is every run of the row; runs in scenes set apart (no
//! planner could keep within 50 m of the follow point) are `excluded_runs`;
//! runs whose simulation diverged (a NaN or infinite state: a failure of the
//! simulation, not an outcome of the flight) are `diverged_runs`, whatever
//! their scene; the others are
//! `counted_runs = successes + collisions + gme_lost_runs`, and the three
//! rates are shares of `counted_runs` (they add up to 1), so
//! `runs = counted_runs + excluded_runs + diverged_runs`.
//! Clearance is taken over the counted runs; path excess, jerk and
//! oscillations over the successful ones (a run cut short by a collision has
//! no comparable path).

use std::collections::BTreeMap;
use std::fmt::Write;

use serde::Serialize;

use crate::evaluate::{Outcome, RunRecord};
use crate::stats::StepHistogram;
use escapefield_eval::stats::{median, percentile};

/// One row of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryRow {
    /// The planner's name.
    pub planner: String,
    /// The fault profile of the row's runs (`nominal`, `degraded`, `harsh`).
    pub faults: String,
    /// The family's name.
    pub family: String,
    /// The GME's (top) speed, m/s.
    pub speed_mps: f64,
    /// Runs in the row.
    pub runs: usize,
    /// Runs in scenes set apart.
    pub excluded_runs: usize,
    /// Runs counted in the rates (`runs - excluded_runs - diverged_runs`).
    pub counted_runs: usize,
    /// Counted runs that succeeded.
    pub successes: usize,
    /// Counted runs that ended in a collision.
    pub collisions: usize,
    /// Counted runs without collision that lost the GME.
    pub gme_lost_runs: usize,
    /// Runs whose simulation diverged (counted apart, in no rate).
    pub diverged_runs: usize,
    /// `successes / counted_runs` (`null` without counted runs).
    pub success_rate: Option<f64>,
    /// `collisions / counted_runs`.
    pub collision_rate: Option<f64>,
    /// `gme_lost_runs / counted_runs`.
    pub gme_lost_rate: Option<f64>,
    /// `excluded_runs / runs`.
    pub excluded_rate: Option<f64>,
    /// 5th percentile of the runs' smallest clearance, m.
    pub min_clearance_m_p05: Option<f64>,
    /// Median of the runs' smallest clearance, m.
    pub min_clearance_m_median: Option<f64>,
    /// Median path excess over the offline optimum per obstacle encounter, m (successful runs).
    pub path_excess_m_median: Option<f64>,
    /// Median of the whole run's path excess, m (successful runs).
    pub path_excess_total_m_median: Option<f64>,
    /// Median RMS jerk, m/s^3 (successful runs).
    pub jerk_rms_mps3_median: Option<f64>,
    /// Median number of velocity reversals (successful runs).
    pub oscillations_median: Option<f64>,
    /// 99th percentile of all planner steps of the row's runs, µs.
    pub planner_step_us_p99: Option<f64>,
    /// Median of all planner steps of the row's runs, µs.
    pub planner_step_us_median: Option<f64>,
    /// Median CPU time (on the step's thread) of all planner steps of the
    /// row's runs, µs: what a step costs whatever else the machine runs.
    pub planner_cpu_us_median: Option<f64>,
    /// 99th percentile of the steps' CPU time, µs.
    pub planner_cpu_us_p99: Option<f64>,
    /// Largest step CPU time (the top bin of the pooled histogram, within 5 %), µs.
    pub planner_cpu_us_max: Option<f64>,
    /// Simulated time of the row's runs, s.
    pub sim_s: f64,
    /// Wall time of the row's runs (summed over threads), s.
    pub wall_s: f64,
    /// Collisions per cause ([`crate::faults::collision_cause`]).
    pub collision_causes: BTreeMap<String, usize>,
    /// Runs in which a failsafe should have acted and did not at some step.
    pub failsafe_miss_runs: usize,
}

impl SummaryRow {
    /// The planner with its fault profile (`escape`, `escape@harsh`).
    pub fn label(&self) -> String {
        crate::evaluate::label(&self.planner, &self.faults)
    }
}

fn share(n: usize, of: usize) -> Option<f64> {
    (of > 0).then(|| n as f64 / of as f64)
}

/// The row of a group of runs (all of one planner, family, speed and fault
/// profile; the profile is the runs' own).
pub fn row_of(planner: &str, family: &str, speed_mps: f64, runs: &[&RunRecord]) -> SummaryRow {
    let mut collision_causes = BTreeMap::new();
    for r in runs
        .iter()
        .filter(|r| r.outcome == Outcome::Collision && !r.excluded)
    {
        let cause = r
            .collision_cause
            .clone()
            .unwrap_or_else(|| "unknown".into());
        *collision_causes.entry(cause).or_insert(0) += 1;
    }
    let failsafe_miss_runs = runs.iter().filter(|r| r.failsafe_misses > 0).count();
    let diverged_runs = runs
        .iter()
        .filter(|r| r.outcome == Outcome::Diverged)
        .count();
    let counted: Vec<&&RunRecord> = runs
        .iter()
        .filter(|r| !r.excluded && r.outcome != Outcome::Diverged)
        .collect();
    let count = |o: Outcome| counted.iter().filter(|r| r.outcome == o).count();
    let (successes, collisions, lost) = (
        count(Outcome::Success),
        count(Outcome::Collision),
        count(Outcome::GmeLost),
    );
    let ok: Vec<&&&RunRecord> = counted
        .iter()
        .filter(|r| r.outcome == Outcome::Success)
        .collect();
    let clearances: Vec<f64> = counted.iter().filter_map(|r| r.min_clearance_m).collect();
    let excess: Vec<f64> = ok
        .iter()
        .filter_map(|r| r.path_excess_per_encounter_m)
        .collect();
    let excess_total: Vec<f64> = ok.iter().filter_map(|r| r.path_excess_m).collect();
    let jerk: Vec<f64> = ok.iter().map(|r| r.jerk_rms_mps3).collect();
    let osc: Vec<f64> = ok.iter().map(|r| f64::from(r.oscillations)).collect();
    let (mut steps, mut cpu_steps) = (StepHistogram::default(), StepHistogram::default());
    for r in runs {
        steps.merge(&r.steps);
        cpu_steps.merge(&r.cpu_steps);
    }
    let excluded_runs = runs.len() - counted.len() - diverged_runs;
    SummaryRow {
        planner: planner.to_string(),
        faults: runs
            .first()
            .map_or_else(|| "nominal".to_string(), |r| r.faults.clone()),
        family: family.to_string(),
        speed_mps,
        runs: runs.len(),
        excluded_runs,
        counted_runs: counted.len(),
        successes,
        collisions,
        gme_lost_runs: lost,
        diverged_runs,
        success_rate: share(successes, counted.len()),
        collision_rate: share(collisions, counted.len()),
        gme_lost_rate: share(lost, counted.len()),
        excluded_rate: share(excluded_runs, runs.len()),
        min_clearance_m_p05: percentile(&clearances, 5.0),
        min_clearance_m_median: median(&clearances),
        path_excess_m_median: median(&excess),
        path_excess_total_m_median: median(&excess_total),
        jerk_rms_mps3_median: median(&jerk),
        oscillations_median: median(&osc),
        planner_step_us_p99: steps.percentile_us(99.0),
        planner_step_us_median: steps.percentile_us(50.0),
        planner_cpu_us_median: cpu_steps.percentile_us(50.0),
        planner_cpu_us_p99: cpu_steps.percentile_us(99.0),
        planner_cpu_us_max: cpu_steps.percentile_us(100.0),
        sim_s: runs.iter().map(|r| r.sim_s).sum(),
        wall_s: runs.iter().map(|r| r.wall_s).sum(),
        collision_causes,
        failsafe_miss_runs,
    }
}

/// Speeds as map keys (exact for the speeds used: multiples of 1e-6 m/s).
fn speed_key(v: f64) -> i64 {
    (v * 1e6).round() as i64
}

/// The rows of `records`, ordered by family, planner (in `planners` order) and speed.
pub fn summarize(records: &[RunRecord], families: &[&str], planners: &[&str]) -> Vec<SummaryRow> {
    let mut groups: BTreeMap<(usize, usize, i64), Vec<&RunRecord>> = BTreeMap::new();
    for r in records {
        let (Some(f), Some(p)) = (
            families.iter().position(|f| *f == r.family),
            planners.iter().position(|p| *p == r.label()),
        ) else {
            continue;
        };
        groups
            .entry((f, p, speed_key(r.speed_mps)))
            .or_default()
            .push(r);
    }
    groups
        .into_iter()
        .map(|((f, _, _), runs)| row_of(&runs[0].planner, families[f], runs[0].speed_mps, &runs))
        .collect()
}

/// Failed runs listed per planner in `summary.md` (all are in `failures.json`).
const MAX_LISTED: usize = 40;

/// A rate as a percentage with one decimal, or "-".
fn pct(x: Option<f64>) -> String {
    x.map_or("-".to_string(), |v| format!("{:.1} %", 100.0 * v))
}

/// A number with `d` decimals, or "-".
fn num(x: Option<f64>, d: usize) -> String {
    match x {
        Some(v) if v.abs() < 0.5 * 10f64.powi(-(d as i32)) => format!("{:.*}", d, 0.0),
        Some(v) => format!("{v:.d$}"),
        None => "-".to_string(),
    }
}

/// What `summary.md` says about how the runs were made.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The command line that reproduces the runs.
    pub command: String,
    /// Seeds per family.
    pub seeds: u64,
    /// Total runs.
    pub runs: usize,
    /// Wall time of the whole benchmark, s.
    pub wall_s: f64,
    /// Threads used.
    pub threads: usize,
    /// The machine.
    pub machine: String,
    /// Scenes set apart, as (family, seed, speed).
    pub excluded_scenes: Vec<(String, u64, f64)>,
    /// Failed runs, as (planner, family, seed, speed, outcome, file).
    pub failures: Vec<(String, String, u64, f64, String, String)>,
}

/// `summary.md`: the success rates per family (planner x speed), the full
/// rows, the figures and the failed runs.
pub fn markdown(rows: &[SummaryRow], info: &RunInfo) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Benchmark summary\n");
    let _ = writeln!(
        s,
        "`{}`: {} runs ({} seeds per family) in {:.0} s on {} threads ({}).\n",
        info.command, info.runs, info.seeds, info.wall_s, info.threads, info.machine
    );
    let _ = writeln!(
        s,
        "Success: no collision and the GME kept (never more than 50 m from the follow point from 20 s after the climb on). \
         Rates are over the runs counted; scenes no planner could fly within 50 m of the follow point are set apart. \
         Path excess: the length flown from the start after the climb to the end, less the offline shortest path keeping d0, \
         per obstacle encounter (successful runs).\n"
    );
    let mut speeds: Vec<f64> = rows.iter().map(|r| r.speed_mps).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    let mut families: Vec<&str> = Vec::new();
    for r in rows {
        if !families.contains(&r.family.as_str()) {
            families.push(&r.family);
        }
    }
    let _ = writeln!(s, "## Success rate\n");
    let head: Vec<String> = speeds.iter().map(|v| format!("{v} m/s")).collect();
    for fam in &families {
        let _ = writeln!(s, "### {fam}\n");
        let _ = writeln!(
            s,
            "| planner | {} | path excess per encounter, m (median) |",
            head.join(" | ")
        );
        let _ = writeln!(s, "|---|{}---|", "---|".repeat(speeds.len()));
        let mut planners: Vec<String> = Vec::new();
        for r in rows.iter().filter(|r| r.family == *fam) {
            if !planners.contains(&r.label()) {
                planners.push(r.label());
            }
        }
        for p in &planners {
            let cells: Vec<String> = speeds
                .iter()
                .map(|v| {
                    rows.iter()
                        .find(|r| r.family == *fam && r.label() == *p && r.speed_mps == *v)
                        .map_or("-".to_string(), |r| {
                            format!(
                                "{} ({}/{})",
                                pct(r.success_rate),
                                r.successes,
                                r.counted_runs
                            )
                        })
                })
                .collect();
            let ex: Vec<String> = speeds
                .iter()
                .map(|v| {
                    rows.iter()
                        .find(|r| r.family == *fam && r.label() == *p && r.speed_mps == *v)
                        .map_or("-".to_string(), |r| num(r.path_excess_m_median, 2))
                })
                .collect();
            let _ = writeln!(s, "| {p} | {} | {} |", cells.join(" | "), ex.join(" / "));
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "![success rate against speed](success_vs_speed.svg)\n");
    let _ = writeln!(s, "![smallest clearance per run](clearance.svg)\n");
    let _ = writeln!(s, "## All rows\n");
    let _ = writeln!(
        s,
        "| family | planner | speed m/s | runs | excl. | success | collision | lost | clearance p05 m | excess/enc. m | jerk m/s³ | osc. | step p99 µs |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.family,
            r.label(),
            r.speed_mps,
            r.runs,
            r.excluded_runs,
            pct(r.success_rate),
            pct(r.collision_rate),
            pct(r.gme_lost_rate),
            num(r.min_clearance_m_p05, 2),
            num(r.path_excess_m_median, 2),
            num(r.jerk_rms_mps3_median, 2),
            num(r.oscillations_median, 1),
            num(r.planner_step_us_p99, 0),
        );
    }
    let _ = writeln!(s);
    let diverged: usize = rows.iter().map(|r| r.diverged_runs).sum();
    if diverged > 0 {
        let _ = writeln!(
            s,
            "**{diverged} runs diverged** (the simulation's state went NaN or infinite: a failure of the \
             simulation, counted in no rate; listed with outcome `diverged` under Failed runs).\n"
        );
    }
    if rows.iter().any(|r| r.faults != "nominal") {
        let _ = writeln!(s, "## Collisions by cause\n");
        let _ = writeln!(
            s,
            "What each collision is put down to (`crates/bench/src/faults.rs`): `failsafe-missed` (a failsafe that should have acted \
             before it did not), `sensor-outage` and `gme-outage` (during one or up to 3 s after), `mover`, `ground`, \
             `still-obstacle` (under the run's noise, loss and wind). Failsafe misses: runs with a step at which a failsafe \
             should have acted and did not.\n"
        );
        let _ = writeln!(
            s,
            "| family | planner | speed m/s | collisions | failsafe-missed | sensor-outage | gme-outage | mover | ground | still-obstacle | failsafe misses (runs) |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
        for r in rows {
            let c = |k: &str| r.collision_causes.get(k).copied().unwrap_or(0);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                r.family,
                r.label(),
                r.speed_mps,
                r.collisions,
                c("failsafe-missed"),
                c("sensor-outage"),
                c("gme-outage"),
                c("mover"),
                c("ground"),
                c("still-obstacle"),
                r.failsafe_miss_runs,
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Scenes set apart\n");
    if info.excluded_scenes.is_empty() {
        let _ = writeln!(s, "None.\n");
    } else {
        for (f, seed, v) in &info.excluded_scenes {
            let _ = writeln!(s, "- {f} seed {seed} at {v} m/s");
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "## Failed runs\n");
    let _ = writeln!(
        s,
        "Each is replayed by `escapefield run FILE --planner NAME` (files under `failures/`).\n"
    );
    if info.failures.is_empty() {
        let _ = writeln!(s, "None.");
    } else {
        let mut planners: Vec<&str> = Vec::new();
        for f in &info.failures {
            if !planners.contains(&f.0.as_str()) {
                planners.push(&f.0);
            }
        }
        for p in planners {
            let mine: Vec<_> = info.failures.iter().filter(|f| f.0 == p).collect();
            let _ = writeln!(
                s,
                "### {p}: {} failed runs
",
                mine.len()
            );
            let _ = writeln!(s, "| family | seed | speed m/s | outcome | file |");
            let _ = writeln!(s, "|---|---|---|---|---|");
            for (_, f, seed, v, o, file) in mine.iter().take(MAX_LISTED) {
                let _ = writeln!(s, "| {f} | {seed} | {v} | {o} | `{file}` |");
            }
            if mine.len() > MAX_LISTED {
                let _ = writeln!(
                    s,
                    "\n... and {} more (all in `failures.json`).",
                    mine.len() - MAX_LISTED
                );
            }
            let _ = writeln!(s);
        }
    }
    s
}
