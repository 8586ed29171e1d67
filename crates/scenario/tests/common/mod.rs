//! The scenario example of the project's interfaces document,
//! `docs/interfaces.md`, read from the repository itself.

use std::path::PathBuf;

/// `docs/interfaces.md` of this repository.
pub fn interfaces_doc() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/interfaces.md")
}

/// The first TOML block of `docs/interfaces.md`; panics when the document or the block is missing.
pub fn interfaces_example() -> String {
    let doc = interfaces_doc();
    let text = std::fs::read_to_string(&doc)
        .unwrap_or_else(|e| panic!("{} cannot be read: {e}", doc.display()));
    let start = text
        .find("```toml\n")
        .unwrap_or_else(|| panic!("{}: no ```toml block", doc.display()))
        + "```toml\n".len();
    let end = start
        + text[start..]
            .find("```")
            .unwrap_or_else(|| panic!("{}: the ```toml block is not closed", doc.display()));
    text[start..end].to_string()
}
