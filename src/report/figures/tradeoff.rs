//! The speed/accuracy trade-off: error against cost on log-log axes, one colour per series,
//! the Pareto front joined and ringed. Drawn with the report's SVG kit for `bilayer tradeoff`
//! (its `tradeoff.svg`) and for the report (from a stored `tradeoff.csv`).

use super::Figure;
use crate::report::svg::legend::{self, Entry, Symbol};
use crate::report::svg::{render, Chart, DrawError, Frame, Panel, Scale, Shape, Stroke};
use serde::Deserialize;
use std::path::Path;

/// One point of the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// Series (scheme or code), e.g. "native onset_resolved".
    pub series: String,
    /// Cost: wall seconds per simulated second.
    pub cost: f64,
    /// Relative error (dimensionless); values below [`ERROR_FLOOR`] are drawn at the floor.
    pub error: f64,
    /// Short label drawn next to the point, e.g. "n=25 tc=2e-5".
    pub label: String,
    /// On the Pareto front.
    pub pareto: bool,
}

/// Smallest error drawn (errors below it, e.g. exact zeros, sit on the bottom edge).
pub const ERROR_FLOOR: f64 = 1e-6;

/// Plot area (px) and margins for ticks, labels and the title.
const PANEL_W: f64 = 620.0;
const PANEL_H: f64 = 420.0;
const LEFT: f64 = 86.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 62.0;
/// Most decades shown on either axis.
const MAX_DECADES: i32 = 8;
/// Colour of the Pareto front's line and rings.
const FRONT: &str = "#888888";
/// Radius of the ring around a point on the front (px).
const RING: f64 = 8.0;
/// Series colours, in order of first appearance.
const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

/// The SVG text: x = cost (wall seconds per simulated second), y = `y_label` (a relative
/// error, drawn at [`ERROR_FLOOR`] when smaller), log-log; the Pareto front joined in grey
/// and its points ringed.
pub fn error_cost_svg(title: &str, y_label: &str, points: &[PlotPoint]) -> String {
    let shown = |p: &PlotPoint| p.error.max(ERROR_FLOOR);
    let finite: Vec<&PlotPoint> = points
        .iter()
        .filter(|p| p.error.is_finite() && p.cost.is_finite() && p.cost > 0.0)
        .collect();
    let fallback = Scale::Log {
        lo_decade: -3,
        hi_decade: 0,
    };
    let x = Scale::log_covering(finite.iter().map(|p| p.cost), MAX_DECADES).unwrap_or(fallback);
    let y = Scale::log_covering(finite.iter().map(|p| shown(p)), MAX_DECADES).unwrap_or(fallback);
    let series = series_names(&finite);
    let mut entries: Vec<Entry> = series
        .iter()
        .enumerate()
        .map(|(k, name)| Entry {
            label: name.clone(),
            colour: COLOURS[k % COLOURS.len()].to_string(),
            symbol: Symbol::Marker {
                shape: Shape::Circle,
                filled: true,
            },
        })
        .collect();
    entries.push(Entry {
        label: "Pareto front (ringed, joined)".to_string(),
        colour: FRONT.to_string(),
        symbol: Symbol::Line { dashed: false },
    });
    let legend_x = LEFT + PANEL_W + RIGHT + 4.0;
    let size = (
        legend_x + legend::width(&entries) + 12.0,
        TOP + PANEL_H + BOTTOM,
    );
    let panel = Panel {
        frame: Frame {
            x: LEFT,
            y: TOP,
            w: PANEL_W,
            h: PANEL_H,
        },
        x,
        y,
        x_label: "cost: wall seconds per simulated second".to_string(),
        y_label: y_label.to_string(),
        title: title.to_string(),
    };
    render(size, |root| {
        let mut chart = panel.draw(root)?;
        draw_points(&mut chart, &finite, &series)?;
        legend::draw(root, (legend_x, TOP), &entries)
    })
}

/// The Pareto front (joined in grey, its points ringed), then every point in its series'
/// colour.
fn draw_points(
    chart: &mut Chart,
    points: &[&PlotPoint],
    series: &[String],
) -> Result<(), DrawError> {
    let shown = |p: &PlotPoint| p.error.max(ERROR_FLOOR);
    let mut front: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.pareto)
        .map(|p| (p.cost, shown(p)))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    let grey = Stroke {
        colour: FRONT,
        width: 1.5,
        dashed: false,
    };
    chart.line(&front, &grey)?;
    for (k, name) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        for p in points.iter().filter(|p| &p.series == name) {
            if p.pareto {
                chart.ring((p.cost, shown(p)), RING, FRONT)?;
            }
            chart.marker(Shape::Circle, (p.cost, shown(p)), colour, true)?;
        }
    }
    Ok(())
}

/// The distinct series names in order of first appearance.
fn series_names(points: &[&PlotPoint]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for p in points {
        if !names.contains(&p.series) {
            names.push(p.series.clone());
        }
    }
    names
}

/// The columns of `tradeoff.csv` the figure reads (the file has more).
#[derive(Deserialize)]
struct Row {
    code: String,
    scheme: String,
    collision_time: f64,
    steps_per_collision: f64,
    cost: Option<f64>,
    restitution_worst: Option<f64>,
    pareto: bool,
}

/// The trade-off figure of a stored `tradeoff.csv` (worst restitution error against cost);
/// None if the file is absent.
pub fn tradeoff_figure(csv_path: &Path) -> Result<Option<Figure>, String> {
    if !csv_path.is_file() {
        return Ok(None);
    }
    let mut reader = csv::Reader::from_path(csv_path).map_err(|e| e.to_string())?;
    let mut points = Vec::new();
    for (i, row) in reader.deserialize::<Row>().enumerate() {
        let row = row.map_err(|e| format!("row {}: {e}", i + 2))?;
        if let (Some(cost), Some(error)) = (row.cost, row.restitution_worst) {
            points.push(PlotPoint {
                series: format!("{} {}", row.code, row.scheme),
                cost,
                error,
                label: format!(
                    "n={} tc={:.0e}",
                    row.steps_per_collision, row.collision_time
                ),
                pareto: row.pareto,
            });
        }
    }
    Ok(Some(Figure {
        file_name: "tradeoff.svg".to_string(),
        caption: format!(
            "Speed against accuracy (`{}`): worst relative restitution error over pairs and \
             onset phases against wall seconds per simulated second; costs were measured on a \
             shared machine (see its load_average column).",
            csv_path.display()
        ),
        svg: error_cost_svg(
            "restitution error against cost",
            "worst relative restitution error",
            &points,
        ),
    }))
}
