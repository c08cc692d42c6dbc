//! Benchmarks of whole runs: cost per particle-step and per simulated second, and the saving of
//! each specialisation (the same scene with a feature switched on and off). The timing
//! `bilayer bench` (`cli/bench.rs`), `cargo bench` (`benches/specialisations.rs`) and the
//! trade-off's measured cost share.
//!
//! Wall time is measured around the step loop only; the first run of a binary also pays for
//! page faults, so each figure is the median of `repeats` runs. Native rows also carry the CPU
//! time of the running thread (`/proc/thread-self/schedstat`), which a loaded machine inflates
//! far less than the wall time. The scaling series ([`scaling_box`]) times periodic boxes of
//! n x n lower spheres, close-packed or at random, so the cost per particle-step can be read
//! against the system size.

use crate::codes::{Code, EnsembleError};
use crate::dem;
use crate::ensemble;
use crate::scene::{Frame, Scene, SceneError};
use crate::trajectory::{Frame as TrajFrame, TrajectoryHeader};
use crate::valid::ValidScene;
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
    /// Wall time per step (us).
    pub us_per_step: f64,
    /// Wall seconds per simulated second.
    pub wall_per_simulated_second: f64,
    /// Median CPU time of the timing thread (s), native runs only (None for the external codes
    /// or where /proc/thread-self/schedstat is unreadable).
    pub cpu_seconds: Option<f64>,
    /// CPU time per particle-step (ns), from `cpu_seconds`.
    pub cpu_ns_per_particle_step: Option<f64>,
    /// Sphere pairs the force loop evaluated per particle-step (its listed pairs), native
    /// runs only.
    pub pairs_per_particle_step: Option<f64>,
    /// Sphere-pair contacts (pairs in touch) per particle-step, native runs only: the
    /// physics' share of the cost, which a larger box of the same layer can change.
    pub contacts_per_particle_step: Option<f64>,
    /// Closed-form free flight (`time.free_flight`) only: the fraction of mobile sphere-steps
    /// stepped at dt (the rest advanced in closed form), which bounds what the scheme can save.
    pub stepped_fraction: Option<f64>,
    /// Closed-form free flight only: wake bounds computed per step, the bookkeeping's share
    /// of the cost (each is a few partners' quadratics and a short march against the plate).
    pub wake_bounds_per_step: Option<f64>,
    /// One-minute load average of the machine when the timing ended (runnable processes;
    /// None where /proc/loadavg is unreadable). Above the core count the figures are inflated.
    pub load_average: Option<f64>,
}

/// The 1-, 5- and 15-minute load averages (runnable processes) from /proc/loadavg, or None
/// where it cannot be read.
pub fn load_averages() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut fields = text.split_whitespace().map(|f| f.parse::<f64>().ok());
    Some([fields.next()??, fields.next()??, fields.next()??])
}

/// CPU time (s) the calling thread has run so far: the first field of
/// `/proc/thread-self/schedstat` (ns); None where it cannot be read.
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// The scene reduced to `seconds` of unrecorded running (settle only), for timing. Only the
/// durations change, so the contact table, dt and domain are the scene's; whether the durations
/// are in bounds is the caller's to check (`validate`).
pub fn timing_scene(scene: &ValidScene, seconds: f64) -> ValidScene {
    let mut s = scene.scene().clone();
    s.time.settle = seconds;
    s.time.transient = 0.0;
    s.time.sample = 2.0 * s.frame_interval();
    ValidScene::with_table(s, scene.table().clone())
}

/// Times the native engine on `scene` for `seconds` simulated seconds, median of `repeats`.
pub fn native(
    scene: &ValidScene,
    case: &str,
    seconds: f64,
    repeats: usize,
) -> Result<BenchRow, dem::SimError> {
    let timed = timing_scene(scene, seconds);
    let mut walls = Vec::with_capacity(repeats);
    let mut cpus = Vec::with_capacity(repeats);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let mut sink = |_: &TrajectoryHeader, _: &TrajFrame| {};
        let cpu_start = thread_cpu_seconds();
        let run = dem::run(&timed, 0, &mut sink, &mut |_| {})?;
        if let (Some(start), Some(end)) = (cpu_start, thread_cpu_seconds()) {
            cpus.push(end - start);
        }
        walls.push(run.wall_seconds);
        last = Some(run);
    }
    let wall = crate::stats::median(&walls).expect("at least one repeat");
    let run = last.expect("at least one repeat");
    debug_assert_eq!(run.mobile, mobile_count(&timed));
    let mut r = row(
        "native",
        case,
        run.specialisation.clone(),
        &timed,
        run.steps,
        wall,
    );
    let particle_steps = run.steps as f64 * r.mobile as f64;
    r.pairs_per_particle_step = Some(run.pairs_evaluated as f64 / particle_steps);
    r.contacts_per_particle_step = Some(run.pair_contacts as f64 / particle_steps);
    if let Some(counts) = run.free_flight {
        r.stepped_fraction = Some(counts.stepped_fraction());
        r.wake_bounds_per_step = Some(counts.wake_bounds as f64 / run.steps.max(1) as f64);
    }
    // Only when every repeat was timed, so the median is of all of them.
    if cpus.len() == walls.len() {
        r.cpu_seconds = crate::stats::median(&cpus);
        r.cpu_ns_per_particle_step = r
            .cpu_seconds
            .map(|cpu| cpu * 1e9 / (run.steps as f64 * r.mobile as f64));
    }
    Ok(r)
}

