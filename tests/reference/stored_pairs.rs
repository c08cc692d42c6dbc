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
const KNOWN: &[Known] = &[
    // s52 lower-layer <v^2>, native 5.92e-5 +- 6.0e-7 vs YADE 4.98e-5 +- 8.1e-7 m^2/s^2 (both
    // 2 x 12 s); LIGGGHTS, 5.64e-5 +- 4.3e-6, agrees with both. s52's slow defect dynamics
    // make runs scatter far beyond their blocking errors (two LIGGGHTS runs differ by 28%), and
    // two runs estimate that scatter poorly, so the native and YADE errors are probably too
    // small; YADE's faceted side wall (double contacts at its corners) is the candidate model
    // difference. Not isolated. (YADE's earlier 1 x 2 s reference disagreed on F instead.)
    (
        "s52",
        Code::Native,
        Code::Yade,
        Species::Lower,
        None,
        Quantity::MeanV2,
        9.31,
    ),
    (
        "s52",
        Code::Native,
        Code::Yade,
        Species::Lower,
        Some(0.773),
        Quantity::MeanV2,
        7.20,
    ),
    (
        "s52",
        Code::Native,
        Code::Yade,
        Species::Lower,
        Some(0.864),
        Quantity::MeanV2,
        7.12,
    ),
];

#[test]
fn stored_references_compared_pairwise() {
    let mut problems = Vec::new();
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
            for r in c.disagreements().filter(|r| !known(r)) {
                problems.push(format!(
                    "{scene} {} vs {}: {} {:?} {} z = {:+.2} (threshold {:.2})",
                    a.name(),
                    b.name(),
                    r.species.name(),
                    r.cut,
                    r.quantity.name(),
                    r.z.unwrap_or(f64::NAN),
                    c.z_threshold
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
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
