//! Whole native runs: determinism across thread counts, a stable summary, and the lab and
//! plate frames agreeing.

use bilayer::codes::Code;
use bilayer::ensemble;
use bilayer::scene::{presets, Frame as DriveFrame, Scene};
use bilayer::trajectory::{Frame, TrajectoryHeader};

/// A preset shortened to `settle` + `sample` seconds.
fn short(name: &str, settle: f64, sample: f64) -> Scene {
    let mut scene = presets::load(name).unwrap();
    scene.time.settle = settle;
    scene.time.transient = 0.0;
    scene.time.sample = sample;
    scene.validate().unwrap();
    scene
}

fn ensemble_json(scene: &Scene, runs: u64, threads: usize) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let scene = scene.validated().unwrap();
    let e = pool
        .install(|| ensemble::run(&scene, Code::Native, runs, &|_| {}, None))
        .unwrap();
    serde_json::to_string(&e.summary).unwrap()
}

#[test]
fn ensemble_statistics_are_bit_identical_for_one_and_two_threads() {
    let scene = short("s46", 0.05, 0.1);
    let one = ensemble_json(&scene, 3, 1);
    let two = ensemble_json(&scene, 3, 2);
    assert!(one == two, "summaries differ between 1 and 2 threads");
}

#[test]
fn same_seed_gives_bit_identical_frames() {
    let scene = short("ph", 0.02, 0.02);
    let frames = || {
        let mut out: Vec<Frame> = Vec::new();
        let mut sink = |_: &TrajectoryHeader, f: &Frame| out.push(f.clone());
        bilayer::dem::run(&scene.validated().unwrap(), 0, &mut sink, &mut |_| {}).unwrap();
        out
    };
    let (a, b) = (frames(), frames());
    let intervals = scene.steps_for(scene.time.sample) / scene.frame_stride();
    assert_eq!(a.len() as u64, intervals + 1);
    assert!(a == b, "two runs of the same scene and seed differ");
}

/// A short s46 run: bit-identical when repeated (checked on the bytes, not a snapshot), and
/// its snapshot holds only what a legitimate reordering of floating-point sums cannot change
/// (the chaotic trajectory moves every moment and every radial count): the groups, the frame
/// count and the full-cell sample counts. The moments are checked to be finite and plausible.
/// The snapshot is plain velocity Verlet's (every sphere stepped); the default, closed-form
/// free flight, is checked bit-identical when repeated too (its trajectory is another one: in
/// its 0.5 s the tracer never enters the innermost cut).
#[test]
fn short_s46_summary_is_stable() {
    use bilayer::scene::FreeFlight;
    use bilayer::stats::{Cut, Species};
    let run_twice = |mode: Option<FreeFlight>| {
        let mut scene = short("s46", 0.3, 0.5);
        scene.time.free_flight = mode;
        let scene = scene.validated().unwrap();
        let run = || {
            ensemble::run(&scene, Code::Native, 1, &|_| {}, None)
                .unwrap()
                .summary
        };
        let (a, b) = (run(), run());
        assert!(
            serde_json::to_string(&a).unwrap() == serde_json::to_string(&b).unwrap(),
            "two runs of the same scene and seed differ ({})",
            mode.map_or("default", FreeFlight::name)
        );
        a
    };
    run_twice(None);
    let a = run_twice(Some(FreeFlight::Stepped));
    let mut text = format!("frames {} runs {}\n", a.frames, a.runs);
    for g in &a.groups {
        let cut = match g.cut {
            Cut::All => "all".to_string(),
            Cut::Within { r_over_radius, .. } => r_over_radius.to_string(),
        };
        let samples = match g.cut {
            Cut::All => g.samples.to_string(),
            Cut::Within { .. } => "-".to_string(),
        };
        text.push_str(&format!(
            "{:?} {:?} {cut} samples {samples}\n",
            g.kind, g.species
        ));
        let (lo, hi) = match g.species {
            Species::Lower => (1e-6, 1e-3),
            Species::Tracer => (1e-4, 1e-2),
        };
        assert!(g.samples > 0, "{text}: no samples");
        assert!(
            (lo..hi).contains(&g.mean_v2) && (1.5..15.0).contains(&g.flatness),
            "{:?} {:?} {cut}: <v^2> = {} m2/s2, F = {}",
            g.kind,
            g.species,
            g.mean_v2,
            g.flatness
        );
    }
    insta::assert_snapshot!("s46_short_summary_groups", text);
}

