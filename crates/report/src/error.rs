//! The error type of the report crate.

use std::path::PathBuf;

/// Why the paper reproduction could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A scenario file of `scenarios/paper/` could not be read.
    #[error(transparent)]
    Scenario(#[from] escapefield_scenario::ScenarioError),
    /// A run could not start.
    #[error(transparent)]
    Sim(#[from] escapefield_sim::SimError),
    /// A run's outputs or a figure could not be written.
    #[error(transparent)]
    Eval(#[from] escapefield_eval::EvalError),
    /// A report file or folder could not be written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// A claim needs an obstacle the run's scenario does not have.
    #[error("run `{run}` has no obstacle #{index}")]
    MissingObstacle {
        /// The run's key.
        run: String,
        /// The obstacle's 0-based index.
        index: usize,
    },
    /// A run the claims need is missing (an inconsistent experiment list).
    #[error("no run of `{scenario}` with planner `{planner}`")]
    MissingRun {
        /// The scenario's file stem.
        scenario: String,
        /// The planner's name.
        planner: String,
    },
}

/// Maps an I/O error on `path` into a [`ReportError`].
pub(crate) fn io_err(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    }
}
