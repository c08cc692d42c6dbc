//! The contact ladder against the closed forms at its fixed accuracy target
//! ([`DEFAULT_TOLERANCE`] = 1 %, independent of dt). The velocity-Verlet schemes of all three
//! codes err by up to ~2 dt / t_c, so the contact laws are checked at dt = t_c / [`FINE`]
//! (~0.5 %), and the presets' dt = t_c / 25 must fail the target on restitution: the ladder
//! is what says a time step is too coarse.

use crate::support::require;
use bilayer::codes::Code;
use bilayer::codes::{liggghts::LIGGGHTS, yade::YADE};
use bilayer::impact::benchmarks::{normal_benchmarks, oblique_benchmarks, Benchmark};
use bilayer::impact::closed_form::Regime;
use bilayer::impact::ladder::{
    ladder_table, outside_tolerance, run_ladder, LadderRow, DEFAULT_TOLERANCE,
};
use bilayer::scene::{presets, CoulombTest, NormalForceSetting};

/// Steps per collision of the contact-law checks: first-order errors ~2 / FINE = 0.5 %.
const FINE: f64 = 400.0;

fn benchmarks() -> Vec<Benchmark> {
    benchmarks_with(CoulombTest::ElasticPart, Some(FINE))
}

/// The ladder of s46 with `coulomb_test`, at dt = t_c / `steps` (None: the preset's t_c / 25).
fn benchmarks_with(coulomb_test: CoulombTest, steps: Option<f64>) -> Vec<Benchmark> {
    let mut scene = presets::load("s46").unwrap();
    scene.contact.coulomb_test = coulomb_test;
    if let Some(n) = steps {
        scene.time.dt = None;
        scene.time.steps_per_collision = Some(n);
    }
    let mut all = normal_benchmarks(&scene).unwrap();
    all.extend(oblique_benchmarks(&scene).unwrap());
    all
}