/// The periodic n x n hexagonal close-packed layer of `ph` (the preset's 8 x 8 box scaled up:
/// n^2 lower spheres plus the tracer), named "ph-hex<n>", for the scaling series. `n` must be
/// even (a periodic hexagonal lattice has an even number of rows); a bad n is refused by the
/// scene's own validation.
pub fn hexagonal_box(n: usize) -> Result<ValidScene, SceneError> {
    crate::scene::presets::ph_hexagonal_box(n).validated()
}

/// How the lower spheres of a scaling box are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum ScalingLayout {
    /// ph's close-packed lattice, n x n ([`hexagonal_box`]): the particles start in the
    /// lattice's row order and keep it, for the layer cannot rearrange.
    Lattice,
    /// n^2 spheres placed at random in a square box ([`random_box`]): the particles start in
    /// random order, as a fluid layer's become over a long run.
    Random,
}

impl ScalingLayout {
    /// What the boxes of this layout are, for the table's title.
    pub fn describe(self) -> String {
        match self {
            ScalingLayout::Lattice => "periodic n x n close-packed layers".to_string(),
            ScalingLayout::Random => format!(
                "periodic boxes of n x n lower spheres placed at random, coverage {RANDOM_BOX_COVERAGE}"
            ),
        }
    }
}

/// Lower-layer coverage of the random scaling boxes: the spheres' cross-sections,
/// n^2 pi r^2, over the box's area.
pub const RANDOM_BOX_COVERAGE: f64 = 0.5;

/// The scaling box of `layout` for `n`.
pub fn scaling_box(layout: ScalingLayout, n: usize) -> Result<ValidScene, SceneError> {
    match layout {
        ScalingLayout::Lattice => hexagonal_box(n),
        ScalingLayout::Random => random_box(n),
    }
}

/// ph's mobile layer and tracer with n^2 lower spheres placed at random (a fluid layer at
/// coverage [`RANDOM_BOX_COVERAGE`]) in a square periodic box, named "ph-random<n>", for the
/// scaling series. A bad n is refused by the scene's own validation.
pub fn random_box(n: usize) -> Result<ValidScene, SceneError> {
    let mut scene = crate::scene::presets::load("ph").expect("the ph preset exists");
    let count = n * n;
    let radius = scene.species.lower.radius();
    let side = (count as f64 * std::f64::consts::PI * radius * radius / RANDOM_BOX_COVERAGE).sqrt();
    scene.name = format!("ph-random{n}");
    scene.description = format!(
        "periodic square box of {count} mobile lower spheres at random, coverage \
         {RANDOM_BOX_COVERAGE}, one Delrin tracer"
    );
    scene.lower_layer.arrangement = crate::scene::Arrangement::Random { count };
    scene.geometry = crate::scene::Geometry::Periodic { lx: side, ly: side };
    scene.validated()
}

/// A plain-text table of the scaling series: ns per particle-step (CPU where measured, else
/// wall) against the number of mobile particles, each relative to the first row, with the
/// listed pairs and the contacts per particle-step (a larger box of the same layer holds more
/// contacts per sphere: the physics' part of any rise).
pub fn scaling_table(rows: &[BenchRow]) -> String {
    let cost = |r: &BenchRow| r.cpu_ns_per_particle_step.unwrap_or(r.ns_per_particle_step);
    let kind = if rows.iter().all(|r| r.cpu_ns_per_particle_step.is_some()) {
        "cpu"
    } else {
        "wall"
    };
    let mut out = format!(
        "{:<12} {:>8} {:>10} {:>16} {:>12} {:>16} {:>19}\n",
        "case",
        "mobile",
        "steps",
        format!("{kind} ns/(p step)"),
        "vs first",
        "pairs/(p step)",
        "contacts/(p step)"
    );
    let first = rows.first().map(cost);
    let per = |x: Option<f64>| x.map_or("-".to_string(), |x| format!("{x:.3}"));
    for r in rows {
        out.push_str(&format!(
            "{:<12} {:>8} {:>10} {:>16.2} {:>12.2} {:>16} {:>19}\n",
            r.case,
            r.mobile,
            r.steps,
            cost(r),
            first.map_or(f64::NAN, |f| cost(r) / f),
            per(r.pairs_per_particle_step),
            per(r.contacts_per_particle_step)
        ));
    }
    out
}

