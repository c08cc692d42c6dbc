//! Parameter sweeps: `--set PATH=V1,V2,...` axes expanded into points (a grid or a zip), each
//! point a scene with its overrides applied and validated before anything runs.
//!
//! A sweep directory holds `sweep.json` (the base scene, the axes and every point's
//! overrides and scene hash), one job plan per point (`points/pNN/plan`, a
//! [`crate::jobs::Plan`] of the point's scene: resumable, local or Slurm), the merged result
//! of each point (`points/pNN/result`, the files `bilayer run` writes), the table
//! `sweep.csv` ([`table`]) and the figures ([`figure`]). A directory of per-point plans
//! rather than one plan of many scenes: a plan holds one scene, and keeping it so lets every
//! point be run, checked and merged with `bilayer jobs` alone.

pub mod figure;
pub mod manifest;
pub mod merge;
pub mod run;
pub mod table;

pub use run::{Sweep, SweepRequest};

use crate::scene::overrides::{self, Override, OverrideError};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

/// One swept parameter: a TOML path and the values it takes, as given.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Axis {
    /// The dotted path, e.g. `contact.lower_lower.friction`.
    pub path: String,
    /// The values, each a TOML value or bare string (see [`crate::scene::overrides`]).
    pub values: Vec<String>,
}

/// How several axes combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Combine {
    /// Every combination (the product of the axes), the first axis varying slowest.
    #[default]
    Grid,
    /// The k-th value of every axis together; the axes must have equal lengths.
    Zip,
}

/// Why a sweep cannot be expanded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// Not `PATH=V1,V2,...`.
    #[error("--set {0}: expected PATH=V1,V2,..., e.g. contact.lower_lower.friction=0,0.1,0.3")]
    Syntax(String),
    /// Zipped axes of different lengths.
    #[error("--zip needs every --set to have as many values: {0}")]
    ZipLengths(String),
    /// The same path swept twice.
    #[error("--set {0} is given twice")]
    Repeated(String),
    /// No axis.
    #[error("a sweep needs at least one --set PATH=V1,V2,...")]
    NoAxis,
    /// Too many points.
    #[error("{0} points: at most {MAX_POINTS} per sweep")]
    TooMany(usize),
    /// A point's overrides are refused (unknown path, wrong type, invalid value).
    #[error("point {point}: {error}")]
    Override {
        /// The point's index.
        point: usize,
        /// Why.
        error: OverrideError,
    },
}

/// Most points of one sweep: 1000 (a grid of three axes of ten values).
pub const MAX_POINTS: usize = 1000;

impl std::str::FromStr for Axis {
    type Err = SweepError;

    /// Parses `PATH=V1,V2,...`; commas inside brackets, braces or quotes do not split.
    fn from_str(text: &str) -> Result<Axis, SweepError> {
        let (path, values) = text
            .split_once('=')
            .ok_or_else(|| SweepError::Syntax(text.to_string()))?;
        let values = split_top_level(values);
        if path.trim().is_empty() || values.iter().any(|v| v.is_empty()) {
            return Err(SweepError::Syntax(text.to_string()));
        }
        Ok(Axis {
            path: path.trim().to_string(),
            values,
        })
    }
}

/// Splits at commas outside `[]`, `{}` and quotes; trims each piece.
fn split_top_level(text: &str) -> Vec<String> {
    let (mut depth, mut quote, mut pieces, mut current) = (0i32, None, Vec::new(), String::new());
    for c in text.chars() {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth -= 1,
            (None, ',') if depth == 0 => {
                pieces.push(current.trim().to_string());
                current.clear();
                continue;
            }
            _ => {}
        }
        current.push(c);
    }
    pieces.push(current.trim().to_string());
    pieces
}

/// One point of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    /// Index in the sweep (0-based), also its directory `pNN`.
    pub index: usize,
    /// One value per axis, in axis order, as given.
    pub values: Vec<String>,
    /// The overrides `PATH=VALUE` that make the point's scene.
    pub overrides: Vec<Override>,
    /// The point's validated scene (with the sweep's sample duration).
    pub scene: Scene,
}

impl Point {
    /// The point's directory name, `p00`, `p01`, ... (as wide as the sweep needs).
    pub fn dir_name(&self, points: usize) -> String {
        let width = points.saturating_sub(1).to_string().len().max(2);
        format!("p{:0width$}", self.index)
    }
}

