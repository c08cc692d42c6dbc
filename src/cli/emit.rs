//! `bilayer liggghts emit` / `bilayer yade emit`: the input files of a scene for another code,
//! one path for every code through [`bilayer::codes::SimCode::inputs`].

use super::note;
use bilayer::codes::shared::write_inputs;
use bilayer::codes::Code;
use bilayer::valid::ValidScene;
use std::path::Path;

/// Writes the input files `code` is given for ensemble member `run` of `scene` into `out`,
/// and says how to run them by hand.
pub fn inputs(code: Code, scene: &str, run: u64, out: &Path) -> anyhow::Result<()> {
    let scene = ValidScene::load(scene)?;
    let sim = code.sim();
    let Some(files) = sim.inputs(&scene, run)? else {
        anyhow::bail!(
            "{} is given no input files: it runs in bilayer's own process",
            code.name()
        );
    };
    write_inputs(out, &files)?;
    for (name, _) in &files {
        note!("wrote {}", out.join(name).display());
    }
    if let Some(command) = files.first().and_then(|(entry, _)| sim.run_command(entry)) {
        note!("run it with: cd {} && {command}", out.display());
    }
    Ok(())
}
