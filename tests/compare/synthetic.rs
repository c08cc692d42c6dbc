//! `compare` on hand-made estimates: the z-score arithmetic, the verdicts and the threshold.

use bilayer::compare::threshold::{
    critical_value, effective_tests, per_test_tail, sidak_z, FAMILY_FALSE_ALARM,
};
use bilayer::compare::{
    compare, compare_at, comparison_table, csv_rows, Family, GroupEstimate, Quantity, Verdict,
};
use bilayer::output::csv_text;
use bilayer::stats::{ErrorSource, Species};
use proptest::prelude::*;

fn group(
    species: Species,
    cut: Option<f64>,
    v2: (f64, Option<f64>),
    f: (f64, Option<f64>),
) -> GroupEstimate {
    GroupEstimate {
        species,
        cut,
        samples: 10_000,
        mean_v2: v2.0,
        mean_v2_err: v2.1,
        flatness: f.0,
        flatness_err: f.1,
        dof: None,
        source: if v2.1.is_some() {
            ErrorSource::Blocking
        } else {
            ErrorSource::None
        },
        reason: "synthetic".to_string(),
        frames_needed: None,
    }
}

#[test]
fn difference_combined_error_and_z_of_one_group() {
    let a = [group(
        Species::Tracer,
        None,
        (1.0e-3, Some(3.0e-5)),
        (3.2, Some(0.03)),
    )];
    let b = [group(
        Species::Tracer,
        None,
        (1.1e-3, Some(4.0e-5)),
        (3.0, Some(0.04)),
    )];
    let c = compare("a", &a, "b", &b);
    let v2 = c.row(Species::Tracer, None, Quantity::MeanV2).unwrap();
    assert!((v2.diff + 1.0e-4).abs() < 1e-15);
    assert!((v2.combined_err.unwrap() - 5.0e-5).abs() < 1e-15);
    assert!((v2.z.unwrap() + 2.0).abs() < 1e-9, "z = {:?}", v2.z);
    assert_eq!(v2.verdict, Verdict::Agree);
    let f = c.row(Species::Tracer, None, Quantity::Flatness).unwrap();
    assert!((f.z.unwrap() - 4.0).abs() < 1e-9, "z = {:?}", f.z);
    assert_eq!(f.verdict, Verdict::Disagree);
    assert_eq!(c.disagreements().count(), 1);
}

#[test]
fn a_missing_error_bar_on_either_side_is_reported_not_passed() {
    let a = [group(Species::Lower, None, (1.0, None), (3.0, None))];
    let b = [group(
        Species::Lower,
        None,
        (9.0, Some(0.1)),
        (9.0, Some(0.1)),
    )];
    let c = compare("a", &a, "b", &b);
    assert!(c
        .rows
        .iter()
        .all(|r| r.verdict == Verdict::NotJudged && r.z.is_none()));
    assert_eq!(c.not_judged().count(), 2);
    assert_eq!(c.disagreements().count(), 0);
    assert_eq!(c.judged().count(), 0);
    let table = comparison_table(&c);
    assert!(table.contains("not judged"), "{table}");
    assert!(
        table.contains("0 agree, 0 disagree, 2 not judged"),
        "{table}"
    );
}

#[test]
fn groups_are_matched_by_species_and_cut_and_unmatched_ones_left_out() {
    let a = [
        group(
            Species::Tracer,
            Some(0.5),
            (1.0, Some(0.1)),
            (3.0, Some(0.1)),
        ),
        group(Species::Tracer, None, (2.0, Some(0.1)), (3.0, Some(0.1))),
        group(
            Species::Tracer,
            Some(0.864),
            (2.0, Some(0.1)),
            (3.0, Some(0.1)),
        ),
    ];
    let b = [
        group(Species::Tracer, None, (2.0, Some(0.1)), (3.0, Some(0.1))),
        group(
            Species::Tracer,
            Some(0.5),
            (1.2, Some(0.1)),
            (3.0, Some(0.1)),
        ),
    ];
    let c = compare("a", &a, "b", &b);
    assert_eq!(c.rows.len(), 4);
    let half = c.row(Species::Tracer, Some(0.5), Quantity::MeanV2).unwrap();
    assert!(
        (half.diff + 0.2).abs() < 1e-12,
        "matched the wrong group: {half:?}"
    );
    assert!(c
        .row(Species::Tracer, Some(0.864), Quantity::MeanV2)
        .is_none());
}

