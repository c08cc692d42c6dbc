//! The points of a study: each a result directory (`bilayer run`, a sweep point's `result`,
//! or a stored reference: stats.csv and provenance.json or run.json), or a row of a sweep
//! run here. Every file is read bounded and every refusal names the file and the field.

use super::Observable;
use crate::scene::Scene;
use crate::sweep::table::{Observables, Row};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The largest stats.csv read (bytes): a few dozen rows of a few hundred bytes.
const MAX_STATS_BYTES: u64 = 4 << 20;

/// The largest provenance.json or run.json read (bytes): a scene and one record per run.
const MAX_PROVENANCE_BYTES: u64 = 64 << 20;

/// The fields of a scene that two points of a study may differ in: the ladder's own path,
/// and the recorded duration (which changes the errors, not what is measured).
pub const MAY_DIFFER: [&str; 2] = [super::LADDER_PATH, "time.sample"];

/// An observable and its standard error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Measured {
    /// The value.
    pub value: f64,
    /// Its quoted standard error, if any.
    pub err: Option<f64>,
}

/// One rung of the ladder.
#[derive(Debug, Clone, PartialEq)]
pub struct LadderPoint {
    /// Where it comes from (a directory).
    pub source: String,
    /// Its scene.
    pub scene: Scene,
    /// Runs merged.
    pub runs: u64,
    /// The four observables, in [`Observable::ALL`] order.
    pub measured: [Measured; 4],
}

impl LadderPoint {
    /// Its time step (s).
    pub fn dt(&self) -> f64 {
        self.scene.dt()
    }

    /// t_c / dt.
    pub fn steps_per_collision(&self) -> f64 {
        self.scene.contact.collision_time / self.dt()
    }

    /// One observable.
    pub fn get(&self, observable: Observable) -> Measured {
        self.measured[observable.index()]
    }

    /// The point of a sweep row and its scene.
    pub fn of_row(row: &Row, scene: &Scene, source: &Path) -> LadderPoint {
        let pair = |o: &Observables| {
            [
                Measured {
                    value: o.mean_v2,
                    err: o.mean_v2_err,
                },
                Measured {
                    value: o.flatness,
                    err: o.flatness_err,
                },
            ]
        };
        let [lv2, lf] = pair(&row.lower);
        let [tv2, tf] = pair(&row.tracer);
        LadderPoint {
            source: source.display().to_string(),
            scene: scene.clone(),
            runs: row.runs as u64,
            measured: [lv2, lf, tv2, tf],
        }
    }
}

/// Why a point cannot join a study.
#[derive(Debug, thiserror::Error)]
pub enum PointsError {
    /// A file is missing, unreadable, or not what it should be.
    #[error("{}: {why}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong and what to do.
        why: String,
    },
    /// Two points' scenes differ in more than the ladder.
    #[error(
        "{}: its scene differs from {}'s in {fields}: a dt study needs scenes that differ only \
         in {} (and time.sample); give points of one scene",
        path.display(), first.display(), super::LADDER_PATH
    )]
    SceneDiffers {
        /// The later point's scene file.
        path: PathBuf,
        /// The first point's directory.
        first: PathBuf,
        /// `field (this against that)`, comma-separated.
        fields: String,
    },
    /// Two points at the same dt.
    #[error("{} and {}: both at {} = {n}; give each dt once", first.display(), second.display(), super::LADDER_PATH)]
    SameDt {
        /// One directory.
        first: PathBuf,
        /// The other.
        second: PathBuf,
        /// Their steps per collision.
        n: f64,
    },
}

fn file_error(path: &Path, why: impl Into<String>) -> PointsError {
    PointsError::File {
        path: path.to_path_buf(),
        why: why.into(),
    }
}

/// Reads every directory and checks that their scenes differ only in [`MAY_DIFFER`] and
/// that no dt repeats; the points in the order given.
pub fn load_all(dirs: &[PathBuf]) -> Result<Vec<LadderPoint>, PointsError> {
    let points: Vec<(LadderPoint, PathBuf)> =
        dirs.iter().map(|d| load(d)).collect::<Result<_, _>>()?;
    if let Some(((first, _), rest)) = points.split_first() {
        for (point, scene_file) in rest {
            check_same_scene(first, point, scene_file)?;
        }
    }
    for (i, (a, _)) in points.iter().enumerate() {
        if let Some((b, _)) = points[..i].iter().find(|(b, _)| b.dt() == a.dt()) {
            return Err(PointsError::SameDt {
                first: b.source.clone().into(),
                second: a.source.clone().into(),
                n: a.steps_per_collision(),
            });
        }
    }
    Ok(points.into_iter().map(|(p, _)| p).collect())
}

/// One result directory: its point and the file its scene came from.
pub fn load(dir: &Path) -> Result<(LadderPoint, PathBuf), PointsError> {
    let (scene, scene_file) = scene_of(dir)?;
    let stats = dir.join("stats.csv");
    let (measured, runs) = full_cell(&stats)?;
    Ok((
        LadderPoint {
            source: dir.display().to_string(),
            scene,
            runs,
            measured,
        },
        scene_file,
    ))
}

