//! The contact ladder against the closed forms, at the presets' dt = t_c / 25, where the
//! velocity-Verlet schemes of all three codes err by up to ~2 dt / t_c (bound:
//! [`tolerance`] = 2.5 dt / t_c = 10 %).

use crate::support::require;
use bilayer::codes::{liggghts::LIGGGHTS, yade::YADE};
use bilayer::compare::impacts::{
    ladder_table, normal_benchmarks, oblique_benchmarks, outside_tolerance, run_ladder, tolerance,
    Benchmark, LadderRow, Regime,
};
use bilayer::ensemble::Code;
use bilayer::scene::{presets, CoulombTest, NormalForceSetting};

fn benchmarks() -> Vec<Benchmark> {
    benchmarks_with(CoulombTest::ElasticPart)
}

fn benchmarks_with(coulomb_test: CoulombTest) -> Vec<Benchmark> {
    let mut scene = presets::load("s46").unwrap();
    scene.contact.coulomb_test = coulomb_test;
    let mut all = normal_benchmarks(&scene).unwrap();
    all.extend(oblique_benchmarks(&scene).unwrap());
    all
}

/// Every check outside the tolerance that no documented model difference explains.
fn unexplained(rows: &[LadderRow]) -> Vec<String> {
    rows.iter()
        .flat_map(|row| {
            outside_tolerance(row)
                .into_iter()
                .filter(|m| m.known.is_none())
                .map(|m| {
                    format!(
                        "{} {}: {} {:+.4}",
                        row.code.name(),
                        row.benchmark.name,
                        m.check,
                        m.error
                    )
                })
        })
        .collect()
}

#[test]
fn ladder_has_both_settings_and_every_oblique_regime() {
    let all = benchmarks();
    assert_eq!(all.len(), 16 + 9);
    let attractive = all
        .iter()
        .filter(|b| b.setup.setting == NormalForceSetting::Attractive)
        .count();
    assert_eq!(attractive, 8);
    let regimes: Vec<Regime> = all
        .iter()
        .filter_map(|b| b.expected.oblique.map(|o| o.regime))
        .collect();
    for regime in [Regime::Sticking, Regime::Transitional, Regime::Sliding] {
        assert!(
            regimes.contains(&regime),
            "no {regime:?} impact in {regimes:?}"
        );
    }
}

/// With Coulomb on the total tangential force the closed forms hold for every impact.
#[test]
fn native_total_force_contact_ladder_within_first_order_tolerance() {
    let rows = run_ladder(
        Code::Native,
        None,
        &benchmarks_with(CoulombTest::TotalForce),
    )
    .unwrap();
    print!("{}", ladder_table(&rows));
    let tol = tolerance(
        rows[0].benchmark.setup.dt,
        rows[0].benchmark.expected.contact_time,
    );
    assert!(
        (tol - 0.1).abs() < 1e-9,
        "dt = t_c/25 gives a 10 % bound, got {tol}"
    );
    let all: Vec<_> = rows.iter().flat_map(outside_tolerance).collect();
    assert!(all.is_empty(), "beyond {tol}: {all:#?}");
}

/// The default elastic-part Coulomb test: head-on impacts as above, oblique ones show the
/// same known difference as LIGGGHTS and YADE.
#[test]
fn native_elastic_part_contact_ladder_within_tolerance_but_known_difference() {
    let rows = run_ladder(Code::Native, None, &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows));
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert_known_tangential_difference(&rows);
}

/// LIGGGHTS, YADE and the native default test Coulomb on the elastic shear force only; on the sliding side of the
/// oblique impacts that gives more spin than the Coulomb impulse model (measured +16 % at 65
/// degrees on 2026-12-13). The list of such misses must not be empty: if it is, the codes'
/// law changed and `known_model_difference` is out of date.
fn assert_known_tangential_difference(rows: &[LadderRow]) {
    let known: Vec<String> = rows
        .iter()
        .flat_map(|row| {
            outside_tolerance(row)
                .into_iter()
                .filter(|m| m.known.is_some())
                .map(|m| format!("{} {} {:+.3}", row.benchmark.name, m.check, m.error))
        })
        .collect();
    println!("known model differences: {known:#?}");
    assert!(
        known.iter().any(|k| k.starts_with("oblique 65 deg spin")),
        "the elastic-only Coulomb test no longer shows at 65 degrees: {known:#?}"
    );
}

#[test]
fn liggghts_contact_ladder_within_first_order_tolerance() {
    let Some(binary) = require(&LIGGGHTS) else {
        return;
    };
    let rows = run_ladder(Code::Liggghts, Some(&binary), &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows));
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert_known_tangential_difference(&rows);
}

#[test]
fn yade_contact_ladder_within_first_order_tolerance_clipped_only() {
    let Some(binary) = require(&YADE) else { return };
    let rows = run_ladder(Code::Yade, Some(&binary), &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows));
    let not_run = rows.iter().filter(|r| r.result.is_err()).count();
    assert_eq!(not_run, 8, "YADE runs exactly the clipped benchmarks");
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert_known_tangential_difference(&rows);
}
