//! The stored references of one scene compared with each other (no simulation: instant),
//! so `cargo test` states how far the codes' long runs agree. Measured disagreements are
//! listed in [`KNOWN`] with their z; an entry that stops disagreeing fails, as does any
//! disagreement not listed.

use super::root;
use bilayer::compare::{compare, comparison_table, Quantity, Verdict};
use bilayer::ensemble::Code;
use bilayer::reference::{load, reference_dir, PRESETS};
use bilayer::stats::Species;

/// (scene, code a, code b, species, cut, quantity, z measured when listed).
type Known = (
    &'static str,
    Code,
    Code,
    Species,
    Option<f64>,
    Quantity,
    f64,
);

/// Disagreements between stored references beyond the statistics. (Before main's switch of
/// the native engine to the elastic-part Coulomb test, s46 and s52 native-vs-LIGGGHTS lower-layer
/// rows disagreed at |z| ~ 4; with the shared law they agree, |z| < 1.3.)
///
/// Under the plateau rules (`bilayer::stats::plateau`: 64 blocks whose error the 2L and 4L
/// levels confirm) the 2 x 12 s and 1 x 24 s references quote errors for only a few groups,
/// and every pair listed here before is now not judged: s52 native-vs-YADE lower-layer <v^2>
/// (z = 9.3, 7.2, 7.1 with the errors of that time; 5.6 for the 0.773 cut with 16-block
/// plateaus) and s46 native-vs-YADE tracer <v^2> in the 0.773 cut (z = 3.8 with 16-block
/// plateaus; native 16-29 % above YADE in every cut). Deciding them needs references of at
/// least 8 runs on both sides (see `bilayer::reference::default_plan`).
const KNOWN: &[Known] = &[];

#[test]
fn stored_references_compared_pairwise() {
    let mut problems = Vec::new();
    let mut judged_anything = false;
    let pairs = [
        (Code::Native, Code::Liggghts),
        (Code::Native, Code::Yade),
        (Code::Liggghts, Code::Yade),
    ];
    for scene in PRESETS {
        for (a, b) in pairs {
            let (Ok(sa), Ok(sb)) = (
                load(&reference_dir(&root(), scene, a).unwrap()),
                load(&reference_dir(&root(), scene, b).unwrap()),
            ) else {
                problems.push(format!(
                    "{scene}: {} or {} reference missing",
                    a.name(),
                    b.name()
                ));
                continue;
            };
            let label = |c: Code, p: &bilayer::reference::Provenance| {
                format!("{} ({} x {} s)", c.name(), p.runs, p.sample_s)
            };
            let c = compare(
                &label(a, &sa.provenance),
                &sa.estimates,
                &label(b, &sb.provenance),
                &sb.estimates,
            );
            println!("{scene}: {}", comparison_table(&c));
            let known = |r: &bilayer::compare::Row| {
                KNOWN.iter().any(|k| {
                    (k.0, k.1, k.2, k.3, k.4, k.5) == (scene, a, b, r.species, r.cut, r.quantity)
                })
            };
            println!(
                "{scene} {} vs {}: {} of {} rows judged{}",
                a.name(),
                b.name(),
                c.judged().count(),
                c.rows.len(),
                if c.judged().count() == 0 {
                    " (NOT JUDGED: see the stored groups' reasons)"
                } else {
                    ""
                }
            );
            judged_anything |= c.judged().count() > 0;
            for r in c.disagreements().filter(|r| !known(r)) {
                problems.push(format!(
                    "{scene} {} vs {}: {} {:?} {} z = {:+.2} (critical {:.2})",
                    a.name(),
                    b.name(),
                    r.species.name(),
                    r.cut,
                    r.quantity.name(),
                    r.z.unwrap_or(f64::NAN),
                    r.critical.unwrap_or(f64::NAN)
                ));
            }
            for k in KNOWN.iter().filter(|k| (k.0, k.1, k.2) == (scene, a, b)) {
                let now = c.row(k.3, k.4, k.5);
                if !now.is_some_and(|r| r.verdict == Verdict::Disagree) {
                    problems.push(format!(
                        "known disagreement {k:?} is now {:?}: remove it from KNOWN",
                        now.map(|r| (r.verdict, r.z))
                    ));
                }
            }
        }
    }
    assert!(
        judged_anything,
        "no pair of stored references could be judged: a comparison that judged nothing is not a pass"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
