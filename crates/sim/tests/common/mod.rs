//! Helpers shared by the closed-loop tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use escapefield_scenario::Scenario;

/// The workspace's `scenarios/` folder.
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Loads a scenario file of the workspace, e.g. `paper/exp1-shapes.toml`.
pub fn load(rel: &str) -> Scenario {
    let path = scenarios_dir().join(rel);
    match escapefield_scenario::load(&path) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    }
}
