//! `compare` on hand-made estimates: the z-score arithmetic, the verdicts and the threshold.

use bilayer::compare::threshold::{effective_tests, sidak_z, FAMILY_FALSE_ALARM};
use bilayer::compare::{compare, comparison_table, csv_rows, GroupEstimate, Quantity, Verdict};
use bilayer::output::csv_text;
use bilayer::stats::Species;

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
        status: if v2.1.is_some() {
            "reliable"
        } else {
            "too_few_blocks"
        }
        .to_string(),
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
        .all(|r| r.verdict == Verdict::NoErrorBar && r.z.is_none()));
    assert_eq!(c.without_error_bar().count(), 2);
    assert_eq!(c.disagreements().count(), 0);
    let table = comparison_table(&c);
    assert!(table.contains("no error bar"), "{table}");
    assert!(
        table.contains("0 agree, 0 disagree, 2 without error bar"),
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
fn threshold_counts_nested_cuts_as_two_tests_per_species_and_quantity() {
    assert_eq!(effective_tests(2, 2, 6), 8);
    assert_eq!(effective_tests(2, 2, 0), 4);
    let cuts: Vec<GroupEstimate> = [None, Some(0.409), Some(0.5)]
        .iter()
        .flat_map(|&cut| {
            [Species::Lower, Species::Tracer]
                .map(|s| group(s, cut, (1.0, Some(0.1)), (3.0, Some(0.1))))
        })
        .collect();
    let c = compare("a", &cuts, "b", &cuts);
    assert_eq!(c.effective_tests, 8);
    assert!((c.z_threshold - sidak_z(FAMILY_FALSE_ALARM, 8)).abs() < 1e-12);
    assert!(
        (c.z_threshold - 3.22).abs() < 0.01,
        "threshold {}",
        c.z_threshold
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
    assert!(text.contains("no_error_bar"), "{text}");
}

/// A stored group whose runs scatter more than the blocking error says quotes the scatter;
/// an unreliable blocking error is not rescued by the scatter.
#[test]
fn run_scatter_raises_the_blocking_error_but_never_replaces_a_missing_one() {
    let group = |status: &str, seed_v2: f64| {
        format!(
            r#"{{"kind": "camera", "species": "lower", "cut": "all", "samples": 100,
                "mean_v2": 1.0, "flatness": 3.0,
                "errors": {{"status": "{status}", "mean_v2_err": 0.01, "flatness_err": 0.5}},
                "seeds": {{"mean_v2": {seed_v2}, "flatness": 0.1}}}}"#
        )
    };
    let text = format!(
        r#"{{"groups": [{}, {}]}}"#,
        group("reliable", 0.2),
        group("too_few_blocks", 0.2)
    );
    let groups = bilayer::compare::camera_estimates_from_json(&text).unwrap();
    assert_eq!(groups[0].mean_v2_err, Some(0.2), "scatter larger: quoted");
    assert_eq!(groups[0].flatness_err, Some(0.5), "blocking larger: kept");
    assert_eq!(groups[1].mean_v2_err, None);
}
