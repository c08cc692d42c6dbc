//! `bilayer liggghts emit` / `bilayer yade emit`: the input files of a scene for another code.

use super::note;
use bilayer::codes::{liggghts, yade};
use bilayer::scene::{placement, Scene};
use std::path::Path;

/// Writes the LIGGGHTS deck of `scene` (ensemble member `run`) into `out`.
pub fn liggghts_deck(scene: &str, run: u64, out: &Path) -> anyhow::Result<()> {
    let scene = Scene::load(scene)?;
    liggghts::check_supported(&scene)?;
    let deck = liggghts::emit(&scene, &placement::place(&scene, run));
    liggghts::write_deck(out, &deck)?;
    for (name, _) in &deck.files {
        note!("wrote {}", out.join(name).display());
    }
    note!(
        "run it with: cd {} && liggghts -in {}",
        out.display(),
        liggghts::DECK_INPUT
    );
    Ok(())
}

/// Writes the YADE script of `scene` (ensemble member `run`) into `out`.
pub fn yade_script(scene: &str, run: u64, out: &Path) -> anyhow::Result<()> {
    let scene = Scene::load(scene)?;
    let script = yade::emit(&scene, &placement::place(&scene, run))?;
    yade::write_script(out, &script)?;
    for (name, _) in &script.files {
        note!("wrote {}", out.join(name).display());
    }
    note!(
        "run it with: cd {} && yade -n -j1 -x {}",
        out.display(),
        script.main_file()
    );
    Ok(())
}
