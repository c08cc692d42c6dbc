//! Velocity pdfs P(v/sigma) on a log scale, one curve per radial cut in the paper's colours,
//! with the Gaussian dashed: one figure per scene and species, one panel per code (as the
//! paper's Figures 3 and 4).

use super::style::{cut_colour, non_paper_cuts, species_title, FULL_CELL, GAUSSIAN};
use super::Figure;
use crate::report::comparison::camera_groups;
use crate::report::group::SceneGroup;
use crate::report::svg::legend::{self, Entry, Symbol};
use crate::report::svg::panel::LABEL_FONT;
use crate::report::svg::{
    render, text, Anchor, Area, Chart, DrawError, Frame, Panel, Scale, Stroke,
};
use crate::stats::{Cut, GroupSummary, Species, Summary};

/// Plot area of one panel (px).
const PANEL_W: f64 = 340.0;
const PANEL_H: f64 = 270.0;
/// Margins around a plot area for ticks, labels and the title (px).
const LEFT: f64 = 80.0;
const RIGHT: f64 = 18.0;
const TOP: f64 = 36.0;
const BOTTOM: f64 = 60.0;
/// Most decades shown below the pdf's maximum.
const MAX_DECADES: i32 = 6;
/// The horizontal axis spans at least and at most this many sigma either side of zero.
const MIN_HALF_RANGE: f64 = 3.0;
const MAX_HALF_RANGE: f64 = 8.0;
/// Points of the Gaussian curve per unit v/sigma.
const GAUSSIAN_DENSITY: f64 = 20.0;
/// Radius of the dot on an isolated tail bin (px).
const TAIL_BIN: f64 = 2.6;

/// One curve: a cut's pdf points (v/sigma, P) and its colour and legend label.
struct Curve<'a> {
    label: String,
    colour: &'static str,
    group: &'a GroupSummary,
}

/// The pdf figure of `species` in `group`: one panel per result, sharing both axes.
pub fn pdf_figure(group: &SceneGroup, species: Species) -> Figure {
    let curves: Vec<Vec<Curve>> = group
        .results
        .iter()
        .map(|r| curves(&r.result.summary, species))
        .collect();
    let all = curves.iter().flatten();
    let half_range = half_range(all.clone());
    let y = Scale::log_covering(all.flat_map(|c| visible(c.group, half_range)), MAX_DECADES)
        .unwrap_or(Scale::Log {
            lo_decade: -4,
            hi_decade: 0,
        });
    let x = Scale::Linear {
        lo: -half_range,
        hi: half_range,
    };
    let entries = legend_entries(curves.iter().find(|c| !c.is_empty()).map(Vec::as_slice));
    let n = group.results.len() as f64;
    let legend_x = n * (LEFT + PANEL_W + RIGHT) + 4.0;
    let size = (
        legend_x + legend::width(&entries) + 12.0,
        TOP + PANEL_H + BOTTOM,
    );
    let svg = render(size, |root| {
        for (k, (r, cs)) in group.results.iter().zip(&curves).enumerate() {
            let panel = Panel {
                frame: Frame::in_row(k, (LEFT, RIGHT), TOP, (PANEL_W, PANEL_H)),
                x,
                y,
                x_label: "v/σ  (camera vx, vy; σ = √<v²> of the cut)".to_string(),
                y_label: "P(v/σ)  (per unit v/σ)".to_string(),
                title: format!("{}: {}", r.label, species_title(species)),
            };
            draw_panel(root, &panel, cs)?;
        }
        legend::draw(root, (legend_x, TOP), &entries)
    });
    Figure {
        file_name: format!("{}-pdf-{}.svg", group.id, species.name()),
        caption: format!(
            "Scene {}, {}: pdfs of the camera velocity per radial cut (log scale), \
             Gaussian dashed; dots mark isolated tail bins; one panel per code.",
            group.scene_name,
            species_title(species)
        ),
        svg,
    }
}