/// Radial cuts only: every judged row is a test of the cuts family.
#[test]
fn every_judged_row_is_a_test_and_few_degrees_of_freedom_raise_the_critical_value() {
    assert_eq!(effective_tests(12), 12);
    assert_eq!(effective_tests(0), 1);
    let cuts: Vec<GroupEstimate> = [Some(0.3), Some(0.409), Some(0.5)]
        .iter()
        .flat_map(|&cut| {
            [Species::Lower, Species::Tracer]
                .map(|s| group(s, cut, (1.0, Some(0.1)), (3.0, Some(0.1))))
        })
        .collect();
    let c = compare("a", &cuts, "b", &cuts);
    let family = c.family(Family::Cuts);
    assert_eq!(family.tests, 12, "2 species x 3 cuts x 2 quantities");
    assert!((family.z_threshold - sidak_z(FAMILY_FALSE_ALARM, 12)).abs() < 1e-12);
    assert!(
        (family.z_threshold - 3.34).abs() < 0.01,
        "{}",
        family.z_threshold
    );
    // Eight runs a side: 7 dof each, 14 combined: the t quantile, larger than the Gaussian.
    let runs: Vec<GroupEstimate> = cuts
        .iter()
        .map(|g| GroupEstimate {
            dof: Some(7.0),
            ..g.clone()
        })
        .collect();
    let c = compare("a", &runs, "b", &runs);
    let row = &c.rows[0];
    assert!((row.dof.unwrap() - 14.0).abs() < 1e-9);
    let t14 = critical_value(per_test_tail(FAMILY_FALSE_ALARM, 12), Some(14.0));
    assert!(
        (row.critical.unwrap() - t14).abs() < 1e-12
            && t14 > c.family(Family::Cuts).z_threshold + 0.5
    );
    // One degree of freedom a side (two runs' scatter): not judged at all.
    let two: Vec<GroupEstimate> = cuts
        .iter()
        .map(|g| GroupEstimate {
            dof: Some(1.0),
            ..g.clone()
        })
        .collect();
    let c = compare("a", &two, "b", &two);
    assert_eq!(c.not_judged().count(), 12);
}

/// A difference of 4 combined errors with 14 degrees of freedom is no disagreement at the
/// 1 % family-wise rate over 12 tests of the cuts (t quantile 4.23), while with exact errors
/// (3.34) it is.
#[test]
fn student_t_decides_where_the_gaussian_would_cry_wolf() {
    let side = |v2: f64, dof: Option<f64>| {
        [Some(0.3), Some(0.409), Some(0.5)]
            .iter()
            .flat_map(|&cut| {
                [Species::Lower, Species::Tracer].map(|s| GroupEstimate {
                    dof,
                    ..group(s, cut, (v2, Some(0.1)), (3.0, Some(0.1)))
                })
            })
            .collect::<Vec<_>>()
    };
    let shift = 4.0 * 0.1 * 2f64.sqrt();
    let exact = compare("a", &side(1.0 + shift, None), "b", &side(1.0, None));
    assert_eq!(exact.disagreements().count(), 6);
    let runs = compare(
        "a",
        &side(1.0 + shift, Some(7.0)),
        "b",
        &side(1.0, Some(7.0)),
    );
    assert_eq!(
        runs.disagreements().count(),
        0,
        "{}",
        comparison_table(&runs)
    );
}

/// The groups of a circular cell: the full cell and seven radial cuts per species, every
/// value 1 (<v^2>) and 3 (F) with error 0.1 and `dof`.
fn circular_cell(dof: Option<f64>) -> Vec<GroupEstimate> {
    let cuts = [0.3, 0.409, 0.5, 0.591, 0.682, 0.773, 0.864];
    std::iter::once(None)
        .chain(cuts.map(Some))
        .flat_map(|cut| {
            [Species::Lower, Species::Tracer].map(|s| GroupEstimate {
                dof,
                ..group(s, cut, (1.0, Some(0.1)), (3.0, Some(0.1)))
            })
        })
        .collect()
}

