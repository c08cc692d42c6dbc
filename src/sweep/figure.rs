//! The sweep's figures: for each swept parameter, the full-cell flatness F and <v^2> of the
//! tracer and the lower layer against it, with their quoted errors, and the paper's values
//! (the full-cell ones of [`crate::paper::values_for`]) marked on the F panel. A parameter whose values are not numbers
//! is plotted against the values' positions 0, 1, ... (named on the axis label).

use super::table::{Observables, Row};
use super::{numeric, Axis};
use crate::paper::{PaperValue, Region, Source};
use crate::report::svg::{
    legend, render, text, Anchor, Area, Chart, DrawError, Entry, Frame, Panel, Scale, Shape,
    Stroke, Symbol,
};
use crate::stats::Species;

const TRACER: &str = "#1f5fa8";
const LOWER: &str = "#c0392b";
const PAPER_TRACER: &str = "#6b9bd1";
const PAPER_LOWER: &str = "#e08a7e";

/// The x value of each row on axis `k` and the axis label.
fn x_values(axes: &[Axis], k: usize, rows: &[Row]) -> (Vec<f64>, String) {
    let axis = &axes[k];
    if axis.values.iter().all(|v| numeric(v).is_some()) {
        let xs = rows
            .iter()
            .map(|r| numeric(&r.values[k]).unwrap_or(f64::NAN))
            .collect();
        return (xs, axis.path.clone());
    }
    let xs = rows
        .iter()
        .map(|r| {
            axis.values
                .iter()
                .position(|v| *v == r.values[k])
                .map_or(f64::NAN, |i| i as f64)
        })
        .collect();
    let names: Vec<String> = axis
        .values
        .iter()
        .enumerate()
        .map(|(i, v)| format!("{i} = {v}"))
        .collect();
    (xs, format!("{} ({})", axis.path, names.join(", ")))
}

fn covering(values: impl Iterator<Item = f64> + Clone) -> Scale {
    let finite = values.filter(|v| v.is_finite());
    let lo = finite.clone().fold(f64::INFINITY, f64::min);
    let hi = finite.fold(f64::NEG_INFINITY, f64::max);
    if lo.is_finite() {
        Scale::linear_covering(lo, hi)
    } else {
        Scale::Linear { lo: 0.0, hi: 1.0 }
    }
}

/// One panel of `quantity` (F or <v^2>) for both species against `xs`.
fn panel<'c, 'a>(
    root: &'c Area<'a>,
    frame: Frame,
    xs: &[f64],
    x_label: &str,
    rows: &[Row],
    flatness: bool,
    paper: &[PaperValue],
) -> Result<Chart<'c, 'a>, DrawError> {
    let get = |o: &Observables| {
        if flatness {
            (o.flatness, o.flatness_err.unwrap_or(0.0))
        } else {
            (o.mean_v2, o.mean_v2_err.unwrap_or(0.0))
        }
    };
    let mut ys: Vec<f64> = rows
        .iter()
        .flat_map(|r| {
            let (t, te) = get(&r.tracer);
            let (l, le) = get(&r.lower);
            [t - te, t + te, l - le, l + le]
        })
        .collect();
    if flatness {
        ys.extend(paper.iter().map(|p| p.flatness));
    }
    let x_lo = xs
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::INFINITY, f64::min);
    let x_hi = xs
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let pad = if x_hi > x_lo {
        0.08 * (x_hi - x_lo)
    } else {
        0.5
    };
    let p = Panel {
        frame,
        x: covering([x_lo - pad, x_hi + pad].into_iter()),
        // <v^2> of the tracer and the lower layer differ ~25-fold: a log axis shows both.
        y: if flatness {
            covering(ys.into_iter())
        } else {
            Scale::log_covering(ys.into_iter(), 6).unwrap_or(Scale::Linear { lo: 0.0, hi: 1.0 })
        },
        x_label: x_label.to_string(),
        y_label: if flatness {
            "flatness F (full cell)".to_string()
        } else {
            "<v^2> (m^2/s^2, full cell, log scale)".to_string()
        },
        title: if flatness {
            "F = <v^4>/<v^2>^2".to_string()
        } else {
            "<v^2>".to_string()
        },
    };
    let mut chart = p.draw(root)?;
    if flatness {
        for v in paper {
            // The paper's simulation solid, the experiment dashed.
            let stroke = Stroke {
                colour: paper_colour(v),
                width: 1.5,
                dashed: v.source == Source::Experiment,
            };
            chart.hline(v.flatness, &stroke)?;
        }
    }
    for (tracer, colour, shape) in [
        (true, TRACER, Shape::Circle),
        (false, LOWER, Shape::Triangle),
    ] {
        for (r, &x) in rows.iter().zip(xs) {
            let (y, err) = get(if tracer { &r.tracer } else { &r.lower });
            chart.error_bar(x, y, err, colour)?;
            chart.marker(shape, (x, y), colour, true)?;
        }
    }
    Ok(chart)
}

/// A published value's legend: "paper simulation, tracer (full cell)", "experiment, lower
/// layer" (the experiment's layer average).
fn paper_label(v: &PaperValue) -> String {
    let species = match v.species {
        Species::Tracer => "tracer",
        Species::Lower => "lower layer",
    };
    let region = match v.region {
        Region::FullCell => " (full cell)",
        Region::CutAverage | Region::Within(_) => "",
    };
    format!("{}, {species}{region}", v.source.name())
}

/// The colour of a published value's line: the tracer's or the lower layer's.
fn paper_colour(v: &PaperValue) -> &'static str {
    match v.species {
        Species::Tracer => PAPER_TRACER,
        Species::Lower => PAPER_LOWER,
    }
}

/// The published values a sweep of scene `name` is drawn against: those of
/// [`crate::paper::values_for`] that describe the full cell (the F panel's region).
pub fn paper_values(name: &str) -> Vec<PaperValue> {
    crate::paper::values_for(name)
        .filter(|v| v.cut().is_none())
        .copied()
        .collect()
}

/// The SVG of swept parameter `k`: F (left) and <v^2> (right) against it.
pub fn svg(axes: &[Axis], k: usize, rows: &[Row], paper: &[PaperValue]) -> String {
    let (xs, x_label) = x_values(axes, k, rows);
    let frame = |x| Frame {
        x,
        y: 40.0,
        w: 400.0,
        h: 330.0,
    };
    let mut entries = vec![
        Entry {
            label: "tracer".into(),
            colour: TRACER.into(),
            symbol: Symbol::Marker {
                shape: Shape::Circle,
                filled: true,
            },
        },
        Entry {
            label: "lower layer".into(),
            colour: LOWER.into(),
            symbol: Symbol::Marker {
                shape: Shape::Triangle,
                filled: true,
            },
        },
    ];
    entries.extend(paper.iter().map(|v| Entry {
        label: format!("{} F = {}", paper_label(v), v.flatness),
        colour: paper_colour(v).into(),
        symbol: Symbol::Line {
            dashed: v.source == Source::Experiment,
        },
    }));
    let title = format!("sweep of {} (errors: quoted standard errors)", axes[k].path);
    render((1100.0, 580.0), |root| {
        panel(root, frame(90.0), &xs, &x_label, rows, true, paper)?;
        panel(root, frame(620.0), &xs, &x_label, rows, false, &[])?;
        text(root, (560.0, 470.0), 15.0, Anchor::Start, &title)?;
        legend::draw(root, (90.0, 450.0), &entries)
    })
}

/// The figure's file name for parameter `path`: `sweep_<path with . as _>.svg`.
pub fn file_name(path: &str) -> String {
    format!("sweep_{}.svg", path.replace('.', "_"))
}