/// The scene recorded in `provenance.json` (a stored reference) or `run.json` (a run).
fn scene_of(dir: &Path) -> Result<(Scene, PathBuf), PointsError> {
    let path = ["provenance.json", "run.json"]
        .iter()
        .map(|f| dir.join(f))
        .find(|p| p.is_file())
        .ok_or_else(|| {
            file_error(
                &dir.join("provenance.json"),
                "no provenance.json or run.json: give a result directory of `bilayer run`, a \
                 sweep point's result or a stored reference",
            )
        })?;
    let text = crate::files::read_text_bounded(&path, MAX_PROVENANCE_BYTES, "a provenance record")
        .map_err(|e| file_error(&path, e.to_string()))?;
    let json: serde_json::Value =
        serde_json::from_str(&text).map_err(|e| file_error(&path, format!("not JSON: {e}")))?;
    let toml = json
        .get("scene_toml")
        .and_then(|v| v.as_str())
        .ok_or_else(|| file_error(&path, "field scene_toml: missing or not text"))?;
    let scene = Scene::parse_toml(toml, &format!("{} scene_toml", path.display()))
        .map_err(|e| file_error(&path, format!("field scene_toml: {e}")))?;
    scene
        .validate()
        .map_err(|e| file_error(&path, format!("field scene_toml: {e}")))?;
    Ok((scene, path))
}

/// The four full-cell camera observables of stats.csv and its runs.
fn full_cell(path: &Path) -> Result<([Measured; 4], u64), PointsError> {
    let text = crate::files::read_text_bounded(path, MAX_STATS_BYTES, "a stats.csv")
        .map_err(|e| file_error(path, e.to_string()))?;
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| file_error(path, format!("header: {e}")))?
        .clone();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| file_error(path, format!("no column {name}: not a bilayer stats.csv")))
    };
    let [kind, species, cut, v2, v2_err, f, f_err, runs] = [
        "kind",
        "species",
        "cut",
        "mean_v2",
        "mean_v2_err",
        "flatness",
        "flatness_err",
        "runs",
    ]
    .map(column);
    let (kind, species, cut) = (kind?, species?, cut?);
    let (v2, v2_err, f, f_err, runs) = (v2?, v2_err?, f?, f_err?, runs?);
    let mut found: BTreeMap<String, ([Measured; 2], u64)> = BTreeMap::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            file_error(
                path,
                format!("line {line}: {e} (truncated? regenerate the result)"),
            )
        })?;
        if &record[kind] != "camera" || &record[cut] != "full_cell" {
            continue;
        }
        let line = record.position().map_or(0, |p| p.line());
        let number = |i: usize, field: &str| -> Result<f64, PointsError> {
            let text = &record[i];
            text.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    file_error(
                        path,
                        format!(
                            "line {line}: field {field}: `{}` is not a finite number",
                            crate::files::printable_line(text)
                        ),
                    )
                })
        };
        let error = |i: usize, field: &str| match &record[i] {
            "" => Ok(None),
            _ => number(i, field).map(Some),
        };
        let pair = [
            Measured {
                value: number(v2, "mean_v2")?,
                err: error(v2_err, "mean_v2_err")?,
            },
            Measured {
                value: number(f, "flatness")?,
                err: error(f_err, "flatness_err")?,
            },
        ];
        let run_count = record[runs]
            .parse::<u64>()
            .map_err(|_| file_error(path, format!("line {line}: field runs: not a count")))?;
        found.insert(record[species].to_string(), (pair, run_count));
    }
    let mut take = |name: &str| {
        found.remove(name).ok_or_else(|| {
            file_error(
                path,
                format!(
                    "no camera full_cell row of species {name} (truncated? regenerate the result)"
                ),
            )
        })
    };
    let ([lv2, lf], runs) = take("lower")?;
    let ([tv2, tf], _) = take("tracer")?;
    Ok(([lv2, lf, tv2, tf], runs))
}

/// Fails if `point`'s scene differs from `first`'s outside [`MAY_DIFFER`], naming the fields.
fn check_same_scene(
    first: &LadderPoint,
    point: &LadderPoint,
    scene_file: &Path,
) -> Result<(), PointsError> {
    let differing = differing_fields(&first.scene, &point.scene);
    if differing.is_empty() {
        return Ok(());
    }
    Err(PointsError::SceneDiffers {
        path: scene_file.to_path_buf(),
        first: first.source.clone().into(),
        fields: differing.join(", "),
    })
}

/// `path (this against that)` for every scene field in which `a` and `b` differ, except
/// [`MAY_DIFFER`] (and `time.dt`, the ladder's other spelling).
pub fn differing_fields(a: &Scene, b: &Scene) -> Vec<String> {
    let (fa, fb) = (flatten(a), flatten(b));
    let mut paths: Vec<&String> = fa.keys().chain(fb.keys()).collect();
    paths.sort();
    paths.dedup();
    paths
        .into_iter()
        .filter(|p| !MAY_DIFFER.contains(&p.as_str()) && p.as_str() != "time.dt")
        .filter(|p| fa.get(*p) != fb.get(*p))
        .map(|p| {
            let show = |v: Option<&String>| v.map_or("unset".to_string(), |v| v.clone());
            format!("{p} ({} against {})", show(fb.get(p)), show(fa.get(p)))
        })
        .collect()
}

/// The scene's fields as dotted paths and their TOML values.
fn flatten(scene: &Scene) -> BTreeMap<String, String> {
    let value = toml::Value::try_from(scene).expect("a Scene always serialises");
    let mut out = BTreeMap::new();
    flatten_into("", &value, &mut out);
    out
}

fn flatten_into(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, String>) {
    match value {
        toml::Value::Table(table) => {
            for (k, v) in table {
                let path = match prefix {
                    "" => k.clone(),
                    _ => format!("{prefix}.{k}"),
                };
                flatten_into(&path, v, out);
            }
        }
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}
