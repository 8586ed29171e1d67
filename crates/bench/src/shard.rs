//! Benchmark shards: `bench --shard K/N` runs the K-th of N interleaved parts
//! of a sweep and writes a part folder (`part.json` and the failed runs'
//! scenario files); [`merge_parts`] checks that the parts make up one sweep,
//! each run exactly once, and writes what one unsharded run would.
//!
//! The sweep's runs are taken in a canonical order (family, seed, speed,
//! planner); part K holds the runs whose index i has `i mod N = K - 1`, so
//! that every part gets a share of every family, speed and planner.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use escapefield_onboard::planner::PlannerChoice;

use crate::faults::FaultProfile;
use serde::{Deserialize, Serialize};

use crate::evaluate::RunRecord;
use crate::generate::{generate, Family};
use crate::runner::{write_outputs, BenchError, BenchOptions, BenchReport};

/// The name of a part folder's description.
pub const PART_FILE: &str = "part.json";

/// One part of N (`K/N`, K from 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which part, from 1.
    pub index: u64,
    /// How many parts.
    pub count: u64,
}

impl Shard {
    /// Parses `K/N` (1 <= K <= N).
    ///
    /// ```
    /// use escapefield_bench::shard::Shard;
    /// assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
    /// assert!(Shard::parse("0/3").is_err() && Shard::parse("4/3").is_err() && Shard::parse("x").is_err());
    /// ```
    pub fn parse(text: &str) -> Result<Shard, String> {
        let bad = || format!("`{text}`: a shard is K/N with 1 <= K <= N (e.g. 2/8)");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = k.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether the run at `i` in the sweep's canonical order is in this part.
    pub fn holds(&self, i: u64) -> bool {
        i % self.count == self.index - 1
    }
}

/// What identifies a sweep: the arguments that choose its runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    /// `--family` as given.
    pub family: String,
    /// The families it names, in order.
    pub families: Vec<String>,
    /// Seeds per family.
    pub seeds: u64,
    /// The first seed.
    pub first_seed: u64,
    /// The planners, in order.
    pub planners: Vec<String>,
    /// The GME speeds, m/s.
    pub speeds: Vec<f64>,
    /// Under the braking guarantee (`--shield`).
    #[serde(default)]
    pub shield: bool,
    /// The fault profiles, in order (`--faults`).
    #[serde(default = "nominal_only")]
    pub faults: Vec<String>,
}

fn nominal_only() -> Vec<String> {
    vec![FaultProfile::Nominal.name().to_string()]
}

