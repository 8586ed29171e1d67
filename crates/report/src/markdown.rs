//! The Markdown writer (`report.md`): figures are linked PNGs next to it.

use crate::doc::{Block, Doc, Table};

/// A table cell: pipes escaped, line breaks folded.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

fn table(t: &Table, out: &mut String) {
    out.push_str(&format!(
        "| {} |\n",
        t.header
            .iter()
            .map(|h| cell(h))
            .collect::<Vec<_>>()
            .join(" | ")
    ));
    out.push_str(&format!(
        "|{}\n",
        t.header.iter().map(|_| "---|").collect::<String>()
    ));
    for row in &t.rows {
        out.push_str(&format!(
            "| {} |\n",
            row.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | ")
        ));
    }
}

/// Renders the report as GitHub-flavoured Markdown.
pub fn render_markdown(doc: &Doc) -> String {
    let mut out = String::new();
    for b in &doc.blocks {
        match b {
            Block::Heading { level, text, .. } => {
                out.push_str(&format!("{} {text}\n\n", "#".repeat(usize::from(*level))));
            }
            Block::Paragraph(text) => out.push_str(&format!("{text}\n\n")),
            Block::List(items) => {
                for i in items {
                    out.push_str(&format!("- {i}\n"));
                }
                out.push('\n');
            }
            Block::Table(t) => {
                table(t, &mut out);
                out.push('\n');
            }
            Block::Figure { png, svg, caption } => {
                let png = png.display().to_string().replace('\\', "/");
                let svg = svg.display().to_string().replace('\\', "/");
                out.push_str(&format!(
                    "![{}]({png})\n\n*{caption}* ([SVG]({svg}))\n\n",
                    cell(caption)
                ));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    #[test]
    fn a_table_has_a_header_a_rule_and_escaped_cells() {
        let mut doc = Doc::default();
        doc.table(Table {
            header: vec!["#".into(), "measured".into()],
            rows: vec![vec!["1.1".into(), "a | b".into()]],
        });
        let md = render_markdown(&doc);
        assert_eq!(md, "| # | measured |\n|---|---|\n| 1.1 | a \\| b |\n\n");
    }

    #[test]
    fn a_figure_links_its_png_and_svg() {
        let mut doc = Doc::default();
        doc.figure(
            PathBuf::from("figures/exp1-top.png"),
            PathBuf::from("figures/exp1-top.svg"),
            "top view",
        );
        let md = render_markdown(&doc);
        assert!(md.contains("![top view](figures/exp1-top.png)"), "{md}");
        assert!(md.contains("([SVG](figures/exp1-top.svg))"), "{md}");
    }
}
