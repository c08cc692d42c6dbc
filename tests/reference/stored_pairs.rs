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
/// Under the plateau and chi^2 rules (`bilayer::stats::plateau`) the s52 native-vs-YADE
/// lower-layer <v^2> rows of the full cell and the 0.864 cut listed here before (z = 9.3 and
/// 7.1 with the errors of that time) are not judged: the two runs of a 2 x 12 s reference
/// scatter beyond their blocking errors there, so no error is quoted. They need references of
/// at least 8 runs (see the closing note of issue 10).
const KNOWN: &[Known] = &[
    // s52 lower-layer <v^2> in the 0.773 cut, native vs YADE (both 2 x 12 s): z = 5.61
    // (critical 3.66); was 7.20 with the older errors. LIGGGHTS agrees with both. YADE's
    // faceted side wall (double contacts at its corners) is the candidate model difference;
    // the runs' scatter of 8-run references would settle whether the blocking errors hold.
    (
        "s52",
        Code::Native,
        Code::Yade,
        Species::Lower,
        Some(0.773),
        Quantity::MeanV2,
        5.61,
    ),
    // s46 tracer <v^2>: native 1.95e-3 +- 8.6e-5 vs YADE 1.54e-3 +- 6.7e-5 m^2/s^2 in the
    // 0.773 cut (z = 3.78, critical 3.60 at 164 dof); every cut has native 16-29 % higher
    // (z 1.2-3.5), the full cell +23 % at z = 3.52. Both are 2 x 12 s references with blocking
    // errors (the runs' chi^2 has 1 dof): regenerating both with 8 runs would give the scatter
    // error and decide whether the tracer runs hotter in the native engine than in YADE.
    (
        "s46",
        Code::Native,
        Code::Yade,
        Species::Tracer,
        Some(0.773),
        Quantity::MeanV2,
        3.78,
    ),
];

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
                load(&reference_dir(&root(), scene, a)),
                load(&reference_dir(&root(), scene, b)),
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