/// The full cell's four observables are the primary family, the cuts a second one; each row
/// says which, and each family is corrected for its own judged rows.
#[test]
fn the_full_cell_is_the_primary_family_and_the_cuts_a_second_one() {
    let c = compare("a", &circular_cell(None), "b", &circular_cell(None));
    assert_eq!(c.rows.len(), 32);
    for r in &c.rows {
        let expected = if r.cut.is_none() {
            Family::Primary
        } else {
            Family::Cuts
        };
        assert_eq!(r.family, expected, "{r:?}");
    }
    let (primary, cuts) = (c.family(Family::Primary), c.family(Family::Cuts));
    assert_eq!((primary.tests, cuts.tests), (4, 28));
    assert!((primary.z_threshold - sidak_z(FAMILY_FALSE_ALARM, 4)).abs() < 1e-12);
    assert!((primary.z_threshold - 3.02).abs() < 0.01, "{primary:?}");
    assert!((cuts.z_threshold - sidak_z(FAMILY_FALSE_ALARM, 28)).abs() < 1e-12);
    let table = comparison_table(&c);
    assert!(table.contains("primary (full cell"), "{table}");
    assert!(
        table.contains("primary: 4 agree, 0 disagree, 0 not judged"),
        "{table}"
    );
    assert!(
        table.contains("cuts: 28 agree, 0 disagree, 0 not judged"),
        "{table}"
    );
    let text = csv_text(&csv_rows(&c)).unwrap();
    assert!(text.lines().next().unwrap().contains(",family,"), "{text}");
    assert!(text.contains(",flatness,primary,"), "{text}");
    let json = serde_json::to_value(&c).unwrap();
    assert_eq!(json["rows"][0]["family"], "primary", "{json}");
    assert_eq!(json["families"][1]["family"], "cuts", "{json}");
}

/// A 3.6-sigma difference in the tracer's F (the s46 tension's LIGGGHTS 2.814 +- 0.023 against
/// YADE 2.950 +- 0.030) with 32 runs a side (62 Welch degrees of freedom): among the four
/// primary rows its critical value is 3.1 and it disagrees; judged in one family with every
/// cut of a circular cell (32 rows) it would be 3.8 and the difference would "agree". With the
/// stored references' 16 and 8 runs (15 degrees of freedom) the critical value is 3.61: the
/// difference agrees, beyond the family's 3.02 for exact errors (a tension, see
/// `tests/reference/stored_pairs.rs`).
#[test]
fn a_three_point_six_sigma_tracer_flatness_difference_disagrees_in_the_primary_family() {
    let with_tracer_flatness = |f: f64, err: f64, dof: f64| {
        let mut groups = circular_cell(Some(dof));
        groups[1].flatness = f;
        groups[1].flatness_err = Some(err);
        groups
    };
    let tension = |dof_a: f64, dof_b: f64| {
        compare(
            "liggghts",
            &with_tracer_flatness(2.814, 0.023, dof_a),
            "yade",
            &with_tracer_flatness(2.950, 0.030, dof_b),
        )
    };
    let c = tension(31.0, 31.0);
    let row = c.row(Species::Tracer, None, Quantity::Flatness).unwrap();
    assert!((row.z.unwrap() + 3.6).abs() < 0.05, "{row:?}");
    assert_eq!(row.verdict, Verdict::Disagree, "{}", comparison_table(&c));
    let one_family = critical_value(per_test_tail(FAMILY_FALSE_ALARM, 32), row.dof);
    assert!(
        one_family > 3.7 && row.critical.unwrap() < 3.2,
        "{one_family}, {row:?}"
    );
    let stored = tension(15.0, 7.0);
    let row = stored
        .row(Species::Tracer, None, Quantity::Flatness)
        .unwrap();
    assert_eq!(row.verdict, Verdict::Agree, "{row:?}");
    assert!(row.z.unwrap().abs() > stored.family(Family::Primary).z_threshold);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, .. ProptestConfig::default() })]

    /// Splitting rows into families never raises a critical value above that of one family of
    /// every judged row, and the primary family of the four full-cell rows with exact errors
    /// has Sidak's critical |z| for four tests, here at alpha = 0.05.
    #[test]
    fn families_never_raise_the_critical_value(
        cut_mask in 0u8..128,
        dofs in proptest::collection::vec(prop_oneof![Just(None), (3.0f64..60.0).prop_map(Some)], 16),
        alpha in prop_oneof![Just(0.05), 0.001f64..0.2],
    ) {
        let cuts = [0.3, 0.409, 0.5, 0.591, 0.682, 0.773, 0.864];
        let chosen = cuts.iter().enumerate().filter(|(i, _)| cut_mask >> i & 1 == 1);
        let groups: Vec<GroupEstimate> = std::iter::once(None)
            .chain(chosen.map(|(_, &c)| Some(c)))
            .flat_map(|cut| [Species::Lower, Species::Tracer].map(|s| (cut, s)))
            .zip(&dofs)
            .map(|((cut, s), &dof)| GroupEstimate {
                dof,
                ..group(s, cut, (1.0, Some(0.1)), (3.0, Some(0.1)))
            })
            .collect();
        let c = compare_at(alpha, "a", &groups, "b", &groups);
        let judged = c.judged().count();
        let full_cell = &circular_cell(None)[..2];
        let exact = compare_at(alpha, "a", full_cell, "b", full_cell);
        let primary = exact.family(Family::Primary);
        prop_assert_eq!(primary.tests, 4);
        prop_assert!((primary.z_threshold - sidak_z(alpha, 4)).abs() < 1e-12);
        for r in exact.rows_of(Family::Primary) {
            prop_assert!((r.critical.unwrap() - sidak_z(alpha, 4)).abs() < 1e-9);
        }
        if alpha == 0.05 {
            prop_assert!((primary.z_threshold - 2.4909).abs() < 1e-3, "{:?}", primary);
        }
        for r in c.judged() {
            let one_family = critical_value(per_test_tail(alpha, judged), r.dof);
            prop_assert!(r.critical.unwrap() <= one_family + 1e-12, "{:?} vs {}", r, one_family);
        }
    }
}

