//! converge.svg: each full-cell observable against dt / t_c (so the limit sits at 0), with
//! the points' standard errors as bars and the fit that holds drawn through them (none
//! where no fit holds), drawn with the report's SVG helpers.

use super::study::Study;
use super::Observable;
use crate::report::svg::{
    render, text, Anchor, Area, DrawError, Frame, Panel, Scale, Shape, Stroke,
};

const POINTS: &str = "#1f5fa8";
const FIT: &str = "#c0392b";

/// Samples of a fitted curve drawn per panel.
const CURVE_SAMPLES: usize = 200;

/// The SVG of the study: a row of four panels.
pub fn svg(study: &Study) -> String {
    let title = format!(
        "dt study of {}: points with their standard errors, the fit y = L + c h^p where one holds",
        study.scene
    );
    render((1580.0, 470.0), |root| {
        for (k, observable) in Observable::ALL.into_iter().enumerate() {
            let frame = Frame::in_row(k, (120.0, 10.0), 40.0, (260.0, 300.0));
            panel(root, frame, study, observable)?;
        }
        text(root, (120.0, 440.0), 15.0, Anchor::Start, &title)
    })
}

/// The (x = dt / t_c, y, err) of each point for `observable`.
fn points_of(study: &Study, observable: Observable) -> Vec<(f64, f64, f64)> {
    study
        .points
        .iter()
        .map(|p| {
            let (y, e) = match observable {
                Observable::LowerV2 => (p.lower_v2, p.lower_v2_err),
                Observable::LowerF => (p.lower_f, p.lower_f_err),
                Observable::TracerV2 => (p.tracer_v2, p.tracer_v2_err),
                Observable::TracerF => (p.tracer_f, p.tracer_f_err),
            };
            (1.0 / p.steps_per_collision, y, e.unwrap_or(0.0))
        })
        .collect()
}

fn panel(
    root: &Area,
    frame: Frame,
    study: &Study,
    observable: Observable,
) -> Result<(), DrawError> {
    let points = points_of(study, observable);
    let fit = study.fits[observable.index()].as_ref();
    let x_hi = points.iter().map(|p| p.0).fold(0.0, f64::max) * 1.1;
    let mut ys: Vec<f64> = points.iter().flat_map(|p| [p.1 - p.2, p.1 + p.2]).collect();
    ys.extend(fit.map(|f| f.limit));
    let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let p = Panel {
        frame,
        x: Scale::Linear {
            lo: 0.0,
            hi: x_hi.max(f64::MIN_POSITIVE),
        },
        y: if lo.is_finite() {
            Scale::linear_covering(lo, hi)
        } else {
            Scale::Linear { lo: 0.0, hi: 1.0 }
        },
        x_label: "dt / t_c = 1 / steps_per_collision".to_string(),
        y_label: match observable.relative() {
            true => format!("{} (m^2/s^2, full cell)", observable.label()),
            false => format!("{} (full cell)", observable.label()),
        },
        title: match fit {
            Some(f) if f.order_fitted => format!("{}: p = {:.2}", observable.label(), f.order),
            Some(_) => format!("{}: p = 1 (assumed)", observable.label()),
            None => format!("{}: no fit holds", observable.label()),
        },
    };
    let mut chart = p.draw(root)?;
    if let Some(f) = fit {
        let curve: Vec<(f64, f64)> = (0..=CURVE_SAMPLES)
            .map(|k| {
                let x = x_hi * k as f64 / CURVE_SAMPLES as f64;
                (x, f.at(x * study.collision_time_s))
            })
            .collect();
        let stroke = Stroke {
            colour: FIT,
            width: 1.5,
            dashed: false,
        };
        chart.line(&curve, &stroke)?;
    }
    for (x, y, e) in points {
        chart.error_bar(x, y, e, POINTS)?;
        chart.marker(Shape::Circle, (x, y), POINTS, true)?;
    }
    Ok(())
}
