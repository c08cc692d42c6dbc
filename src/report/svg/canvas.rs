//! The SVG canvas: a plotters drawing area over an SVG document held in a `String`, the
//! strokes and fonts of the figures, and the colours they name.

use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// The drawing area of a whole figure, coordinates in pixels (px) from its top-left corner.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, plotters::coord::Shift>;

/// What drawing on the canvas can fail with (plotters' error of its SVG backend).
pub type DrawError = DrawingAreaErrorKind<std::io::Error>;

/// Font of every label: the generic family, so a figure renders anywhere without fonts (the
/// SVG backend writes `<text>` elements, so writing a figure needs no font either).
const FONT: &str = "sans-serif";

/// plotters' SVG backend writes a font of size s as `font-size = s / 1.24`: the size to ask for
/// so that the document says `px`.
fn plotters_size(px: f64) -> f64 {
    px * 1.24
}

/// The style of a label of font size `px` (px) in colour `colour`.
pub fn font(px: f64, colour: &str) -> TextStyle<'static> {
    (FONT, plotters_size(px)).into_font().color(&rgb(colour))
}

/// The stroke of a line or path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke<'a> {
    /// CSS colour, `#rrggbb`.
    pub colour: &'a str,
    /// Width (px; plotters draws whole pixels, so it is rounded).
    pub width: f64,
    /// Dashed (6 px on, 4 px off) rather than solid.
    pub dashed: bool,
}

impl Stroke<'_> {
    /// The plotters style of the stroke (without its dashes, which are drawn as pieces).
    pub fn style(&self) -> ShapeStyle {
        rgb(self.colour).stroke_width(self.width.round().max(1.0) as u32)
    }
}

/// The colour `#rrggbb` (black if it is not one: every colour of the figures is a constant).
pub fn rgb(colour: &str) -> RGBColor {
    let channel = |k: usize| {
        colour
            .get(1 + 2 * k..3 + 2 * k)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .unwrap_or(0)
    };
    RGBColor(channel(0), channel(1), channel(2))
}

/// How a text label is anchored at its point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The point is the label's left end.
    Start,
    /// The point is the label's centre.
    Middle,
    /// The point is the label's right end.
    End,
}

/// Draws `text` of font size `size` (px) with its baseline's `anchor` point at (x, y) (px).
pub fn text(
    area: &Area,
    (x, y): (f64, f64),
    size: f64,
    anchor: Anchor,
    text: &str,
) -> Result<(), DrawError> {
    let h = match anchor {
        Anchor::Start => HPos::Left,
        Anchor::Middle => HPos::Center,
        Anchor::End => HPos::Right,
    };
    let style = font(size, INK).pos(Pos::new(h, VPos::Bottom));
    area.draw(&Text::new(text.to_string(), (x as i32, y as i32), style))
}

/// Colour of frames, ticks and labels.
pub const INK: &str = "#222222";

/// The SVG text of a figure of `width` x `height` (px) on a white ground, drawn by `draw`. A
/// drawing error (which writing to a `String` does not have) gives a figure that says it.
pub fn render(
    (width, height): (f64, f64),
    draw: impl for<'a> FnOnce(&Area<'a>) -> Result<(), DrawError>,
) -> String {
    let size = (width.ceil() as u32, height.ceil() as u32);
    let mut svg = String::new();
    let drawn = {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE)
            .and_then(|()| draw(&root))
            .and_then(|()| root.present())
    };
    match drawn {
        Ok(()) => svg,
        Err(e) => failed(size, &e.to_string()),
    }
}

/// A figure that says it could not be drawn, and why.
fn failed((w, h): (u32, u32), why: &str) -> String {
    let why = why
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\">\n\
         <text x=\"20\" y=\"40\" font-family=\"{FONT}\">the figure could not be drawn: {why}</text>\n</svg>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_are_read_from_hex() {
        assert_eq!(rgb("#1f77b4"), RGBColor(0x1f, 0x77, 0xb4));
        assert_eq!(rgb("white"), RGBColor(0, 0, 0));
    }

    #[test]
    fn text_is_escaped_and_the_document_closed() {
        let svg = render((100.0, 50.0), |area| {
            text(area, (10.0, 20.0), 13.0, Anchor::Start, "<v²> & F")
        });
        assert!(svg.contains("&lt;v²&gt; &amp; F"), "{svg}");
        assert!(svg.trim_end().ends_with("</svg>"), "{svg}");
    }
}
