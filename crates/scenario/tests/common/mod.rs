//! The scenario example of the interfaces spec, read from `../shared/spec/interfaces.md`
//! beside the repository (the spec is not copied into the project).

use std::path::Path;

/// The first TOML block of the spec, or `None` (with a loud note) when the spec is not beside the repository.
pub fn interfaces_example() -> Option<String> {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/spec/interfaces.md");
    let Ok(text) = std::fs::read_to_string(&spec) else {
        eprintln!(
            "SKIPPED: {} not found; the spec's example cannot be checked here",
            spec.display()
        );
        return None;
    };
    let start = text.find("```toml\n")? + "```toml\n".len();
    let end = start + text[start..].find("```")?;
    Some(text[start..end].to_string())
}
