//! The reference index (`bilayer reference index`): per scene and code the samples, runs,
//! errors, whether each target of the references is met, the command that regenerates it and
//! what that cost, as Markdown (`<root>/README.md`).
//!
//! The targets (full cell, one standard error as quoted by [`crate::stats::plateau`]): the
//! largest tracer-F error and relative lower-layer <v^2> error per scene and code, from
//! `reference/plans.toml` ([`crate::reference::plans`]).

use super::comparison::camera_groups;
use super::document::{Cell, Table};
use super::format::{significant, value_pm};
use super::load::ResultDir;
use super::markdown::table_markdown;
use super::reference::{scene_names, CODES};
use crate::codes::{Code, CodeError};
use crate::stats::{Cut, GroupSummary, Species};
use std::path::Path;

/// The targets of one reference: the largest tracer-F standard error and the largest relative
/// standard error of the lower layer's <v^2> (None: no target).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Targets {
    /// Tracer F, full cell (dimensionless).
    pub tracer_flatness_err: f64,
    /// Lower layer <v^2>, full cell, relative (dimensionless).
    pub lower_v2_rel_err: Option<f64>,
}

/// The targets of `scene` through `code` (`reference/plans.toml`); a frozen lower layer (fz:
/// it moves with the plate, so its horizontal <v^2> is zero) has no <v^2> target.
pub fn targets(scene: &str, code: Code, frozen_lower: bool) -> Targets {
    let entry = crate::reference::plans().entry(scene, code);
    Targets {
        tracer_flatness_err: entry.tracer_flatness_err,
        lower_v2_rel_err: entry.lower_v2_rel_err.filter(|_| !frozen_lower),
    }
}

/// Whether one target is met: yes, no, or not judged (no error quoted).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Met {
    /// The quoted error is within the target.
    Yes,
    /// It is not.
    No,
    /// The group quotes no error (or has no samples): not judged.
    NotJudged,
}

impl Met {
    fn of(err: Option<f64>, target: f64) -> Met {
        match err.filter(|e| e.is_finite()) {
            Some(e) if e <= target => Met::Yes,
            Some(_) => Met::No,
            None => Met::NotJudged,
        }
    }

    fn word(self) -> &'static str {
        match self {
            Met::Yes => "met",
            Met::No => "**not met**",
            Met::NotJudged => "**not judged** (no error)",
        }
    }
}

fn full_cell(r: &ResultDir, species: Species) -> Option<&GroupSummary> {
    camera_groups(&r.summary).find(|g| g.species == species && g.cut == Cut::All)
}

/// The tracer-F and lower-<v^2> verdicts of a reference against its targets.
pub fn judge(r: &ResultDir, code: Code) -> (Met, Option<Met>) {
    let t = targets(&r.run.scene, code, r.scene.lower_layer.frozen);
    let tracer = full_cell(r, Species::Tracer).map_or(Met::NotJudged, |g| {
        Met::of(g.quoted.flatness_err, t.tracer_flatness_err)
    });
    let lower = t.lower_v2_rel_err.map(|target| {
        full_cell(r, Species::Lower).map_or(Met::NotJudged, |g| {
            Met::of(g.quoted.mean_v2_err.map(|e| e / g.mean_v2), target)
        })
    });
    (tracer, lower)
}

/// Why a scene has no usable reference through a code.
#[derive(Debug, Clone, PartialEq)]
pub enum Absence {
    /// The code cannot express the scene (the reason, as the code's emitter gives it): no
    /// reference can exist, and none is expected.
    CannotExpress(String),
    /// An interrupted regeneration's plan is on disk: `done` of its `runs` runs are finished
    /// (`reference regenerate` with the same arguments resumes it).
    UnderWay {
        /// Finished runs.
        done: usize,
        /// Runs of the plan.
        runs: usize,
        /// The plan directory, as found under the index's root.
        plan: String,
    },
    /// Nothing is stored: why it could not be loaded.
    Missing(String),
}

impl Absence {
    /// Looks at `dir` (`<root>/<scene>/<code>`, whose reference failed to load with
    /// `load_error`): a plan beside it, else whether the code can express the scene (the
    /// scene as the other codes' references of it record it, or the preset of that name).
    pub fn of(root: &Path, scene: &str, code: Code, dir: &Path, load_error: &str) -> Absence {
        let plan_dir = crate::reference::plan_dir(dir);
        if let Ok(plan) = crate::jobs::Plan::open(&plan_dir) {
            let states = crate::jobs::status(&plan);
            return Absence::UnderWay {
                done: states
                    .iter()
                    .filter(|s| matches!(s.state, crate::jobs::ChunkState::Done))
                    .count(),
                runs: states.len(),
                plan: plan_dir.display().to_string(),
            };
        }
        let recorded = CODES
            .iter()
            .filter(|&&other| other != code)
            .find_map(|other| ResultDir::load_reference(&root.join(scene).join(other.name())).ok())
            .map(|r| r.scene)
            .or_else(|| crate::valid::ValidScene::load(scene).ok());
        match recorded.map(|s| code.sim().inputs(&s, 0)) {
            Some(Err(why @ (CodeError::Unsupported { .. } | CodeError::Pair { .. }))) => {
                Absence::CannotExpress(why.to_string())
            }
            _ => Absence::Missing(load_error.to_string()),
        }
    }

