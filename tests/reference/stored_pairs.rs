//! The stored references of one scene compared with each other, every pair of codes for
//! every preset and physics sibling (no simulation: instant), so `cargo test` states how far
//! the codes' long runs agree. A pair with a code that cannot express the scene is not
//! expected; one whose reference is still being made is listed in [`AWAITED`]. Measured disagreements are listed in [`KNOWN`] and open tensions in [`TENSIONS`],
//! each with its z; an entry that stops being one fails, as does any disagreement or tension
//! not listed.

use super::root;
use bilayer::codes::Code;
use bilayer::compare::{compare, comparison_table, Comparison, Quantity, Row, Verdict};
use bilayer::reference::{load, reference_dir, PRESETS};
use bilayer::report::index::Absence;
use bilayer::scene::presets;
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

/// Disagreements between stored references beyond the statistics: none. (Before main's switch
/// of the native engine to the elastic-part Coulomb test, s46 and s52 native-vs-LIGGGHTS
/// lower-layer rows disagreed at |z| ~ 4; with the shared law they agree, |z| < 1.3.)
///
/// Under the plateau rules (`bilayer::stats::plateau`: 64 blocks whose error the 2L and 4L
/// levels confirm) the 2 x 12 s and 1 x 24 s references quoted errors for only a few groups,
/// and the pairs listed here then were not judged: s52 native-vs-YADE lower-layer <v^2>
/// (z = 9.3, 7.2, 7.1 with the errors of that time; 5.6 for the 0.773 cut with 16-block
/// plateaus) and s46 native-vs-YADE tracer <v^2> in the 0.773 cut (z = 3.8 with 16-block
/// plateaus). The references of 8 to 80 runs judge every row and none of these disagrees.
const KNOWN: &[Known] = &[];

/// Open tensions: rows whose |z| is beyond their family's critical value for exact errors
/// (Gaussian, e.g. 3.02 for the four primary rows) but within the row's Student-t critical
/// value, so they agree only because the errors have few degrees of freedom.
///
/// s46 LIGGGHTS (16 x 24 s) against YADE (8 x 12 s), tracer F in the full cell: 2.8145 +-
/// 0.0234 against 2.9497 +- 0.0297, z = -3.57 with 16 Welch degrees of freedom, where the
/// primary family's critical value is 3.60. It is a documented open tension (see
/// reference/README.md): another helper is investigating its cause, the side wall first
/// (LIGGGHTS's cylinder region, YADE's 128 facets, the native exact cylinder). A longer YADE
/// reference raises the degrees of freedom and will turn it into a disagreement (move it to
/// [`KNOWN`]) or make it vanish (remove it): either way this test fails until the list says so.
/// The tracer's 0.864 cut holds the full cell's samples (its centre never passes that radius),
/// so the same difference is a tension of the cuts family too (critical 3.53 for exact errors,
/// 4.46 at its degrees of freedom).
const TENSIONS: &[Known] = &[
    (
        "s46",
        Code::Liggghts,
        Code::Yade,
        Species::Tracer,
        None,
        Quantity::Flatness,
        -3.57,
    ),
    (
        "s46",
        Code::Liggghts,
        Code::Yade,
        Species::Tracer,
        Some(0.864),
        Quantity::Flatness,
        -3.57,
    ),
];

/// References of a physics sibling still being made (scene, code, what makes it): their pairs
/// are said, not judged, while the plan is on disk. An entry whose reference loads, or whose
/// plan is gone, fails the test, so the list stays true.
///
/// s46-physics LIGGGHTS (16 x 24 s at t_c/400, about 35 min a run on a free core): `bilayer
/// reference regenerate --scene s46-physics --code liggghts --jobs 2 --time-limit 20000`,
/// each chunk committed as it finishes.
const AWAITED: &[(&str, Code)] = &[("s46-physics", Code::Liggghts)];

/// Whether `r` is a tension: agreeing, with |z| beyond its family's exact-error critical value.
pub(super) fn is_tension(c: &Comparison, r: &Row) -> bool {
    r.verdict == Verdict::Agree
        && r.z
            .is_some_and(|z| z.abs() > c.family(r.family).z_threshold)
}