/// The curves of a summary: its radial cuts, or the full cell when it has none.
fn curves(summary: &Summary, species: Species) -> Vec<Curve<'_>> {
    let groups: Vec<&GroupSummary> = camera_groups(summary)
        .filter(|g| g.species == species)
        .collect();
    let cuts: Vec<f64> = groups
        .iter()
        .filter_map(|g| g.cut.r_over_radius())
        .collect();
    let others = non_paper_cuts(&cuts);
    let full_samples = groups.iter().find(|g| g.cut == Cut::All).map(|g| g.samples);
    let radial: Vec<Curve> = groups
        .iter()
        .filter_map(|g| {
            let r = g.cut.r_over_radius()?;
            let same = full_samples == Some(g.samples) && g.samples > 0;
            Some(Curve {
                label: match same {
                    true => format!("r/R = {r} (= {})", crate::stats::FULL_CELL),
                    false => format!("r/R = {r}"),
                },
                colour: cut_colour(r, &others),
                group: g,
            })
        })
        .collect();
    if !radial.is_empty() {
        return radial;
    }
    groups
        .into_iter()
        .filter(|g| g.cut == Cut::All)
        .map(|g| Curve {
            label: "full cell".to_string(),
            colour: FULL_CELL,
            group: g,
        })
        .collect()
}

/// Half-range of v/sigma: the widest |v/sigma| with a non-zero pdf, rounded up to a whole
/// sigma, within [MIN_HALF_RANGE, MAX_HALF_RANGE].
fn half_range<'a>(curves: impl Iterator<Item = &'a Curve<'a>>) -> f64 {
    curves
        .flat_map(|c| c.group.pdf.iter())
        .filter(|p| p.pdf > 0.0)
        .map(|p| p.v_over_sigma.abs().ceil())
        .fold(MIN_HALF_RANGE, f64::max)
        .min(MAX_HALF_RANGE)
}

/// The pdf values within +-half_range.
fn visible(group: &GroupSummary, half_range: f64) -> impl Iterator<Item = f64> + '_ {
    group
        .pdf
        .iter()
        .filter(move |p| p.v_over_sigma.abs() <= half_range)
        .map(|p| p.pdf)
}

/// Draws the axes, the curves (the outermost cut first, so the smaller cuts' curves stay
/// visible over the larger ones they nearly coincide with), a marker on every isolated tail
/// bin (a non-zero bin between empty ones, which a line cannot show), then the Gaussian on
/// top.
fn draw_panel<'c, 'a>(
    root: &'c Area<'a>,
    panel: &Panel,
    curves: &[Curve],
) -> Result<Chart<'c, 'a>, DrawError> {
    let mut chart = panel.draw(root)?;
    for c in curves.iter().rev() {
        let points: Vec<(f64, f64)> = c
            .group
            .pdf
            .iter()
            .map(|p| (p.v_over_sigma, p.pdf))
            .collect();
        let stroke = Stroke {
            colour: c.colour,
            width: 1.8,
            dashed: false,
        };
        chart.line(&points, &stroke)?;
        for at in isolated(&points) {
            chart.dot(at, TAIL_BIN, c.colour)?;
        }
    }
    draw_gaussian(&mut chart, panel)?;
    if curves.iter().all(|c| c.group.samples == 0) {
        let f = panel.frame;
        text(
            root,
            (f.x + f.w / 2.0, f.y + f.h / 2.0),
            LABEL_FONT,
            Anchor::Middle,
            "no samples",
        )?;
    }
    Ok(chart)
}

/// The points with a positive pdf whose neighbours on both sides are zero or absent.
fn isolated(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let empty = |i: Option<usize>| i.and_then(|i| points.get(i)).is_none_or(|p| p.1 <= 0.0);
    points
        .iter()
        .enumerate()
        .filter(|(i, p)| p.1 > 0.0 && empty(i.checked_sub(1)) && empty(Some(i + 1)))
        .map(|(_, p)| *p)
        .collect()
}

fn draw_gaussian(chart: &mut Chart, panel: &Panel) -> Result<(), DrawError> {
    let Scale::Linear { lo, hi } = panel.x else {
        return Ok(());
    };
    let n = ((hi - lo) * GAUSSIAN_DENSITY).round() as usize;
    let points: Vec<(f64, f64)> = (0..=n)
        .map(|i| {
            let x = lo + (hi - lo) * i as f64 / n as f64;
            (
                x,
                (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt(),
            )
        })
        .collect();
    let stroke = Stroke {
        colour: GAUSSIAN,
        width: 1.5,
        dashed: true,
    };
    chart.line(&points, &stroke)
}

fn legend_entries(curves: Option<&[Curve]>) -> Vec<Entry> {
    let mut entries: Vec<Entry> = curves
        .unwrap_or_default()
        .iter()
        .map(|c| Entry {
            label: c.label.clone(),
            colour: c.colour.to_string(),
            symbol: Symbol::Line { dashed: false },
        })
        .collect();
    entries.push(Entry {
        label: "Gaussian".to_string(),
        colour: GAUSSIAN.to_string(),
        symbol: Symbol::Line { dashed: true },
    });
    entries
}
