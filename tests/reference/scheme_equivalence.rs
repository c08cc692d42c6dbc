//! Issue 29's paper-grade equivalence: the closed-form free flight (`time.free_flight =
//! "closed_form"`) against the plain velocity Verlet reference of the same scene, dt and
//! ensemble size. In exact arithmetic the two schemes are the same map, so their paper-grade
//! statistics must agree on every judged row (Student t per row, Sidak per family, as the
//! verification pairs are judged), with no tension either. The closed-form ensembles are stored
//! under `reference/equivalence/<preset>-closed-form/native/` (see its README.md for the
//! commands); no simulation runs here.

use super::root;
use super::stored_pairs::{described, is_tension};
use bilayer::codes::Code;
use bilayer::compare::{compare, comparison_table, Verdict};
use bilayer::reference::{load, reference_dir};

/// The presets whose closed-form ensemble is stored.
const STORED: &[&str] = &["s46", "ph"];

#[test]
fn closed_form_agrees_with_plain_verlet_at_paper_grade() {
    let mut problems = Vec::new();
    for preset in STORED {
        let plain = load(&reference_dir(&root(), preset, Code::Native).unwrap())
            .unwrap_or_else(|e| panic!("{preset}: plain Verlet reference: {e}"));
        let closed_name = format!("{preset}-closed-form");
        let dir = reference_dir(&root().join("equivalence"), &closed_name, Code::Native).unwrap();
        let closed = load(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let (p, c) = (&plain.provenance, &closed.provenance);
        assert_eq!(
            (p.runs, p.sample_s, p.dt_s),
            (c.runs, c.sample_s, c.dt_s),
            "{preset}: the closed-form ensemble must have the plain reference's runs, length and dt"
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
        for r in cmp.rows.iter().filter(|r| r.verdict == Verdict::NotJudged) {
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
