//! The reproducibility report of the stored references (`bilayer report --reference`): every
//! `<root>/<scene>/<code>/` that is there: first what the data say (which numbers are physics,
//! [`super::physics`]), then per scene the statistics, the paper's values with
//! each code's z against them, the distribution over runs, the cross-code comparison, the
//! figures and the provenance; then the contact ladder and the speed/accuracy trade-off.
//!
//! A reference that cannot be read is listed with the reason, never left out silently; a code
//! without a reference for a scene is named as missing.

use super::build::{figures_of, heading, provenance, scene_blocks, Report};
use super::document::Block;
use super::figures::tradeoff::tradeoff_figure;
use super::group::{group_by_scene, labels};
use super::load::ResultDir;
use super::paper_table::paper_table;
use super::runs::runs_table;
use crate::codes::Code;
use crate::impact::benchmarks::{normal_benchmarks, oblique_benchmarks};
use crate::impact::ladder::{ladder_table, run_ladder, DEFAULT_TOLERANCE};
use crate::reference::PRESETS;
use std::path::{Path, PathBuf};

/// The codes a scene's references are stored for, in report order.
pub const CODES: [Code; 3] = Code::ALL;

/// What was found for one scene under the reference root.
#[derive(Debug)]
pub struct SceneReferences {
    /// Scene name (its directory under the root).
    pub scene: String,
    /// The references read, in [`CODES`] order.
    pub loaded: Vec<ResultDir>,
    /// (code, why) for each code whose reference is missing or could not be read.
    pub problems: Vec<(Code, String)>,
}

/// The scenes to report: `scenes` if given, else every directory of `root` holding a code
/// directory, presets first in their order, then the others by name.
pub fn scene_names(root: &Path, scenes: &[String]) -> Vec<String> {
    if !scenes.is_empty() {
        return scenes.to_vec();
    }
    let mut found: Vec<String> = std::fs::read_dir(root)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            CODES.iter().any(|c| {
                e.path()
                    .join(c.name())
                    .join("provenance.json")
                    .symlink_metadata()
                    .is_ok()
            })
        })
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    found.sort_by_key(|name| {
        (
            PRESETS
                .iter()
                .position(|p| p == name)
                .unwrap_or(PRESETS.len()),
            name.clone(),
        )
    });
    found
}

/// Reads the references of `scene` under `root`.
pub fn load_scene(root: &Path, scene: &str) -> SceneReferences {
    let mut loaded = Vec::new();
    let mut problems = Vec::new();
    for code in CODES {
        let dir: PathBuf = root.join(scene).join(code.name());
        if !dir.join("provenance.json").is_file() {
            problems.push((code, format!("no reference at `{}`", dir.display())));
            continue;
        }
        match ResultDir::load_reference(&dir) {
            Ok(r) => loaded.push(r),
            Err(e) => problems.push((code, format!("cannot be read: {e}"))),
        }
    }
    SceneReferences {
        scene: scene.to_string(),
        loaded,
        problems,
    }
}

/// The report of the references of `scenes` (every scene found when empty) under `root`;
/// committed inputs are looked up under `inputs_root`; `ladder` runs the native contact
/// ladder for its table.
pub fn build_reference(root: &Path, scenes: &[String], inputs_root: &Path, ladder: bool) -> Report {
    let names = scene_names(root, scenes);
    let title = format!("bilayer reproducibility report: {}", names.join(", "));
    let mut blocks = vec![heading(1, &title), Block::Paragraph(preamble(root))];
    blocks.extend(super::physics::what_the_data_say(root));
    blocks.extend(super::sensitivity::sensitivity_findings(root));
    for name in &names {
        let refs = load_scene(root, name);
        blocks.extend(scene_report(&refs, inputs_root));
    }
    if ladder {
        blocks.extend(ladder_blocks());
    }
    blocks.extend(tradeoff_blocks(&root.join("tradeoff")));
    Report { title, blocks }
}

