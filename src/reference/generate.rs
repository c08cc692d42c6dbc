//! Making a reference: run the ensemble and record its provenance.

use super::provenance::{inputs_sha256, Provenance};
use super::ReferenceError;
use crate::codes::Code;
use crate::ensemble::{self, Ensemble};
use crate::scene::Scene;
use crate::stats::RecorderState;
use crate::valid::ValidScene;

/// A freshly made reference, not yet stored.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The ensemble's statistics and run records.
    pub ensemble: Ensemble,
    /// How it was made.
    pub provenance: Provenance,
    /// The merged accumulators the statistics were finished from, stored as `recorder.json`
    /// so that the derived files can be rewritten ([`super::rederive`]) without rerunning and
    /// checked when the reference is read ([`super::verified_summary`]); None stores none (a
    /// reference without one is refused when read).
    pub recorder: Option<RecorderState>,
}

/// The scene `name` (preset or TOML path) with its recorded time set to `sample_s` (s),
/// validated.
pub fn scene_for(name: &str, sample_s: f64) -> Result<ValidScene, ReferenceError> {
    let mut scene = ValidScene::load(name)?.into_scene();
    scene.time.sample = sample_s;
    Ok(scene.validated()?)
}

/// Runs `runs` runs of `scene` with `code` and records the provenance; `progress` is told of
/// steps done, as for [`ensemble::run`].
pub fn generate(
    scene: &ValidScene,
    code: Code,
    runs: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Generated, ReferenceError> {
    let inputs = inputs_sha256(scene, code, runs)?;
    let started = std::time::Instant::now();
    let (recorder, ensemble) = ensemble::run_exact(scene, code, runs, progress)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let provenance = provenance_of(scene, &ensemble, inputs, wall_seconds);
    Ok(Generated {
        ensemble,
        provenance,
        recorder: Some(recorder.state()),
    })
}

/// The provenance of `ensemble` (runs 0..n of `scene`), made in `wall_seconds` (s) from the
/// inputs hashing to `inputs` ([`inputs_sha256`]); not from a plan.
pub(crate) fn provenance_of(
    scene: &Scene,
    ensemble: &Ensemble,
    inputs: Option<String>,
    wall_seconds: f64,
) -> Provenance {
    Provenance::of_ensemble(scene, ensemble, inputs, wall_seconds)
}
