//! The distribution over runs: each run's full-cell F and <v^2> per code and species, beside
//! the merged value. Some scenes (s52's lower layer) live in states that outlast a run, so the
//! runs differ by far more than one run's error bar; the mean alone hides that.

use super::comparison::camera_groups;
use super::document::{Block, Table};
use super::figures::style::species_title;
use super::format::{scientific, significant, value_pm};
use super::group::SceneGroup;
use crate::stats::{Cut, Species};

/// Per code and species: runs, merged F and <v^2> with errors, and every run's values.
pub fn runs_table(g: &SceneGroup) -> Vec<Block> {
    let mut table = Table::new(&[
        "code",
        "layer",
        "runs",
        "F (merged)",
        "F per run (min … max)",
        "<v²> (m²/s², merged)",
        "<v²> per run, max/min",
    ])
    .with_text_columns(&[1, 4]);
    let mut details = Vec::new();
    for r in &g.results {
        for species in Species::ALL {
            let Some(grp) = camera_groups(&r.result.summary)
                .find(|x| x.species == species && x.cut == Cut::All)
            else {
                continue;
            };
            let runs = &grp.seeds.per_run;
            let f: Vec<f64> = runs
                .iter()
                .map(|x| x.flatness)
                .filter(|x| x.is_finite())
                .collect();
            let v: Vec<f64> = runs
                .iter()
                .map(|x| x.mean_v2)
                .filter(|x| x.is_finite())
                .collect();
            let (f_lo, f_hi) = range(&f);
            let (v_lo, v_hi) = range(&v);
            table.push(vec![
                r.label.into(),
                species_title(species).into(),
                runs.len().to_string().into(),
                value_pm(grp.flatness, grp.quoted.flatness_err).into(),
                format!("{} … {}", significant(f_lo, 4), significant(f_hi, 4)).into(),
                sci_pm(grp.mean_v2, grp.quoted.mean_v2_err).into(),
                significant(v_hi / v_lo, 3).into(),
            ]);
            details.push(format!(
                "{} {}: F = {}; <v²> = {} m²/s²",
                r.label,
                species_title(species),
                f.iter()
                    .map(|x| significant(*x, 4))
                    .collect::<Vec<_>>()
                    .join(", "),
                v.iter()
                    .map(|x| scientific(*x, 4))
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
    }
    vec![
        Block::Table(table),
        Block::Paragraph(
            "Every run's full-cell values, in run order (seed streams 0, 1, …):".to_string(),
        ),
        Block::List(details),
    ]
}

/// (min, max) of the values; NaN for none.
fn range(values: &[f64]) -> (f64, f64) {
    values
        .iter()
        .fold((f64::NAN, f64::NAN), |(lo, hi), &x| (lo.min(x), hi.max(x)))
}

/// "value ± err" in exponent notation, the value to the decimals of the error's two
/// significant digits (SI values such as <v^2> ~ 1e-4 m^2/s^2).
pub fn sci_pm(value: f64, err: Option<f64>) -> String {
    if !value.is_finite() {
        return "—".to_string();
    }
    match err.filter(|e| e.is_finite() && *e > 0.0) {
        Some(e) => {
            let digits = (value.abs().log10().floor() - e.log10().floor()) as i64 + 2;
            format!(
                "{} ± {}",
                scientific(value, digits.clamp(1, 12) as usize),
                scientific(e, 2)
            )
        }
        None => scientific(value, 4),
    }
}
