//! A legend: a framed list of symbols and their labels.

use super::doc::{Anchor, Label, Stroke, Svg};
use super::panel::TICK_FONT;
use super::series::{marker, Shape};

/// Height of one legend row (px).
const ROW: f64 = 19.0;
/// Width of a legend's symbol column (px).
const SYMBOL_W: f64 = 26.0;

/// What a legend entry shows next to its label.
#[derive(Debug, Clone, PartialEq)]
pub enum Symbol {
    /// A line segment, solid or dashed.
    Line {
        /// Dashed rather than solid.
        dashed: bool,
    },
    /// A data marker, filled or open.
    Marker {
        /// Its shape.
        shape: Shape,
        /// Filled rather than open.
        filled: bool,
    },
}

/// One legend row.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Label text.
    pub label: String,
    /// CSS colour of the symbol.
    pub colour: String,
    /// The symbol.
    pub symbol: Symbol,
}

/// The width (px) a legend of these entries needs, from an average glyph width.
pub fn width(entries: &[Entry]) -> f64 {
    let chars = entries
        .iter()
        .map(|e| e.label.chars().count())
        .max()
        .unwrap_or(0);
    SYMBOL_W + 14.0 + 0.58 * TICK_FONT * chars as f64
}

/// Draws the legend with its top-left corner at (x, y) (px).
pub fn draw(svg: &mut Svg, (x, y): (f64, f64), entries: &[Entry]) {
    let h = ROW * entries.len() as f64 + 8.0;
    svg.rect(x, y, width(entries), h, "white", Some("#bbbbbb"));
    for (k, e) in entries.iter().enumerate() {
        let mid = y + 4.0 + ROW * (k as f64 + 0.5);
        let (x0, x1) = (x + 6.0, x + 6.0 + SYMBOL_W);
        match e.symbol {
            Symbol::Line { dashed } => svg.line(
                (x0, mid),
                (x1, mid),
                &Stroke {
                    colour: &e.colour,
                    width: 2.0,
                    dashed,
                },
            ),
            Symbol::Marker { shape, filled } => {
                svg.raw(marker(shape, ((x0 + x1) / 2.0, mid), &e.colour, filled))
            }
        }
        let label = Label::new(&e.label, "legend");
        svg.text(
            (x1 + 6.0, mid + 0.35 * TICK_FONT),
            TICK_FONT,
            Anchor::Start,
            &label,
        );
    }
}
