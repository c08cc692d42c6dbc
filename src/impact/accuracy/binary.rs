//! The binary cases of the accuracy table: head-on impacts of every pair at [`PHASES`] onset
//! phases, and oblique impacts on the plate in the two regimes with a closed form.

use super::{Measurement, PHASES};
use crate::impact::benchmarks::{oblique_benchmarks, Benchmark};
use crate::impact::closed_form::Regime;
use crate::impact::native::run_impact;
use crate::impact::restitution::{elastic_frictionless, pairs_in, setups};
use crate::impact::setup::ImpactSetup;
use crate::scene::{CoulombTest, Scene};
use crate::valid::ValidScene;

/// The oblique regimes with a closed form and their case names; both run with Coulomb tested
/// on the total force, the closed form's law (the codes' test on the elastic part lets the
/// dashpot exceed the cap and misses the closed form by a finite amount as dt -> 0; see
/// [`crate::contact::tangential`]).
const REGIMES: [(Regime, &str); 2] = [
    (Regime::Sticking, "oblique sticking"),
    (Regime::Sliding, "oblique sliding"),
];

/// Head-on impacts of every pair of `scene`: the worst relative restitution error over the
/// phases, and the worst |1 - e^2| of the elastic, frictionless impacts.
pub fn head_on(scene: &ValidScene) -> Vec<Measurement> {
    let elastic = elastic_frictionless(scene)
        .map(|s| {
            let all = setups(&s, PHASES);
            (s, all)
        })
        .map_err(|e| e.to_string());
    let plain = setups(scene, PHASES);
    let mut out = Vec::new();
    for (k, group) in plain.chunks(PHASES).enumerate() {
        let case = head_on_name(group[0].kind.field());
        out.push(Measurement {
            case: case.clone(),
            observable: "restitution",
            error: worst(scene, group, |s, e| (e / s.params.restitution - 1.0).abs()),
            reference: "closed form",
        });
        let energy = match &elastic {
            Ok((s, all)) => worst(s, &all[k * PHASES..(k + 1) * PHASES], |_, e| {
                (1.0 - e * e).abs()
            }),
            Err(e) => Err(e.clone()),
        };
        out.push(Measurement {
            case,
            observable: "energy (elastic)",
            error: energy,
            reference: "conservation",
        });
    }
    out
}

fn head_on_name(pair: &str) -> String {
    format!("head-on {pair}")
}

/// The largest `error(setup, restitution)` over `group`'s impacts; a NaN counts as infinite.
fn worst(
    scene: &ValidScene,
    group: &[ImpactSetup],
    error: impl Fn(&ImpactSetup, f64) -> f64,
) -> Result<f64, String> {
    let mut worst = 0.0f64;
    for s in group {
        let e = run_impact(scene, s).map_err(|e| e.to_string())?.restitution;
        let err = error(s, e);
        worst = worst.max(if err.is_nan() { f64::INFINITY } else { err });
    }
    Ok(worst)
}

/// Oblique impacts on the plate with Coulomb tested on the total force: per regime with a
/// closed form, the worst absolute error of the tangential ratio and the worst relative
/// error of the spin.
pub fn oblique(scene: &ValidScene) -> Vec<Measurement> {
    let mut out = Vec::new();
    for (regime, case) in REGIMES {
        let mut base = Scene::clone(scene);
        base.contact.coulomb_test = CoulombTest::TotalForce;
        let benchmarks = oblique_benchmarks(&base).map_err(|e| e.to_string());
        let errors = benchmarks.and_then(|all| {
            let cases: Vec<&Benchmark> = all
                .iter()
                .filter(|b| b.expected.oblique.is_some_and(|o| o.regime == regime))
                .collect();
            oblique_errors(&cases)
        });
        let (tangential, spin) = match errors {
            Ok((t, w)) => (Ok(t), Ok(w)),
            Err(e) => (Err(e.clone()), Err(e)),
        };
        for (observable, error) in [("tangential ratio", tangential), ("spin", spin)] {
            out.push(Measurement {
                case: case.to_string(),
                observable,
                error,
                reference: "closed form",
            });
        }
    }
    out
}

/// (worst |u'/u0 - closed form|, worst |spin / closed form - 1|) over `cases`.
fn oblique_errors(cases: &[&Benchmark]) -> Result<(f64, f64), String> {
    if cases.is_empty() {
        return Err("no incidence of the ladder in this regime".to_string());
    }
    let (mut tangential, mut spin) = (0.0f64, 0.0f64);
    for b in cases {
        let o = run_impact(&b.scene, &b.setup).map_err(|e| e.to_string())?;
        let ex = b.expected.oblique.expect("oblique case");
        let (r, w) = (
            ex.tangential_ratio.expect("closed regime"),
            ex.spin.expect("closed regime"),
        );
        tangential = tangential.max(nan_worst((o.tangential_ratio - r).abs()));
        spin = spin.max(nan_worst((o.spin / w - 1.0).abs()));
    }
    Ok((tangential, spin))
}

fn nan_worst(x: f64) -> f64 {
    if x.is_nan() {
        f64::INFINITY
    } else {
        x
    }
}

/// Every (case, observable, reference) of the binary cases of `scene`, in table order.
pub fn case_names(scene: &Scene) -> Vec<(String, &'static str, &'static str)> {
    let mut out = Vec::new();
    for kind in pairs_in(scene) {
        let case = head_on_name(kind.field());
        out.push((case.clone(), "restitution", "closed form"));
        out.push((case, "energy (elastic)", "conservation"));
    }
    for (_, case) in REGIMES {
        out.push((case.to_string(), "tangential ratio", "closed form"));
        out.push((case.to_string(), "spin", "closed form"));
    }
    out
}
