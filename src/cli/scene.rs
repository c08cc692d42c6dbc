//! `bilayer scene`: list, show and check scenes.

use super::{out, outln};
use bilayer::contact::PairKind;
use bilayer::scene::presets;
use bilayer::valid::ValidScene;
use clap::Subcommand;

#[derive(Debug, Subcommand)]
pub enum SceneAction {
    /// List the built-in scenes: the verification presets, then their physics siblings.
    List,
    /// Print a scene as self-documenting TOML: every field, defaulted ones included, with its
    /// meaning, unit and default as a comment (copy it to start a scene file of your own).
    Show {
        /// Preset name or scene file.
        name: String,
    },
    /// Validate a scene and print the contact parameters every code is given.
    Check {
        /// Preset name or scene file.
        name: String,
    },
}

pub fn run(action: SceneAction) -> anyhow::Result<()> {
    match action {
        SceneAction::List => {
            for name in presets::all_names() {
                let scene = presets::load(name).expect("preset");
                outln!("{name:<12} {}", scene.description)?;
            }
        }
        SceneAction::Show { name } => out!("{}", ValidScene::load(&name)?.documented_toml())?,
        SceneAction::Check { name } => {
            let scene = ValidScene::load(&name)?;
            out!("{}", contact_table_text(&scene))?;
        }
    }
    Ok(())
}

/// The derived contact table, one line per pair kind.
fn contact_table_text(scene: &ValidScene) -> String {
    let table = scene.table();
    let (limit, kind) = table.stability_limit();
    let mut out = format!(
        "scene {}: valid; dt = {:.4e} s (stability limit {:.4e} s, set by {}), {} steps per frame\n",
        scene.name,
        scene.dt(),
        limit,
        kind.field(),
        scene.frame_stride()
    );
    out.push_str(&format!(
        "{:<13} {:>6} {:>5} {:>11} {:>11} {:>11} {:>11} {:>11}\n",
        "pair", "e", "mu", "m_eff kg", "kn N/m", "gn N s/m", "kt N/m", "gt N s/m"
    ));
    for kind in PairKind::ALL {
        let p = table.get(kind);
        out.push_str(&format!(
            "{:<13} {:>6.3} {:>5.2} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e} {:>11.4e}\n",
            kind.field(),
            p.restitution,
            p.mu,
            p.m_eff,
            p.kn,
            p.gamma_n,
            p.kt,
            p.gamma_t
        ));
    }
    out
}
