//! A short native ensemble against the stored native, LIGGGHTS and YADE references (at least
//! one row of them judged), judged by
//! z-score (threshold: `bilayer::compare::threshold`). Disagreements beyond the statistics
//! are not hidden by a wider tolerance: they are listed in [`KNOWN`] with their measured z,
//! and an entry that stops disagreeing fails the test too, so the list stays true.

use super::root;
use bilayer::codes::Code;
use bilayer::compare::{camera_estimates, compare, comparison_table, Quantity, Verdict};
use bilayer::ensemble;
use bilayer::reference::{load, reference_dir, scene_for};
use bilayer::stats::Species;

/// Recorded time per native run (s) and runs: eight independent runs, so the native error is
/// their scatter with 7 degrees of freedom (`bilayer::stats::plateau`), whatever the
/// correlation times; 8 x 3 s cost some 40-80 CPU-s per scene.
const NATIVE_SAMPLE_S: f64 = 3.0;
const NATIVE_RUNS: u64 = 8;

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

/// Stored references whose full-cell groups cannot be judged under the plateau and
/// independent-run rules, with the reason and what regenerating them needs: said here (and
/// printed) rather than passed. An entry whose full cell becomes judged fails, so the list is
/// kept true; every other comparison must judge its full-cell groups, and every judged row
/// must agree.
const NOT_JUDGED: &[(&str, Code, &str)] = &[];

fn native_against_stored(scene_name: &str) {
    let (sample_s, runs) = (NATIVE_SAMPLE_S, NATIVE_RUNS);
    let scene = scene_for(scene_name, sample_s)
        .unwrap()
        .validated()
        .unwrap();
    let native = ensemble::run(&scene, Code::Native, runs, &|_| {}, None).unwrap();
    let ours = camera_estimates(&native.summary);
    let mut problems = Vec::new();
    let mut judged_rows = 0;
    // The stored native reference too: while an external reference cannot judge (NOT_JUDGED),
    // the scene's comparison still judges groups against the native one.
    for code in [Code::Native, Code::Liggghts, Code::Yade] {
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
        let judged = c.judged().count();
        judged_rows += judged;
        let full_cell_judged = [Species::Lower, Species::Tracer].iter().all(|&s| {
            [Quantity::MeanV2, Quantity::Flatness].iter().all(|&q| {
                c.row(s, None, q)
                    .is_some_and(|r| r.verdict != Verdict::NotJudged)
            })
        });
        let stored_reason = |species| {
            stored
                .estimates
                .iter()
                .find(|g| g.species == species && g.cut.is_none())
                .map_or("missing".to_string(), |g| g.reason.clone())
        };
        println!(
            "{scene_name} {}: {judged} of {} rows judged; stored full cell: lower: {}; tracer: {}",
            code.name(),
            c.rows.len(),
            stored_reason(Species::Lower),
            stored_reason(Species::Tracer)
        );
        let listed = NOT_JUDGED
            .iter()
            .find(|(s, c, _)| *s == scene_name && *c == code);
        match (listed, full_cell_judged) {
            (Some((_, _, why)), false) => {
                println!("NOT JUDGED {scene_name} {} full cell: {why}", code.name())
            }
            (Some(_), true) => problems.push(format!(
                "{scene_name} {}: the full cell is judged now; remove it from NOT_JUDGED",
                code.name()
            )),
            (None, false) => problems.push(format!(
                "{scene_name} {}: a full-cell group could not be judged",
                code.name()
            )),
            (None, true) => {}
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
                problems.push(super::stored_pairs::described(
                    scene_name,
                    Code::Native,
                    code,
                    row,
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
    if judged_rows == 0 {
        problems.push(format!(
            "{scene_name}: no row of any stored reference was judged"
        ));
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn native_s46_against_stored_native_liggghts_and_yade() {
    native_against_stored("s46");
}

#[test]
fn native_ph_against_stored_native_liggghts_and_yade() {
    native_against_stored("ph");
}
