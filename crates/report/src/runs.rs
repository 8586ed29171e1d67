//! Running every [`RunSpec`] in parallel (rayon) with a progress bar (indicatif).

use std::path::{Path, PathBuf};
use std::time::Instant;

use escapefield_eval::{compute_metrics, write_run_outputs, Metrics, RunLog};
use escapefield_scenario::Scenario;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::error::ReportError;
use crate::experiments::RunSpec;

/// One finished run.
#[derive(Debug, Clone)]
pub struct PaperRun {
    /// What was run.
    pub spec: RunSpec,
    /// Its log (which holds the scenario flown, the variant applied).
    pub log: RunLog,
    /// Its metrics.
    pub metrics: Metrics,
    /// Where its `metrics.json`, `trajectory.csv` and figures were written, if they were.
    pub dir: Option<PathBuf>,
    /// Wall time of the simulation, s.
    pub wall_s: f64,
}

impl PaperRun {
    /// The scenario flown.
    pub fn scenario(&self) -> &Scenario {
        &self.log.scenario
    }
}

/// Where the paper's scenario files come from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScenarioSource {
    /// The copies built into the program (`scenarios/paper/` at build time).
    BuiltIn,
    /// `<dir>/<file>.toml`.
    Dir(std::path::PathBuf),
}

/// Loads a run's scenario from `source` with its variant applied.
pub fn load_scenario(spec: &RunSpec, source: &ScenarioSource) -> Result<Scenario, ReportError> {
    let scenario = match source {
        ScenarioSource::Dir(dir) => {
            escapefield_scenario::load(&dir.join(format!("{}.toml", spec.file)))?
        }
        ScenarioSource::BuiltIn => {
            let name = format!("scenarios/paper/{}.toml (built in)", spec.file);
            let text = crate::builtin_scenario(spec.file).ok_or_else(|| {
                ReportError::Scenario(escapefield_scenario::ScenarioError {
                    file: name.clone(),
                    line: 1,
                    column: 1,
                    key: String::new(),
                    message: "no such built-in scenario".into(),
                })
            })?;
            escapefield_scenario::parse_str(text, &name)?
        }
    };
    Ok(spec.variant.apply(scenario))
}

/// Flies one run; writes its outputs to `runs_dir/<file>[-still]/<planner>/` when given.
pub fn fly(
    spec: &RunSpec,
    scenarios_dir: &ScenarioSource,
    runs_dir: Option<&Path>,
) -> Result<PaperRun, ReportError> {
    let scenario = load_scenario(spec, scenarios_dir)?;
    let start = Instant::now();
    let log = escapefield_sim::run(&scenario, spec.planner)?;
    let wall_s = start.elapsed().as_secs_f64();
    let (metrics, dir) = match runs_dir {
        Some(root) => {
            let dir = root.join(spec.key());
            (write_run_outputs(&log, &dir)?, Some(dir))
        }
        None => (compute_metrics(&log), None),
    };
    Ok(PaperRun {
        spec: *spec,
        log,
        metrics,
        dir,
        wall_s,
    })
}

/// A progress bar of `len` steps, or a hidden one.
pub(crate) fn progress_bar(len: usize, show: bool, what: &str) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    if let Ok(style) = ProgressStyle::with_template("{msg:<10} [{bar:30}] {pos}/{len} {elapsed}") {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message(what.to_string());
    bar
}

/// Flies every run in parallel, in the order given; the first error stops the batch.
pub fn fly_all(
    specs: &[RunSpec],
    scenarios_dir: &ScenarioSource,
    runs_dir: Option<&Path>,
    progress: bool,
) -> Result<Vec<PaperRun>, ReportError> {
    let bar = progress_bar(specs.len(), progress, "runs");
    let runs = specs
        .par_iter()
        .map(|spec| {
            let run = fly(spec, scenarios_dir, runs_dir);
            bar.inc(1);
            run
        })
        .collect::<Result<Vec<_>, _>>();
    bar.finish();
    runs
}

/// The finished runs, looked up by file, variant and planner.
#[derive(Debug, Clone)]
pub struct Runs(pub Vec<PaperRun>);

impl Runs {
    /// The run of `spec`.
    pub fn get(&self, spec: &RunSpec) -> Result<&PaperRun, ReportError> {
        self.0
            .iter()
            .find(|r| {
                r.spec.file == spec.file
                    && r.spec.variant == spec.variant
                    && r.spec.planner == spec.planner
            })
            .ok_or_else(|| ReportError::MissingRun {
                scenario: format!("{}{}", spec.file, spec.variant.suffix()),
                planner: spec.planner.name().to_string(),
            })
    }
}
