//! The distribution over runs: each run's full-cell F and <v^2> (relative to the merged
//! <v^2>) as small open markers per code and species, beside the merged value with its error
//! bar (filled).

use super::style::{group_colours, species_shape, species_title};
use super::Figure;
use crate::report::comparison::camera_groups;
use crate::report::group::SceneGroup;
use crate::report::svg::legend::{self, Entry, Symbol};
use crate::report::svg::{render, Area, Chart, DrawError, Frame, Panel, Scale, Tick};
use crate::stats::{Cut, GroupSummary, Species};

const PANEL_W: f64 = 360.0;
const PANEL_H: f64 = 280.0;
const LEFT: f64 = 84.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 60.0;
/// Offset of the species within a code's slot (x units: one slot per code).
const SPECIES_DX: f64 = 0.2;
/// Offset of the per-run markers from the merged marker (x units).
const RUNS_DX: f64 = 0.08;

/// One panel's quantity.
#[derive(Clone, Copy)]
enum What {
    Flatness,
    RelativeV2,
}

impl What {
    /// (merged value, its error, per-run values) of a group.
    fn values(self, g: &GroupSummary) -> (f64, Option<f64>, Vec<f64>) {
        match self {
            What::Flatness => (
                g.flatness,
                g.quoted.flatness_err,
                g.seeds.per_run.iter().map(|r| r.flatness).collect(),
            ),
            What::RelativeV2 => (
                1.0,
                g.quoted.mean_v2_err.map(|e| e / g.mean_v2),
                g.seeds
                    .per_run
                    .iter()
                    .map(|r| r.mean_v2 / g.mean_v2)
                    .collect(),
            ),
        }
    }

    fn label(self) -> &'static str {
        match self {
            What::Flatness => "F, full cell  (dimensionless)",
            What::RelativeV2 => "<v²> / merged <v²>, full cell",
        }
    }
}

/// The figure of a scene whose results have at least two runs each; None otherwise.
pub fn runs_figure(group: &SceneGroup) -> Option<Figure> {
    if !group.results.iter().any(|r| {
        Species::ALL
            .iter()
            .any(|&s| full(r, s).is_some_and(|g| g.seeds.per_run.len() > 1))
    }) {
        return None;
    }
    let n = group.results.len() as f64;
    let ticks: Vec<Tick> = group
        .results
        .iter()
        .enumerate()
        .map(|(i, r)| Tick {
            value: i as f64,
            text: r.label.to_string(),
            exponent: None,
        })
        .collect();
    let entries: Vec<Entry> = Species::ALL
        .iter()
        .flat_map(|&s| {
            [
                Entry {
                    label: format!("{}: merged ± error", species_title(s)),
                    colour: "#222222".to_string(),
                    symbol: Symbol::Marker {
                        shape: species_shape(s),
                        filled: true,
                    },
                },
                Entry {
                    label: format!("{}: one run", species_title(s)),
                    colour: "#222222".to_string(),
                    symbol: Symbol::Marker {
                        shape: species_shape(s),
                        filled: false,
                    },
                },
            ]
        })
        .collect();
    let panels = [What::Flatness, What::RelativeV2];
    let legend_x = panels.len() as f64 * (LEFT + PANEL_W + RIGHT) + 4.0;
    let size = (
        legend_x + legend::width(&entries) + 12.0,
        TOP + PANEL_H + BOTTOM,
    );
    let svg = render(size, |root| {
        for (k, what) in panels.into_iter().enumerate() {
            let panel = Panel {
                frame: Frame::in_row(k, (LEFT, RIGHT), TOP, (PANEL_W, PANEL_H)),
                x: Scale::Linear {
                    lo: -0.5,
                    hi: n - 0.5,
                },
                y: y_scale(group, what),
                x_label: "code".to_string(),
                y_label: what.label().to_string(),
                title: format!("{}: runs, full cell", group.scene_name),
            };
            draw_panel(root, &panel, &ticks, group, what)?;
        }
        legend::draw(root, (legend_x, TOP), &entries)
    });
    Some(Figure {
        file_name: format!("{}-runs.svg", group.id),
        caption: format!(
            "Scene {}: every run's full-cell F and <v²> (relative to the merged <v²>), open, \
             beside the merged value ± its quoted error, filled; the spread of the runs is what \
             the error of the mean rests on.",
            group.scene_name
        ),
        svg,
    })
}

/// The full-cell summary of species `s` in result `r`, when it has samples.
fn full(r: &crate::report::group::Labelled, s: Species) -> Option<GroupSummary> {
    camera_groups(&r.result.summary)
        .find(|g| g.species == s && g.cut == Cut::All && g.samples > 0)
        .cloned()
}

/// A linear scale over every merged value +- its error and every run's value.
fn y_scale(group: &SceneGroup, what: What) -> Scale {
    let mut values = Vec::new();
    for r in &group.results {
        for s in Species::ALL {
            if let Some(g) = full(r, s) {
                let (m, e, runs) = what.values(&g);
                values.extend([m - e.unwrap_or(0.0), m + e.unwrap_or(0.0)]);
                values.extend(runs);
            }
        }
    }
    let finite = values.iter().copied().filter(|v| v.is_finite());
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo <= hi {
        Scale::linear_covering(lo, hi)
    } else {
        Scale::Linear { lo: 0.0, hi: 1.0 }
    }
}

/// One panel: per code and species, every run (open, offset) and the merged value ± error.
fn draw_panel<'c, 'a>(
    root: &'c Area<'a>,
    panel: &Panel,
    ticks: &[Tick],
    group: &SceneGroup,
    what: What,
) -> Result<Chart<'c, 'a>, DrawError> {
    let mut chart = panel.draw_with(root, ticks)?;
    let colours = group_colours(group);
    for (i, (r, colour)) in group.results.iter().zip(&colours).enumerate() {
        for (j, s) in Species::ALL.into_iter().enumerate() {
            let Some(g) = full(r, s) else { continue };
            let (m, e, runs) = what.values(&g);
            let x = i as f64 + (j as f64 - 0.5) * 2.0 * SPECIES_DX;
            for v in runs {
                chart.marker(species_shape(s), (x + RUNS_DX, v), colour, false)?;
            }
            if let Some(err) = e {
                chart.error_bar(x, m, err, colour)?;
            }
            chart.marker(species_shape(s), (x, m), colour, e.is_some())?;
        }
    }
    Ok(chart)
}
