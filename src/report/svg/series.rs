//! Data drawn in a panel: lines (with gaps where a point cannot be shown), markers and
//! vertical error bars.

use super::doc::{px, Stroke, Svg};
use super::panel::Panel;

/// Half-width of an error bar's cap (px).
const CAP: f64 = 3.5;
/// Radius of a marker (px).
const MARKER: f64 = 4.5;

/// The shape of a data marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// A circle (the paper's upper-layer symbol).
    Circle,
    /// An upward triangle (the paper's lower-layer symbol).
    Triangle,
    /// A square.
    Square,
}

/// The path data of a line through `points` (data units). A point that cannot be placed or
/// lies outside the panel ends the current piece, so gaps show as gaps, never as a jump.
pub fn line_data(panel: &Panel, points: &[(f64, f64)]) -> String {
    let mut d = String::new();
    let mut pen_down = false;
    for &(x, y) in points {
        match panel.to_px(x, y).filter(|&p| panel.inside(p)) {
            Some((px_x, px_y)) => {
                let op = if pen_down { 'L' } else { 'M' };
                if !d.is_empty() {
                    d.push(' ');
                }
                d.push_str(&format!("{op}{} {}", px(px_x), px(px_y)));
                pen_down = true;
            }
            None => pen_down = false,
        }
    }
    d
}

/// The SVG element of a marker centred at (x, y) (px); `filled` or open (white inside).
pub fn marker(shape: Shape, (x, y): (f64, f64), colour: &str, filled: bool) -> String {
    let fill = if filled { colour } else { "white" };
    let paint = format!(r#"fill="{fill}" stroke="{colour}" stroke-width="1.5""#);
    let r = MARKER;
    let polygon = |pts: &[(f64, f64)]| {
        let pts: Vec<String> = pts
            .iter()
            .map(|(dx, dy)| format!("{},{}", px(x + dx), px(y + dy)))
            .collect();
        format!(
            r#"<polygon class="marker" points="{}" {paint}/>"#,
            pts.join(" ")
        )
    };
    match shape {
        Shape::Circle => format!(
            r#"<circle class="marker" cx="{}" cy="{}" r="{}" {paint}/>"#,
            px(x),
            px(y),
            px(r)
        ),
        Shape::Triangle => polygon(&[(0.0, -1.2 * r), (1.1 * r, 0.75 * r), (-1.1 * r, 0.75 * r)]),
        Shape::Square => polygon(&[(-r, -r), (r, -r), (r, r), (-r, r)]),
    }
}

/// Draws a vertical error bar y +- err (data units) at x, with caps, clipped to the panel;
/// nothing when it cannot be placed.
pub fn error_bar(svg: &mut Svg, panel: &Panel, x: f64, y: f64, err: f64, colour: &str) {
    let (Some(lo), Some(hi)) = (panel.to_px(x, y - err), panel.to_px(x, y + err)) else {
        return;
    };
    let top = panel.frame.y;
    let bottom = panel.frame.y + panel.frame.h;
    let (y_lo, y_hi) = (lo.1.min(bottom), hi.1.max(top));
    let x = lo.0;
    let d = format!(
        "M{} {} L{} {} M{} {} L{} {} M{} {} L{} {}",
        px(x),
        px(y_lo),
        px(x),
        px(y_hi),
        px(x - CAP),
        px(y_lo),
        px(x + CAP),
        px(y_lo),
        px(x - CAP),
        px(y_hi),
        px(x + CAP),
        px(y_hi)
    );
    let stroke = Stroke {
        colour,
        width: 1.3,
        dashed: false,
    };
    svg.path(&d, &stroke, "error-bar");
}
