//! Flatness F and <v^2> against the radius of the cut r/R, with error bars: one series per
//! code and species (the paper's Figure 5: triangles lower layer, circles tracer). The full
//! cell is plotted right of the cuts, at a tick labelled "full cell" (it is no radius). The
//! flatness figure marks the paper's simulation values (at their cut) and the experiment's
//! layer averages (beside the full cell). Error bars are drawn before any marker, so no bar
//! hides a point.

use super::style::{group_colours, species_shape, species_title, GAUSSIAN};
use super::Figure;
use crate::paper::{values_for, Source};
use crate::report::comparison::camera_groups;
use crate::report::group::SceneGroup;
use crate::report::svg::legend::{self, Entry, Symbol};
use crate::report::svg::{
    render, Area, Chart, DrawError, Frame, Panel, Scale, Shape, Stroke, Tick,
};
use crate::stats::{GroupSummary, Species};

/// Plot area of one panel (px).
const PANEL_W: f64 = 380.0;
const PANEL_H: f64 = 280.0;
/// Margins around a plot area for ticks, labels and the title (px).
const LEFT: f64 = 84.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 60.0;
/// Horizontal spacing of the series at one cut, so error bars do not overlap (r/R).
const DODGE: f64 = 0.014;
/// Space left of the smallest cut and right of the full cell (r/R).
const X_PAD: f64 = 0.05;
/// Where the full cell is drawn (r/R axis units, right of every cut).
const FULL_X: f64 = 1.05;
/// Ticks at or beyond this r/R are replaced by the full cell's.
const LAST_TICK: f64 = 0.951;
/// Colours of the paper's simulation values and the experiment's averages.
const PAPER_SIM: &str = "#9400d3";
const EXPERIMENT: &str = "#b8860b";

/// What is plotted against r/R.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Flatness F = <v^4>/<v^2>^2 (dimensionless), both species in one panel, F = 3 marked.
    Flatness,
    /// <v^2> (mm^2/s^2), one panel per species (their scales differ by about 20).
    MeanV2,
}

/// One point: r/R, the value and its error (plot units).
struct Point {
    r: f64,
    value: f64,
    err: Option<f64>,
}

/// One series: a result's species.
struct Series {
    /// Index of the result in its scene, which sets the horizontal offset.
    result: usize,
    label: String,
    colour: &'static str,
    species: Species,
    points: Vec<Point>,
}

impl Quantity {
    fn name(self) -> &'static str {
        match self {
            Quantity::Flatness => "flatness",
            Quantity::MeanV2 => "v2",
        }
    }

    fn axis_label(self) -> &'static str {
        match self {
            Quantity::Flatness => "flatness F = <v⁴>/<v²>²  (dimensionless)",
            Quantity::MeanV2 => "<v²>  (m²/s²)",
        }
    }

    fn point(self, g: &GroupSummary, r: f64) -> Point {
        match self {
            Quantity::Flatness => Point {
                r,
                value: g.flatness,
                err: g.quoted.flatness_err,
            },
            Quantity::MeanV2 => Point {
                r,
                value: g.mean_v2,
                err: g.quoted.mean_v2_err,
            },
        }
    }

    /// The species of each panel.
    fn panels(self) -> Vec<Vec<Species>> {
        match self {
            Quantity::Flatness => vec![vec![Species::Lower, Species::Tracer]],
            Quantity::MeanV2 => vec![vec![Species::Lower], vec![Species::Tracer]],
        }
    }
}

