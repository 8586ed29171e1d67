//! The benchmark beyond the paper (`escapefield bench`).
//!
//! Data flow: a family and a seed → [`generate::generate`] (a seeded course,
//! kept only if the offline [`shortest`] path search finds a way that keeps d0)
//! → one scenario per GME speed ([`generate::BenchScene::scenario`]), checked
//! for reach by [`exclusion::optimum_lag`] → `escapefield_sim::run` with each
//! planner → [`evaluate::evaluate`] (outcome, clearance, smoothness, path
//! excess over the optimum per obstacle encounter) → [`summary`] rows,
//! [`charts`] and the files of [`runner::run_bench`].
//!
//! Everything random comes from `ChaCha8Rng` streams seeded by the family and
//! the seed: the same arguments give the same scenes and, the simulator being
//! deterministic, the same results (apart from wall-clock step times).

#![warn(missing_docs)]

pub mod charts;
pub mod course;
pub mod evaluate;
pub mod examples;
pub mod exclusion;
pub mod faults;
pub mod generate;
pub mod runner;
pub mod shard;
pub mod shortest;
pub mod stats;
pub mod summary;

pub use runner::{run_bench, BenchError, BenchOptions, BenchReport};
