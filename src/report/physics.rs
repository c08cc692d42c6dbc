//! "What the data say": the report's first section. Per preset, one table that tells the
//! numbers apart: the verification set's values (the three codes' shared model at the
//! presets' dt), how far that dt biases them (the stored `bilayer converge` study of the
//! preset, `<root>/converge/<preset>/converge.json`), the physics sibling's values (converged,
//! Coulomb at every step: `<root>/<preset>-physics/<code>/`), and the paper's and the
//! experiment's. A cell whose data are not stored says so.

use super::build::heading;
use super::comparison::camera_groups;
use super::document::{Block, Table};
use super::format::value_pm;
use super::reference::load_scene;
use super::runs::sci_pm;
use crate::codes::Code;
use crate::paper::{values_for, Region, Source};
use crate::reference::PRESETS;
use crate::stats::{Cut, Species};
use std::path::Path;

/// Largest `converge.json` read (bytes): a study holds a few points and four observables.
const MAX_STUDY_BYTES: u64 = 1 << 20;

/// One row of the table: a full-cell observable.
#[derive(Debug, Clone, Copy)]
struct Observable {
    species: Species,
    /// <v^2> when false, F when true.
    flatness: bool,
    /// Its name in a `converge.json`.
    study_key: &'static str,
    label: &'static str,
}

const OBSERVABLES: [Observable; 4] = [
    Observable {
        species: Species::Lower,
        flatness: false,
        study_key: "lower_v2",
        label: "lower <v²> (m²/s²)",
    },
    Observable {
        species: Species::Lower,
        flatness: true,
        study_key: "lower_F",
        label: "lower F",
    },
    Observable {
        species: Species::Tracer,
        flatness: false,
        study_key: "tracer_v2",
        label: "tracer <v²> (m²/s²)",
    },
    Observable {
        species: Species::Tracer,
        flatness: true,
        study_key: "tracer_F",
        label: "tracer F",
    },
];

/// The section, for every preset with a stored reference under `root`.
pub fn what_the_data_say(root: &Path) -> Vec<Block> {
    let mut blocks = vec![
        heading(2, "What the data say"),
        Block::Paragraph(
            "Per preset, full cell, camera velocities. Verification: the three codes at the \
             presets' dt (t_c/25) under the contact law they share (the Coulomb test on the \
             spring only); they test that the codes agree, not the physics. dt bias: how \
             far the verification value is from its own dt → 0 limit, from the stored `bilayer \
             converge` study (relative for <v²>, absolute for F; \"no fit\" quotes the finest \
             point's difference instead of a limit). Physics: the preset's physics sibling \
             (`<preset>-physics`: Coulomb at every step, a dt at which every observable's \
             fitted bias is below half its error; docs/physics.md). Paper / experiment: the \
             published values; the experiment's have no quoted error. The studies are read \
             from `<root>/converge/<preset>/converge.json`. Numbers that differ \
             between the verification and physics columns are artefacts the three codes share."
                .to_string(),
        ),
    ];
    for preset in PRESETS {
        let refs = load_scene(root, preset);
        if refs.loaded.is_empty() {
            continue;
        }
        blocks.push(heading(3, preset));
        blocks.push(Block::Table(preset_table(root, preset)));
    }
    blocks
}

/// The table of one preset.
fn preset_table(root: &Path, preset: &str) -> Table {
    let physics = format!("{preset}-physics");
    let verification = load_scene(root, preset);
    let sibling = load_scene(root, &physics);
    let has_sibling = crate::scene::presets::PHYSICS
        .iter()
        .any(|s| s.name == physics);
    let study = read_study(&root.join("converge").join(preset).join("converge.json"));
    let mut header = vec!["observable".to_string()];
    header.extend(
        Code::ALL
            .iter()
            .map(|c| format!("verification, {}", c.name())),
    );
    header.push("dt bias (verification)".to_string());
    header.extend(
        [Code::Native, Code::Liggghts]
            .iter()
            .map(|c| format!("physics, {}", c.name())),
    );
    header.push("paper simulation".to_string());
    header.push("experiment".to_string());
    let mut table =
        Table::new(&header.iter().map(String::as_str).collect::<Vec<_>>()).with_text_columns(&[0]);
    for o in OBSERVABLES {
        let mut row = vec![o.label.to_string()];
        row.extend(Code::ALL.iter().map(|&c| value_of(&verification, c, o)));
        row.push(match &study {
            Ok(study) => bias_cell(study, o),
            Err(why) => why.clone(),
        });
        row.extend([Code::Native, Code::Liggghts].iter().map(|&c| {
            if has_sibling {
                value_of(&sibling, c, o)
            } else {
                "no sibling yet".to_string()
            }
        }));
        row.push(published(preset, o, Source::Simulation));
        row.push(published(preset, o, Source::Experiment));
        table.push(row.into_iter().map(Into::into).collect());
    }
    table
}

/// A code's full-cell value of `o` with its error, or why there is none.
fn value_of(refs: &super::reference::SceneReferences, code: Code, o: Observable) -> String {
    let Some(r) = refs.loaded.iter().find(|r| r.run.code == code.name()) else {
        return "not stored".to_string();
    };
    camera_groups(&r.summary)
        .find(|g| g.species == o.species && g.cut == Cut::All)
        .map_or("no group".to_string(), |g| {
            if o.flatness {
                value_pm(g.flatness, g.quoted.flatness_err)
            } else {
                sci_pm(g.mean_v2, g.quoted.mean_v2_err)
            }
        })
}

/// The study's bias at the scene's dt for `o`, as "-1.79 ± 0.45 % (not converged)".
fn bias_cell(study: &serde_json::Value, o: Observable) -> String {
    let Some(obs) = study["observables"]
        .as_array()
        .and_then(|all| all.iter().find(|x| x["observable"] == o.study_key))
    else {
        return "not in the study".to_string();
    };
    let relative = obs["bias_units"] == "relative";
    let show = |v: f64, e: f64| {
        if relative {
            format!("{:+.2} ± {:.2} %", 100.0 * v, 100.0 * e)
        } else {
            format!("{v:+.4} ± {e:.4}")
        }
    };
    let number = |key: &str| obs[key].as_f64().filter(|v| v.is_finite());
    match (number("bias"), number("bias_err")) {
        (Some(b), Some(e)) => format!(
            "{} ({})",
            show(b, e),
            obs["verdict"].as_str().unwrap_or("?").replace('_', " ")
        ),
        _ => match (
            number("finest_minus_scene"),
            number("finest_minus_scene_err"),
        ) {
            (Some(d), Some(e)) => format!("no fit; finest point − scene dt: {}", show(d, e)),
            _ => "no fit".to_string(),
        },
    }
}

/// The stored study at `path`, or the cell text saying why there is none.
fn read_study(path: &Path) -> Result<serde_json::Value, String> {
    if !path.is_file() {
        return Err("no study stored".to_string());
    }
    let text = crate::files::read_text_bounded(path, MAX_STUDY_BYTES, "a converge.json")
        .map_err(|e| format!("`{}` cannot be read: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("`{}` is not JSON: {e}", path.display()))
}

/// The published full-cell flatness of `o` from `source` ("—" where none is published: the
/// paper gives no <v²>).
fn published(preset: &str, o: Observable, source: Source) -> String {
    if !o.flatness {
        return "—".to_string();
    }
    values_for(preset)
        .find(|v| {
            v.species == o.species
                && v.source == source
                && matches!(v.region, Region::FullCell | Region::CutAverage)
        })
        .map_or("—".to_string(), |v| value_pm(v.flatness, v.flatness_err))
}
