//! An SVG document assembled as text: a few element writers, coordinates in pixels (px).

use std::fmt::Write as _;

/// Font of every label: the generic family, so a figure renders anywhere without fonts.
const FONT: &str = "sans-serif";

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

impl Anchor {
    fn name(self) -> &'static str {
        match self {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        }
    }
}

/// The stroke of a line or path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke<'a> {
    /// CSS colour.
    pub colour: &'a str,
    /// Width (px).
    pub width: f64,
    /// Dashed (6 px on, 4 px off) rather than solid.
    pub dashed: bool,
}

/// An SVG document of a fixed size (px) being written element by element.
#[derive(Debug, Clone)]
pub struct Svg {
    body: String,
    width: f64,
    height: f64,
}

/// `&`, `<`, `>` and `"` as XML entities.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A pixel coordinate with two decimals, trailing zeros dropped (compact, stable output).
pub fn px(x: f64) -> String {
    let s = format!("{x:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

fn stroke_attrs(s: &Stroke) -> String {
    let dash = if s.dashed {
        r#" stroke-dasharray="6 4""#
    } else {
        ""
    };
    format!(
        r#"stroke="{}" stroke-width="{}"{dash}"#,
        s.colour,
        px(s.width)
    )
}

impl Svg {
    /// An empty white canvas of `width` x `height` (px).
    pub fn new(width: f64, height: f64) -> Svg {
        let mut svg = Svg {
            body: String::new(),
            width,
            height,
        };
        svg.rect(0.0, 0.0, width, height, "white", None);
        svg
    }

    /// A straight line from (x1, y1) to (x2, y2) (px).
    pub fn line(&mut self, (x1, y1): (f64, f64), (x2, y2): (f64, f64), stroke: &Stroke) {
        let attrs = stroke_attrs(stroke);
        let (x1, y1, x2, y2) = (px(x1), px(y1), px(x2), px(y2));
        self.push(format!(
            r#"<line x1="{x1}" y1="{y1}" x2="{x2}" y2="{y2}" {attrs}/>"#
        ));
    }

    /// A path with data `d` (`M x y L x y ...`), not filled; `class` tags it for readers.
    pub fn path(&mut self, d: &str, stroke: &Stroke, class: &str) {
        let attrs = stroke_attrs(stroke);
        self.push(format!(
            r#"<path class="{class}" d="{d}" fill="none" {attrs} stroke-linejoin="round" stroke-linecap="round"/>"#
        ));
    }

    /// A rectangle with its top-left corner at (x, y) (px), filled, optionally outlined.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, fill: &str, outline: Option<&str>) {
        let outline = outline.map_or(String::new(), |c| format!(r#" stroke="{c}""#));
        let (x, y, w, h) = (px(x), px(y), px(w), px(h));
        self.push(format!(
            r#"<rect x="{x}" y="{y}" width="{w}" height="{h}" fill="{fill}"{outline}/>"#
        ));
    }

    /// An element given as SVG text (a marker from [`super::series::marker`]).
    pub fn raw(&mut self, element: String) {
        self.push(element);
    }

    /// A label of font size `size` (px) at (x, y) (px; y is the baseline), rotated about that
    /// point as the label says.
    pub fn text(&mut self, (x, y): (f64, f64), size: f64, anchor: Anchor, label: &Label) {
        let rotate = if label.rotate != 0.0 {
            format!(
                r#" transform="rotate({} {} {})""#,
                px(label.rotate),
                px(x),
                px(y)
            )
        } else {
            String::new()
        };
        let sup = label.superscript.as_deref().map_or(String::new(), |s| {
            format!(
                r#"<tspan dy="{}" font-size="{}">{}</tspan>"#,
                px(-0.45 * size),
                px(0.72 * size),
                escape(s)
            )
        });
        self.push(format!(
            r#"<text x="{}" y="{}" font-family="{FONT}" font-size="{}" text-anchor="{}" class="{}"{rotate}>{}{sup}</text>"#,
            px(x),
            px(y),
            px(size),
            anchor.name(),
            label.class,
            escape(&label.text),
        ));
    }

    /// The finished document text.
    pub fn finish(self) -> String {
        let mut out = String::new();
        let (w, h) = (px(self.width), px(self.height));
        writeln!(
            out,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}">"#
        )
        .expect("String write");
        out.push_str(&self.body);
        out.push_str("</svg>\n");
        out
    }

    fn push(&mut self, element: String) {
        self.body.push_str(&element);
        self.body.push('\n');
    }
}

/// The text of a label: plain text, an optional superscript, a rotation and a class name.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// Text before the superscript (escaped on output).
    pub text: String,
    /// Raised, smaller text after it (a power of ten's exponent).
    pub superscript: Option<String>,
    /// Rotation (degrees, clockwise).
    pub rotate: f64,
    /// CSS class, so tests and readers can find tick labels, axis labels, legend entries.
    pub class: &'static str,
}

impl Label {
    /// A horizontal label of class `class`.
    pub fn new(text: impl Into<String>, class: &'static str) -> Label {
        Label {
            text: text.into(),
            superscript: None,
            rotate: 0.0,
            class,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinates_are_compact_and_never_negative_zero() {
        assert_eq!(px(12.0), "12");
        assert_eq!(px(12.345), "12.35");
        assert_eq!(px(-0.001), "0");
        assert_eq!(px(0.5), "0.5");
    }

    #[test]
    fn text_is_escaped() {
        assert_eq!(escape("<v^2> & \"F\""), "&lt;v^2&gt; &amp; &quot;F&quot;");
    }
}
