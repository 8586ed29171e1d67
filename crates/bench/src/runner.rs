//! `escapefield bench`: generates the scenes, runs every planner on every
//! scene at every speed in parallel (rayon, all cores by default) with a
//! progress bar and an estimate of the time left (indicatif, weighted by the
//! simulated time of the runs), and writes the summary, the figures and the
//! replayable scenario files of the failed runs.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
use escapefield_scenario::{to_toml_string, Scenario};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use crate::charts::{self, ChartError};
use crate::evaluate::{evaluate, Outcome, RunRecord, SceneFacts};
use crate::examples;
use crate::exclusion::optimum_lag;
use crate::faults::FaultProfile;
use crate::generate::{fmt_speed, generate, BenchScene, Family, GenError};
use crate::shard::{write_part, Shard};
use crate::summary::{markdown, summarize, RunInfo, SummaryRow};

/// The settings of `escapefield bench` (the binary's command line fills them).
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    /// Scenario family: forest, walls, pairs, intruders, routes, mixed, streets, or all.
    pub family: String,
    /// Seeds per family (seeds FIRST_SEED .. FIRST_SEED + N - 1).
    pub seeds: u64,
    /// The first seed.
    pub first_seed: u64,
    /// Planners, comma-separated (default: every planner but `follow`);
    /// `NAME:bare` flies one without the braking guarantee under `--shield`.
    pub planners: Option<Vec<String>>,
    /// GME speeds (for `routes`, the top of the speed profile), m/s, comma-separated.
    pub speeds: Vec<f64>,
    /// Output folder.
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    pub jobs: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
    /// Run only this part of the sweep and write a part folder for
    /// [`crate::shard::merge_parts`] (`--shard K/N`).
    pub shard: Option<Shard>,
    /// Fly every planner under the braking guarantee (`[shield] enabled =
    /// true` in every scene; `--shield`).
    pub shield: bool,
    /// The fault profiles to fly every scene under (`--faults`; default `nominal`).
    pub faults: Vec<FaultProfile>,
}

impl Default for BenchOptions {
    fn default() -> Self {
        BenchOptions {
            family: "all".to_string(),
            seeds: 20,
            first_seed: 0,
            planners: None,
            speeds: vec![5.0, 10.0, 15.0, 20.0],
            out: PathBuf::from("out/bench"),
            jobs: None,
            quiet: false,
            shard: None,
            shield: false,
            faults: vec![FaultProfile::Nominal],
        }
    }
}

impl BenchOptions {
    /// The families asked for.
    pub fn families(&self) -> Result<Vec<Family>, BenchError> {
        if self.family == "all" {
            return Ok(Family::ALL.to_vec());
        }
        self.family
            .split(',')
            .map(|n| {
                Family::from_name(n.trim()).ok_or_else(|| BenchError::UnknownFamily(n.to_string()))
            })
            .collect()
    }

    /// The rows' planner labels, in order: each planner under each fault
    /// profile (`escape`, `escape@harsh`, ...).
    pub fn labels(&self, planners: &[PlannerChoice]) -> Vec<String> {
        planners
            .iter()
            .flat_map(|p| {
                self.faults
                    .iter()
                    .map(move |f| crate::evaluate::label(&p.name(), f.name()))
            })
            .collect()
    }

    /// The planners asked for.
    pub fn planner_kinds(&self) -> Result<Vec<PlannerChoice>, BenchError> {
        match &self.planners {
            None => Ok(PlannerKind::ALL
                .iter()
                .copied()
                .filter(|k| *k != PlannerKind::Follow)
                .map(PlannerChoice::from)
                .collect()),
            Some(names) => names
                .iter()
                .map(|n| {
                    PlannerChoice::from_name(n.trim())
                        .ok_or_else(|| BenchError::UnknownPlanner(n.to_string()))
                })
                .collect(),
        }
    }

    /// The command line that reproduces these arguments.
    pub fn command(&self, planners: &[PlannerChoice]) -> String {
        let names: Vec<String> = planners.iter().map(|p| p.name()).collect();
        let speeds: Vec<String> = self.speeds.iter().map(|v| fmt_speed(*v)).collect();
        let mut c = format!(
            "escapefield bench --family {} --seeds {}",
            self.family, self.seeds
        );
        if self.first_seed != 0 {
            c += &format!(" --first-seed {}", self.first_seed);
        }
        if self.shield {
            c += " --shield";
        }
        if self.faults != [FaultProfile::Nominal] {
            let names: Vec<&str> = self.faults.iter().map(|f| f.name()).collect();
            c += &format!(" --faults {}", names.join(","));
        }
        c += &format!(
            " --planners {} --speeds {} --out {}",
            names.join(","),
            speeds.join(","),
            self.out.display()
        );
        c
    }
}

