//! Scenario files: the TOML schema of `interfaces.md`, its defaults, and its
//! validation.
//!
//! [`load`] and [`parse_str`] return either a complete, valid [`Scenario`] or a
//! [`ScenarioError`] naming the file, the line, the column and the dotted key
//! of the fault (`exp1.toml:12:1: key `drone.radius_m`: must be positive, got -0.3`).
//! Nothing is half-read: unknown keys, wrong types, NaN or infinite numbers,
//! out-of-range values and obstacles that hold the drone's start are refused.
//! [`to_toml_string`] writes a scenario back to a file that reads back equal.
//!
//! ```
//! let s = escapefield_scenario::parse_str(
//!     "name = \"demo\"\n[gme]\npath = [[5.0, 0.0], [100.0, 0.0]]\n",
//!     "demo.toml",
//! )
//! .unwrap();
//! assert_eq!(s.drone.min_altitude_m, 10.0);
//! assert_eq!(s.gme.start, glam::DVec2::new(5.0, 0.0));
//! ```

pub mod bounds;
mod error;
mod geometry;
mod onboard;
mod parse;
mod reader;
mod types;
mod write;

use std::path::Path;

pub use error::ScenarioError;
pub use onboard::{follow_config, vehicle_limits, OnboardTables};
pub use types::*;
pub use write::to_toml_string;

/// Reads and validates the scenario file at `path`.
///
/// Errors name the file as `path` displays.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| ScenarioError {
        file: file.clone(),
        line: 1,
        column: 1,
        key: String::new(),
        message: format!("cannot read the scenario file: {e}"),
    })?;
    let text = decode_utf8(bytes, &file)?;
    parse_str(&text, &file)
}

/// The text of a file's `bytes`, or an error at the line and column of the
/// first byte that is not UTF-8 (and the key written on that line).
fn decode_utf8(bytes: Vec<u8>, file: &str) -> Result<String, ScenarioError> {
    String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let at = e.utf8_error().valid_up_to();
        let lossy = String::from_utf8_lossy(bytes);
        // the valid prefix is the same in the lossy text, so its offsets hold
        let src = reader::Source { text: &lossy, file };
        let mut err = src.error(
            &(at..at),
            "",
            format!(
                "the file is not UTF-8 text: byte 0x{:02x} at byte offset {at}",
                bytes.get(at).copied().unwrap_or(0)
            ),
        );
        err.key = key_at_line(&lossy, err.line);
        err
    })
}

/// Parses and validates scenario TOML `text`; `file` is the name used in errors.
pub fn parse_str(text: &str, file: &str) -> Result<Scenario, ScenarioError> {
    let src = reader::Source { text, file };
    let doc = toml::de::DeTable::parse(text).map_err(|e| syntax_error(&src, &e))?;
    parse::scenario(&src, &doc)
}

/// Reads only the on-board tables (`[drone]`, `[follow]`, `[planner.NAME]`)
/// of TOML `text`, checked as in a scenario file, allowing the root tables
/// `extra_tables` besides (the caller reads them): what `fly`'s
/// configuration shares with a scenario file.
///
/// ```
/// let t = escapefield_scenario::parse_onboard_str(
///     "[drone]\nmin_altitude_m = 15.0\n[fly]\nplanner = \"escape\"\n",
///     "fly.toml",
///     &["fly"],
/// )
/// .unwrap();
/// assert_eq!(t.drone.min_altitude_m, 15.0);
/// let e = escapefield_scenario::parse_onboard_str("[planner.nosuch]\nk = 1.0\n", "fly.toml", &[]);
/// assert_eq!(e.unwrap_err().key, "planner.nosuch");
/// ```
pub fn parse_onboard_str(
    text: &str,
    file: &str,
    extra_tables: &[&str],
) -> Result<OnboardTables, ScenarioError> {
    let src = reader::Source { text, file };
    let doc = toml::de::DeTable::parse(text).map_err(|e| syntax_error(&src, &e))?;
    parse::onboard_tables(&src, &doc, extra_tables)
}

/// The 1-based line and column of the dotted `key` (`failsafe.gme_stale_s`)
/// in TOML `text`, for errors found after the text was read; `None` when
/// the text does not parse or has no such key.
pub fn key_position(text: &str, key: &str) -> Option<(usize, usize)> {
    let doc = toml::de::DeTable::parse(text).ok()?;
    let mut table = doc.get_ref();
    let mut parts = key.split('.').peekable();
    while let Some(part) = parts.next() {
        let (k, v) = table.get_key_value(part)?;
        if parts.peek().is_none() {
            return Some(error::line_column(text, k.span().start));
        }
        match v.get_ref() {
            toml::de::DeValue::Table(t) => table = t,
            _ => return None,
        }
    }
    None
}

/// A TOML syntax error, with the key guessed from the line it is on.
fn syntax_error(src: &reader::Source<'_>, e: &toml::de::Error) -> ScenarioError {
    let span = e.span().unwrap_or(0..0);
    let mut err = src.error(&span, "", format!("invalid TOML: {}", e.message()));
    err.key = key_at_line(src.text, err.line);
    err
}

/// The dotted key written on `line` (1-based) under the table header above it
/// (`obstacle[1].center` under the second `[[obstacle]]`); "" if none.
fn key_at_line(text: &str, line: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let upto = line.min(lines.len());
    // the table in force on `line`: the last header at or above it
    let mut table = String::new();
    let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
    for l in &lines[..upto] {
        let l = l.trim();
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let name = name.trim().to_string();
            let n = counts.entry(name.clone()).or_insert(0);
            table = format!("{name}[{n}]");
            *n += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    let Some(here) = lines.get(line.saturating_sub(1)).map(|l| l.trim()) else {
        return String::new();
    };
    if here.starts_with('[') {
        return table;
    }
    let Some((key, _)) = here.split_once('=') else {
        return table;
    };
    reader::join(&table, key.trim())
}
