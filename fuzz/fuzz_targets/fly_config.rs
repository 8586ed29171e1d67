//! `fly`'s configuration on arbitrary bytes: never a panic; a refusal
//! names a line inside the text; an accepted one builds a pilot for its
//! planner and a finite 3-D grid.
#![no_main]

use escapefield_mavlink::fly::config::{ConfigError, FlyConfig};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    match FlyConfig::parse_str(&text, "fly.toml") {
        Ok(c) => {
            let grid = c.grid_3d();
            assert!(grid.azimuth_step_rad.is_finite() && grid.azimuth_step_rad > 0.0);
            assert!(
                grid.azimuth_count() * grid.ring_count <= 1 << 20,
                "{grid:?}"
            );
            let _ = c.pilot(c.planner);
        }
        Err(e) => {
            let lines = text.split('\n').count();
            let (line, column) = match &e {
                ConfigError::Toml { line, column, .. }
                | ConfigError::Value { line, column, .. } => (*line, *column),
                ConfigError::Scenario(s) => (s.line, s.column),
                ConfigError::Read { .. } => panic!("parse_str reads no file: {e}"),
            };
            assert!(line >= 1 && line <= lines, "line {line} of {lines}: {e}");
            assert!(column >= 1, "{e}");
        }
    }
});
