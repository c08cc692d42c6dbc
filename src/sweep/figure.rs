//! The sweep's figures: for each swept parameter, the full-cell flatness F and <v^2> of the
//! tracer and the lower layer against it, with their quoted errors, and the paper's values
//! (the full-cell ones of [`crate::paper::values_for`]) marked on the F panel
//! ([`crate::report::figures::sweep`] draws it). A parameter whose values are not numbers is
//! plotted against the values' positions 0, 1, ... (named on the axis label).

use super::table::Row;
use super::{numeric, Axis};
use crate::paper::PaperValue;
pub use crate::report::figures::sweep::paper_values;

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

/// The SVG of swept parameter `k`: F (left) and <v^2> (right) against it.
pub fn svg(axes: &[Axis], k: usize, rows: &[Row], paper: &[PaperValue]) -> String {
    let (xs, x_label) = x_values(axes, k, rows);
    let points: Vec<_> = rows.iter().map(|r| [&r.tracer, &r.lower]).collect();
    let title = format!("sweep of {} (errors: quoted standard errors)", axes[k].path);
    crate::report::figures::sweep::svg(&x_label, &xs, &points, &title, paper)
}

/// The figure's file name for parameter `path`: `sweep_<path with . as _>.svg`.
pub fn file_name(path: &str) -> String {
    format!("sweep_{}.svg", path.replace('.', "_"))
}