/// Why the benchmark could not run or write its results.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// `--family` names no family.
    #[error("unknown family `{0}` (forest, walls, pairs, intruders, routes, mixed, streets, all)")]
    UnknownFamily(String),
    /// `--planners` names no planner.
    #[error("unknown planner `{0}` (see `escapefield planners`)")]
    UnknownPlanner(String),
    /// Bad numbers in the arguments.
    #[error("{0}")]
    BadArgs(String),
    /// A scene could not be generated.
    #[error(transparent)]
    Generate(#[from] GenError),
    /// A run could not start.
    #[error(transparent)]
    Sim(#[from] escapefield_sim::SimError),
    /// A file could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// JSON could not be written.
    #[error("{0}")]
    Json(#[from] serde_json::Error),
    /// A summary figure could not be drawn.
    #[error(transparent)]
    Chart(#[from] ChartError),
    /// An example figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] escapefield_eval::EvalError),
    /// The thread pool could not be built.
    #[error("thread pool: {0}")]
    Threads(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// What a benchmark produced.
#[derive(Debug, Clone)]
pub struct BenchReport {
    /// The summary rows.
    pub rows: Vec<SummaryRow>,
    /// Every run.
    pub records: Vec<RunRecord>,
    /// Wall time of the whole benchmark, s.
    pub wall_s: f64,
    /// Threads used.
    pub threads: usize,
    /// Where it was written.
    pub out: PathBuf,
}

impl BenchReport {
    /// A short text for the terminal: success rates per family, planner and speed.
    pub fn text(&self) -> String {
        let mut s = format!(
            "{} runs in {:.0} s on {} threads; written to {}\n",
            self.records.len(),
            self.wall_s,
            self.threads,
            self.out.display()
        );
        let mut last = String::new();
        for r in &self.rows {
            let head = format!("{} {}", r.family, r.label());
            if head != last {
                s += &format!("\n  {:<10} {:<11}", r.family, r.label());
                last = head;
            }
            let rate = r
                .success_rate
                .map_or("-".to_string(), |x| format!("{:.1}%", 100.0 * x));
            s += &format!("  {}m/s {:>6}", fmt_speed(r.speed_mps), rate);
        }
        s.push('\n');
        s
    }
}

/// One failed run as `failures.json` lists it.
#[derive(Debug, Clone, Serialize)]
struct FailureEntry {
    planner: String,
    faults: String,
    family: String,
    seed: u64,
    speed_mps: f64,
    outcome: Outcome,
    collision_cause: Option<String>,
    excluded: bool,
    scenario_file: String,
    replay: String,
}

/// A scene at one speed, ready to run.
struct Case {
    scene: usize,
    speed_mps: f64,
    faults: FaultProfile,
    scenario: Scenario,
    excluded: bool,
}

/// Writes a progress line to stderr if the last one is 30 s old.
fn log_progress(pb: &ProgressBar, last: &Mutex<Instant>, done: usize, total: usize) {
    let Ok(mut t) = last.lock() else {
        return;
    };
    if t.elapsed().as_secs_f64() < LOG_EVERY_S {
        return;
    }
    *t = Instant::now();
    let share = pb.position() as f64 / pb.length().unwrap_or(1).max(1) as f64;
    eprintln!(
        "runs: {done}/{total} ({:.0} % of the simulated time), {:.0} s elapsed, about {:.0} s left",
        100.0 * share,
        pb.elapsed().as_secs_f64(),
        pb.eta().as_secs_f64()
    );
}

/// Seconds between progress lines when there is no terminal.
const LOG_EVERY_S: f64 = 30.0;

fn progress(len: u64, quiet: bool, prefix: &str) -> ProgressBar {
    let pb = if quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(len), ProgressDrawTarget::stderr())
    };
    if let Ok(style) = ProgressStyle::with_template(
        "{prefix:>10} [{elapsed_precise}] {wide_bar} {percent:>3}% ETA {eta_precise} {msg}",
    ) {
        pb.set_style(style);
    }
    pb.set_prefix(prefix.to_string());
    pb
}

/// The machine, as `summary.md` names it: CPU model and logical cores.
pub fn machine_description() -> String {
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{model}, {cores} logical cores, {}", std::env::consts::OS)
}

/// Runs the benchmark of `args` and writes `summary.json`, `summary.md`,
/// `runs.csv`, `failures.json`, `failures/*.toml`, the figures
/// `success_vs_speed`, `clearance` and `examples/<family>` into `args.out`.
pub fn run_bench(args: &BenchOptions) -> Result<BenchReport, BenchError> {
    let families = args.families()?;
    let planners = args.planner_kinds()?;
    if args.seeds == 0 || args.speeds.is_empty() || planners.is_empty() || args.faults.is_empty() {
        return Err(BenchError::BadArgs(
            "need at least one seed, one speed, one planner and one fault profile".to_string(),
        ));
    }
    if let Some(v) = args
        .speeds
        .iter()
        .find(|v| !v.is_finite() || **v <= 0.0 || **v > 25.0)
    {
        return Err(BenchError::BadArgs(format!(
            "speed {v} m/s: speeds must lie in (0, 25] m/s"
        )));
    }
    let threads = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .max(1);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| BenchError::Threads(e.to_string()))?;
    std::fs::create_dir_all(&args.out).map_err(io(&args.out))?;
    let started = Instant::now();
    pool.install(|| run_in_pool(args, &families, &planners, threads, started))
}

fn run_in_pool(
    args: &BenchOptions,
    families: &[Family],
    planners: &[PlannerChoice],
    threads: usize,
    started: Instant,
) -> Result<BenchReport, BenchError> {
    // 0. the sweep's runs in their canonical order (family, seed, speed,
    // fault profile, planner); a shard keeps every N-th of them, from its K-th on
    let sweep: Vec<(Family, u64, f64, PlannerChoice, FaultProfile)> = families
        .iter()
        .flat_map(|&f| {
            (args.first_seed..args.first_seed + args.seeds).flat_map(move |seed| {
                args.speeds.iter().flat_map(move |&v| {
                    args.faults
                        .iter()
                        .flat_map(move |&fp| planners.iter().map(move |&p| (f, seed, v, p, fp)))
                })
            })
        })
        .collect();
    let mine: Vec<(Family, u64, f64, PlannerChoice, FaultProfile)> = sweep
        .into_iter()
        .enumerate()
        .filter(|(i, _)| args.shard.is_none_or(|sh| sh.holds(*i as u64)))
        .map(|(_, j)| j)
        .collect();

    // 1. scenes
    let mut keys: Vec<(Family, u64)> = mine.iter().map(|j| (j.0, j.1)).collect();
    keys.dedup();
    let pb = progress(keys.len() as u64, args.quiet, "scenes");
    let scenes: Vec<BenchScene> = keys
        .par_iter()
        .map(|&(f, s)| {
            let r = generate(f, s);
            pb.inc(1);
            r
        })
        .collect::<Result<_, _>>()?;
    pb.finish_and_clear();
    let scene_of = |f: Family, seed: u64| keys.iter().position(|k| *k == (f, seed));

    // 2. cases (scene x speed) and the scenes out of reach
    let mut pairs: Vec<(usize, f64, FaultProfile)> = mine
        .iter()
        .filter_map(|j| scene_of(j.0, j.1).map(|i| (i, j.2, j.4)))
        .collect();
    pairs.dedup();
    let cases: Vec<Case> = pairs
        .par_iter()
        .map(|&(i, v, fp)| {
            let mut scenario = scenes[i].scenario(v);
            scenario.shield.enabled = args.shield;
            // Set apart on the nominal scene: the faults do not move the optimum.
            let lag = optimum_lag(&scenario, &scenes[i].optimum.points_m);
            fp.apply(&mut scenario);
            Case {
                scene: i,
                speed_mps: v,
                faults: fp,
                scenario,
                excluded: lag.excluded,
            }
        })
        .collect();

    // 3. runs, longest first (for the load balance)
    let mut jobs: Vec<(usize, PlannerChoice)> = mine
        .iter()
        .filter_map(|j| {
            let scene = scene_of(j.0, j.1)?;
            let c = cases
                .iter()
                .position(|c| c.scene == scene && c.speed_mps == j.2 && c.faults == j.4)?;
            Some((c, j.3))
        })
        .collect();
    jobs.sort_by(|a, b| {
        cases[b.0]
            .scenario
            .duration_s
            .total_cmp(&cases[a.0].scenario.duration_s)
    });
    let total_sim: f64 = jobs.iter().map(|j| cases[j.0].scenario.duration_s).sum();
    let pb = progress(total_sim.ceil() as u64, args.quiet, "runs");
    let done = AtomicUsize::new(0);
    let n_jobs = jobs.len();
    // Without a terminal the bar is not drawn: a line every 30 s instead.
    let log_lines = !args.quiet && !std::io::stderr().is_terminal();
    let last_line = Mutex::new(Instant::now());
    let mut records: Vec<RunRecord> = jobs
        .par_iter()
        .map(|&(c, kind)| {
            let case = &cases[c];
            let scene = &scenes[case.scene];
            let t0 = Instant::now();
            let log = escapefield_sim::run(&case.scenario, kind)?;
            let wall_s = t0.elapsed().as_secs_f64();
            let facts = SceneFacts {
                family: scene.family.name(),
                seed: scene.seed,
                speed_mps: case.speed_mps,
                optimum_m: &scene.optimum.points_m,
                optimum_length_m: scene.optimum.length_m,
                encounters: scene.course.encounters,
                excluded: case.excluded,
                faults: case.faults.name(),
            };
            let rec = evaluate(&log, &facts, wall_s);
            pb.inc(case.scenario.duration_s.round() as u64);
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            pb.set_message(format!("{k}/{n_jobs} runs"));
            if log_lines {
                log_progress(&pb, &last_line, k, n_jobs);
            }
            Ok(rec)
        })
        .collect::<Result<_, BenchError>>()?;
    pb.finish_and_clear();

    // 4. failed runs: their scenario files
    let fail_dir = args.out.join("failures");
    let mut written = std::collections::BTreeSet::new();
    for (rec, &(c, _)) in records.iter_mut().zip(&jobs) {
        if rec.outcome == Outcome::Success {
            continue;
        }
        let sc = &cases[c].scenario;
        let rel = format!("failures/{}.toml", sc.name);
        if written.insert(rel.clone()) {
            std::fs::create_dir_all(&fail_dir).map_err(io(&fail_dir))?;
            let path = args.out.join(&rel);
            std::fs::write(&path, to_toml_string(sc)).map_err(io(&path))?;
        }
        rec.scenario_file = Some(rel);
    }
    let mut excluded_scenes: Vec<(String, u64, f64)> = cases
        .iter()
        .filter(|c| c.excluded)
        .map(|c| {
            let s = &scenes[c.scene];
            (s.family.name().to_string(), s.seed, c.speed_mps)
        })
        .collect();
    excluded_scenes.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.total_cmp(&b.2)));
    if let Some(shard) = args.shard {
        let wall_s = started.elapsed().as_secs_f64();
        write_part(
            args,
            shard,
            families,
            planners,
            &records,
            &excluded_scenes,
            wall_s,
            threads,
        )?;
        return Ok(BenchReport {
            rows: Vec::new(),
            records,
            wall_s,
            threads,
            out: args.out.clone(),
        });
    }
    let first_scenes: Vec<BenchScene> = families
        .iter()
        .filter_map(|f| scenes.iter().find(|s| s.family == *f).cloned())
        .collect();
    let wall_s = started.elapsed().as_secs_f64();
    write_outputs(
        args,
        families,
        planners,
        records,
        excluded_scenes,
        &first_scenes,
        wall_s,
        threads,
    )
}

