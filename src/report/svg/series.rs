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
    /// A diamond (a square on its corner).
    Diamond,
}

/// The path data of a line through `points` (data units). A point that cannot be placed or
/// lies outside the panel ends the current piece, so gaps show as gaps, never as a jump; a
/// piece of one point is a zero-length segment, which round caps draw as a dot.
pub fn line_data(panel: &Panel, points: &[(f64, f64)]) -> String {
    let pieces = points
        .split(|&(x, y)| panel.to_px(x, y).filter(|&p| panel.inside(p)).is_none())
        .filter(|piece| !piece.is_empty());
    let mut d: Vec<String> = Vec::new();
    for piece in pieces {
        let at: Vec<String> = piece
            .iter()
            .filter_map(|&(x, y)| panel.to_px(x, y))
            .map(|(x, y)| format!("{} {}", px(x), px(y)))
            .collect();
        let tail = if at.len() == 1 { &at[..] } else { &at[1..] };
        d.push(format!("M{} L{}", at[0], tail.join(" L")));
    }
    d.join(" ")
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
        Shape::Diamond => polygon(&[
            (0.0, -1.3 * r),
            (1.3 * r, 0.0),
            (0.0, 1.3 * r),
            (-1.3 * r, 0.0),
        ]),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::svg::{Frame, Scale};

    #[test]
    fn a_gap_splits_the_line_and_a_lone_point_is_a_dot() {
        let panel = Panel {
            frame: Frame {
                x: 0.0,
                y: 0.0,
                w: 100.0,
                h: 100.0,
            },
            x: Scale::Linear { lo: 0.0, hi: 10.0 },
            y: Scale::Log {
                lo_decade: -2,
                hi_decade: 0,
            },
            x_label: String::new(),
            y_label: String::new(),
            title: String::new(),
        };
        let points = [(1.0, 0.1), (2.0, 0.0), (3.0, 0.1), (4.0, 1.0), (5.0, 1e-3)];
        assert_eq!(line_data(&panel, &points), "M10 50 L10 50 M30 50 L40 0");
    }
}
