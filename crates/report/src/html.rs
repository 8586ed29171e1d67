//! The HTML writer (`report.html`): one self-contained file. Styles are
//! inline and every figure is embedded as a base64 PNG (its text drawn with
//! the bundled font), so the page fetches nothing.

use std::path::Path;

use crate::base64;
use crate::doc::{Block, Doc, Table};
use crate::error::{io_err, ReportError};

const STYLE: &str = "body{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;\
color:#222;line-height:1.45}table{border-collapse:collapse;margin:1em 0;font-size:0.9em}\
th,td{border:1px solid #bbb;padding:4px 8px;vertical-align:top;text-align:left}\
th{background:#eee}td.yes{background:#d9f2d9;font-weight:bold}td.no{background:#f8d7d7;\
font-weight:bold}figure{margin:1.5em 0}figure img{max-width:100%;border:1px solid #ddd}\
figcaption{font-style:italic;margin-top:0.3em}code{background:#f3f3f3;padding:0 3px}";

/// Escapes `&`, `<`, `>` and `"`.
pub fn escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for ch in text.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            c => out.push(c),
        }
    }
    out
}

/// Escapes text and turns `**bold**` and `` `code` `` spans into `<strong>` and `<code>`.
fn inline(text: &str) -> String {
    escape(text)
        .split("**")
        .enumerate()
        .map(|(k, part)| {
            if k % 2 == 1 {
                format!("<strong>{}</strong>", code_spans(part))
            } else {
                code_spans(part)
            }
        })
        .collect()
}

/// Turns `` `code` `` spans of escaped text into `<code>`.
fn code_spans(text: &str) -> String {
    text.split('`')
        .enumerate()
        .map(|(k, part)| {
            if k % 2 == 1 {
                format!("<code>{part}</code>")
            } else {
                part.to_string()
            }
        })
        .collect()
}

fn table(t: &Table, out: &mut String) {
    out.push_str("<table>\n<tr>");
    for h in &t.header {
        out.push_str(&format!("<th>{}</th>", inline(h)));
    }
    out.push_str("</tr>\n");
    for row in &t.rows {
        out.push_str("<tr>");
        for c in row {
            let class = match c.as_str() {
                "yes" => " class=\"yes\"",
                "no" => " class=\"no\"",
                _ => "",
            };
            out.push_str(&format!("<td{class}>{}</td>", inline(c)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</table>\n");
}

/// Renders the report as one HTML page; figures are read from `base_dir`
/// (the report's folder) and embedded.
pub fn render_html(doc: &Doc, base_dir: &Path) -> Result<String, ReportError> {
    let title = doc
        .blocks
        .iter()
        .find_map(|b| match b {
            Block::Heading { text, .. } => Some(text.as_str()),
            _ => None,
        })
        .unwrap_or("report");
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>{}</title>\n\
         <style>{STYLE}</style>\n</head>\n<body>\n",
        escape(title)
    );
    for b in &doc.blocks {
        match b {
            Block::Heading { level, text, id } => {
                out.push_str(&format!(
                    "<h{level} id=\"{}\">{}</h{level}>\n",
                    escape(id),
                    inline(text)
                ));
            }
            Block::Paragraph(text) => out.push_str(&format!("<p>{}</p>\n", inline(text))),
            Block::List(items) => {
                out.push_str("<ul>\n");
                for i in items {
                    out.push_str(&format!("<li>{}</li>\n", inline(i)));
                }
                out.push_str("</ul>\n");
            }
            Block::Table(t) => table(t, &mut out),
            Block::Figure { png, svg, caption } => {
                let path = base_dir.join(png);
                let bytes = std::fs::read(&path).map_err(io_err(&path))?;
                out.push_str(&format!(
                    "<figure><img alt=\"{}\" src=\"data:image/png;base64,{}\">\
                     <figcaption>{} (vector: <code>{}</code>)</figcaption></figure>\n",
                    escape(caption),
                    base64::encode(&bytes),
                    inline(caption),
                    escape(&svg.display().to_string().replace('\\', "/"))
                ));
            }
        }
    }
    out.push_str("</body>\n</html>\n");
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    /// Bytes standing for a PNG file (the writer embeds them without decoding).
    const PNG_BYTES: &[u8] = b"\x89PNG\r\n\x1a\n not really an image";

    fn tmp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("escapefield-report-{name}-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("figures")).unwrap();
        dir
    }

    #[test]
    fn the_page_embeds_its_figure_and_fetches_nothing() {
        let dir = tmp_dir("html");
        std::fs::write(dir.join("figures/a.png"), PNG_BYTES).unwrap();
        let mut doc = Doc::default();
        doc.heading(1, "Title <x>", "title");
        doc.para("see `report.md`");
        doc.figure(
            PathBuf::from("figures/a.png"),
            PathBuf::from("figures/a.svg"),
            "a figure",
        );
        let html = render_html(&doc, &dir).unwrap();
        assert!(html.contains(&format!(
            "src=\"data:image/png;base64,{}\"",
            base64::encode(PNG_BYTES)
        )));
        assert!(html.contains("<title>Title &lt;x&gt;</title>"));
        assert!(html.contains("<code>report.md</code>"));
        // self-contained: every src is a data URI, nothing is linked in
        assert_eq!(
            html.matches("src=\"").count(),
            html.matches("src=\"data:").count()
        );
        for fetch in ["http://", "https://", "<link", "<script", "@import", "url("] {
            assert!(!html.contains(fetch), "{fetch}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn claim_verdicts_are_coloured() {
        let mut doc = Doc::default();
        doc.table(Table {
            header: vec!["reproduced".into()],
            rows: vec![vec!["yes".into()], vec!["no".into()]],
        });
        let html = render_html(&doc, Path::new(".")).unwrap();
        assert!(html.contains("<td class=\"yes\">yes</td>"));
        assert!(html.contains("<td class=\"no\">no</td>"));
    }

    #[test]
    fn a_missing_figure_is_an_error_naming_it() {
        let mut doc = Doc::default();
        doc.figure(PathBuf::from("nope.png"), PathBuf::from("nope.svg"), "x");
        let err = render_html(&doc, Path::new("/nonexistent")).unwrap_err();
        assert!(err.to_string().contains("nope.png"), "{err}");
    }
}