/// Writes what a finished sweep gives (`summary.json`, `summary.md`,
/// `runs.csv`, `failures.json`, the figures and the examples) into `args.out`,
/// from its runs (whose failed runs' scenario files are already there), the
/// scenes out of reach and the first scene of each family.
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_outputs(
    args: &BenchOptions,
    families: &[Family],
    planners: &[PlannerChoice],
    mut records: Vec<RunRecord>,
    excluded_scenes: Vec<(String, u64, f64)>,
    first_scenes: &[BenchScene],
    wall_s: f64,
    threads: usize,
) -> Result<BenchReport, BenchError> {
    let mut failures: Vec<FailureEntry> = records
        .iter()
        .filter(|r| r.outcome != Outcome::Success)
        .filter_map(|r| {
            let rel = r.scenario_file.clone()?;
            Some(FailureEntry {
                planner: r.planner.clone(),
                faults: r.faults.clone(),
                family: r.family.clone(),
                seed: r.seed,
                speed_mps: r.speed_mps,
                outcome: r.outcome,
                collision_cause: r.collision_cause.clone(),
                excluded: r.excluded,
                replay: format!(
                    "escapefield run {} --planner {}",
                    args.out.join(&rel).display(),
                    r.planner
                ),
                scenario_file: rel,
            })
        })
        .collect();
    // Stable order: family, planner, speed, seed.
    let fam_names: Vec<&str> = families.iter().map(|f| f.name()).collect();
    let labels = args.labels(planners);
    let planner_names: Vec<&str> = labels.iter().map(String::as_str).collect();
    let order = |r: &RunRecord| {
        (
            fam_names.iter().position(|f| *f == r.family),
            planner_names.iter().position(|p| *p == r.label()),
            (r.speed_mps * 1e6).round() as i64,
            r.seed,
        )
    };
    records.sort_by_key(order);
    failures.sort_by_key(|f| {
        (
            planner_names
                .iter()
                .position(|p| *p == crate::evaluate::label(&f.planner, &f.faults)),
            fam_names.iter().position(|n| *n == f.family),
            (f.speed_mps * 1e6).round() as i64,
            f.seed,
        )
    });

    // 5. summary files
    let rows = summarize(&records, &fam_names, &planner_names);
    write_json(&args.out.join("summary.json"), &rows)?;
    write_json(&args.out.join("failures.json"), &failures)?;
    write_runs_csv(&args.out.join("runs.csv"), &records)?;
    let d0 = escapefield_scenario::DroneCfg::default().clearance_m;
    charts::write_success_vs_speed(&args.out, &rows, &fam_names, &planner_names)?;
    charts::write_clearance(&args.out, &records, &fam_names, &planner_names, d0)?;
    write_examples(args, first_scenes, families, planners)?;
    let info = RunInfo {
        command: args.command(planners),
        seeds: args.seeds,
        runs: records.len(),
        wall_s,
        threads,
        machine: machine_description(),
        excluded_scenes,
        failures: failures
            .iter()
            .map(|f| {
                (
                    crate::evaluate::label(&f.planner, &f.faults),
                    f.family.clone(),
                    f.seed,
                    f.speed_mps,
                    f.outcome.as_str().to_string(),
                    f.scenario_file.clone(),
                )
            })
            .collect(),
    };
    let md_path = args.out.join("summary.md");
    std::fs::write(&md_path, markdown(&rows, &info)).map_err(io(&md_path))?;
    Ok(BenchReport {
        rows,
        records,
        wall_s,
        threads,
        out: args.out.clone(),
    })
}

