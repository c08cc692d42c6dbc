//! Impact accuracy beyond binary (`bilayer tradeoff --impacts`): the orders of accuracy of the
//! two native schemes on head-on, oblique and multi-contact impacts, the energy read after the
//! last half kick, the multi-contact runner's own checks, and the CLI's table and figure.

use bilayer::impact::accuracy::{self, multi::Case, scheme_scene, AccuracyRow};
use bilayer::impact::native::multi::{run_multi_impact, MultiImpactError};
use bilayer::impact::restitution::{elastic_frictionless, setups};
use bilayer::scene::{presets, Integrator};

fn rows_of(schemes: &[Integrator], steps: &[f64]) -> Vec<AccuracyRow> {
    let scene = presets::load("s46").unwrap();
    accuracy::measure(&scene, schemes, steps, &mut |_| {}).unwrap()
}

fn order(rows: &[AccuracyRow], case: &str, scheme: &str, observable: &str) -> f64 {
    rows.iter()
        .find(|r| r.case == case && r.scheme == scheme && r.observable == observable)
        .and_then(|r| r.order)
        .unwrap_or_else(|| panic!("no order for {case} {scheme} {observable}"))
}

#[test]
fn binary_head_on_is_first_order_in_verlet_and_second_in_onset_resolved() {
    let steps = [10.0, 25.0, 50.0, 100.0];
    let rows = rows_of(
        &[Integrator::VelocityVerlet, Integrator::OnsetResolved],
        &steps,
    );
    for pair in ["lower_lower", "lower_plate", "lower_tracer", "tracer_plate"] {
        let case = format!("head-on {pair}");
        let vv = order(&rows, &case, "velocity_verlet", "restitution");
        let or = order(&rows, &case, "onset_resolved", "restitution");
        assert!((0.8..1.3).contains(&vv), "{case}: Verlet order {vv}");
        assert!(
            (1.7..2.3).contains(&or),
            "{case}: onset-resolved order {or}"
        );
    }
    assert!(rows.iter().all(|r| r.error.is_some()), "a point failed");
}

#[test]
fn multi_contact_impacts_are_first_order_in_both_schemes() {
    // The verdict on the onset-resolved scheme: its binary matching buys nothing once a body
    // is in several contacts; both schemes converge like dt there.
    let rows = rows_of(
        &[Integrator::VelocityVerlet, Integrator::OnsetResolved],
        &[25.0, 50.0, 100.0, 200.0],
    );
    for case in Case::ALL {
        for scheme in ["velocity_verlet", "onset_resolved"] {
            let p = order(&rows, case.name(), scheme, "velocities");
            assert!(
                (0.8..1.3).contains(&p),
                "{} {scheme}: order {p}",
                case.name()
            );
        }
    }
}

/// Mean over `phases` onset phases of (e_measured / e_set - 1), per pair of s46 (scene order of
/// `setups`), for `scheme` at n = t_c / dt.
fn mean_restitution_errors(scheme: Integrator, n: f64, phases: usize) -> Vec<f64> {
    let scene = presets::load("s46").unwrap();
    let s = scheme_scene(&scene, scheme, n).unwrap();
    let set = setups(&s, phases);
    let e = bilayer::impact::restitution::native_restitutions(&s, &set).unwrap();
    set.chunks(phases)
        .zip(e.chunks(phases))
        .map(|(group, measured)| {
            let target = s.contact.pair(group[0].kind).restitution;
            measured.iter().map(|m| m / target - 1.0).sum::<f64>() / phases as f64
        })
        .collect()
}

#[test]
fn matched_coefficients_remove_the_mean_restitution_bias_of_velocity_verlet() {
    // Plain Verlet's dashpot sees the half-step velocity: an O(dt) damping lag that biases
    // every impact the same way (too dissipative), besides the onset-phase error whose sign
    // varies. With the coefficients matched to the discrete map only the latter is left,
    // and it averages out over phases; its elastic impacts conserve energy to rounding.
    for n in [25.0, 50.0] {
        let vv = mean_restitution_errors(Integrator::VelocityVerlet, n, 64);
        let matched = mean_restitution_errors(Integrator::VelocityVerletMatched, n, 64);
        for (a, b) in vv.iter().zip(&matched) {
            assert!(
                b.abs() < a.abs() / 3.0,
                "n = {n}: verlet {a:+e}, matched {b:+e}"
            );
        }
    }
    let scene = presets::load("s46").unwrap();
    let s = scheme_scene(&scene, Integrator::VelocityVerletMatched, 25.0).unwrap();
    let elastic = elastic_frictionless(&s).unwrap();
    let e =
        bilayer::impact::restitution::native_restitutions(&elastic, &setups(&elastic, 4)).unwrap();
    let error = bilayer::impact::restitution::energy_error(&e);
    assert!(error < 1e-9, "elastic energy error {error}");
}