/// Expands `axes` over `base` into points (`combine`), each validated; `sample` (s), when
/// given, replaces every point's `time.sample`. Every point is checked before any is
/// returned, so a bad value anywhere refuses the whole sweep.
pub fn expand(
    base: &Scene,
    axes: &[Axis],
    combine: Combine,
    sample: Option<f64>,
) -> Result<Vec<Point>, SweepError> {
    if axes.is_empty() {
        return Err(SweepError::NoAxis);
    }
    for (i, a) in axes.iter().enumerate() {
        if axes[..i].iter().any(|b| b.path == a.path) {
            return Err(SweepError::Repeated(a.path.clone()));
        }
    }
    let combos: Vec<Vec<usize>> = match combine {
        Combine::Zip => {
            let n = axes[0].values.len();
            if axes.iter().any(|a| a.values.len() != n) {
                let lengths: Vec<String> = axes
                    .iter()
                    .map(|a| format!("{} has {}", a.path, a.values.len()))
                    .collect();
                return Err(SweepError::ZipLengths(lengths.join(", ")));
            }
            (0..n).map(|k| vec![k; axes.len()]).collect()
        }
        Combine::Grid => {
            let total = axes
                .iter()
                .try_fold(1usize, |acc, a| acc.checked_mul(a.values.len()))
                .unwrap_or(usize::MAX);
            if total > MAX_POINTS {
                return Err(SweepError::TooMany(total));
            }
            let mut combos = vec![vec![]];
            for a in axes {
                combos = combos
                    .into_iter()
                    .flat_map(|c| {
                        (0..a.values.len()).map(move |k| {
                            let mut c = c.clone();
                            c.push(k);
                            c
                        })
                    })
                    .collect();
            }
            combos
        }
    };
    if combos.len() > MAX_POINTS {
        return Err(SweepError::TooMany(combos.len()));
    }
    combos
        .into_iter()
        .enumerate()
        .map(|(index, combo)| {
            let values: Vec<String> = combo
                .iter()
                .zip(axes)
                .map(|(&k, a)| a.values[k].clone())
                .collect();
            let fail = |error| SweepError::Override {
                point: index,
                error,
            };
            let overrides: Vec<Override> = axes
                .iter()
                .zip(&values)
                .map(|(a, v)| format!("{}={v}", a.path).parse())
                .collect::<Result<_, _>>()
                .map_err(fail)?;
            let mut scene = overrides::apply(base, &overrides).map_err(fail)?;
            if let Some(s) = sample {
                scene.time.sample = s;
                scene.validate().map_err(|error| {
                    fail(OverrideError::Invalid {
                        overrides: format!("(--duration {s})"),
                        error,
                    })
                })?;
            }
            Ok(Point {
                index,
                values,
                overrides,
                scene,
            })
        })
        .collect()
}

/// The numeric value of an axis value, if it is a number (then the axis is plotted against
/// it; otherwise the values are categories in order).
pub fn numeric(value: &str) -> Option<f64> {
    match overrides::parse_value(value) {
        toml::Value::Float(x) => Some(x),
        toml::Value::Integer(i) => Some(i as f64),
        _ => None,
    }
}

/// Area fraction of the lower layer, N pi d^2 / 4 over the cell's area (pi R^2 or lx ly).
pub fn lower_coverage(scene: &Scene) -> f64 {
    let disc = std::f64::consts::PI * scene.species.lower.diameter.powi(2) / 4.0;
    let area = match (scene.cell_radius(), scene.periods()) {
        (Some(r), _) => std::f64::consts::PI * r * r,
        (None, Some((lx, ly))) => lx * ly,
        (None, None) => f64::NAN,
    };
    scene.lower_count() as f64 * disc / area
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s46() -> Scene {
        crate::scene::presets::load("s46").unwrap()
    }

    #[test]
    fn values_split_at_top_level_commas_only() {
        let a: Axis = "sampling.radial_cuts=[0.4, 0.5],[0.6]".parse().unwrap();
        assert_eq!(a.values, vec!["[0.4, 0.5]", "[0.6]"]);
        let a: Axis = "drive.gamma_kind=rms,peak".parse().unwrap();
        assert_eq!(a.values, vec!["rms", "peak"]);
        assert!("drive.gamma_kind=rms,".parse::<Axis>().is_err());
        assert!("friction".parse::<Axis>().is_err());
    }

    #[test]
    fn grid_and_zip_expand_in_order_and_validate_every_point() {
        let axes: Vec<Axis> = [
            "contact.lower_lower.friction=0,0.1,0.3",
            "lower_layer.arrangement.count=40,46,52",
        ]
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
        let grid = expand(&s46(), &axes, Combine::Grid, Some(0.5)).unwrap();
        assert_eq!(grid.len(), 9);
        assert_eq!(grid[1].values, vec!["0", "46"]);
        assert_eq!(grid[1].scene.lower_count(), 46);
        assert_eq!(grid[3].scene.contact.lower_lower.friction, 0.1);
        assert!(grid.iter().all(|p| p.scene.time.sample == 0.5));
        let zip = expand(&s46(), &axes, Combine::Zip, None).unwrap();
        assert_eq!(zip.len(), 3);
        assert_eq!(zip[2].values, vec!["0.3", "52"]);
        assert_eq!(zip[0].dir_name(3), "p00");
        let bad: Axis = "contact.lower_lower.friction=0.1,-1".parse().unwrap();
        let e = expand(&s46(), &[bad], Combine::Grid, None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("point 1") && e.contains("contact.lower_lower.friction"),
            "{e}"
        );
        let unknown: Axis = "contact.lower_lowr.friction=0.1".parse().unwrap();
        assert!(expand(&s46(), &[unknown], Combine::Grid, None).is_err());
    }

    #[test]
    fn s46_coverage_is_the_paper_s_0_73() {
        let c = lower_coverage(&s46());
        assert!((c - 0.73).abs() < 0.005, "{c}");
    }
}