fn write_json<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), BenchError> {
    let text = serde_json::to_string_pretty(value)?;
    std::fs::write(path, text + "\n").map_err(io(path))
}

/// `runs.csv`: one line per run.
fn write_runs_csv(path: &Path, records: &[RunRecord]) -> Result<(), BenchError> {
    let opt = |x: Option<f64>| x.map_or(String::new(), |v| format!("{v:.4}"));
    let mut s = String::from(
        "planner,family,seed,speed_mps,outcome,excluded,min_clearance_m,collision_s,collision_with,path_length_m,path_excess_m,path_excess_per_encounter_m,encounters,jerk_rms_mps3,oscillations,planner_step_us_p99,sim_s,wall_s,scenario_file,faults,collision_cause,failsafe_misses\n",
    );
    for r in records {
        s += &format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{:.4},{},{:.1},{:.2},{:.4},{},{},{},{}\n",
            r.planner,
            r.family,
            r.seed,
            r.speed_mps,
            r.outcome.as_str(),
            r.excluded,
            opt(r.min_clearance_m),
            opt(r.collision_s),
            r.collision_with.as_deref().unwrap_or(""),
            opt(r.path_length_m),
            opt(r.path_excess_m),
            opt(r.path_excess_per_encounter_m),
            r.encounters,
            r.jerk_rms_mps3,
            r.oscillations,
            r.planner_step_us_p99,
            r.sim_s,
            r.wall_s,
            r.scenario_file.as_deref().unwrap_or(""),
            r.faults,
            r.collision_cause.as_deref().unwrap_or(""),
            r.failsafe_misses,
        );
    }
    std::fs::write(path, s).map_err(io(path))
}

/// `examples/<family>.svg|png`: the first seed of each family at 10 m/s (or
/// the first speed asked), with the path of `escape` (or the first planner).
fn write_examples(
    args: &BenchOptions,
    scenes: &[BenchScene],
    families: &[Family],
    planners: &[PlannerChoice],
) -> Result<(), BenchError> {
    let speed = if args.speeds.contains(&10.0) {
        10.0
    } else {
        args.speeds[0]
    };
    let kind = planners
        .iter()
        .copied()
        .find(|p| p.kind == PlannerKind::Escape)
        .unwrap_or(planners[0]);
    let dir = args.out.join("examples");
    for f in families {
        let Some(scene) = scenes.iter().find(|s| s.family == *f) else {
            continue;
        };
        let mut scenario = scene.scenario(speed);
        scenario.shield.enabled = args.shield;
        let log = escapefield_sim::run(&scenario, kind)?;
        let pts = log.rows.iter().map(|r| r.pos_m).collect();
        let label = format!("{} at {} m/s", kind.name(), fmt_speed(speed));
        let fig = examples::scene_figure(scene, speed, Some((&label, pts)));
        examples::write_top(&fig, &dir, f.name())?;
    }
    Ok(())
}
