//! The figure of a sweep: the full-cell flatness F and <v^2> of the tracer and the lower layer
//! against a swept parameter, with their quoted errors, and the published values marked on the
//! F panel. Drawn with the report's SVG kit for `bilayer sweep` (its `sweep_<path>.svg`,
//! `crate::sweep::figure`) and for the report's sensitivity findings (from stored sweeps).

use crate::paper::{PaperValue, Region, Source};
use crate::report::svg::{
    legend, render, text, Anchor, Area, Chart, DrawError, Entry, Frame, Panel, Scale, Shape,
    Stroke, Symbol,
};
use crate::stats::{Cut, Species, Summary, VelocityKind};

/// The full-cell camera statistics of one species at one point.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Observables {
    /// Flatness F (dimensionless).
    pub flatness: f64,
    /// Its quoted standard error.
    pub flatness_err: Option<f64>,
    /// <v^2> (m^2/s^2).
    pub mean_v2: f64,
    /// Its quoted standard error (m^2/s^2).
    pub mean_v2_err: Option<f64>,
    /// Samples (vx and vy pooled).
    pub samples: u64,
    /// Where the error comes from: "runs", "blocking" or "none".
    pub error_from: &'static str,
}

impl Observables {
    /// The full-cell camera statistics of `species` in `summary` (NaN and no errors where the
    /// group is absent).
    pub fn of(summary: &Summary, species: Species) -> Observables {
        match summary.group(VelocityKind::Camera, species, Cut::All) {
            Some(g) => Observables {
                flatness: g.flatness,
                flatness_err: g.quoted.flatness_err,
                mean_v2: g.mean_v2,
                mean_v2_err: g.quoted.mean_v2_err,
                samples: g.samples,
                error_from: match g.quoted.source {
                    crate::stats::ErrorSource::Runs => "runs",
                    crate::stats::ErrorSource::Blocking => "blocking",
                    crate::stats::ErrorSource::None => "none",
                },
            },
            None => Observables {
                flatness: f64::NAN,
                flatness_err: None,
                mean_v2: f64::NAN,
                mean_v2_err: None,
                samples: 0,
                error_from: "none",
            },
        }
    }
}

const TRACER: &str = "#1f5fa8";
const LOWER: &str = "#c0392b";
const PAPER_TRACER: &str = "#6b9bd1";
const PAPER_LOWER: &str = "#e08a7e";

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

/// One panel of `quantity` (F or <v^2>) for both species (`points`: tracer, lower layer) against
/// `xs`.
fn panel<'c, 'a>(
    root: &'c Area<'a>,
    frame: Frame,
    xs: &[f64],
    x_label: &str,
    points: &[[&Observables; 2]],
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
    let mut ys: Vec<f64> = points
        .iter()
        .flat_map(|[tracer, lower]| {
            let (t, te) = get(tracer);
            let (l, le) = get(lower);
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
        for (&[t, l], &x) in points.iter().zip(xs) {
            let (y, err) = get(if tracer { t } else { l });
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

/// The SVG of a swept parameter: F (left) and <v^2> (right) of the tracer and the lower layer
/// (`points`, one [tracer, lower layer] per point) against its values `xs`, labelled
/// `x_label`, with the published values `paper` marked on the F panel; `title` under the
/// panels.
pub fn svg(
    x_label: &str,
    xs: &[f64],
    points: &[[&Observables; 2]],
    title: &str,
    paper: &[PaperValue],
) -> String {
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
    render((1100.0, 580.0), |root| {
        panel(root, frame(90.0), xs, x_label, points, true, paper)?;
        panel(root, frame(620.0), xs, x_label, points, false, &[])?;
        text(root, (560.0, 470.0), 15.0, Anchor::Start, title)?;
        legend::draw(root, (90.0, 450.0), &entries)
    })
}
