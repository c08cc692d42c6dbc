//! The report as a list of blocks (headings, text, tables, figures, collapsed code), rendered
//! by [`super::markdown`] and [`super::html`] so both files hold the same content.

use super::figures::Figure;

/// One block of the report.
#[derive(Debug, Clone, PartialEq)]
pub enum Block {
    /// A heading of level 1..=4.
    Heading {
        /// Level (1 is the document title).
        level: u8,
        /// Text.
        text: String,
    },
    /// A paragraph of plain text; spans between backticks are code.
    Paragraph(String),
    /// A bulleted list; items as paragraphs.
    List(Vec<String>),
    /// A table.
    Table(Table),
    /// A figure: Markdown links its file under `figures/`, HTML inlines its SVG.
    Figure(Figure),
    /// Preformatted text shown as it is (a fixed-width table of the terminal).
    Pre(String),
    /// A collapsed block of code (`<details>`), such as a scene file.
    Details {
        /// The always visible line.
        summary: String,
        /// Language of the code, for Markdown's fence ("toml").
        language: &'static str,
        /// The code.
        code: String,
    },
}

/// One cell: its text and whether it is emphasised (a significant difference).
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Text (plain).
    pub text: String,
    /// Shown bold.
    pub strong: bool,
}

impl From<String> for Cell {
    fn from(text: String) -> Cell {
        Cell {
            text,
            strong: false,
        }
    }
}

impl From<&str> for Cell {
    fn from(text: &str) -> Cell {
        Cell::from(text.to_string())
    }
}

/// A header row and body rows of equal length; text columns are left-aligned, numbers
/// right-aligned.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// Column headings (with units).
    pub header: Vec<String>,
    /// Whether each column is left-aligned (text) rather than right-aligned (numbers).
    pub left: Vec<bool>,
    /// Body rows.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// A table with these column headings and no rows; the first column is text, the others
    /// numbers.
    pub fn new(header: &[&str]) -> Table {
        Table {
            header: header.iter().map(|h| h.to_string()).collect(),
            left: (0..header.len()).map(|i| i == 0).collect(),
            rows: Vec::new(),
        }
    }

    /// The same table with the columns `text` (indices) left-aligned as well.
    pub fn with_text_columns(mut self, text: &[usize]) -> Table {
        for &i in text {
            self.left[i] = true;
        }
        self
    }

    /// Appends a row of as many cells as there are headings.
    pub fn push(&mut self, row: Vec<Cell>) {
        assert_eq!(row.len(), self.header.len(), "table row width");
        self.rows.push(row);
    }
}

/// `text` split into (is_code, piece) at backticks.
pub fn code_spans(text: &str) -> impl Iterator<Item = (bool, &str)> {
    text.split('`')
        .enumerate()
        .map(|(i, piece)| (i % 2 == 1, piece))
}
