//! A legend: a framed list of symbols and their labels, drawn by plotters' series labels.
//!
//! The entries are not tied to one drawn series (a figure's legend serves several panels, and
//! names conventions such as "open: no reliable error"), so each is given to plotters as an
//! empty series carrying its label and symbol.

use super::canvas::Area;
use super::canvas::{font, rgb, DrawError, INK};
use super::panel::TICK_FONT;
use super::series::{Marker, Shape};
use plotters::chart::SeriesLabelPosition;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Width of a legend's symbol column (px).
const SYMBOL_W: i32 = 26;
/// Colour of the legend's border.
const BORDER: &str = "#bbbbbb";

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
    /// CSS colour of the symbol, `#rrggbb`.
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
    SYMBOL_W as f64 + 14.0 + 0.58 * TICK_FONT * chars as f64
}

/// The symbol of an entry, its left end at `(x, y)` (px).
/// (A `'static` element: plotters can place only those in a legend.)
fn symbol<DB: DrawingBackend>(
    entry: &Entry,
    (x, y): (i32, i32),
) -> DynElement<'static, DB, (i32, i32)> {
    let colour = rgb(&entry.colour);
    let span = vec![(x, y), (x + SYMBOL_W - 4, y)];
    match entry.symbol {
        Symbol::Line { dashed: false } => PathElement::new(span, colour.stroke_width(2)).into_dyn(),
        Symbol::Line { dashed: true } => {
            DashedPathElement::new(span, 6, 4, colour.stroke_width(2)).into_dyn()
        }
        Symbol::Marker { shape, filled } => Marker {
            at: (x + SYMBOL_W / 2 - 2, y),
            shape,
            colour: entry.colour.clone(),
            filled,
        }
        .into_dyn(),
    }
}

/// Draws the legend with its top-left corner at (x, y) (px in the figure). plotters draws a
/// chart's series labels inside its plotting area (clipped to it), so the legend gets a chart of
/// its own, without axes, over the space right of and below (x, y).
pub fn draw(root: &Area, (x, y): (f64, f64), entries: &[Entry]) -> Result<(), DrawError> {
    let (width, height) = root.dim_in_pixel();
    let mut chart = ChartBuilder::on(root)
        .margin_left(x.max(0.0) as u32)
        .margin_top(y.max(0.0) as u32)
        .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
    if (x as u32) >= width || (y as u32) >= height {
        return Ok(());
    }
    for entry in entries {
        let shown = entry.clone();
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())?
            .label(entry.label.as_str())
            .legend(move |at| symbol(&shown, at));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .legend_area_size(SYMBOL_W)
        .margin(6)
        .label_font(font(TICK_FONT, INK))
        .background_style(WHITE.filled())
        .border_style(rgb(BORDER))
        .draw()
}
