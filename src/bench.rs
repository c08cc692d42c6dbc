//! Benchmarks of whole runs: cost per particle-step and per simulated second, and the saving of
//! each specialisation (the same scene with a feature switched on and off).
//!
//! Wall time is measured around the step loop only; the first run of a binary also pays for
//! page faults, so each figure is the median of `repeats` runs.

use crate::dem;
use crate::scene::{Frame, Scene};
use crate::trajectory::{Frame as TrajFrame, TrajectoryHeader};
use serde::Serialize;

/// One row of a benchmark table.
#[derive(Debug, Clone, Serialize)]
pub struct BenchRow {
    /// Code that ran ("native", "liggghts", "yade").
    pub code: String,
    /// Scene name, with the variant, e.g. "s46" or "s46 mu=0".
    pub case: String,
    /// Engine specialisation or code version.
    pub detail: String,
    /// Particles integrated.
    pub mobile: usize,
    /// Steps run.
    pub steps: u64,
    /// Time step (s).
    pub dt: f64,
    /// Median wall time (s).
    pub wall_seconds: f64,
    /// Wall time per particle-step (ns).
    pub ns_per_particle_step: f64,
    /// Wall seconds per simulated second.
    pub wall_per_simulated_second: f64,
}

/// The scene reduced to `seconds` of unrecorded running (settle only), for timing.
pub fn timing_scene(scene: &Scene, seconds: f64) -> Scene {
    let mut s = scene.clone();
    s.time.settle = seconds;
    s.time.transient = 0.0;
    s.time.sample = 2.0 * s.frame_interval();
    s
}

/// Times the native engine on `scene` for `seconds` simulated seconds, median of `repeats`.
pub fn native(
    scene: &Scene,
    case: &str,
    seconds: f64,
    repeats: usize,
) -> Result<BenchRow, dem::SimError> {
    let timed = timing_scene(scene, seconds);
    let mut walls = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let mut sink = |_: &TrajectoryHeader, _: &TrajFrame| {};
        let run = dem::run(&timed, 0, &mut sink, &mut |_| {})?;
        walls.push(run.wall_seconds);
        last = Some(run);
    }
    walls.sort_by(f64::total_cmp);
    let wall = walls[walls.len() / 2];
    let run = last.expect("at least one repeat");
    let simulated = run.steps as f64 * timed.dt();
    Ok(BenchRow {
        code: "native".into(),
        case: case.into(),
        detail: run.specialisation,
        mobile: run.mobile,
        steps: run.steps,
        dt: timed.dt(),
        wall_seconds: wall,
        ns_per_particle_step: wall * 1e9 / (run.steps as f64 * run.mobile as f64),
        wall_per_simulated_second: wall / simulated,
    })
}

/// The variants whose cost difference shows what each specialisation saves: friction off
/// (no tangential history, no rotation), virtual floor off, plate frame instead of lab frame,
/// and, for a frozen scene, the same lattice mobile.
pub fn specialisation_variants(scene: &Scene) -> Vec<(String, Scene)> {
    let mut out = vec![(scene.name.clone(), scene.clone())];
    let mut frictionless = scene.clone();
    for kind in crate::contact::PairKind::ALL {
        frictionless.contact.pair_mut(kind).friction = 0.0;
    }
    out.push((format!("{} mu=0", scene.name), frictionless));
    let mut no_floor = scene.clone();
    no_floor.virtual_floor.enabled = false;
    out.push((format!("{} no floor", scene.name), no_floor));
    let mut plate = scene.clone();
    plate.drive.frame = if scene.drive.frame == Frame::Lab {
        Frame::Plate
    } else {
        Frame::Lab
    };
    out.push((
        format!("{} {:?} frame", scene.name, plate.drive.frame).to_lowercase(),
        plate,
    ));
    if scene.lower_layer.frozen {
        let mut mobile = scene.clone();
        mobile.lower_layer.frozen = false;
        out.push((format!("{} unfrozen", scene.name), mobile));
    }
    out
}

/// A plain-text table of benchmark rows.
pub fn table(rows: &[BenchRow]) -> String {
    let mut out = format!(
        "{:<9} {:<22} {:<40} {:>6} {:>10} {:>10} {:>12} {:>12}\n",
        "code", "case", "detail", "mobile", "steps", "wall s", "ns/(p step)", "wall s/sim s"
    );
    for r in rows {
        out.push_str(&format!(
            "{:<9} {:<22} {:<40} {:>6} {:>10} {:>10.3} {:>12.2} {:>12.3}\n",
            r.code,
            r.case,
            r.detail,
            r.mobile,
            r.steps,
            r.wall_seconds,
            r.ns_per_particle_step,
            r.wall_per_simulated_second
        ));
    }
    out
}
