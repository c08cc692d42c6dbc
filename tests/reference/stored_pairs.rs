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

/// Disagreements between stored references beyond the statistics.
const KNOWN: &[Known] = &[
    // Lower-layer <v^2> 5.2 % lower in the native engine than in LIGGGHTS on s46 (native
    // reference made before the native engine switched to LIGGGHTS' and YADE's Coulomb law on
    // the elastic shear force only; the ladder shows that law adds tangential impulse).
    (
        "s46",
        Code::Native,
        Code::Liggghts,
        Species::Lower,
        None,
        Quantity::MeanV2,
        -4.19,
    ),
    // s52: the native lower layer is hotter over the full cell (+4.8 %) but colder inside
    // r < 0.682 R (-6.9 %) and less intermittent (F -10 %) than LIGGGHTS': the difference sits
    // near the side wall (LIGGGHTS: primitive zcylinder wall/gran). Not yet isolated; the
    // Coulomb law on the elastic force only is the first suspect (see the contact ladder).
    (
        "s52",
        Code::Native,
        Code::Liggghts,
        Species::Lower,
        None,
        Quantity::MeanV2,
        3.93,
    ),
    (
        "s52",
        Code::Native,
        Code::Liggghts,
        Species::Lower,
        None,
        Quantity::Flatness,
        -4.05,
    ),
    (
        "s52",
        Code::Native,
        Code::Liggghts,
        Species::Lower,
        Some(0.682),
        Quantity::MeanV2,
        -4.24,
    ),
    (
        "s52",
        Code::Native,
        Code::Liggghts,
        Species::Lower,
        Some(0.682),
        Quantity::Flatness,
        -3.71,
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