/// Mobile (integrated) particles of a scene: the lower layer unless frozen, plus the tracer.
pub fn mobile_count(scene: &Scene) -> usize {
    1 + if scene.lower_layer.frozen {
        0
    } else {
        scene.lower_count()
    }
}

/// A row from a measured wall time `wall` (s) over `steps` steps of `scene`'s dt.
fn row(code: &str, case: &str, detail: String, scene: &Scene, steps: u64, wall: f64) -> BenchRow {
    let mobile = mobile_count(scene);
    BenchRow {
        code: code.into(),
        case: case.into(),
        detail,
        mobile,
        steps,
        dt: scene.dt(),
        wall_seconds: wall,
        ns_per_particle_step: wall * 1e9 / (steps as f64 * mobile as f64),
        us_per_step: wall * 1e6 / steps as f64,
        wall_per_simulated_second: wall / (steps as f64 * scene.dt()),
        cpu_seconds: None,
        cpu_ns_per_particle_step: None,
        pairs_per_particle_step: None,
        contacts_per_particle_step: None,
        stepped_fraction: None,
        wake_bounds_per_step: None,
        load_average: load_averages().map(|l| l[0]),
    }
}

/// Times an external code (LIGGGHTS, YADE) on `scene` for `seconds` simulated seconds,
/// through its [`crate::codes::SimCode`] run: its own loop time, start-up excluded (LIGGGHTS:
/// its loop time, single process; YADE: its wall time from building the scene to the last
/// frame, one thread).
pub fn external(
    code: Code,
    scene: &ValidScene,
    case: &str,
    seconds: f64,
) -> Result<BenchRow, EnsembleError> {
    let timed = timing_scene(scene, seconds);
    let mut sink = |_: &TrajectoryHeader, _: &TrajFrame| {};
    let run = code.sim().run(&timed, 0, &mut sink, &mut |_| {})?;
    Ok(row(
        code.name(),
        case,
        run.detail,
        &timed,
        run.steps,
        run.wall_seconds,
    ))
}

/// Cost ratio of the native row to another code's row of the same case: native wall per
/// simulated second / the other's (below 1: native is faster).
pub fn ratio(native: &BenchRow, other: &BenchRow) -> f64 {
    native.wall_per_simulated_second / other.wall_per_simulated_second
}

/// Ensemble throughput: `runs` native runs of `seconds` simulated seconds each on the global
/// thread pool, against one run alone.
#[derive(Debug, Clone, Serialize)]
pub struct Throughput {
    /// Worker threads of the pool.
    pub threads: usize,
    /// Runs in the ensemble.
    pub runs: u64,
    /// Wall time of one run alone (s).
    pub single_wall_seconds: f64,
    /// Wall time of the whole ensemble (s).
    pub ensemble_wall_seconds: f64,
    /// Simulated seconds per wall second of the ensemble (all runs together).
    pub simulated_per_wall_second: f64,
    /// single * runs / ensemble: the speed-up over running the runs one after another.
    pub speedup: f64,
}

/// Measures the ensemble throughput of the native engine on `scene`.
pub fn ensemble_throughput(
    scene: &ValidScene,
    seconds: f64,
    runs: u64,
) -> Result<Throughput, EnsembleError> {
    let timed = timing_scene(scene, seconds);
    let wall_of = |k: u64| -> Result<f64, EnsembleError> {
        let start = std::time::Instant::now();
        ensemble::run(&timed, Code::Native, k, &|_| {}, None)?;
        Ok(start.elapsed().as_secs_f64())
    };
    let single = wall_of(1)?;
    let all = wall_of(runs)?;
    let simulated = runs as f64 * dem::total_steps(&timed) as f64 * timed.dt();
    Ok(Throughput {
        threads: rayon::current_num_threads(),
        runs,
        single_wall_seconds: single,
        ensemble_wall_seconds: all,
        simulated_per_wall_second: simulated / all,
        speedup: single * runs as f64 / all,
    })
}

