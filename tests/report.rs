//! `bilayer report`: files, well-formed SVG with the right content, tables and comparisons,
//! provenance, error messages; snapshots of one figure and of the tables.

pub(crate) mod fixtures;
mod stored;
mod xml;

use bilayer::report::figures::pdf::pdf_figure;
use bilayer::report::figures::radial::{radial_figure, Quantity};
use bilayer::report::group::{group_by_scene, labels};
use bilayer::report::{build, write_report, ReportError, ResultDir};
use bilayer::scene::Scene;
use fixtures::{scene, summary, write_result, CUTS};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Writes synthetic results (code, F shift, with errors) of `scene` under `root` and loads them.
fn results(root: &Path, scene: &Scene, runs: &[(&str, f64, bool)]) -> Vec<ResultDir> {
    runs.iter()
        .map(|&(code, shift, errors)| {
            let dir = root.join(format!("{}-{code}", scene.name));
            write_result(
                &dir,
                scene,
                code,
                &summary(&scene.sampling.radial_cuts, shift, errors),
            );
            ResultDir::load(&dir).unwrap()
        })
        .collect()
}

/// The native and LIGGGHTS results of the fixed synthetic input; LIGGGHTS's F is 0.3 higher.
fn two_codes(root: &Path) -> Vec<ResultDir> {
    results(
        root,
        &scene(),
        &[("native", 0.0, true), ("liggghts", 0.3, true)],
    )
}

fn count(haystack: &str, needle: &str) -> usize {
    haystack.matches(needle).count()
}

fn bilayer(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(args)
        .output()
        .expect("bilayer binary")
}

