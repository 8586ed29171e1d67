//! `escapefield-mavlink fly ...` and `escapefield-mavlink sim ...`: the
//! bridge's two programs on their own, as `escapefield fly` and
//! `escapefield sim` run them.

use clap::{Parser, Subcommand};
use escapefield_mavlink::{run_fly, run_sim, FlyArgs, SimArgs};

#[derive(Parser)]
#[command(
    name = "escapefield-mavlink",
    about = "The escapefield MAVLink bridge: fly and sim"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Fly the on-board planner against a PX4 or ArduPilot autopilot.
    Fly(FlyArgs),
    /// Run a scenario with the simulator acting as a PX4-like autopilot on MAVLink.
    Sim(SimArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Fly(a) => run_fly(a),
        Command::Sim(a) => run_sim(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
