//! Issue 29's paper-grade equivalence: the closed-form free flight, the native default since
//! 2026-12-22 (`time.free_flight`), against plain velocity Verlet (every sphere stepped) at the
//! same scene, dt and ensemble size. In exact arithmetic the two schemes are the same map, so
//! their paper-grade statistics must agree on every judged row (Student t per row, Sidak per
//! family, as the verification pairs are judged), with no tension either. The closed-form
//! ensembles are the stored native references `reference/<preset>/native/`; the plain ones are
//! the references they replaced, kept under `reference/equivalence/<preset>-stepped/native/`
//! (see its README.md); no simulation runs here.

use super::root;
use super::stored_pairs::{described, is_tension};
use bilayer::codes::Code;
use bilayer::compare::{compare, comparison_table, Row, Verdict};
use bilayer::reference::{load, reference_dir, scene_for};
use bilayer::stats::Species;

/// The presets whose plain-Verlet reference is kept beside the closed-form default's.
const STORED: &[&str] = &["s46", "s52", "ph", "fz"];

#[test]
fn closed_form_agrees_with_plain_verlet_at_paper_grade() {
    let mut problems = Vec::new();
    for preset in STORED {
        let closed = load(&reference_dir(&root(), preset, Code::Native).unwrap())
            .unwrap_or_else(|e| panic!("{preset}: the stored native reference: {e}"));
        let plain_name = format!("{preset}-stepped");
        let dir = reference_dir(&root().join("equivalence"), &plain_name, Code::Native).unwrap();
        let plain = load(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let (p, c) = (&plain.provenance, &closed.provenance);
        assert_eq!(
            c.recorded_schemes(),
            ["velocity_verlet+closed_form"],
            "{preset}: the stored native reference must be the closed-form default's"
        );
        // s52's plain reference keeps no run records (made on 2026-12-15, before the records
        // and before closed-form free flight existed); the others must name plain Verlet.
        assert!(
            p.recorded_schemes().iter().all(|s| *s == "velocity_verlet"),
            "{}: the baseline must be plain velocity Verlet, its runs name {:?}",
            dir.display(),
            p.recorded_schemes()
        );
        assert_eq!(
            (p.runs, p.sample_s, p.dt_s, &p.scene_sha256),
            (c.runs, c.sample_s, c.dt_s, &c.scene_sha256),
            "{preset}: both ensembles must have the same scene text, runs, length and dt"
        );
        let cmp = compare(
            "plain Verlet",
            &plain.estimates,
            "closed form",
            &closed.estimates,
        );
        println!("{preset}: {}", comparison_table(&cmp));
        let judged = cmp.judged().count();
        println!("{preset}: {judged} of {} rows judged", cmp.rows.len());
        // A frozen lower layer moves with the plate: its horizontal <v^2> is zero and its F
        // undefined in both ensembles, so its rows cannot be judged (fz); every other row must.
        let frozen = scene_for(preset, p.sample_s).unwrap().lower_layer.frozen;
        let unjudgeable = |r: &&Row| frozen && r.species == Species::Lower;
        for r in cmp
            .rows
            .iter()
            .filter(|r| r.verdict == Verdict::NotJudged && !unjudgeable(r))
        {
            problems.push(format!(
                "not judged {}: every row of two paper-grade ensembles must be",
                described(preset, Code::Native, Code::Native, r)
            ));
        }
        for r in cmp.disagreements() {
            problems.push(format!(
                "disagreement {}",
                described(preset, Code::Native, Code::Native, r)
            ));
        }
        for r in cmp.rows.iter().filter(|r| is_tension(&cmp, r)) {
            problems.push(format!(
                "tension {}",
                described(preset, Code::Native, Code::Native, r)
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
