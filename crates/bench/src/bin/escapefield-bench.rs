//! `escapefield-bench`: the benchmark on its own (the same as `escapefield bench`).

use clap::Parser;
use escapefield_bench::{run_bench, BenchArgs};

/// Runs the benchmark: seeded scenario families, every planner, every speed.
#[derive(Debug, Parser)]
#[command(name = "escapefield-bench", version, about)]
struct Cli {
    #[command(flatten)]
    args: BenchArgs,
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let report = run_bench(&cli.args)?;
    print!("{}", report.text());
    Ok(())
}