/// The figure of `quantity` against r/R for every result of `group`; None for a scene
/// without radial cuts (a periodic box).
pub fn radial_figure(group: &SceneGroup, quantity: Quantity) -> Option<Figure> {
    let series = all_series(group, quantity);
    let min_r = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.r))
        .filter(|&r| r < 1.0)
        .reduce(f64::min)?;
    let x = Scale::Linear {
        lo: ((min_r - X_PAD) * 20.0).floor() / 20.0,
        hi: FULL_X + X_PAD,
    };
    let marks = paper_marks(group, quantity);
    let panels = quantity.panels();
    let mut entries = legend_entries(&series, quantity);
    entries.extend(mark_entries(&marks));
    let legend_x = panels.len() as f64 * (LEFT + PANEL_W + RIGHT) + 4.0;
    let width = legend_x + legend::width(&entries) + 12.0;
    let svg = render((width, TOP + PANEL_H + BOTTOM), |root| {
        for (k, species) in panels.iter().enumerate() {
            let shown: Vec<&Series> = series
                .iter()
                .filter(|s| species.contains(&s.species))
                .collect();
            let panel = Panel {
                frame: Frame::in_row(k, (LEFT, RIGHT), TOP, (PANEL_W, PANEL_H)),
                x,
                y: y_scale(&shown, quantity, &marks),
                x_label: "r/R  (cut radius / cell radius)".to_string(),
                y_label: quantity.axis_label().to_string(),
                title: panel_title(group, species),
            };
            let mut chart = draw_panel(root, &panel, &shown, quantity, group.results.len())?;
            draw_marks(&mut chart, &marks, species)?;
        }
        legend::draw(root, (legend_x, TOP), &entries)
    });
    Some(Figure {
        file_name: format!("{}-{}-vs-r.svg", group.id, quantity.name()),
        caption: caption(group, quantity),
        svg,
    })
}

fn caption(group: &SceneGroup, quantity: Quantity) -> String {
    let what = match quantity {
        Quantity::Flatness => "Flatness F of the camera velocity pdfs",
        Quantity::MeanV2 => "<v²> of the camera velocities",
    };
    format!(
        "Scene {}: {what} against r/R (the full cell at the right), ± one quoted standard \
         error; open symbols have no reliable error bar.{}",
        group.scene_name,
        match quantity {
            Quantity::Flatness if values_for(&group.scene_name).next().is_some() => {
                " Squares: the paper's simulation values (quoted ±1 %), diamonds: the experiment's \
                 layer averages (drawn beside the full cell)."
            }
            _ => "",
        }
    )
}

/// A published value drawn in the flatness figure.
struct Mark {
    species: Species,
    r: f64,
    value: f64,
    source: Source,
}

/// The scene's published flatness values (none for <v^2>, which the paper does not give).
fn paper_marks(group: &SceneGroup, quantity: Quantity) -> Vec<Mark> {
    if quantity != Quantity::Flatness {
        return Vec::new();
    }
    values_for(&group.scene_name)
        .map(|v| Mark {
            species: v.species,
            r: match v.source {
                Source::Experiment => FULL_X + 2.0 * DODGE,
                Source::Simulation => v.cut().unwrap_or(FULL_X) + 2.0 * DODGE,
            },
            value: v.flatness,
            source: v.source,
        })
        .collect()
}

fn mark_colour(source: Source) -> &'static str {
    match source {
        Source::Simulation => PAPER_SIM,
        Source::Experiment => EXPERIMENT,
    }
}

fn draw_marks(chart: &mut Chart, marks: &[Mark], species: &[Species]) -> Result<(), DrawError> {
    for m in marks.iter().filter(|m| species.contains(&m.species)) {
        let shape = match m.source {
            Source::Simulation => Shape::Square,
            Source::Experiment => Shape::Diamond,
        };
        chart.marker(shape, (m.r, m.value), mark_colour(m.source), true)?;
    }
    Ok(())
}

fn mark_entries(marks: &[Mark]) -> Vec<Entry> {
    let mut entries = Vec::new();
    for source in [Source::Simulation, Source::Experiment] {
        if marks.iter().any(|m| m.source == source) {
            entries.push(Entry {
                label: match source {
                    Source::Simulation => "paper simulation (tracer)".to_string(),
                    Source::Experiment => "experiment, layer average".to_string(),
                },
                colour: mark_colour(source).to_string(),
                symbol: Symbol::Marker {
                    shape: match source {
                        Source::Simulation => Shape::Square,
                        Source::Experiment => Shape::Diamond,
                    },
                    filled: true,
                },
            });
        }
    }
    entries
}

