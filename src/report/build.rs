//! Assembling the report's blocks: per scene, the statistics of each code, the comparison of
//! codes that ran it, the figures and the provenance of every result directory.

use super::comparison::compare;
use super::document::Block;
use super::figures::pdf::pdf_figure;
use super::figures::radial::{radial_figure, Quantity};
use super::figures::runs::runs_figure;
use super::figures::Figure;
use super::group::{group_by_scene, labels, Labelled, SceneGroup};
use super::inputs::committed_inputs;
use super::load::{Origin, ResultDir};
use super::tables::{comparison_table, comparison_verdict, provenance_table, statistics_table};
use crate::scene::Geometry;
use crate::stats::Species;
use std::path::Path;

/// A report: its title and blocks (figures among them).
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Document title.
    pub title: String,
    /// Content, in order.
    pub blocks: Vec<Block>,
}

impl Report {
    /// The figures, in document order.
    pub fn figures(&self) -> impl Iterator<Item = &Figure> {
        self.blocks.iter().filter_map(|b| match b {
            Block::Figure(f) => Some(f),
            _ => None,
        })
    }
}

/// The report of `results`; committed inputs are looked up under `inputs_root` (a checkout
/// holding `liggghts_inputs/` and `yade_scripts/`).
pub fn build(results: &[ResultDir], inputs_root: &Path) -> Report {
    let labels = labels(results);
    let groups = group_by_scene(results, &labels);
    let names: Vec<&str> = groups.iter().map(|g| g.scene_name.as_str()).collect();
    let title = format!("bilayer report: {}", names.join(", "));
    let mut blocks = vec![heading(1, &title)];
    blocks.extend(preamble(results));
    for g in &groups {
        blocks.extend(scene_section(g, inputs_root));
    }
    Report { title, blocks }
}

/// A heading block.
pub fn heading(level: u8, text: &str) -> Block {
    Block::Heading {
        level,
        text: text.to_string(),
    }
}

fn preamble(results: &[ResultDir]) -> Vec<Block> {
    vec![
        Block::Paragraph(format!(
            "Made by bilayer {} from {} result director{} (`bilayer run` output or stored \
             references):",
            env!("CARGO_PKG_VERSION"),
            results.len(),
            if results.len() == 1 { "y" } else { "ies" }
        )),
        Block::List(
            results
                .iter()
                .map(|r| {
                    format!(
                        "`{}` ({} {}, scene {})",
                        r.path.display(),
                        match r.origin {
                            Origin::Run => "run",
                            Origin::Reference => "reference",
                        },
                        r.run.code,
                        r.run.scene
                    )
                })
                .collect(),
        ),
        Block::Paragraph(
            "Velocities are camera velocities: displacement between consecutive frames over the \
             frame interval, vx and vy pooled; units are SI (<v²> in m²/s²). Errors are one \
             standard error: the scatter of independent runs where there are at least four, else \
             the blocking plateau over correlated frames; where a group has too little data no \
             error is quoted and it is not judged. Results \
             are compared when their scenes agree in everything but the sample duration and the \
             seed; z = difference / combined error."
                .to_string(),
        ),
    ]
}

fn scene_section(g: &SceneGroup, inputs_root: &Path) -> Vec<Block> {
    let mut blocks = scene_blocks(g);
    blocks.push(heading(3, "The paper's values"));
    blocks.extend(super::paper_table::paper_table(g));
    blocks.push(heading(3, "Figures"));
    blocks.extend(figures_of(g).into_iter().map(Block::Figure));
    blocks.push(heading(3, "Provenance"));
    for r in &g.results {
        blocks.extend(provenance(r, inputs_root));
    }
    blocks
}

/// The head of a scene's section: its heading and line, the statistics of each result and
/// the comparison of every pair of results.
pub fn scene_blocks(g: &SceneGroup) -> Vec<Block> {
    let mut blocks = vec![
        heading(2, &format!("Scene {}", g.id)),
        Block::Paragraph(scene_line(g)),
        heading(3, "Statistics per code"),
    ];
    for r in &g.results {
        blocks.push(heading(
            4,
            &format!("{} (`{}`)", r.label, r.result.path.display()),
        ));
        blocks.push(Block::Table(statistics_table(r.result)));
    }
    blocks.extend(comparisons(g));
    blocks
}

fn scene_line(g: &SceneGroup) -> String {
    let scene = &g.results[0].result.scene;
    let cell = match scene.geometry {
        Geometry::Circular { radius, .. } => format!(
            "circular cell R = {} mm, radial cuts r/R = {}",
            radius * 1e3,
            scene
                .sampling
                .radial_cuts
                .iter()
                .map(f64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
        Geometry::Periodic { lx, ly } => {
            format!(
                "periodic box {} mm x {} mm (no radial cuts)",
                lx * 1e3,
                ly * 1e3
            )
        }
    };
    let codes: Vec<&str> = g.results.iter().map(|r| r.label).collect();
    format!(
        "{}. Geometry: {cell}. Results: {}.",
        scene.description,
        codes.join(", ")
    )
}

fn comparisons(g: &SceneGroup) -> Vec<Block> {
    if g.results.len() < 2 {
        return Vec::new();
    }
    let mut blocks = vec![heading(3, "Comparison between codes")];
    for (i, a) in g.results.iter().enumerate() {
        for b in &g.results[i + 1..] {
            let rows = compare(a.label, &a.result.summary, b.label, &b.result.summary);
            blocks.push(heading(4, &format!("{} − {}", a.label, b.label)));
            blocks.push(Block::Paragraph(comparison_verdict(&rows)));
            blocks.push(Block::Table(comparison_table(&rows)));
        }
    }
    blocks
}

/// The scene's figures: pdfs of each species, then flatness and <v^2> against r/R (circular
/// cells only).
pub fn figures_of(g: &SceneGroup) -> Vec<Figure> {
    let pdfs = Species::ALL.into_iter().map(|s| pdf_figure(g, s));
    let radial = [Quantity::Flatness, Quantity::MeanV2]
        .into_iter()
        .filter_map(|q| radial_figure(g, q));
    pdfs.chain(radial).chain(runs_figure(g)).collect()
}

/// The provenance blocks of one result: its table, its scene file and the committed inputs.
pub fn provenance(r: &Labelled, inputs_root: &Path) -> Vec<Block> {
    let result = r.result;
    let inputs = committed_inputs(inputs_root, &result.run.scene, &result.run.scene_sha256);
    vec![
        heading(4, r.label),
        Block::Table(provenance_table(result)),
        Block::Details {
            summary: format!("scene.toml of {}", result.path.display()),
            language: "toml",
            code: result.scene_toml.clone(),
        },
        Block::Paragraph(format!(
            "Committed inputs of scene {} (in `{}`):",
            result.run.scene,
            std::fs::canonicalize(inputs_root)
                .unwrap_or_else(|_| inputs_root.to_path_buf())
                .display()
        )),
        Block::List(inputs.iter().map(|i| i.describe()).collect()),
    ]
}
