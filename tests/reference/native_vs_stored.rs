//! A short native ensemble against the stored LIGGGHTS and YADE references, judged by
//! z-score (threshold: `bilayer::compare::threshold`). Disagreements beyond the statistics
//! are not hidden by a wider tolerance: they are listed in [`KNOWN`] with their measured z,
//! and an entry that stops disagreeing fails the test too, so the list stays true.

use super::root;
use bilayer::compare::{camera_estimates, compare, comparison_table, Quantity, Verdict};
use bilayer::ensemble::{self, Code};
use bilayer::reference::{load, reference_dir, scene_for};
use bilayer::stats::Species;

/// Recorded time per native run (s) and runs: 2 x 8 s gives about 15,000 camera frames, 30
/// blocks of 512 frames (> 10 tau_int of the tracer), so the blocking errors are reliable; it
/// costs some 15-35 CPU-s per scene.
const NATIVE_SAMPLE_S: f64 = 8.0;
const NATIVE_RUNS: u64 = 2;

/// A measured disagreement: scene, code of the stored reference, species, cut (None: full
/// cell), quantity, and the z-score measured when it was listed.
struct Known {
    scene: &'static str,
    code: Code,
    species: Species,
    cut: Option<f64>,
    quantity: Quantity,
    z: f64,
}

/// Disagreements measured between the native engine and the stored references.
const KNOWN: &[Known] = &[];

/// Comparisons in which no group has a reliable error bar on both sides, with the reason:
/// said here rather than passed. An entry that gains error bars fails, so the list is kept
/// true; the full-cell groups of every other comparison must be judged.
const WITHOUT_ERROR_BARS: &[(&str, Code, &str)] = &[
    (
        "ph",
        Code::Liggghts,
        "ph: tau_int exceeds the 256-frame autocorrelation window (every code)",
    ),
    (
        "ph",
        Code::Yade,
        "ph: tau_int exceeds the 256-frame autocorrelation window (every code)",
    ),
];

fn native_against_stored(scene_name: &str) {
    let (sample_s, runs) = (NATIVE_SAMPLE_S, NATIVE_RUNS);
    let scene = scene_for(scene_name, sample_s).unwrap();
    let native = ensemble::run(&scene, Code::Native, runs, &|_| {}, None).unwrap();
    let ours = camera_estimates(&native.summary);
    let mut problems = Vec::new();
    for code in [Code::Liggghts, Code::Yade] {
        let dir = reference_dir(&root(), scene_name, code).unwrap();
        let stored = load(&dir).unwrap_or_else(|e| panic!("{e}"));
        let p = &stored.provenance;
        let name = format!("{} ({} x {} s stored)", code.name(), p.runs, p.sample_s);
        let c = compare(
            &format!("native ({runs} x {sample_s} s)"),
            &ours,
            &name,
            &stored.estimates,
        );
        println!("{scene_name}:\n{}", comparison_table(&c));
        let judged = c
            .rows
            .iter()
            .filter(|r| r.verdict != Verdict::NoErrorBar)
            .count();
        let full_cell_judged = [Species::Lower, Species::Tracer].iter().all(|&s| {
            [Quantity::MeanV2, Quantity::Flatness].iter().all(|&q| {
                c.row(s, None, q)
                    .is_some_and(|r| r.verdict != Verdict::NoErrorBar)
            })
        });
        let listed = WITHOUT_ERROR_BARS
            .iter()
            .find(|(s, c, _)| *s == scene_name && *c == code);
        match (listed, judged) {
            (Some((_, _, why)), 0) => {
                println!("{scene_name} {}: no error bars ({why})", code.name())
            }
            (Some(_), n) => problems.push(format!(
                "{scene_name} {}: {n} rows now have error bars; remove it from WITHOUT_ERROR_BARS",
                code.name()
            )),
            (None, _) if !full_cell_judged => problems.push(format!(
                "{scene_name} {}: a full-cell group has no error bar; run longer",
                code.name()
            )),
            (None, _) => {}
        }
        for row in c.disagreements() {
            let listed = KNOWN.iter().any(|k| {
                k.scene == scene_name
                    && k.code == code
                    && k.species == row.species
                    && k.cut == row.cut
                    && k.quantity == row.quantity
            });
            if !listed {
                problems.push(format!(
                    "{scene_name} native vs {}: {} {:?} {} z = {:+.2} (threshold {:.2})",
                    code.name(),
                    row.species.name(),
                    row.cut,
                    row.quantity.name(),
                    row.z.unwrap_or(f64::NAN),
                    c.z_threshold
                ));
            }
        }
        for k in KNOWN
            .iter()
            .filter(|k| k.scene == scene_name && k.code == code)
        {
            match c.row(k.species, k.cut, k.quantity) {
                Some(row) if row.verdict == Verdict::Disagree => {}
                other => problems.push(format!(
                    "known disagreement {scene_name} {} {} {:?} {} (listed at z = {:+.2}) is now {:?}: remove it from KNOWN",
                    code.name(),
                    k.species.name(),
                    k.cut,
                    k.quantity.name(),
                    k.z,
                    other.map(|r| (r.verdict, r.z))
                )),
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn native_s46_against_stored_liggghts_and_yade() {
    native_against_stored("s46");
}

#[test]
fn native_ph_against_stored_liggghts_and_yade() {
    native_against_stored("ph");
}