fn preamble(root: &Path) -> String {
    format!(
        "Made by bilayer {} from the stored references under `{}`. Velocities are camera \
         velocities (displacement between consecutive 955 fps frames over the frame interval, \
         vx and vy pooled); units are SI throughout: <v²> in m²/s², F = <v⁴>/<v²>² \
         dimensionless. Errors are one standard error: the scatter of the independent runs \
         (K − 1 degrees of freedom) where there are at least four, else the blocking plateau; \
         a group with no reliable error is not judged. The paper's simulation values are \
         quoted ±1 % (taken as one standard error); the experiment's averages have no quoted \
         error. z = (bilayer − paper) / combined error.",
        env!("CARGO_PKG_VERSION"),
        root.display()
    )
}

/// The blocks of one scene: what is missing, the paper's values, the runs, then the
/// statistics, comparison, figures and provenance of the references read.
pub fn scene_report(refs: &SceneReferences, inputs_root: &Path) -> Vec<Block> {
    let mut blocks = Vec::new();
    if refs.loaded.is_empty() {
        blocks.push(heading(2, &format!("Scene {}", refs.scene)));
    }
    let missing: Vec<String> = refs
        .problems
        .iter()
        .map(|(code, why)| format!("{}: {why}; not judged", code.name()))
        .collect();
    let labels = labels(&refs.loaded);
    let groups = group_by_scene(&refs.loaded, &labels);
    for (k, g) in groups.iter().enumerate() {
        let head = scene_blocks(g);
        // Heading and scene line, then what a reader asks first: the paper's values and the
        // figures; then the runs, the statistics and comparisons, the provenance.
        let (title, rest) = head.split_at(2);
        let mut section = title.to_vec();
        if k == 0 && !missing.is_empty() {
            section.push(Block::List(missing.clone()));
        }
        section.push(heading(3, "The paper's values"));
        section.extend(paper_table(g));
        section.push(heading(3, "Figures"));
        section.extend(figures_of(g).into_iter().map(Block::Figure));
        section.push(heading(3, "Distribution over runs (full cell)"));
        section.extend(runs_table(g));
        section.extend(rest.iter().cloned());
        section.push(heading(3, "Provenance"));
        for r in &g.results {
            section.extend(provenance(r, inputs_root));
        }
        blocks.extend(section);
    }
    if refs.loaded.is_empty() {
        blocks.push(Block::List(missing));
    }
    blocks
}

/// The contact ladder of the native engine at the presets' contact parameters (s46), as
/// `bilayer validate --ladder-only` prints it; LIGGGHTS and YADE are run by `bilayer validate`.
fn ladder_blocks() -> Vec<Block> {
    let mut blocks = vec![heading(2, "Contact-level ladder")];
    let table = crate::valid::ValidScene::load("s46")
        .map_err(|e| e.to_string())
        .and_then(|base| {
            let mut benchmarks = normal_benchmarks(&base).map_err(|e| e.to_string())?;
            benchmarks.extend(oblique_benchmarks(&base).map_err(|e| e.to_string())?);
            run_ladder(Code::Native, &benchmarks).map_err(|e| e.to_string())
        });
    match table {
        Ok(rows) => {
            blocks.push(Block::Paragraph(
                "Single impacts of the s46 contact parameters against their closed forms \
                 (native engine; `bilayer validate s46 --ladder-only --codes native liggghts \
                 yade` runs the external codes too)."
                    .to_string(),
            ));
            blocks.push(Block::Pre(ladder_table(&rows, DEFAULT_TOLERANCE)));
        }
        Err(e) => blocks.push(Block::Paragraph(format!(
            "The ladder could not be run: {e}; not judged."
        ))),
    }
    blocks
}

/// The speed/accuracy figure from `dir/tradeoff.csv`, or a line saying it is absent.
fn tradeoff_blocks(dir: &Path) -> Vec<Block> {
    let mut blocks = vec![heading(2, "Speed and accuracy")];
    let csv = dir.join("tradeoff.csv");
    match tradeoff_figure(&csv) {
        Ok(Some(figure)) => blocks.push(Block::Figure(figure)),
        Ok(None) => blocks.push(Block::Paragraph(format!(
            "No trade-off sweep stored (`{}` absent; `bilayer tradeoff s46 --out {}` makes it).",
            csv.display(),
            dir.display()
        ))),
        Err(e) => blocks.push(Block::Paragraph(format!(
            "`{}` cannot be read: {e}.",
            csv.display()
        ))),
    }
    blocks
}
