//! `escapefield`: the command line. It parses, calls the libraries, prints.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, Context, Result};
use clap::{Parser, Subcommand};
use commands::Diverged;
use escapefield_onboard::planner::{PlannerChoice, PlannerKind, BARE_SUFFIX};

/// Prints a line to stdout; a closed stdout (`escapefield ... | head`) is not an error.
macro_rules! say {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}

mod commands;

/// Escape-force obstacle avoidance for a drone following a ground vehicle.
#[derive(Debug, Parser)]
#[command(name = "escapefield", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run one scenario file and write metrics.json, trajectory.csv and figures.
    Run {
        /// The scenario file (TOML).
        scenario: PathBuf,
        /// The planner (see `escapefield planners`); `NAME:bare` flies it
        /// without the braking guarantee whatever the scenario's `[shield]` says.
        #[arg(long, default_value = "escape")]
        planner: String,
        /// Output folder (default out/<scenario name>/<planner>, `:` as `-`).
        #[arg(long)]
        out: Option<PathBuf>,
        /// Do not write the MCAP flight log `run.mcap`.
        #[arg(long)]
        no_mcap: bool,
    },
    /// Reproduce every experiment of the paper with every planner it involves,
    /// and write report.html, report.md, the figures and every run's outputs.
    Paper {
        /// Output folder.
        #[arg(long, default_value = "out/paper")]
        out: PathBuf,
        /// Fly the scenario files of this folder instead of the built-in
        /// copies of the repository's `scenarios/paper/`.
        #[arg(long, value_name = "DIR")]
        scenarios: Option<PathBuf>,
    },
    /// Benchmark the planners over seeded scenario families; writes summary.json and summary.md.
    Bench(commands::bench::BenchArgs),
    /// Fly the on-board planner against a PX4 or ArduPilot autopilot over MAVLink
    /// (the companion-computer program).
    Fly(commands::fly::FlyArgs),
    /// Run a scenario with the simulator acting as a PX4-like autopilot on MAVLink.
    Sim(commands::sim::SimArgs),
    /// Supply a scenario's world (GME, obstacles, the sensor's data,
    /// collisions) around a vehicle flown by a real autopilot's own
    /// simulator (PX4 SIH, ArduPilot SITL), over MAVLink.
    World(commands::world::WorldArgs),
    /// List the planners (each may also be named NAME:bare: without the braking guarantee).
    Planners,
}

/// Exit status of `run` when the simulation diverged (its state went NaN or
/// infinite): a failure of the simulation, distinct from bad input (1).
const EXIT_DIVERGED: u8 = 3;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.is::<Diverged>() => {
            eprintln!("error: {e:#}");
            ExitCode::from(EXIT_DIVERGED)
        }
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scenario,
            planner,
            out,
            no_mcap,
        } => run_scenario(&scenario, &planner, out.as_deref(), !no_mcap),
        Command::Paper { out, scenarios } => paper(&out, scenarios),
        Command::Bench(args) => {
            let report = match &args.merge {
                Some(commands::bench::BenchCommand::Merge { parts, out, quiet }) => {
                    escapefield_bench::shard::merge_parts(parts, out, *quiet)?
                }
                None => escapefield_bench::run_bench(&(&args).into())?,
            };
            if args.shard.is_some() {
                say!(
                    "{} runs in {:.0} s; part written to {}",
                    report.records.len(),
                    report.wall_s,
                    report.out.display()
                );
            } else {
                say!("{}", report.text());
            }
            Ok(())
        }
        Command::Fly(args) => commands::fly::run(&args),
        Command::Sim(args) => commands::sim::run(&args),
        Command::World(args) => commands::world::run(&args),
        Command::Planners => {
            for kind in PlannerKind::ALL {
                say!("{:<10} {}", kind.name(), kind.description());
            }
            Ok(())
        }
    }
}

fn paper(out: &Path, scenarios: Option<PathBuf>) -> Result<()> {
    let report = escapefield_report::run_paper_with(&escapefield_report::PaperOptions {
        out_dir: out.to_path_buf(),
        scenarios_dir: scenarios.map_or(
            escapefield_report::ScenarioSource::BuiltIn,
            escapefield_report::ScenarioSource::Dir,
        ),
        progress: true,
    })
    .with_context(|| format!("reproducing the paper into {}", out.display()))?;
    say!("{}", report.summary_text());
    Ok(())
}

fn planner_choice(name: &str) -> Result<PlannerChoice> {
    PlannerChoice::from_name(name).ok_or_else(|| {
        let names: Vec<&str> = PlannerKind::ALL.iter().map(|k| k.name()).collect();
        anyhow!(
            "unknown planner `{name}`; the planners are: {} (each also as NAME{BARE_SUFFIX}, without the braking guarantee)",
            names.join(", ")
        )
    })
}

fn run_scenario(path: &Path, planner: &str, out: Option<&Path>, mcap: bool) -> Result<()> {
    let choice = planner_choice(planner)?;
    let scenario = escapefield_scenario::load(path)?;
    let log = if mcap {
        escapefield_sim::run_recorded(&scenario, choice)?
    } else {
        escapefield_sim::run(&scenario, choice)?
    };
    let dir = out.map(Path::to_path_buf).unwrap_or_else(|| {
        Path::new("out")
            .join(&scenario.name)
            .join(choice.name().replace(':', "-"))
    });
    let metrics = commands::write_run(&log, &dir, mcap)?;
    say!("written to {}", dir.display());
    commands::diverged_is_failure(&metrics)
}