/// A part folder's `part.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Part {
    sweep: Sweep,
    shard: Shard,
    /// Wall time of the part, s.
    wall_s: f64,
    /// Threads it ran on.
    threads: usize,
    /// Its runs (their failed runs' scenario files are in the folder).
    records: Vec<RunRecord>,
    /// The scenes out of reach among its runs: (family, seed, speed).
    excluded: Vec<(String, u64, f64)>,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> BenchError + '_ {
    move |source| BenchError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `part.json` of shard `shard` into `args.out` (the failed runs'
/// scenario files are already there).
#[allow(clippy::too_many_arguments)]
pub(crate) fn write_part(
    args: &BenchOptions,
    shard: Shard,
    families: &[Family],
    planners: &[PlannerChoice],
    records: &[RunRecord],
    excluded: &[(String, u64, f64)],
    wall_s: f64,
    threads: usize,
) -> Result<(), BenchError> {
    let part = Part {
        sweep: Sweep {
            family: args.family.clone(),
            families: families.iter().map(|f| f.name().to_string()).collect(),
            seeds: args.seeds,
            first_seed: args.first_seed,
            planners: planners.iter().map(|p| p.name()).collect(),
            speeds: args.speeds.clone(),
            shield: args.shield,
            faults: args.faults.iter().map(|f| f.name().to_string()).collect(),
        },
        shard,
        wall_s,
        threads,
        records: records.to_vec(),
        excluded: excluded.to_vec(),
    };
    let path = args.out.join(PART_FILE);
    let text = serde_json::to_string(&part)?;
    std::fs::write(&path, text + "\n").map_err(io(&path))
}

/// A run's place in the sweep: (family, seed, speed in µm/s, planner with its fault profile).
type RunKey = (String, u64, i64, String);

fn key_of(r: &RunRecord) -> RunKey {
    (
        r.family.clone(),
        r.seed,
        (r.speed_mps * 1e6).round() as i64,
        r.label(),
    )
}

fn describe(k: &RunKey) -> String {
    format!(
        "{} seed {} at {} m/s with {}",
        k.0,
        k.1,
        k.2 as f64 / 1e6,
        k.3
    )
}

/// Merges the part folders `parts` (in any order) into `out`: refuses parts
/// of different sweeps, a part given twice, and a run missing or given twice,
/// naming them; then writes what the unsharded sweep writes (the same
/// `runs.csv` lines, timings aside).
pub fn merge_parts(parts: &[PathBuf], out: &Path, quiet: bool) -> Result<BenchReport, BenchError> {
    if parts.is_empty() {
        return Err(BenchError::BadArgs(
            "bench merge: give the part folders written by `bench --shard K/N`".to_string(),
        ));
    }
    let mut loaded: Vec<(PathBuf, Part)> = Vec::new();
    for dir in parts {
        let path = dir.join(PART_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            BenchError::BadArgs(format!(
                "{}: not a benchmark part ({e}); write one with `escapefield bench ... --shard K/N --out {}`",
                path.display(),
                dir.display()
            ))
        })?;
        let part: Part = serde_json::from_str(&text).map_err(|e| {
            BenchError::BadArgs(format!("{}: not a benchmark part: {e}", path.display()))
        })?;
        loaded.push((dir.clone(), part));
    }
    let (first_dir, first) = (&loaded[0].0, &loaded[0].1);
    let sweep = first.sweep.clone();
    let count = first.shard.count;
    let mut seen_shards: BTreeMap<u64, &Path> = BTreeMap::new();
    for (dir, p) in &loaded {
        if p.sweep != sweep {
            return Err(BenchError::BadArgs(format!(
                "{} is a part of another sweep than {} ({:?} against {:?})",
                dir.display(),
                first_dir.display(),
                p.sweep,
                sweep
            )));
        }
        if p.shard.count != count {
            return Err(BenchError::BadArgs(format!(
                "{} is part {}/{}, {} is part {}/{}: the parts must split the sweep alike",
                dir.display(),
                p.shard.index,
                p.shard.count,
                first_dir.display(),
                first.shard.index,
                first.shard.count
            )));
        }
        if let Some(other) = seen_shards.insert(p.shard.index, dir) {
            return Err(BenchError::BadArgs(format!(
                "part {}/{} given twice: {} and {}",
                p.shard.index,
                count,
                other.display(),
                dir.display()
            )));
        }
    }
    let families: Vec<Family> = sweep
        .families
        .iter()
        .map(|n| Family::from_name(n).ok_or_else(|| BenchError::UnknownFamily(n.clone())))
        .collect::<Result<_, _>>()?;
    let planners: Vec<PlannerChoice> = sweep
        .planners
        .iter()
        .map(|n| PlannerChoice::from_name(n).ok_or_else(|| BenchError::UnknownPlanner(n.clone())))
        .collect::<Result<_, _>>()?;

    let faults: Vec<FaultProfile> = sweep
        .faults
        .iter()
        .map(|n| {
            FaultProfile::from_name(n)
                .ok_or_else(|| BenchError::BadArgs(format!("unknown fault profile `{n}`")))
        })
        .collect::<Result<_, _>>()?;

    // Every run of the sweep exactly once.
    let mut expected: BTreeMap<RunKey, u64> = BTreeMap::new();
    let mut i = 0u64;
    for f in &families {
        for seed in sweep.first_seed..sweep.first_seed + sweep.seeds {
            for &v in &sweep.speeds {
                for fp in &faults {
                    for p in &planners {
                        let k = (
                            f.name().to_string(),
                            seed,
                            (v * 1e6).round() as i64,
                            crate::evaluate::label(&p.name(), fp.name()),
                        );
                        expected.insert(k, i % count + 1);
                        i += 1;
                    }
                }
            }
        }
    }
    let mut got: BTreeMap<RunKey, &Path> = BTreeMap::new();
    let mut records = Vec::new();
    for (dir, p) in &loaded {
        for r in &p.records {
            let k = key_of(r);
            if !expected.contains_key(&k) {
                return Err(BenchError::BadArgs(format!(
                    "{}: the run {} is not of this sweep",
                    dir.display(),
                    describe(&k)
                )));
            }
            if let Some(other) = got.insert(k.clone(), dir) {
                return Err(BenchError::BadArgs(format!(
                    "the run {} is in two parts: {} and {}",
                    describe(&k),
                    other.display(),
                    dir.display()
                )));
            }
            records.push(r.clone());
        }
    }
    let missing: Vec<(&RunKey, &u64)> = expected
        .iter()
        .filter(|(k, _)| !got.contains_key(*k))
        .collect();
    if let Some((k, shard)) = missing.first() {
        return Err(BenchError::BadArgs(format!(
            "{} runs of the sweep are missing, the first {} (of part {shard}/{count}; give every part 1..{count})",
            missing.len(),
            describe(k)
        )));
    }

    // The failed runs' scenario files, and the scenes out of reach.
    std::fs::create_dir_all(out).map_err(io(out))?;
    for (dir, p) in &loaded {
        for r in &p.records {
            if let Some(rel) = &r.scenario_file {
                let to = out.join(rel);
                if let Some(parent) = to.parent() {
                    std::fs::create_dir_all(parent).map_err(io(parent))?;
                }
                let from = dir.join(rel);
                std::fs::copy(&from, &to).map_err(io(&from))?;
            }
        }
    }
    let mut excluded: Vec<(String, u64, f64)> = loaded
        .iter()
        .flat_map(|(_, p)| p.excluded.iter().cloned())
        .collect();
    excluded.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.total_cmp(&b.2)));
    excluded.dedup();

    let args = BenchOptions {
        family: sweep.family.clone(),
        seeds: sweep.seeds,
        first_seed: sweep.first_seed,
        planners: Some(sweep.planners.clone()),
        speeds: sweep.speeds.clone(),
        out: out.to_path_buf(),
        jobs: None,
        quiet,
        shard: None,
        shield: sweep.shield,
        faults: faults.clone(),
    };
    let first_scenes = families
        .iter()
        .map(|&f| generate(f, sweep.first_seed))
        .collect::<Result<Vec<_>, _>>()?;
    let wall_s: f64 = loaded.iter().map(|(_, p)| p.wall_s).sum();
    let threads = loaded.iter().map(|(_, p)| p.threads).max().unwrap_or(1);
    write_outputs(
        &args,
        &families,
        &planners,
        records,
        excluded,
        &first_scenes,
        wall_s,
        threads,
    )
}
