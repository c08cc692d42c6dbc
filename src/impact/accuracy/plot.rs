//! `impacts.svg`: error against n (steps per collision) on log-log axes, one panel per case,
//! one colour per scheme, a solid line for the case's first observable and a dashed one for
//! its second; drawn with the report's SVG kit.

use super::{AccuracyRow, ORDER_FLOOR};
use crate::report::svg::legend::{self, Entry, Symbol};
use crate::report::svg::panel::LABEL_FONT;
use crate::report::svg::{
    render, text, Anchor, Area, Chart, DrawError, Frame, Panel, Scale, Shape, Stroke,
};

/// Plot area of one panel (px), its margins, and panels per row.
const PANEL_W: f64 = 300.0;
const PANEL_H: f64 = 210.0;
const LEFT: f64 = 78.0;
const RIGHT: f64 = 14.0;
const TOP: f64 = 34.0;
const BOTTOM: f64 = 58.0;
const COLUMNS: usize = 3;
/// Height of the figure's title line above the first row of panels (px).
const TITLE_H: f64 = 28.0;
/// Most decades shown on the error axis.
const MAX_DECADES: i32 = 10;
/// Scheme colours: velocity Verlet, onset-resolved, velocity Verlet with matched coefficients.
const COLOURS: [(&str, &str); 3] = [
    ("velocity_verlet", "#1f77b4"),
    ("onset_resolved", "#d62728"),
    ("velocity_verlet_matched", "#2ca02c"),
];

/// The SVG text of the table `rows`.
pub fn impacts_svg(title: &str, rows: &[AccuracyRow]) -> String {
    let cases = distinct(rows.iter().map(|r| r.case.clone()));
    let steps: Vec<f64> = rows.iter().map(|r| r.n).collect();
    let x = Scale::log_covering(steps.iter().copied(), 6).unwrap_or(Scale::Log {
        lo_decade: 1,
        hi_decade: 3,
    });
    let rows_of_panels = cases.len().div_ceil(COLUMNS).max(1);
    let legend_y = TITLE_H + rows_of_panels as f64 * (TOP + PANEL_H + BOTTOM);
    let entries = legend_entries();
    let size = (
        COLUMNS as f64 * (LEFT + PANEL_W + RIGHT),
        legend_y + 22.0 * entries.len() as f64 + 10.0,
    );
    render(size, |root| {
        text(root, (LEFT, 20.0), LABEL_FONT, Anchor::Start, title)?;
        for (k, case) in cases.iter().enumerate() {
            let of_case: Vec<&AccuracyRow> = rows.iter().filter(|r| &r.case == case).collect();
            draw_case(root, panel_frame(k), x, case, &of_case)?;
        }
        legend::draw(root, (LEFT, legend_y), &entries)
    })
}

/// Where panel `k` goes: [`COLUMNS`] to a row.
fn panel_frame(k: usize) -> Frame {
    let (row, column) = (k / COLUMNS, k % COLUMNS);
    Frame {
        x: LEFT + column as f64 * (LEFT + PANEL_W + RIGHT),
        y: TITLE_H + TOP + row as f64 * (TOP + PANEL_H + BOTTOM),
        w: PANEL_W,
        h: PANEL_H,
    }
}

fn draw_case<'c, 'a>(
    root: &'c Area<'a>,
    frame: Frame,
    x: Scale,
    case: &str,
    rows: &[&AccuracyRow],
) -> Result<Chart<'c, 'a>, DrawError> {
    let observables = distinct(rows.iter().map(|r| r.observable.to_string()));
    let shown = |e: f64| e.max(ORDER_FLOOR);
    let y = Scale::log_covering(rows.iter().filter_map(|r| r.error).map(shown), MAX_DECADES)
        .unwrap_or(Scale::Log {
            lo_decade: -3,
            hi_decade: 0,
        });
    let panel = Panel {
        frame,
        x,
        y,
        x_label: "n = t_c / dt".to_string(),
        y_label: format!("error: {}", observables.join(", dashed ")),
        title: case.to_string(),
    };
    let mut chart = panel.draw(root)?;
    for (o, observable) in observables.iter().enumerate() {
        for (scheme, colour) in COLOURS {
            let points: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.scheme == scheme && r.observable == observable)
                .filter_map(|r| r.error.filter(|e| e.is_finite()).map(|e| (r.n, shown(e))))
                .collect();
            let stroke = Stroke {
                colour,
                width: 1.5,
                dashed: o > 0,
            };
            chart.line(&points, &stroke)?;
            for &at in &points {
                chart.marker(Shape::Circle, at, colour, o == 0)?;
            }
        }
    }
    Ok(chart)
}

fn legend_entries() -> Vec<Entry> {
    let mut entries: Vec<Entry> = COLOURS
        .iter()
        .map(|(scheme, colour)| Entry {
            label: scheme.to_string(),
            colour: colour.to_string(),
            symbol: Symbol::Marker {
                shape: Shape::Circle,
                filled: true,
            },
        })
        .collect();
    entries.push(Entry {
        label: format!(
            "dashed, open: the panel's second observable; errors below {ORDER_FLOOR:.0e} \
             (round-off) drawn at it"
        ),
        colour: "#444444".to_string(),
        symbol: Symbol::Line { dashed: true },
    });
    entries
}

/// The distinct values in order of first appearance.
fn distinct(values: impl Iterator<Item = String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for v in values {
        if !out.contains(&v) {
            out.push(v);
        }
    }
    out
}