#[test]
fn csv_rows_carry_every_column() {
    let a = [group(
        Species::Tracer,
        Some(0.5),
        (1.0, Some(0.1)),
        (3.0, None),
    )];
    let c = compare("native", &a, "liggghts", &a);
    let text = csv_text(&csv_rows(&c)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap();
    assert!(
        header.starts_with("a,b,species,cut,quantity,family,value_a"),
        "{header}"
    );
    let first = lines.next().unwrap();
    assert!(
        first.starts_with("native,liggghts,tracer,0.5,mean_v2,"),
        "{first}"
    );
    assert!(text.contains("not_judged"), "{text}");
}

/// A stored summary is re-quoted from its blocking curve and per-run values, whatever status
/// and errors it stored: eight runs quote their scatter (7 dof), two runs with a flat curve the
/// plateau, a curve that keeps rising nothing.
#[test]
fn stored_groups_are_requoted_by_todays_rules() {
    let levels = |growth: f64| {
        (0..12)
            .map(|k| {
                let err = 0.001 * growth.powi(k.min(if growth > 1.3 { 12 } else { 4 }));
                format!(
                    r#"{{"block_frames": {}, "blocks": {}, "mean_v2_err": {err}, "flatness_err": {}}}"#,
                    1u64 << k,
                    1u64 << (16 - k),
                    3.0 * err
                )
            })
            .collect::<Vec<_>>()
            .join(",")
    };
    let runs = |values: &[f64]| {
        values
            .iter()
            .map(|v| {
                format!(
                    r#"{{"samples": 100, "mean_v2": {v}, "flatness": {}}}"#,
                    3.0 + v
                )
            })
            .collect::<Vec<_>>()
            .join(",")
    };
    let group = |levels: String, runs: String| {
        format!(
            r#"{{"kind": "camera", "species": "lower", "cut": "all", "samples": 100,
                "mean_v2": 1.0, "mean_v4": 3.0, "flatness": 3.0,
                "errors": {{"status": "reliable", "mean_v2_err": 1e-9, "flatness_err": 1e-9}},
                "levels": [{levels}],
                "seeds": {{"mean_v2": null, "flatness": null, "per_run": [{runs}]}}}}"#
        )
    };
    let eight = [0.9, 1.1, 1.0, 0.95, 1.05, 1.0, 0.98, 1.02];
    let text = format!(
        r#"{{"frame_interval": 0.001, "groups": [{}, {}, {}]}}"#,
        group(levels(1.2), runs(&eight)),
        group(levels(1.2), runs(&[1.0, 1.0])),
        group(levels(1.5), runs(&[1.0])),
    );
    let groups = bilayer::compare::camera_estimates_from_json(&text).unwrap();
    let mean = eight.iter().sum::<f64>() / 8.0;
    let sd = (eight.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 7.0).sqrt();
    assert_eq!(groups[0].source, ErrorSource::Runs);
    assert!((groups[0].mean_v2_err.unwrap() - sd / 8f64.sqrt()).abs() < 1e-12);
    assert_eq!(groups[0].dof, Some(7.0));
    assert_eq!(
        groups[1].source,
        ErrorSource::Blocking,
        "{}",
        groups[1].reason
    );
    assert!((groups[1].mean_v2_err.unwrap() - 0.001 * 1.2f64.powi(4)).abs() < 1e-12);
    assert_eq!(groups[2].source, ErrorSource::None);
    assert_eq!(groups[2].mean_v2_err, None);
    assert!(
        groups[2].reason.contains("no_plateau"),
        "{}",
        groups[2].reason
    );
}