#[test]
fn a_tiny_native_run_gives_a_report_with_html_markdown_and_figures() {
    let tmp = tempfile::tempdir().unwrap();
    let mut tiny = bilayer::scene::presets::load("s46").unwrap();
    tiny.time.settle = 0.05;
    tiny.time.transient = 0.02;
    let scene_file = tmp.path().join("tiny.toml");
    std::fs::write(&scene_file, tiny.to_toml_string()).unwrap();
    let run_dir = tmp.path().join("run");
    let out = tmp.path().join("report");
    let run = bilayer(&[
        "run",
        scene_file.to_str().unwrap(),
        "--duration",
        "0.1",
        "--threads",
        "1",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let report = bilayer(&[
        "report",
        run_dir.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    for file in [
        "report.html",
        "report.md",
        "figures/s46-pdf-lower.svg",
        "figures/s46-pdf-tracer.svg",
        "figures/s46-flatness-vs-r.svg",
        "figures/s46-v2-vs-r.svg",
    ] {
        assert!(
            out.join(file).is_file(),
            "{file} missing in {}",
            out.display()
        );
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("clipped/velocity_verlet"),
        "the native engine's specialisation:\n{md}"
    );
    assert!(md.contains("matches scene.toml"), "{md}");
}

#[test]
fn the_html_is_self_contained_and_inlines_every_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let report = build(
        &two_codes(tmp.path()),
        Path::new(env!("CARGO_MANIFEST_DIR")),
    );
    let out = tmp.path().join("out");
    let written = write_report(&report, &out).unwrap();
    assert_eq!(written.len(), 2 + 4, "{written:?}");
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    for forbidden in ["<script", " src=", "href=", "<link", "@import", "url("] {
        assert!(
            !html.contains(forbidden),
            "report.html contains {forbidden}"
        );
    }
    assert_eq!(count(&html, "<svg "), 4, "one inline SVG per figure");
    assert_eq!(
        count(&html, "<details>"),
        2,
        "one collapsed scene.toml per result"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for f in report.figures() {
        assert!(
            md.contains(&format!("](figures/{})", f.file_name)),
            "{} not linked",
            f.file_name
        );
        let on_disk = std::fs::read_to_string(out.join("figures").join(&f.file_name)).unwrap();
        assert_eq!(on_disk, f.svg);
    }
}

#[test]
fn every_figure_is_well_formed_xml() {
    let tmp = tempfile::tempdir().unwrap();
    let mut all = two_codes(tmp.path());
    let fz = bilayer::valid::ValidScene::load("fz").unwrap();
    all.extend(results(
        &tmp.path().join("fz"),
        &fz,
        &[("yade", 0.0, false)],
    ));
    let report = build(&all, tmp.path());
    let figures: Vec<_> = report.figures().collect();
    assert_eq!(
        figures.len(),
        4 + 2,
        "s46: 2 pdfs + 2 radial; fz (no cuts): 2 pdfs"
    );
    for f in figures {
        xml::check(&f.svg).unwrap_or_else(|e| panic!("{}: {e}", f.file_name));
    }
}

#[test]
fn the_xml_check_rejects_malformed_markup() {
    assert!(xml::check(r#"<svg a="1"><g></g></svg>"#).is_ok());
    for bad in [
        r#"<svg><g></svg>"#,
        r#"<svg a=1></svg>"#,
        "<svg>&</svg>",
        "<svg></svg><svg></svg>",
        "<svg>",
    ] {
        assert!(xml::check(bad).is_err(), "accepted {bad}");
    }
}

/// The `<polyline>`s (line pieces) drawn in `colour` (plotters writes `#RRGGBB`).
fn polylines(svg: &str, colour: &str) -> usize {
    let stroke = format!(r#"stroke="{}""#, colour.to_uppercase());
    svg.lines()
        .filter(|l| l.starts_with("<polyline") && l.contains(&stroke))
        .count()
}

/// The error bars of an SVG: plotters draws each as three lines and an open ring of radius 3
/// at its middle.
fn error_bars(svg: &str) -> usize {
    svg.lines()
        .filter(|l| {
            l.starts_with("<circle") && l.contains(r#"r="3""#) && l.contains(r#"fill="none""#)
        })
        .count()
}

#[test]
fn a_pdf_figure_has_one_curve_per_cut_and_a_dashed_gaussian_per_panel() {
    let tmp = tempfile::tempdir().unwrap();
    let all = two_codes(tmp.path());
    let labels = labels(&all);
    let groups = group_by_scene(&all, &labels);
    let svg = pdf_figure(&groups[0], bilayer::stats::Species::Tracer).svg;
    for colour in ["#f28e1c", "#2ca02c", "#d62728", "#1f4fd6", "#000000"] {
        // Two panels, each curve broken once by the empty bin at v/sigma = -4.1, and the
        // legend's line.
        assert!(
            polylines(&svg, colour) >= 5,
            "a broken curve of paper colour {colour} per panel"
        );
    }
    let min_pieces = ["#f28e1c", "#2ca02c", "#d62728", "#1f4fd6", "#000000"]
        .iter()
        .map(|c| polylines(&svg, c))
        .min();
    assert_eq!(
        min_pieces,
        Some(5),
        "the gap breaks each curve once, no more"
    );
    // Dashed: plotters draws a dashed line as one short piece per dash, 2 x 10 sigma long.
    assert!(
        polylines(&svg, "#555555") > 2 * 40,
        "the Gaussian is dashed in both panels"
    );
    assert_eq!(count(&svg, "r/R = 0.409"), 1, "one legend entry per cut");
}

/// The exponents of the power-of-ten tick labels of an SVG ("10⁻³", in superscript digits).
fn y_tick_exponents(svg: &str) -> Vec<String> {
    const SUPERSCRIPT: &str = "⁰¹²³⁴⁵⁶⁷⁸⁹";
    svg.lines()
        .filter_map(|l| l.strip_prefix("10"))
        .filter(|e| !e.is_empty() && e.chars().all(|c| c == '⁻' || SUPERSCRIPT.contains(c)))
        .map(|e| {
            e.chars()
                .map(|c| match SUPERSCRIPT.chars().position(|d| d == c) {
                    Some(d) => char::from(b'0' + d as u8),
                    None => '-',
                })
                .collect()
        })
        .collect()
}

#[test]
fn log_scale_ticks_are_consecutive_powers_of_ten_covering_the_pdf() {
    let tmp = tempfile::tempdir().unwrap();
    let all = two_codes(tmp.path());
    let labels = labels(&all);
    let groups = group_by_scene(&all, &labels);
    let svg = pdf_figure(&groups[0], bilayer::stats::Species::Lower).svg;
    let exps: Vec<i32> = y_tick_exponents(&svg)
        .iter()
        .map(|e| e.parse().unwrap())
        .collect();
    // Two panels with the same axis; the pdf spans 0.45 down to 0.45 exp(-5.5^1.5/1.5) = 8.6e-5.
    let one_panel: Vec<i32> = (-5..=0).collect();
    assert_eq!(exps, [one_panel.clone(), one_panel].concat(), "{exps:?}");
}

#[test]
fn flatness_figure_has_an_error_bar_per_point_with_an_error_and_open_symbols_without() {
    let tmp = tempfile::tempdir().unwrap();
    let all = results(
        tmp.path(),
        &scene(),
        &[("native", 0.0, true), ("yade", 0.0, false)],
    );
    let labels = labels(&all);
    let groups = group_by_scene(&all, &labels);
    let svg = radial_figure(&groups[0], Quantity::Flatness).unwrap().svg;
    let points = 2 * (CUTS.len() + 1);
    assert_eq!(error_bars(&svg), points, "native's points only");
    let open = svg.lines().filter(|l| {
        (l.starts_with("<polygon") || l.starts_with("<circle")) && l.contains(r##"fill="#FFFFFF""##)
    });
    assert_eq!(
        open.count(),
        points + 1,
        "yade's points and the legend's open symbol"
    );
    assert!(
        svg.contains("Gaussian, F = 3"),
        "the F = 3 line is in the legend"
    );
    let v2 = radial_figure(&groups[0], Quantity::MeanV2).unwrap().svg;
    assert!(v2.contains("(m²/s²)"), "<v^2> axis has its unit");
}

#[test]
fn a_periodic_scene_has_no_radial_figures_and_plots_the_full_cell() {
    let tmp = tempfile::tempdir().unwrap();
    let fz = bilayer::valid::ValidScene::load("fz").unwrap();
    let all = results(tmp.path(), &fz, &[("native", 0.0, true)]);
    let labels = labels(&all);
    let groups = group_by_scene(&all, &labels);
    assert!(radial_figure(&groups[0], Quantity::Flatness).is_none());
    let svg = pdf_figure(&groups[0], bilayer::stats::Species::Tracer).svg;
    assert!(
        polylines(&svg, "#7f7f7f") >= 2,
        "one curve: the full cell (and its legend line)"
    );
    assert_eq!(count(&svg, "\nfull cell\n"), 1, "its legend entry");
    for colour in ["#f28e1c", "#2ca02c", "#d62728", "#1f4fd6"] {
        assert_eq!(polylines(&svg, colour), 0, "no cut's curve");
    }
}

#[test]
fn codes_of_one_scene_are_compared_with_combined_errors_and_flagged_z() {
    let tmp = tempfile::tempdir().unwrap();
    let report = build(&two_codes(tmp.path()), tmp.path());
    let md = bilayer::report::markdown::render(&report.blocks);
    // The report's verdicts are `bilayer::compare`'s, in two families: the 4 full-cell rows
    // (per-test tail 2.5e-3) and 20 judged cut rows (5.0e-4); 23 + 23 dof (Welch 46):
    // critical |t| 3.20 and 3.74. Lower layer: dF = -0.3, combined error 0.05 sqrt 2 =
    // 0.0707, z = -4.24 (disagree); tracer: 0.2 sqrt 2 = 0.28, z = -1.06.
    for expected in [
        "| primary | lower | full_cell | F | −0.300 | 0.071 | **−4.24** | 46 | 3.20 | **disagree** |",
        "| primary | tracer | full_cell | F | −0.30 | 0.28 | −1.06 | 46 | 3.20 | agree |",
        "| cuts | lower | 0.409 | F | −0.300 | 0.071 | **−4.24** | 46 | 3.74 | **disagree** |",
        "| cuts | tracer | 0.409 | F | −0.30 | 0.28 | −1.06 | 46 | 3.74 | agree |",
        "Primary family (full cell): 1 of 4 judged differences disagree (bold), 3 agree; 0 not judged",
        "Cuts family (radial cuts): 5 of 20 judged differences disagree (bold), 15 agree; 0 not judged",
        "Sidak-corrected on its own at 1 % family-wise",
    ] {
        assert!(md.contains(expected), "missing {expected:?}:\n{md}");
    }
}

#[test]
fn runs_of_one_scene_with_other_durations_are_compared_and_other_scenes_are_not() {
    let tmp = tempfile::tempdir().unwrap();
    let mut longer = scene();
    longer.time.sample = 5.0;
    let mut all = results(&tmp.path().join("a"), &scene(), &[("native", 0.0, true)]);
    all.extend(results(
        &tmp.path().join("b"),
        &longer,
        &[("native", 0.0, true)],
    ));
    all.extend(results(
        &tmp.path().join("c"),
        &bilayer::valid::ValidScene::load("fz").unwrap(),
        &[("native", 0.0, true)],
    ));
    let labels = labels(&all);
    assert_eq!(
        labels,
        ["native (s46-native)", "native (s46-native)", "native"]
    );
    let groups = group_by_scene(&all, &labels);
    let sizes: Vec<usize> = groups.iter().map(|g| g.results.len()).collect();
    assert_eq!(sizes, [2, 1]);
}

#[test]
fn provenance_lists_versions_durations_scene_and_committed_inputs() {
    let tmp = tempfile::tempdir().unwrap();
    let checkout = Path::new(env!("CARGO_MANIFEST_DIR"));
    let report = build(&two_codes(tmp.path()), checkout);
    let md = bilayer::report::markdown::render(&report.blocks);
    for expected in [
        "| engine / code detail | liggghts engine |",
        "| settle + transient + sample (s) | 2 + 1 + 2 |",
        "| dt (s) | 8.000e-7 |",
        "| runs (seed streams) | 1 (0) |",
        "`liggghts_inputs/s46/in.bilayer`: generated from scene sha256",
        "`yade_scripts/s46.py`: generated from scene sha256",
        "(`bilayer yade emit scene.toml` writes this run's)",
        "`liggghts_inputs/s46/atoms.data`: present",
        "<details><summary>scene.toml of",
        "sample = 2.0",
    ] {
        assert!(md.contains(expected), "missing {expected:?}:\n{md}");
    }
    let elsewhere =
        bilayer::report::markdown::render(&build(&two_codes(tmp.path()), tmp.path()).blocks);
    assert!(
        elsewhere.contains("`yade_scripts/s46.py`: not in this checkout"),
        "{elsewhere}"
    );
}

#[test]
fn the_committed_inputs_of_the_preset_are_recognised_as_its_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let mut preset = bilayer::scene::presets::load("s46").unwrap();
    preset.sampling.radial_cuts = bilayer::scene::presets::load("s46")
        .unwrap()
        .sampling
        .radial_cuts;
    let all = results(tmp.path(), &preset, &[("liggghts", 0.0, true)]);
    let report = build(&all, Path::new(env!("CARGO_MANIFEST_DIR")));
    let md = bilayer::report::markdown::render(&report.blocks);
    assert!(
        md.contains("`liggghts_inputs/s46/in.bilayer`: generated from this scene"),
        "{md}"
    );
}

#[test]
fn a_summary_round_trips_through_summary_json_with_nan_as_null() {
    let tmp = tempfile::tempdir().unwrap();
    let mut s = summary(&CUTS, 0.0, true);
    s.groups[0].samples = 0;
    s.groups[0].flatness = f64::NAN;
    s.groups[0].mean_v2 = f64::NAN;
    write_result(tmp.path(), &scene(), "native", &s);
    let loaded = ResultDir::load(tmp.path()).unwrap().summary;
    assert!(loaded.groups[0].flatness.is_nan() && loaded.groups[0].mean_v2.is_nan());
    assert_eq!(
        (loaded.frames, loaded.runs, loaded.groups.len()),
        (s.frames, s.runs, s.groups.len())
    );
    for (a, b) in loaded.groups.iter().zip(&s.groups).skip(1) {
        assert_eq!(
            (a.kind, a.species, a.samples, a.errors.status),
            (b.kind, b.species, b.samples, b.errors.status)
        );
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-14 * y.abs();
        assert!(
            close(a.mean_v2, b.mean_v2) && close(a.flatness, b.flatness),
            "{} {}",
            a.mean_v2,
            a.flatness
        );
        let (ea, eb) = (a.errors.flatness_err, b.errors.flatness_err);
        assert_eq!(ea.is_some(), eb.is_some());
        assert!(ea.zip(eb).is_none_or(|(x, y)| close(x, y)), "{ea:?} {eb:?}");
        assert_eq!(a.pdf.len(), b.pdf.len());
    }
}

#[test]
fn a_directory_without_summary_json_is_named_with_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = ResultDir::load(tmp.path()).unwrap_err().to_string();
    assert!(
        empty.contains(&tmp.path().join("run.json").display().to_string()),
        "{empty}"
    );
    write_result(tmp.path(), &scene(), "native", &summary(&CUTS, 0.0, true));
    std::fs::remove_file(tmp.path().join("summary.json")).unwrap();
    let err = ResultDir::load(tmp.path()).unwrap_err();
    assert!(matches!(err, ReportError::Missing { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.contains(&tmp.path().join("summary.json").display().to_string()),
        "{msg}"
    );
    assert!(msg.contains("bilayer run"), "{msg}");
    let cli = bilayer(&[
        "report",
        tmp.path().to_str().unwrap(),
        "--out",
        tmp.path().join("r").to_str().unwrap(),
    ]);
    assert!(!cli.status.success());
    assert!(String::from_utf8_lossy(&cli.stderr).contains("summary.json: missing"));
}

#[test]
fn a_directory_that_does_not_exist_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("no-such-run");
    let msg = ResultDir::load(&missing).unwrap_err().to_string();
    let expected = format!("{}: no such directory", missing.display());
    assert!(msg.starts_with(&expected), "{msg}");
}

#[test]
fn a_malformed_run_json_is_named_with_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    write_result(tmp.path(), &scene(), "native", &summary(&CUTS, 0.0, true));
    std::fs::write(
        tmp.path().join("run.json"),
        r#"{"status": "complete", "code": "native"}"#,
    )
    .unwrap();
    let msg = ResultDir::load(tmp.path()).unwrap_err().to_string();
    let path: PathBuf = tmp.path().join("run.json");
    assert!(
        msg.starts_with(&format!("{}: malformed provenance record", path.display())),
        "{msg}"
    );
    assert!(
        msg.contains("bilayer_version") && msg.contains("run `bilayer run`"),
        "{msg}"
    );
}

#[test]
fn snapshot_of_a_flatness_figure() {
    let tmp = tempfile::tempdir().unwrap();
    let all = results(tmp.path(), &scene(), &[("native", 0.0, true)]);
    let labels = labels(&all);
    let groups = group_by_scene(&all, &labels);
    let svg = radial_figure(&groups[0], Quantity::Flatness).unwrap().svg;
    insta::assert_snapshot!("report_flatness_svg", svg);
}

#[test]
fn snapshot_of_the_markdown_tables() {
    let tmp = tempfile::tempdir().unwrap();
    let mut all = two_codes(tmp.path());
    for (r, name) in all.iter_mut().zip(["runs/s46-native", "runs/s46-liggghts"]) {
        r.path = PathBuf::from(name);
    }
    let md = bilayer::report::markdown::render(&build(&all, tmp.path()).blocks);
    let tables = &md[md.find("### Statistics per code").unwrap()..md.find("### Figures").unwrap()];
    insta::assert_snapshot!("report_tables_md", tables);
}

#[test]
fn a_scene_toml_edited_after_the_run_is_flagged_in_the_provenance() {
    let tmp = tempfile::tempdir().unwrap();
    let mut edited = scene();
    write_result(tmp.path(), &edited, "native", &summary(&CUTS, 0.0, true));
    edited.gravity = 9.80;
    std::fs::write(tmp.path().join("scene.toml"), edited.to_toml_string()).unwrap();
    let result = ResultDir::load(tmp.path()).unwrap();
    assert!(!result.scene_matches_record());
    let md = bilayer::report::markdown::render(&build(&[result], tmp.path()).blocks);
    assert!(md.contains("differs from scene.toml as read now"), "{md}");
}

/// Rewrites run.json of the result in `dir` with `edit` applied.
fn edit_run_json(dir: &Path, edit: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>)) {
    let path = dir.join("run.json");
    let mut run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(run.as_object_mut().unwrap());
    std::fs::write(&path, serde_json::to_string_pretty(&run).unwrap()).unwrap();
}

#[test]
fn a_partial_or_unmarked_result_is_refused_with_what_to_do() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    write_result(&dir, &scene(), "native", &summary(&CUTS, 0.0, true));
    assert!(ResultDir::load(&dir).is_ok());
    edit_run_json(&dir, |run| {
        run.insert("status".into(), "partial".into());
        run.insert("reason".into(), "killed after 19 of 20 frames".into());
    });
    let err = ResultDir::load(&dir).unwrap_err();
    assert!(matches!(err, ReportError::Incomplete { .. }), "{err:?}");
    let msg = err.to_string();
    assert!(
        msg.starts_with(&format!("{}: not a complete result", dir.display()))
            && msg.contains("killed after 19 of 20 frames")
            && msg.contains("bilayer run SCENE --out DIR"),
        "{msg}"
    );
    edit_run_json(&dir, |run| {
        run.remove("status");
        run.remove("reason");
    });
    let msg = ResultDir::load(&dir).unwrap_err().to_string();
    assert!(msg.contains("no completeness marker"), "{msg}");
    let cli = bilayer(&[
        "report",
        dir.to_str().unwrap(),
        "--out",
        tmp.path().join("r").to_str().unwrap(),
    ]);
    assert!(!cli.status.success());
    let stderr = String::from_utf8_lossy(&cli.stderr);
    assert!(stderr.contains("not a complete result"), "{stderr}");
    assert!(!tmp.path().join("r").exists(), "a report was written");
}

#[test]
fn a_scene_name_that_is_a_path_is_refused_on_loading() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    write_result(&dir, &scene(), "native", &summary(&CUTS, 0.0, true));
    edit_run_json(&dir, |run| {
        run.insert("scene".into(), "../../escape".into());
    });
    let msg = ResultDir::load(&dir).unwrap_err().to_string();
    assert!(
        msg.contains("../../escape") && msg.contains("separator"),
        "{msg}"
    );
}

#[test]
fn a_figure_name_that_is_a_path_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let mut report = build(&two_codes(tmp.path()), tmp.path());
    let figure = report
        .blocks
        .iter_mut()
        .find_map(|b| match b {
            bilayer::report::document::Block::Figure(f) => Some(f),
            _ => None,
        })
        .unwrap();
    figure.file_name = "../../outside.svg".to_string();
    let out = tmp.path().join("deep/out");
    let err = write_report(&report, &out).unwrap_err();
    assert!(matches!(err, ReportError::Name(_)), "{err:?}");
    assert!(err.to_string().contains("outside.svg"), "{err}");
    assert!(!out.exists() && !tmp.path().join("outside.svg").exists());
}

/// The cells of the row of `table_of` (the Markdown after `### <preset>`) whose first cell is
/// `label`.
fn row_cells(markdown: &str, preset: &str, label: &str) -> Vec<String> {
    let section = markdown
        .split(&format!("### {preset}\n"))
        .nth(1)
        .unwrap_or_else(|| panic!("no section for {preset}"));
    let row = section
        .lines()
        .find(|l| l.starts_with(&format!("| {label} |")))
        .unwrap_or_else(|| panic!("{preset}: no row {label}"));
    row.trim_matches('|')
        .split(" | ")
        .map(|c| c.trim().to_string())
        .collect()
}

/// The stored references' report opens with what the data say: per preset the verification
/// values, the dt bias of the stored study, the physics sibling's values, the paper's.
#[test]
fn the_reference_report_opens_with_what_the_data_say() {
    use bilayer::report::format::value_pm;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("reference");
    let md = bilayer::report::markdown::render(&bilayer::report::physics::what_the_data_say(&root));
    let tracer_f = |dir: &str| {
        let stored = bilayer::reference::load(&root.join(dir)).unwrap();
        let g = stored
            .estimates
            .iter()
            .find(|g| g.species == bilayer::stats::Species::Tracer && g.cut.is_none())
            .unwrap()
            .clone();
        value_pm(g.flatness, g.flatness_err)
    };
    let s46 = row_cells(&md, "s46", "tracer F");
    // observable, native, liggghts, yade, dt bias, physics native, physics liggghts, paper, experiment
    assert_eq!(s46.len(), 9, "{s46:?}");
    assert_eq!(s46[1], tracer_f("s46/native"), "{s46:?}");
    assert_eq!(s46[3], tracer_f("s46/yade"), "{s46:?}");
    assert_eq!(s46[5], tracer_f("s46-physics/native"), "{s46:?}");
    assert_eq!(s46[7], "3.250 ± 0.033", "the paper's full-cell value");
    assert_eq!(s46[8], "3.420", "the experiment's, with no error");
    let lower = row_cells(&md, "s46", "lower &lt;v²&gt; (m²/s²)");
    assert!(
        lower[4].starts_with("-1.79 ± 0.45 %") && lower[4].contains("not converged"),
        "the stored study's bias at the presets' dt: {lower:?}"
    );
    let ph = row_cells(&md, "ph", "tracer &lt;v²&gt; (m²/s²)");
    assert!(ph[4].starts_with("no fit; finest point"), "{ph:?}");
    let s52 = row_cells(&md, "s52", "tracer F");
    assert_eq!(s52[4], "no study stored", "{s52:?}");
    assert_eq!(s52[5], "no sibling yet", "{s52:?}");
}
