//! `compare` on hand-made estimates: the z-score arithmetic, the verdicts and the threshold.

use bilayer::compare::threshold::{
    critical_value, effective_tests, per_test_tail, sidak_z, FAMILY_FALSE_ALARM,
};
use bilayer::compare::{compare, comparison_table, csv_rows, GroupEstimate, Quantity, Verdict};
use bilayer::output::csv_text;
use bilayer::stats::{ErrorSource, Species};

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

#[test]
fn every_judged_row_is_a_test_and_few_degrees_of_freedom_raise_the_critical_value() {
    assert_eq!(effective_tests(12), 12);
    assert_eq!(effective_tests(0), 1);
    let cuts: Vec<GroupEstimate> = [None, Some(0.409), Some(0.5)]
        .iter()
        .flat_map(|&cut| {
            [Species::Lower, Species::Tracer]
                .map(|s| group(s, cut, (1.0, Some(0.1)), (3.0, Some(0.1))))
        })
        .collect();
    let c = compare("a", &cuts, "b", &cuts);
    assert_eq!(c.effective_tests, 12, "2 species x 3 cuts x 2 quantities");
    assert!((c.z_threshold - sidak_z(FAMILY_FALSE_ALARM, 12)).abs() < 1e-12);
    assert!((c.z_threshold - 3.34).abs() < 0.01, "{}", c.z_threshold);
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
    assert!((row.critical.unwrap() - t14).abs() < 1e-12 && t14 > c.z_threshold + 0.5);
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
/// 1 % family-wise rate over 12 tests (t quantile 4.23), while with exact errors (3.34) it is.
#[test]
fn student_t_decides_where_the_gaussian_would_cry_wolf() {
    let side = |v2: f64, dof: Option<f64>| {
        [None, Some(0.409), Some(0.5)]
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
        header.starts_with("a,b,species,cut,quantity,value_a"),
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
