//! `bilayer reference regenerate`: rerun and rewrite the stored references.

use super::note;
use bilayer::ensemble::Code;
use bilayer::reference::{self, default_plan, Plan, PRESETS};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// What `bilayer reference` can do.
#[derive(Debug, clap::Subcommand)]
pub enum ReferenceAction {
    /// Rerun scenes through codes and rewrite `reference/<scene>/<code>/` (one run at a time).
    Regenerate(RegenerateArgs),
}

/// Options of `bilayer reference regenerate`.
#[derive(Debug, clap::Args)]
pub struct RegenerateArgs {
    /// Preset name or scene file (default: every preset).
    #[arg(long)]
    pub scene: Option<String>,
    /// Code (default: native, liggghts and yade).
    #[arg(long, value_enum)]
    pub code: Option<Code>,
    /// Recorded time per run (s, simulated); default: the committed plan for the scene and code.
    #[arg(long, value_parser = super::seconds)]
    pub duration: Option<f64>,
    /// Independent runs (1 to 10000); default: the committed plan.
    #[arg(long, value_parser = super::runs_parser())]
    pub runs: Option<u64>,
    /// Replace a reference made from a different scene (hash).
    #[arg(long)]
    pub force: bool,
    /// Directory holding the references.
    #[arg(long, default_value = "reference")]
    pub root: PathBuf,
}

pub fn run(action: ReferenceAction) -> anyhow::Result<()> {
    match action {
        ReferenceAction::Regenerate(args) => regenerate(&args),
    }
}

fn regenerate(args: &RegenerateArgs) -> anyhow::Result<()> {
    // One simulation process at a time: external codes are one process per run.
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build_global()?;
    let scenes: Vec<String> = match &args.scene {
        Some(s) => vec![s.clone()],
        None => PRESETS.iter().map(|s| s.to_string()).collect(),
    };
    let codes = match args.code {
        Some(c) => vec![c],
        None => vec![Code::Native, Code::Liggghts, Code::Yade],
    };
    for name in &scenes {
        for &code in &codes {
            let default = default_plan(name, code);
            let plan = Plan {
                sample_s: args.duration.unwrap_or(default.sample_s),
                runs: args.runs.unwrap_or(default.runs),
            };
            regenerate_one(name, code, plan, args)?;
        }
    }
    Ok(())
}

fn regenerate_one(name: &str, code: Code, plan: Plan, args: &RegenerateArgs) -> anyhow::Result<()> {
    let scene = reference::scene_for(name, plan.sample_s)?;
    let target = reference::reference_dir(&args.root, &scene.name, code);
    reference::ensure_replaceable(&target, &scene.hash_hex(), args.force)?;
    let total = bilayer::dem::total_steps(&scene) * plan.runs;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{name:>4} {:<8} {{bar:30}} {{percent:>3}}% | elapsed {{elapsed}} | eta {{eta}}",
            code.name()
        ))
        .expect("template"),
    );
    let generated = reference::generate(&scene, code, plan.runs, &|steps| bar.inc(steps))?;
    bar.finish_and_clear();
    let dir = reference::store(&args.root, &generated, args.force)?;
    note!(
        "{name} {}: {} run(s) x {} s recorded in {:.0} s wall -> {}",
        code.name(),
        plan.runs,
        plan.sample_s,
        generated.provenance.wall_seconds,
        dir.display()
    );
    Ok(())
}