/// Whether `list` names `r` of `scene`, `a` against `b`.
fn listed(list: &[Known], scene: &str, a: Code, b: Code, r: &Row) -> bool {
    list.iter()
        .any(|k| (k.0, k.1, k.2, k.3, k.4, k.5) == (scene, a, b, r.species, r.cut, r.quantity))
}

/// "s46 liggghts vs yade: tracer None F z = -3.57 (critical 3.60)".
pub(super) fn described(scene: &str, a: Code, b: Code, r: &Row) -> String {
    format!(
        "{scene} {} vs {}: {} {:?} {} z = {:+.2} (critical {:.2})",
        a.name(),
        b.name(),
        r.species.name(),
        r.cut,
        r.quantity.name(),
        r.z.unwrap_or(f64::NAN),
        r.critical.unwrap_or(f64::NAN)
    )
}

/// The listed entries of `list` for this pair that `still` no longer holds for.
fn stale(
    list: &[Known],
    (scene, a, b): (&str, Code, Code),
    c: &Comparison,
    still: impl Fn(&Row) -> bool,
    what: &str,
) -> Vec<String> {
    list.iter()
        .filter(|k| (k.0, k.1, k.2) == (scene, a, b))
        .filter_map(|k| {
            let now = c.row(k.3, k.4, k.5);
            (!now.is_some_and(&still)).then(|| {
                format!(
                    "listed {what} {k:?} is now {:?}: update the list",
                    now.map(|r| (r.verdict, r.z, r.critical))
                )
            })
        })
        .collect()
}

#[test]
fn stored_references_compared_pairwise() {
    let mut problems = Vec::new();
    let mut judged_anything = false;
    let pairs = [
        (Code::Native, Code::Liggghts),
        (Code::Native, Code::Yade),
        (Code::Liggghts, Code::Yade),
    ];
    let siblings = presets::PHYSICS.iter().map(|s| s.name);
    for scene in PRESETS.iter().copied().chain(siblings) {
        for (a, b) in pairs {
            let loaded = |code: Code| {
                let dir = reference_dir(&root(), scene, code).unwrap();
                load(&dir).map_err(|e| Absence::of(&root(), scene, code, &dir, &e.to_string()))
            };
            let (sa, sb) = match (loaded(a), loaded(b)) {
                (Ok(sa), Ok(sb)) => (sa, sb),
                (la, lb) => {
                    for (code, absence) in [(a, la.err()), (b, lb.err())] {
                        let Some(absence) = absence else { continue };
                        let awaited = AWAITED.contains(&(scene, code));
                        match absence {
                            Absence::CannotExpress(why) => println!(
                                "{scene} {} vs {}: none expected, {} cannot express it ({why})",
                                a.name(),
                                b.name(),
                                code.name()
                            ),
                            Absence::UnderWay { done, runs, plan } if awaited => println!(
                                "{scene} {} vs {}: NOT JUDGED, the {} reference is under way \
                                 ({done} of {runs} runs in {plan})",
                                a.name(),
                                b.name(),
                                code.name()
                            ),
                            other => problems.push(format!(
                                "{scene}: the {} reference is missing: {other:?}",
                                code.name()
                            )),
                        }
                    }
                    continue;
                }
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
            for r in c.disagreements().filter(|r| !listed(KNOWN, scene, a, b, r)) {
                problems.push(format!("disagreement {}", described(scene, a, b, r)));
            }
            let tensions = c.rows.iter().filter(|r| is_tension(&c, r));
            for r in tensions.filter(|r| !listed(TENSIONS, scene, a, b, r)) {
                problems.push(format!("tension {}", described(scene, a, b, r)));
            }
            let pair = (scene, a, b);
            let disagrees = |r: &Row| r.verdict == Verdict::Disagree;
            problems.extend(stale(KNOWN, pair, &c, disagrees, "disagreement"));
            problems.extend(stale(TENSIONS, pair, &c, |r| is_tension(&c, r), "tension"));
        }
    }
    for &(scene, code) in AWAITED {
        if load(&reference_dir(&root(), scene, code).unwrap()).is_ok() {
            problems.push(format!(
                "{scene} {} is stored now: remove it from AWAITED so its pairs are judged",
                code.name()
            ));
        }
    }
    assert!(
        judged_anything,
        "no pair of stored references could be judged: a comparison that judged nothing is not a pass"
    );
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