fn panel_title(group: &SceneGroup, species: &[Species]) -> String {
    match species {
        [one] => format!("{}: {}", group.scene_name, species_title(*one)),
        _ => format!("{}: lower layer and tracer", group.scene_name),
    }
}

fn all_series(group: &SceneGroup, quantity: Quantity) -> Vec<Series> {
    let colours = group_colours(group);
    let mut out = Vec::new();
    for species in Species::ALL {
        for (i, (r, colour)) in group.results.iter().zip(&colours).enumerate() {
            let points = camera_groups(&r.result.summary)
                .filter(|g| g.species == species && g.samples > 0)
                .map(|g| quantity.point(g, g.cut.r_over_radius().unwrap_or(FULL_X)))
                .collect();
            out.push(Series {
                result: i,
                label: format!("{}, {}", r.label, species_title(species)),
                colour,
                species,
                points,
            });
        }
    }
    out
}

/// A linear scale over every value +- its error (and F = 3 for the flatness).
fn y_scale(series: &[&Series], quantity: Quantity, marks: &[Mark]) -> Scale {
    let bounds = series.iter().flat_map(|s| s.points.iter()).flat_map(|p| {
        let e = p.err.unwrap_or(0.0);
        [p.value - e, p.value + e]
    });
    let reference = (quantity == Quantity::Flatness).then_some(3.0);
    let (lo, hi) = bounds
        .chain(reference)
        .chain(marks.iter().map(|m| m.value))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return Scale::Linear { lo: 0.0, hi: 1.0 };
    }
    Scale::linear_covering(lo, hi)
}

/// Draws the series; the `results` results of the scene are set side by side at each cut.
fn draw_panel<'c, 'a>(
    root: &'c Area<'a>,
    panel: &Panel,
    series: &[&Series],
    quantity: Quantity,
    results: usize,
) -> Result<Chart<'c, 'a>, DrawError> {
    let mut ticks: Vec<Tick> = panel
        .x
        .ticks(8)
        .into_iter()
        .filter(|t| t.value < LAST_TICK)
        .collect();
    ticks.push(Tick {
        value: FULL_X,
        text: crate::stats::FULL_CELL.to_string(),
        exponent: None,
    });
    let mut chart = panel.draw_with(root, &ticks)?;
    if quantity == Quantity::Flatness {
        let stroke = Stroke {
            colour: GAUSSIAN,
            width: 1.5,
            dashed: true,
        };
        chart.hline(3.0, &stroke)?;
    }
    let n = results as f64;
    let dx = |s: &Series| (s.result as f64 - (n - 1.0) / 2.0) * DODGE;
    for s in series {
        for p in &s.points {
            if let Some(err) = p.err {
                chart.error_bar(p.r + dx(s), p.value, err, s.colour)?;
            }
        }
    }
    for s in series {
        for p in &s.points {
            let at = (p.r + dx(s), p.value);
            chart.marker(species_shape(s.species), at, s.colour, p.err.is_some())?;
        }
    }
    Ok(chart)
}

fn legend_entries(series: &[Series], quantity: Quantity) -> Vec<Entry> {
    let mut entries: Vec<Entry> = series
        .iter()
        .filter(|s| !s.points.is_empty())
        .map(|s| Entry {
            label: s.label.clone(),
            colour: s.colour.to_string(),
            symbol: Symbol::Marker {
                shape: species_shape(s.species),
                filled: true,
            },
        })
        .collect();
    if quantity == Quantity::Flatness {
        entries.push(Entry {
            label: "Gaussian, F = 3".to_string(),
            colour: GAUSSIAN.to_string(),
            symbol: Symbol::Line { dashed: true },
        });
    }
    if series
        .iter()
        .flat_map(|s| &s.points)
        .any(|p| p.err.is_none())
    {
        entries.push(Entry {
            label: "open: no reliable error".to_string(),
            colour: "#444444".to_string(),
            symbol: Symbol::Marker {
                shape: Shape::Square,
                filled: false,
            },
        });
    }
    entries
}
