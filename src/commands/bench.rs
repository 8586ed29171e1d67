//! `escapefield bench`: the command line of the benchmark.

use std::path::PathBuf;

use escapefield_bench::faults::FaultProfile;
use escapefield_bench::shard::Shard;
use escapefield_bench::BenchOptions;

/// The arguments of `escapefield bench`.
#[derive(Debug, Clone, PartialEq, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct BenchArgs {
    /// `bench merge`: merge part folders of a sharded sweep.
    #[command(subcommand)]
    pub merge: Option<BenchCommand>,
    /// Scenario family: forest, walls, pairs, intruders, routes, mixed, streets, or all.
    #[arg(long, default_value = "all")]
    pub family: String,
    /// Seeds per family (seeds FIRST_SEED .. FIRST_SEED + N - 1).
    #[arg(long, default_value_t = 20)]
    pub seeds: u64,
    /// The first seed.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u64,
    /// Planners, comma-separated (default: every planner but `follow`); with
    /// `--shield`, `NAME:bare` flies one without the braking guarantee beside
    /// the shielded ones (`escape,escape:bare`).
    #[arg(long, value_delimiter = ',')]
    pub planners: Option<Vec<String>>,
    /// GME speeds (for `routes`, the top of the speed profile), m/s, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = vec![5.0, 10.0, 15.0, 20.0])]
    pub speeds: Vec<f64>,
    /// Output folder.
    #[arg(long, default_value = "out/bench")]
    pub out: PathBuf,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Run only the K-th of N interleaved parts of the sweep (by family, seed,
    /// speed, planner) and write a part folder for `bench merge`.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Fly every planner under the braking guarantee (as `[shield] enabled =
    /// true` in every scene; docs/method.md).
    #[arg(long)]
    pub shield: bool,
    /// Fault profiles to fly every scene under, comma-separated: `nominal`,
    /// `degraded`, `harsh` (defined in docs/benchmarks.md).
    #[arg(long, value_delimiter = ',', default_value = "nominal", value_parser = parse_faults)]
    pub faults: Vec<FaultProfile>,
}

/// One name of `--faults`.
fn parse_faults(name: &str) -> Result<FaultProfile, String> {
    FaultProfile::from_name(name.trim()).ok_or_else(|| {
        format!("unknown fault profile `{name}`; the profiles are nominal, degraded, harsh")
    })
}

/// The subcommands of `escapefield bench`.
#[derive(Debug, Clone, PartialEq, clap::Subcommand)]
pub enum BenchCommand {
    /// Merge the part folders of a sweep run with `--shard K/N` (in any order)
    /// into what one unsharded run writes; refuses parts of different sweeps
    /// and a run missing or given twice.
    Merge {
        /// The part folders.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/bench")]
        out: PathBuf,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
}

impl From<&BenchArgs> for BenchOptions {
    fn from(args: &BenchArgs) -> Self {
        BenchOptions {
            family: args.family.clone(),
            seeds: args.seeds,
            first_seed: args.first_seed,
            planners: args.planners.clone(),
            speeds: args.speeds.clone(),
            out: args.out.clone(),
            jobs: args.jobs,
            quiet: args.quiet,
            shard: args.shard,
            shield: args.shield,
            faults: args.faults.clone(),
        }
    }
}