/// Every check outside the tolerance that no documented model difference explains.
fn unexplained(rows: &[LadderRow]) -> Vec<String> {
    rows.iter()
        .flat_map(|row| {
            outside_tolerance(row, DEFAULT_TOLERANCE)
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
fn native_total_force_contact_ladder_within_one_percent_at_a_fine_step() {
    let rows = run_ladder(
        Code::Native,
        &benchmarks_with(CoulombTest::TotalForce, Some(FINE)),
    )
    .unwrap();
    let table = ladder_table(&rows, DEFAULT_TOLERANCE);
    print!("{table}");
    assert!(table.contains("within 1.00 %") && table.contains("legend:"));
    let all: Vec<_> = rows
        .iter()
        .flat_map(|r| outside_tolerance(r, DEFAULT_TOLERANCE))
        .collect();
    assert!(all.is_empty(), "beyond {DEFAULT_TOLERANCE}: {all:#?}");
}

/// The presets' dt = t_c / 25 is too coarse for 1 % restitution: the ladder says so, with a
/// FAIL verdict, whatever the tolerance used to be.
#[test]
fn the_presets_coarse_step_fails_the_one_percent_restitution_target() {
    let rows = run_ladder(
        Code::Native,
        &benchmarks_with(CoulombTest::TotalForce, None),
    )
    .unwrap();
    let table = ladder_table(&rows, DEFAULT_TOLERANCE);
    print!("{table}");
    let restitution_misses = rows
        .iter()
        .flat_map(|r| outside_tolerance(r, DEFAULT_TOLERANCE))
        .filter(|m| m.check == "restitution" && m.known.is_none())
        .count();
    assert!(restitution_misses > 0, "t_c/25 met 1 % everywhere?");
    assert!(table.contains("FAIL"), "{table}");
}

/// The default elastic-part Coulomb test: head-on impacts as above, oblique ones show the
/// same known difference as LIGGGHTS and YADE.
#[test]
fn native_elastic_part_contact_ladder_within_one_percent_but_known_difference() {
    let rows = run_ladder(Code::Native, &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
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
            outside_tolerance(row, DEFAULT_TOLERANCE)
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
#[ignore = "needs liggghts"]
fn liggghts_contact_ladder_within_one_percent_at_a_fine_step() {
    if require(&LIGGGHTS).is_none() {
        return;
    }
    let rows = run_ladder(Code::Liggghts, &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert_known_tangential_difference(&rows);
}

#[test]
#[ignore = "needs yade"]
fn yade_contact_ladder_within_one_percent_at_a_fine_step_clipped_only() {
    if require(&YADE).is_none() {
        return;
    }
    let rows = run_ladder(Code::Yade, &benchmarks()).unwrap();
    print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
    let not_run = rows.iter().filter(|r| r.result.is_err()).count();
    assert_eq!(not_run, 8, "YADE runs exactly the clipped benchmarks");
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert_known_tangential_difference(&rows);
}

/// The laws without a spring at a fine step: every impact with a closed form (pure sliding
/// at every incidence, slid to rest or not; viscous Coulomb where its cap holds throughout)
/// within 1 %, and both regimes of each law present.
#[test]
fn native_sliding_and_viscous_coulomb_ladders_within_one_percent_where_closed() {
    use bilayer::scene::TangentialLawKind;
    for (law, regimes) in [
        (
            TangentialLawKind::Sliding,
            [Regime::Sliding, Regime::Stopped],
        ),
        (
            TangentialLawKind::ViscousCoulomb,
            [Regime::Sliding, Regime::Transitional],
        ),
    ] {
        let mut scene = presets::load("s46").unwrap();
        scene.contact.tangential_law = law;
        scene.time.dt = None;
        scene.time.steps_per_collision = Some(FINE);
        let obliques = oblique_benchmarks(&scene).unwrap();
        assert_native_closed_forms(&format!("{law:?}"), &obliques, &regimes);
    }
}

/// The native ladder of `obliques` has every regime of `regimes` and meets every closed form
/// within 1 %; returns its rows.
fn assert_native_closed_forms(
    label: &str,
    obliques: &[Benchmark],
    regimes: &[Regime],
) -> Vec<LadderRow> {
    let found = regimes_of(obliques);
    for regime in regimes {
        assert!(
            found.contains(regime),
            "{label}: no {regime:?} in {found:?}"
        );
    }
    let rows = run_ladder(Code::Native, obliques).unwrap();
    print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
    let misses: Vec<_> = rows
        .iter()
        .flat_map(|r| outside_tolerance(r, DEFAULT_TOLERANCE))
        .collect();
    assert!(misses.is_empty(), "{label} beyond 1 %: {misses:#?}");
    rows
}

/// LIGGGHTS writes `tangential no_history` for the viscous Coulomb law; neither external code
/// accepts the sliding law, and YADE neither, naming the field.
#[test]
fn external_codes_express_or_refuse_the_tangential_laws_naming_the_field() {
    use bilayer::scene::TangentialLawKind;
    let mut scene = presets::load("s46").unwrap();
    scene.contact.tangential_law = TangentialLawKind::ViscousCoulomb;
    bilayer::codes::liggghts::check_supported(&scene).unwrap();
    let placement = bilayer::scene::placement::place(&scene, 0);
    let deck = bilayer::codes::liggghts::emit(&scene, &placement);
    let input = &deck.files[0].1;
    assert!(input.contains("tangential no_history"), "{input}");
    assert!(!input.contains("tangential history"), "{input}");
    let yade = bilayer::codes::yade::emit(&scene, &placement).unwrap_err();
    assert!(
        yade.to_string().contains("contact.tangential_law"),
        "{yade}"
    );
    scene.contact.tangential_law = TangentialLawKind::Sliding;
    let liggghts = bilayer::codes::liggghts::check_supported(&scene).unwrap_err();
    assert!(
        liggghts.to_string().contains("contact.tangential_law"),
        "{liggghts}"
    );
}

/// The s46 oblique impacts without rotation (`contact.rotation = false`) at dt = t_c / FINE,
/// with `law` and `coulomb_test`; `matched` sets k_t/k_n = gamma_t/gamma_n = 1 = m_t / m, the
/// ratio of the non-rotating closed forms (the presets' 2/7 is the rotating sphere's).
fn non_rotating_obliques(
    law: bilayer::scene::TangentialLawKind,
    coulomb_test: CoulombTest,
    matched: bool,
) -> Vec<Benchmark> {
    let mut scene = presets::load("s46").unwrap();
    scene.contact.rotation = false;
    scene.contact.tangential_law = law;
    scene.contact.coulomb_test = coulomb_test;
    if matched {
        scene.contact.tangential_stiffness_ratio = 1.0;
        scene.contact.tangential_damping_ratio = 1.0;
    }
    scene.time.dt = None;
    scene.time.steps_per_collision = Some(FINE);
    oblique_benchmarks(&scene).unwrap()
}

fn regimes_of(benchmarks: &[Benchmark]) -> Vec<Regime> {
    benchmarks
        .iter()
        .filter_map(|b| b.expected.oblique.map(|o| o.regime))
        .collect()
}

/// Every row's sphere left without spin, exactly, and the closed form said so.
fn assert_no_spin(rows: &[LadderRow]) {
    for row in rows {
        let Ok(m) = &row.result else { continue };
        assert_eq!(
            m.outcome.spin,
            0.0,
            "{} {} spins",
            row.code.name(),
            row.benchmark.name
        );
        assert_eq!(m.spin_err, Some(0.0), "{}", row.benchmark.name);
    }
}

/// Without rotation every tangential law meets its closed form (m_t = m) within 1 % where
/// one exists: the spring with history (strict Coulomb, matched ratios) sticks with
/// u'/u0 = -e below u0/v0 = mu and slides with u'/u0 = 1 - mu (1 + e) v0 / u0 above
/// mu (1 + e); pure sliding slides or stops; viscous Coulomb slides where its cap holds.
#[test]
fn native_non_rotating_ladders_within_one_percent_for_every_tangential_law() {
    use bilayer::scene::TangentialLawKind as L;
    for (law, test, matched, regimes) in [
        (
            L::SpringHistory,
            CoulombTest::TotalForce,
            true,
            vec![Regime::Sticking, Regime::Sliding],
        ),
        (
            L::Sliding,
            CoulombTest::ElasticPart,
            false,
            vec![Regime::Sliding, Regime::Stopped],
        ),
        (
            L::ViscousCoulomb,
            CoulombTest::ElasticPart,
            false,
            vec![Regime::Sliding, Regime::Transitional],
        ),
    ] {
        let obliques = non_rotating_obliques(law, test, matched);
        let rows = assert_native_closed_forms(&format!("{law:?}"), &obliques, &regimes);
        assert_no_spin(&rows);
    }
}

/// The rotating closed form does not fit a non-rotating sphere: at the presets' ratios
/// (2/7, unmatched without rotation) the spring law has no tangential closed form, and only
/// the spin (zero) is checked; a sliding impact loses mu (1 + e) v0, not 7/2 of it.
#[test]
fn non_rotating_closed_forms_use_the_full_mass() {
    use bilayer::scene::TangentialLawKind as L;
    let unmatched = non_rotating_obliques(L::SpringHistory, CoulombTest::TotalForce, false);
    assert!(regimes_of(&unmatched)
        .iter()
        .all(|r| *r == Regime::Unmatched));
    assert!(unmatched
        .iter()
        .all(|b| b.expected.oblique.unwrap().spin == Some(0.0)));
    let sliding = non_rotating_obliques(L::Sliding, CoulombTest::ElasticPart, false);
    let b = sliding.last().unwrap(); // 85 degrees: slides throughout
    let (v0, u0, mu) = (
        b.setup.normal_speed,
        b.setup.tangential_speed,
        b.setup.params.mu,
    );
    let e = b.expected.restitution;
    let r = b.expected.oblique.unwrap().tangential_ratio.unwrap();
    assert!((r - (1.0 - mu * (1.0 + e) * v0 / u0)).abs() < 1e-12, "{r}");
}

/// LIGGGHTS with `fix nve` (rotation off): the spring law at matched ratios 1 and viscous
/// Coulomb against the non-rotating closed forms; misses only where the elastic-part Coulomb
/// test explains them, and no sphere ever spins.
#[test]
#[ignore = "needs liggghts"]
fn liggghts_non_rotating_contact_ladder_within_one_percent_at_a_fine_step() {
    use bilayer::scene::TangentialLawKind as L;
    if require(&LIGGGHTS).is_none() {
        return;
    }
    for (law, matched) in [(L::SpringHistory, true), (L::ViscousCoulomb, false)] {
        let obliques = non_rotating_obliques(law, CoulombTest::ElasticPart, matched);
        let rows = run_ladder(Code::Liggghts, &obliques).unwrap();
        print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
        let misses = unexplained(&rows);
        assert!(misses.is_empty(), "{law:?}: {misses:#?}");
        assert!(
            rows.iter().all(|r| r.result.is_ok()),
            "{law:?}: a row not run"
        );
        assert_no_spin(&rows);
    }
}

/// YADE with `blockedDOFs = "XYZ"` (rotation off), at the ratios it can express (2/7, which
/// no non-rotating closed form matches): restitution, contact time and overlap against the
/// closed forms, and no spin at all.
#[test]
#[ignore = "needs yade"]
fn yade_non_rotating_contact_ladder_blocks_every_spin() {
    use bilayer::scene::TangentialLawKind as L;
    if require(&YADE).is_none() {
        return;
    }
    let obliques = non_rotating_obliques(L::SpringHistory, CoulombTest::ElasticPart, false);
    let rows = run_ladder(Code::Yade, &obliques).unwrap();
    print!("{}", ladder_table(&rows, DEFAULT_TOLERANCE));
    let misses = unexplained(&rows);
    assert!(misses.is_empty(), "{misses:#?}");
    assert!(rows.iter().all(|r| r.result.is_ok()), "a row not run");
    assert_no_spin(&rows);
}
