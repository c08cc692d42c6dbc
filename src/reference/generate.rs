//! Making a reference: run the ensemble and record its provenance.

use super::provenance::{code_version, git_state, inputs_sha256, utc_now, Provenance};
use super::ReferenceError;
use crate::ensemble::{self, Code, Ensemble};
use crate::scene::{Scene, ValidScene};
use crate::stats::{Cut, RecorderState, Species, VelocityKind};

/// A freshly made reference, not yet stored.
#[derive(Debug, Clone)]
pub struct Generated {
    /// The ensemble's statistics and run records.
    pub ensemble: Ensemble,
    /// How it was made.
    pub provenance: Provenance,
    /// The merged accumulators the statistics were finished from, stored as `recorder.json`
    /// so that the derived files can be rewritten ([`super::rederive`]) without rerunning
    /// (None for an ensemble run in this process, which keeps no merged recorder).
    pub recorder: Option<RecorderState>,
}

/// The scene `name` (preset or TOML path) with its recorded time set to `sample_s` (s).
pub fn scene_for(name: &str, sample_s: f64) -> Result<Scene, ReferenceError> {
    let mut scene = Scene::load(name)?;
    scene.time.sample = sample_s;
    scene.validate()?;
    Ok(scene)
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
    let ensemble = ensemble::run(scene, code, runs, progress, None)?;
    let wall_seconds = started.elapsed().as_secs_f64();
    let provenance = provenance_of(scene, &ensemble, inputs, wall_seconds);
    Ok(Generated {
        ensemble,
        provenance,
        recorder: None,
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
    let code = ensemble.code;
    let (git_commit, git_dirty) = git_state();
    let tracer_samples = ensemble
        .summary
        .group(VelocityKind::Camera, Species::Tracer, Cut::All)
        .map_or(0, |g| g.samples);
    Provenance {
        code: code.name().to_string(),
        code_version: code_version(code),
        bilayer_version: env!("CARGO_PKG_VERSION").to_string(),
        git_commit,
        git_dirty,
        scene: scene.name.clone(),
        scene_sha256: scene.hash_hex(),
        scene_toml: scene.to_toml_string(),
        inputs_sha256: inputs,
        runs: ensemble.runs.len() as u64,
        dt_s: scene.dt(),
        frame_interval_s: scene.frame_interval(),
        settle_s: scene.time.settle,
        transient_s: scene.time.transient,
        sample_s: scene.time.sample,
        frames: ensemble.summary.frames,
        tracer_samples,
        wall_seconds,
        run_wall_seconds: ensemble.runs.iter().map(|r| r.wall_seconds).collect(),
        date_utc: utc_now(),
        plan_id: None,
        plan_chunks: None,
    }
}