/// The variants whose cost difference shows what each specialisation saves: friction off
/// (no tangential history, no rotation), virtual floor off, plate frame instead of lab frame,
/// in the lab frame the other free-flight mode (every sphere stepped, plain velocity Verlet,
/// for a scene in closed form, the default; closed form for a stepped one), and, for a frozen
/// scene, the same lattice mobile. Each is validated.
pub fn specialisation_variants(scene: &Scene) -> Result<Vec<(String, ValidScene)>, SceneError> {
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
    if scene.drive.frame == Frame::Lab {
        use crate::scene::FreeFlight::{ClosedForm, Stepped};
        let (other, label) = match scene.free_flight() {
            Stepped => (ClosedForm, "closed form"),
            _ => (Stepped, "stepped"),
        };
        let mut flipped = scene.clone();
        flipped.time.free_flight = Some(other);
        out.push((format!("{} {label}", scene.name), flipped));
    }
    if scene.lower_layer.frozen {
        let mut mobile = scene.clone();
        mobile.lower_layer.frozen = false;
        out.push((format!("{} unfrozen", scene.name), mobile));
    }
    out.into_iter()
        .map(|(case, s)| Ok((case, s.validated()?)))
        .collect()
}

/// A plain-text table of benchmark rows.
pub fn table(rows: &[BenchRow]) -> String {
    let mut out = format!(
        "{:<9} {:<22} {:<40} {:>6} {:>10} {:>10} {:>12} {:>12} {:>10} {:>12} {:>6} {:>8} {:>8}\n",
        "code",
        "case",
        "detail",
        "mobile",
        "steps",
        "wall s",
        "ns/(p step)",
        "cpu ns/(p st)",
        "us/step",
        "wall s/sim s",
        "load",
        "stepped",
        "wakes/st"
    );
    for r in rows {
        let load = r
            .load_average
            .map_or_else(|| "?".to_string(), |l| format!("{l:.2}"));
        let cpu = r
            .cpu_ns_per_particle_step
            .map_or_else(|| "-".to_string(), |c| format!("{c:.2}"));
        let stepped = r
            .stepped_fraction
            .map_or_else(|| "-".to_string(), |f| format!("{:.1}%", 100.0 * f));
        let wakes = r
            .wake_bounds_per_step
            .map_or_else(|| "-".to_string(), |w| format!("{w:.3}"));
        out.push_str(&format!(
            "{:<9} {:<22} {:<40} {:>6} {:>10} {:>10.3} {:>12.2} {:>12} {:>10.3} {:>12.3} {:>6} {:>8} {:>8}\n",
            r.code,
            r.case,
            r.detail,
            r.mobile,
            r.steps,
            r.wall_seconds,
            r.ns_per_particle_step,
            cpu,
            r.us_per_step,
            r.wall_per_simulated_second,
            load,
            stepped,
            wakes
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The counts behind the scaling table: a close-packed layer lists about three pairs per
    /// sphere (six neighbours, each pair once) and only some of them touch.
    #[test]
    fn a_close_packed_box_lists_three_pairs_per_sphere_and_touches_fewer() {
        let scene = hexagonal_box(8).unwrap();
        let row = native(&scene, "ph-hex8", 0.02, 1).unwrap();
        let pairs = row.pairs_per_particle_step.unwrap();
        let contacts = row.contacts_per_particle_step.unwrap();
        assert!(
            (2.5..3.5).contains(&pairs),
            "{pairs} pairs per particle-step"
        );
        assert!(
            contacts > 0.0 && contacts < pairs,
            "{contacts} contacts, {pairs} pairs"
        );
        let table = scaling_table(&[row]);
        assert!(table.contains("contacts/(p step)"), "{table}");
        assert!(table.contains(&format!("{pairs:.3}")), "{table}");
    }

    /// A random box holds n^2 lower spheres and the tracer at the stated coverage, and a
    /// dilute layer lists far fewer pairs per sphere than the close-packed one.
    #[test]
    fn a_random_box_has_n_squared_spheres_at_its_coverage_and_lists_fewer_pairs() {
        let scene = scaling_box(ScalingLayout::Random, 8).unwrap();
        assert_eq!(scene.name, "ph-random8");
        assert_eq!(mobile_count(&scene), 65);
        let crate::scene::Geometry::Periodic { lx, ly } = scene.geometry else {
            panic!("periodic")
        };
        let r = scene.species.lower.radius();
        let coverage = 64.0 * std::f64::consts::PI * r * r / (lx * ly);
        assert!((coverage - RANDOM_BOX_COVERAGE).abs() < 1e-12, "{coverage}");
        let row = native(&scene, "ph-random8", 0.02, 1).unwrap();
        let pairs = row.pairs_per_particle_step.unwrap();
        assert!(
            pairs > 0.0 && pairs < 1.5,
            "{pairs} pairs per particle-step"
        );
        assert_eq!(
            scaling_box(ScalingLayout::Lattice, 8).unwrap().name,
            "ph-hex8"
        );
    }
}