    /// The index's line for it.
    fn words(&self) -> String {
        match self {
            Absence::CannotExpress(why) => format!("none can exist ({why})"),
            Absence::UnderWay { done, runs, plan } => format!(
                "under way: {done} of {runs} runs done in {plan} (the regenerate command resumes it)"
            ),
            Absence::Missing(why) => format!("no usable reference ({why})"),
        }
    }
}

/// The index of the references of every scene under `root`, as Markdown.
pub fn reference_index(root: &Path) -> String {
    let mut table = Table::new(&[
        "scene",
        "code",
        "runs × sample (s)",
        "tracer samples",
        "tracer F (full cell)",
        "target ≤",
        "tracer target",
        "lower <v²> rel. error",
        "target ≤",
        "lower target",
        "run time (s)",
        "regenerate",
    ])
    .with_text_columns(&[1, 6, 9, 11]);
    let mut remaining = Vec::new();
    for scene in scene_names(root, &[]) {
        for code in CODES {
            let dir = root.join(&scene).join(code.name());
            let command = format!(
                "`bilayer reference regenerate --scene {scene} --code {}`",
                code.name()
            );
            let r = match ResultDir::load_reference(&dir) {
                Ok(r) => r,
                Err(e) => {
                    let absence = Absence::of(root, &scene, code, &dir, &e.to_string());
                    remaining.push(format!("{scene} {}: {}", code.name(), absence.words()));
                    let mut row: Vec<Cell> = vec![scene.as_str().into(), code.name().into()];
                    row.extend((0..9).map(|_| Cell::from("—")));
                    row.push(match absence {
                        Absence::CannotExpress(_) => "— (the code cannot express the scene)".into(),
                        _ => command.into(),
                    });
                    table.push(row);
                    continue;
                }
            };
            let t = targets(&scene, code, r.scene.lower_layer.frozen);
            let (tracer_met, lower_met) = judge(&r, code);
            let tracer = full_cell(&r, Species::Tracer);
            let lower = full_cell(&r, Species::Lower);
            let lower_rel = lower.and_then(|g| g.quoted.mean_v2_err.map(|e| e / g.mean_v2));
            for (what, met) in [("tracer F", Some(tracer_met)), ("lower <v²>", lower_met)] {
                if let Some(m @ (Met::No | Met::NotJudged)) = met {
                    remaining.push(format!(
                        "{scene} {}: {what} target {}",
                        code.name(),
                        m.word().replace("**", "")
                    ));
                }
            }
            table.push(vec![
                scene.as_str().into(),
                code.name().into(),
                format!("{} × {}", r.run.runs, r.run.sample_s).into(),
                tracer.map_or(0, |g| g.samples).to_string().into(),
                tracer
                    .map_or("—".to_string(), |g| {
                        value_pm(g.flatness, g.quoted.flatness_err)
                    })
                    .into(),
                significant(t.tracer_flatness_err, 2).into(),
                tracer_met.word().into(),
                lower_rel
                    .map_or("—".to_string(), |e| {
                        format!("{} %", significant(100.0 * e, 2))
                    })
                    .into(),
                t.lower_v2_rel_err
                    .map_or("—".to_string(), |e| {
                        format!("{} %", significant(100.0 * e, 2))
                    })
                    .into(),
                lower_met
                    .map_or(
                        match r.scene.lower_layer.frozen {
                            true => "no target (frozen layer)",
                            false => "no target",
                        },
                        Met::word,
                    )
                    .into(),
                significant(r.run.run_wall_seconds.iter().sum::<f64>(), 3).into(),
                command.into(),
            ]);
        }
    }
    let mut out = format!(
        "# Stored references\n\n\
         Generated by `bilayer reference index --root {}` (bilayer {}); do not edit by hand. \
         Errors are one standard error of the full cell as quoted today (the scatter of the \
         independent runs where there are at least four, else the blocking plateau). Targets: \
         the `target ≤` columns, from `reference/plans.toml`. Run time is the cost of the reference: the sum of its \
         runs' own wall times on the machine that made them (core-seconds, whatever the \
         number of parallel jobs and of sittings a plan took; each provenance.json also \
         records the wall time of the regeneration that finished it).\n\n",
        root.display(),
        env!("CARGO_PKG_VERSION")
    );
    out.push_str(&table_markdown(&table));
    out.push_str("\n## What remains\n\n");
    if remaining.is_empty() {
        out.push_str("Every reference meets its targets.\n");
    } else {
        for r in remaining {
            out.push_str(&format!("- {r}\n"));
        }
    }
    out
}