#[test]
fn oblique_impacts_converge_in_both_schemes() {
    // Strict Coulomb on the plate. The onset-resolved normal force is averaged over the kick
    // window where the contact starts and ends; its tangential law used to act over the whole
    // window against that average, so the cap cut the first step's force and left a 13 %
    // tangential-ratio error at n = 200 that did not shrink with dt. Now it acts over the
    // window fraction in contact (`NormalLaw::window_fraction`).
    let rows = rows_of(
        &[Integrator::VelocityVerlet, Integrator::OnsetResolved],
        &[25.0, 50.0, 100.0, 200.0],
    );
    let error = |scheme: &str, n: f64| {
        rows.iter()
            .find(|r| {
                r.case == "oblique sticking"
                    && r.scheme == scheme
                    && r.n == n
                    && r.observable == "tangential ratio"
            })
            .and_then(|r| r.error)
            .unwrap_or_else(|| panic!("no oblique sticking error for {scheme} at n = {n}"))
    };
    for scheme in ["velocity_verlet", "onset_resolved"] {
        let p = order(&rows, "oblique sticking", scheme, "tangential ratio");
        assert!((0.8..1.3).contains(&p), "{scheme}: order {p}");
        assert!(
            error(scheme, 200.0) < 5e-3,
            "{scheme}: {}",
            error(scheme, 200.0)
        );
    }
    for observable in ["tangential ratio", "spin"] {
        let worst = rows
            .iter()
            .filter(|r| {
                r.case == "oblique sliding"
                    && r.scheme == "onset_resolved"
                    && r.observable == observable
            })
            .filter_map(|r| r.error)
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "oblique sliding {observable}: {worst}");
    }
}

#[test]
fn the_two_schemes_converge_to_the_same_multi_contact_outcome() {
    let scene = presets::load("s46").unwrap();
    for case in Case::ALL {
        let outcome = |integrator| {
            let s = scheme_scene(&scene, integrator, accuracy::REFERENCE_N).unwrap();
            run_multi_impact(&s, &case.impact(&s, 0.1)).unwrap()
        };
        let (vv, or) = (
            outcome(Integrator::VelocityVerlet),
            outcome(Integrator::OnsetResolved),
        );
        for (a, b) in vv.velocities.iter().zip(&or.velocities) {
            let d = (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>().sqrt();
            assert!(d < 1e-3 * 0.1, "{}: {a:?} vs {b:?}", case.name());
        }
    }
}

#[test]
fn onset_resolved_elastic_energy_is_read_after_the_last_half_kick() {
    // Read at the first step the surfaces are apart, the onset-resolved impact still owed the
    // next step's opening half kick of its window force: |1 - e^2| came out as 1.2e-2 at
    // n = 10 (second order). Read once the force is zero it is 4e-4 and fourth order.
    let scene = presets::load("s46").unwrap();
    let mut worst = Vec::new();
    for n in [10.0, 20.0] {
        let s = scheme_scene(&scene, Integrator::OnsetResolved, n).unwrap();
        let elastic = elastic_frictionless(&s).unwrap();
        let e = bilayer::impact::restitution::native_restitutions(&elastic, &setups(&elastic, 4))
            .unwrap();
        worst.push(bilayer::impact::restitution::energy_error(&e));
    }
    assert!(worst[0] < 1e-3, "n = 10: energy error {}", worst[0]);
    let order = (worst[0] / worst[1]).log2();
    assert!(order > 3.0, "energy error {worst:?}: order {order}");
}

#[test]
fn an_elastic_chain_conserves_momentum_and_energy_and_a_short_limit_is_an_error() {
    let scene = presets::load("s46").unwrap();
    let s = elastic_frictionless(&scheme_scene(&scene, Integrator::VelocityVerlet, 100.0).unwrap())
        .unwrap();
    let impact = Case::Chain.impact(&s, 0.1);
    let o = run_multi_impact(&s, &impact).unwrap();
    let px: f64 = o.velocities.iter().map(|v| v[0]).sum();
    assert!((px - 0.1).abs() < 1e-12, "momentum / m: {px} m/s");
    assert!(
        (o.kinetic_after / o.kinetic_before - 1.0).abs() < 1e-3,
        "energy {} -> {} J",
        o.kinetic_before,
        o.kinetic_after
    );
    // Newton's cradle: the last sphere leaves fastest and the first one does not follow it.
    assert!(o.velocities[2][0] > o.velocities[1][0] && o.velocities[2][0] > 0.09);
    let mut short = impact.clone();
    short.max_time = 0.5 * accuracy::multi::GAP * s.species.lower.radius() / 0.1;
    let err = run_multi_impact(&s, &short).unwrap_err();
    assert!(
        matches!(err, MultiImpactError::NotSeparated { .. })
            && err.to_string().contains("max_time"),
        "{err}"
    );
}

#[test]
fn tradeoff_impacts_writes_a_table_pandas_reads_and_a_figure_per_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = crate::support::bilayer_in(
        dir.path(),
        &[
            "tradeoff",
            "s46",
            "--impacts",
            "--steps-per-collision",
            "10,25,50",
            "--out",
            "imp",
            "--quiet",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table = String::from_utf8_lossy(&out.stdout);
    assert!(
        table.contains("three-sphere chain") && table.contains("order"),
        "{table}"
    );
    let mut reader = csv::Reader::from_path(dir.path().join("imp/impacts.csv")).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    assert_eq!(
        header,
        [
            "case",
            "scheme",
            "n",
            "dt",
            "observable",
            "error",
            "order",
            "reference",
            "note"
        ]
    );
    let records: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
    // 7 pairs x 2 + 2 oblique regimes x 2 + 3 multi-contact cases x 2 observables, 3 schemes x 3 n.
    assert_eq!(records.len(), (14 + 4 + 6) * 3 * 3);
    assert!(
        records.iter().all(|r| r[5].parse::<f64>().is_ok()),
        "an empty error"
    );
    let svg = std::fs::read_to_string(dir.path().join("imp/impacts.svg")).unwrap();
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"));
    assert_eq!(svg.matches("plate + neighbour hit").count(), 1);
    let bad = crate::support::bilayer_in(
        dir.path(),
        &[
            "tradeoff",
            "--impacts",
            "--steps-per-collision",
            "0.5",
            "--quiet",
        ],
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--steps-per-collision"));
}
