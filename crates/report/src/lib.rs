//! The paper reproduction (`escapefield paper`): every experiment of the
//! paper flown with every planner it
//! involves, in parallel, then the claims table, the figures like the paper's
//! Figs. 6 to 9 and the metrics tables, written as `report.md` and a
//! self-contained `report.html`.
//!
//! ```no_run
//! let report = escapefield_report::run_paper(std::path::Path::new("out/paper"), true).unwrap();
//! println!("{}", report.summary_text());
//! ```

#![warn(missing_docs)]

pub mod base64;
mod builtin;
pub mod claims;
pub mod doc;
pub mod error;
pub mod experiments;
pub mod figures;
pub mod fmt;
pub mod html;
pub mod markdown;
pub mod passage;
pub mod report;
pub mod runs;

use std::path::{Path, PathBuf};
use std::time::Instant;

pub use builtin::builtin_scenario;
pub use claims::{evaluate_claims, Claim, ClaimScope};
pub use error::ReportError;
pub use experiments::{paper_runs, ExperimentId, RunSpec, Variant};
pub use runs::{PaperRun, Runs, ScenarioSource};

use error::io_err;
use figures::FigureSet;

/// What `escapefield paper` does.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperOptions {
    /// Where the report goes (`report.html`, `report.md`, `figures/`, `runs/`).
    pub out_dir: PathBuf,
    /// Where the scenario files come from (the built-in copies by default).
    pub scenarios_dir: ScenarioSource,
    /// Show progress bars on the terminal.
    pub progress: bool,
}

/// The finished reproduction.
#[derive(Debug, Clone)]
pub struct PaperReport {
    /// Where it was written.
    pub out_dir: PathBuf,
    /// The runs.
    pub runs: Runs,
    /// The claims, in the paper's order.
    pub claims: Vec<Claim>,
    /// The figures written.
    pub figures: Vec<FigureSet>,
    /// `report.html`.
    pub report_html: PathBuf,
    /// `report.md`.
    pub report_md: PathBuf,
    /// Wall time of the runs, s.
    pub runs_wall_s: f64,
    /// Wall time of everything, s.
    pub total_wall_s: f64,
}

impl PaperReport {
    /// A few lines for the terminal: the tally, the claims not reproduced, where the report is.
    pub fn summary_text(&self) -> String {
        let (ok, n) = claims::tally(&self.claims, None);
        let (eok, en) = claims::tally(&self.claims, Some(ClaimScope::EscapeAlone));
        let (cok, cn) = claims::tally(&self.claims, Some(ClaimScope::Comparison));
        let mut out = format!(
            "{} runs in {:.1} s; {ok} of {n} claims reproduced ({eok} of {en} of the escape force \
             alone, {cok} of {cn} comparisons)\n",
            self.runs.0.len(),
            self.total_wall_s
        );
        for c in &self.claims {
            out.push_str(&format!(
                "  {:<5} {:<3} {}\n",
                c.id,
                if c.reproduced { "yes" } else { "NO" },
                c.title
            ));
        }
        out.push_str(&format!(
            "report: {} (and {})",
            self.report_html.display(),
            self.report_md.display()
        ));
        out
    }
}

/// Runs the reproduction with the built-in scenario files and writes the report to `out_dir`.
pub fn run_paper(out_dir: &Path, progress: bool) -> Result<PaperReport, ReportError> {
    run_paper_with(&PaperOptions {
        out_dir: out_dir.to_path_buf(),
        scenarios_dir: ScenarioSource::BuiltIn,
        progress,
    })
}

/// Runs the reproduction as `opts` say and writes the report.
pub fn run_paper_with(opts: &PaperOptions) -> Result<PaperReport, ReportError> {
    let start = Instant::now();
    let out = &opts.out_dir;
    std::fs::create_dir_all(out).map_err(io_err(out))?;
    let specs = paper_runs();
    let runs = Runs(runs::fly_all(
        &specs,
        &opts.scenarios_dir,
        Some(&out.join("runs")),
        opts.progress,
    )?);
    let runs_wall_s = start.elapsed().as_secs_f64();
    let claims = evaluate_claims(&runs)?;
    let figures = figures::write_figures(&runs, out, opts.progress)?;
    let doc = report::build_report(&report::ReportInput {
        runs: &runs,
        claims: &claims,
        figures: &figures,
        runs_wall_s,
    });
    let report_md = out.join("report.md");
    std::fs::write(&report_md, markdown::render_markdown(&doc)).map_err(io_err(&report_md))?;
    let report_html = out.join("report.html");
    let html = html::render_html(&doc, out)?;
    std::fs::write(&report_html, html).map_err(io_err(&report_html))?;
    Ok(PaperReport {
        out_dir: out.clone(),
        runs,
        claims,
        figures,
        report_html,
        report_md,
        runs_wall_s,
        total_wall_s: start.elapsed().as_secs_f64(),
    })
}
