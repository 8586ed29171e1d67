//! The paper's scenario files, built into the program (`scenarios/paper/`
//! of the source tree at build time), so that an installed `escapefield`
//! runs `paper` from any directory.

/// The built-in copy of `scenarios/paper/<file>.toml`, `None` for a file not there.
///
/// ```
/// assert!(escapefield_report::builtin_scenario("exp1-shapes").is_some());
/// assert!(escapefield_report::builtin_scenario("nope").is_none());
/// ```
pub fn builtin_scenario(file: &str) -> Option<&'static str> {
    Some(match file {
        "comparison" => include_str!("../../../scenarios/paper/comparison.toml"),
        "exp1-shapes" => include_str!("../../../scenarios/paper/exp1-shapes.toml"),
        "exp2-box-5mps" => include_str!("../../../scenarios/paper/exp2-box-5mps.toml"),
        "exp2-box-10mps" => include_str!("../../../scenarios/paper/exp2-box-10mps.toml"),
        "exp2-box-15mps" => include_str!("../../../scenarios/paper/exp2-box-15mps.toml"),
        "exp2-box-20mps" => include_str!("../../../scenarios/paper/exp2-box-20mps.toml"),
        "exp3-intruder" => include_str!("../../../scenarios/paper/exp3-intruder.toml"),
        _ => return None,
    })
}