/// The rigid cell simulated in the plate's rest frame is the same physics: its horizontal
/// statistics agree with the lab frame's within the error bars (different rounding makes the
/// two trajectories diverge, so only statistics can agree).
#[test]
fn lab_and_plate_frames_give_the_same_horizontal_statistics() {
    let lab = short("s46", 0.5, 2.5);
    let mut plate = lab.clone();
    plate.drive.frame = DriveFrame::Plate;
    // Four runs a side: the runs' scatter is the error (3 dof), judged by the one comparison.
    let run = |s: &Scene| {
        ensemble::run(&s.validated().unwrap(), Code::Native, 4, &|_| {}, None)
            .unwrap()
            .summary
    };
    let (a, b) = (run(&lab), run(&plate));
    use bilayer::compare::{camera_estimates, compare, comparison_table, Quantity, Verdict};
    use bilayer::stats::Species;
    let c = compare("lab", &camera_estimates(&a), "plate", &camera_estimates(&b));
    let table = comparison_table(&c);
    assert_eq!(c.disagreements().count(), 0, "{table}");
    for species in [Species::Lower, Species::Tracer] {
        let row = c.row(species, None, Quantity::MeanV2).unwrap();
        assert_eq!(row.verdict, Verdict::Agree, "{table}");
    }
}

/// The golden runs: a short fixed-seed run of every preset, its camera frames (positions and
/// velocities, every bit) hashed with SHA-256, and the run's counts and largest overlap
/// (printed in full), once with every sphere stepped (plain velocity Verlet: the hashes these
/// lines had before closed-form free flight became the default, kept) and once as the preset
/// runs by default (closed form, `time.free_flight`). An optimisation of the engine must leave
/// the hashes as they are; a deliberate change of its arithmetic (a different order of the
/// force sums, a new formula) updates the snapshot, and its commit says why. The hashes are
/// those of this platform's IEEE arithmetic and libm (the plate's sin and cos): another libm
/// may differ.
#[test]
fn golden_runs_of_every_preset_keep_their_bits() {
    use bilayer::scene::FreeFlight;
    use sha2::{Digest, Sha256};
    let mut text = String::new();
    for name in presets::NAMES {
        for mode in [Some(FreeFlight::Stepped), None] {
            let mut scene = short(name, 0.05, 0.02);
            scene.time.free_flight = mode;
            let label = scene.free_flight().name();
            let scene = scene.validated().unwrap();
            let mut hash = Sha256::new();
            let mut frames = 0;
            let mut sink = |_: &TrajectoryHeader, f: &Frame| {
                frames += 1;
                hash.update(f.step.to_le_bytes());
                for x in f.positions.iter().chain(&f.velocities).flatten() {
                    hash.update(x.to_bits().to_le_bytes());
                }
            };
            let run = bilayer::dem::run(&scene, 0, &mut sink, &mut |_| {}).unwrap();
            let digest: String = hash.finalize().iter().map(|b| format!("{b:02x}")).collect();
            let default = if mode.is_none() { " (default)" } else { "" };
            text.push_str(&format!(
                "{name} {label}{default} frames {frames} sha256 {digest}\n  steps {} list builds \
                 {} pairs {} contacts {} largest overlap ratio {:e}\n",
                run.steps,
                run.list_builds,
                run.pairs_evaluated,
                run.pair_contacts,
                run.max_overlap_ratio
            ));
        }
    }
    insta::assert_snapshot!("golden_runs", text);
}
