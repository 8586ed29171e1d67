//! The report as a list of blocks, which the Markdown and HTML writers render
//! the same way.

use std::path::PathBuf;

/// A table of text cells.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column headings.
    pub header: Vec<String>,
    /// Rows, each as many cells as the header.
    pub rows: Vec<Vec<String>>,
}

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1 to 4, with an anchor id.
    Heading {
        /// 1 (the title) to 4.
        level: u8,
        /// Its text.
        text: String,
        /// Its anchor (letters, digits and dashes).
        id: String,
    },
    /// A paragraph; `` `code` `` spans are kept.
    Paragraph(String),
    /// A bulleted list.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// A figure: a PNG (embedded in the HTML, linked from the Markdown) and its SVG.
    Figure {
        /// The PNG, relative to the report's folder.
        png: PathBuf,
        /// The SVG, relative to the report's folder.
        svg: PathBuf,
        /// Its caption.
        caption: String,
    },
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Doc {
    /// Its blocks, in order.
    pub blocks: Vec<Block>,
}

impl Doc {
    /// Adds a heading.
    pub fn heading(&mut self, level: u8, text: impl Into<String>, id: impl Into<String>) {
        self.blocks.push(Block::Heading {
            level: level.clamp(1, 4),
            text: text.into(),
            id: id.into(),
        });
    }

    /// Adds a paragraph.
    pub fn para(&mut self, text: impl Into<String>) {
        self.blocks.push(Block::Paragraph(text.into()));
    }

    /// Adds a list.
    pub fn list(&mut self, items: Vec<String>) {
        self.blocks.push(Block::List(items));
    }

    /// Adds a table.
    pub fn table(&mut self, t: Table) {
        self.blocks.push(Block::Table(t));
    }

    /// Adds a figure.
    pub fn figure(&mut self, png: PathBuf, svg: PathBuf, caption: impl Into<String>) {
        self.blocks.push(Block::Figure {
            png,
            svg,
            caption: caption.into(),
        });
    }
}
