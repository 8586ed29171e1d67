//! The one error type of this crate: what is wrong, and exactly where.

/// A scenario file that cannot be used, with the place of the fault.
///
/// Displays as `FILE:LINE:COLUMN: key `KEY`: MESSAGE`, e.g.
/// `paper/exp1.toml:12:1: key `drone.radius_m`: must be positive, got -0.3`
/// (without the `key` part when no key applies, e.g. an unreadable file).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{column}: {}{message}", key_part(.key))]
pub struct ScenarioError {
    /// The file's name as given to [`crate::load`] or [`crate::parse_str`].
    pub file: String,
    /// 1-based line of the fault.
    pub line: usize,
    /// 1-based column (in characters) of the fault.
    pub column: usize,
    /// Dotted key of the fault, e.g. `obstacle[2].radius_m` (0-based array
    /// indices); empty when no key applies.
    pub key: String,
    /// What is wrong.
    pub message: String,
}

fn key_part(key: &str) -> String {
    if key.is_empty() {
        String::new()
    } else {
        format!("key `{key}`: ")
    }
}

/// 1-based (line, column) of a byte offset in `text`; the column counts characters.
pub(crate) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = text[line_start..offset].chars().count() + 1;
    (line, column)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbé = 2\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // after "bé" (3 bytes) comes the space: column 3
        assert_eq!(line_column(text, 9), (2, 3));
        assert_eq!(line_column(text, 1000), (3, 1));
    }

    #[test]
    fn display_names_file_line_column_key() {
        let e = ScenarioError {
            file: "paper/exp1.toml".into(),
            line: 12,
            column: 1,
            key: "drone.radius_m".into(),
            message: "must be positive, got -0.3".into(),
        };
        assert_eq!(
            e.to_string(),
            "paper/exp1.toml:12:1: key `drone.radius_m`: must be positive, got -0.3"
        );
    }
}
