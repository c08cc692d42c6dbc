//! The report and the index of the stored references: built from the repository's
//! `reference/` as it is, rendered in headless Chromium, and the index of a fixture.

use bilayer::report::{build_reference, write_report, ResultDir};
use bilayer::stats::Species;
use std::path::{Path, PathBuf};
use std::process::Command;

fn checkout() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Every `reference/<scene>/<code>` holding provenance.json, as (scene, code).
fn stored_references() -> Vec<(String, String)> {
    let mut found = Vec::new();
    for scene in std::fs::read_dir(checkout().join("reference"))
        .unwrap()
        .flatten()
    {
        for code in ["native", "liggghts", "yade"] {
            if scene.path().join(code).join("provenance.json").is_file() {
                found.push((
                    scene.file_name().to_string_lossy().into_owned(),
                    code.to_string(),
                ));
            }
        }
    }
    found
}

#[test]
fn the_stored_reference_report_shows_every_scene_and_code_and_judges_honestly() {
    let root = checkout().join("reference");
    let report = build_reference(&root, &[], checkout(), false);
    let md = bilayer::report::markdown::render(&report.blocks);
    let stored = stored_references();
    assert!(
        !stored.is_empty(),
        "no stored reference in {}",
        root.display()
    );
    for (scene, code) in &stored {
        let dir = root.join(scene).join(code);
        assert!(
            md.contains(&format!("#### {code} (`{}`)", dir.display())),
            "{scene} {code} is not shown"
        );
    }
    // A comparison row without a z (no error on one side) is never called agreement.
    for line in md
        .lines()
        .filter(|l| l.starts_with("| ") && l.contains("| — |"))
    {
        if line.ends_with("| agree |") || line.ends_with("| **disagree** |") {
            panic!("a row without z has a verdict: {line}");
        }
    }
    assert!(
        md.contains("not judged"),
        "ph's and fz's single runs are not judged"
    );
    for expected in [
        "| paper simulation | tracer | full_cell | 3.250 ± 0.033 |",
        "| experiment | lower layer |",
    ] {
        assert!(md.contains(expected), "missing {expected:?}");
    }
}

/// The path of Chromium, or None (skipped with a reason; under CI a failure).
fn chromium() -> Option<PathBuf> {
    crate::support::require_program("chromium", "apt-get install chromium")
}

/// A headless Chromium screenshot of `page` at 1300 x `height` px; its size in bytes.
fn screenshot(chromium: &Path, page: &Path, png: &Path, height: u32) -> u64 {
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            &format!("--screenshot={}", png.display()),
            &format!("--window-size=1300,{height}"),
            &format!("file://{}", page.display()),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success() && png.is_file(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::metadata(png).unwrap().len()
}

#[test]
#[ignore = "needs chromium"]
fn the_reference_report_renders_in_chromium_with_every_figure() {
    let Some(chromium) = chromium() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("report");
    let report = build_reference(&checkout().join("reference"), &[], checkout(), false);
    write_report(&report, &out).unwrap();
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    let linked: Vec<&str> = md
        .split("](figures/")
        .skip(1)
        .map(|rest| &rest[..rest.find(')').unwrap()])
        .collect();
    assert!(linked.len() >= 8, "figures linked: {linked:?}");
    for name in &linked {
        let svg = std::fs::read_to_string(out.join("figures").join(name))
            .unwrap_or_else(|e| panic!("figure {name} linked but not written: {e}"));
        assert!(
            svg.contains("<polyline") || svg.contains("<circle"),
            "figure {name} draws nothing"
        );
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert_eq!(
        html.matches("<svg ").count(),
        linked.len(),
        "one inline SVG per figure"
    );
    let blank = tmp.path().join("blank.html");
    std::fs::write(&blank, "<!DOCTYPE html><html><body></body></html>").unwrap();
    let height = 2400;
    let page = screenshot(
        &chromium,
        &out.join("report.html"),
        &tmp.path().join("page.png"),
        height,
    );
    let empty = screenshot(&chromium, &blank, &tmp.path().join("blank.png"), height);
    // A uniform screenshot compresses to almost nothing; text, tables and figures do not.
    assert!(
        page > 20 * empty,
        "the page renders like a blank one: {page} bytes against {empty} for a blank page"
    );
}

#[test]
fn the_index_of_a_fixture_says_what_is_met_missing_and_not_judged() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("reference");
    // s46 native: the repository's stored reference; s46 liggghts, yade: absent.
    let dst = root.join("s46/native");
    copy_stored_reference("s46/native", &dst);
    let index = bilayer::report::index::reference_index(&root);
    let loaded = bilayer::report::ResultDir::load_reference(&dst).unwrap();
    let tracer = loaded
        .summary
        .groups
        .iter()
        .find(|g| {
            g.kind.name() == "camera"
                && g.species.name() == "tracer"
                && g.cut.r_over_radius().is_none()
        })
        .unwrap();
    let err = tracer
        .quoted
        .flatness_err
        .expect("the stored s46 native reference has an error");
    let expected = if err <= 0.03 {
        "| met |"
    } else {
        "| **not met** |"
    };
    let row = index
        .lines()
        .find(|l| l.starts_with("| s46 | native |"))
        .unwrap();
    assert!(row.contains(expected), "tracer F error {err}: {row}");
    // The cost column is the runs' summed wall time, not the last sitting's wall time.
    let run_time: f64 = loaded.run.run_wall_seconds.iter().sum();
    let cost = format!("| {} |", bilayer::report::format::significant(run_time, 3));
    assert!(
        run_time > 0.0 && row.contains(&cost),
        "run time {run_time} s: {row}"
    );
    assert!(
        row.contains("`bilayer reference regenerate --scene s46 --code native`"),
        "{row}"
    );
    for code in ["liggghts", "yade"] {
        assert!(
            index.contains(&format!("- s46 {code}: no usable reference")),
            "{code} is not listed as missing:\n{index}"
        );
    }
    assert!(
        !index.contains("Every reference meets its targets."),
        "{index}"
    );
}

/// Copies the files of the stored reference `reference/<which>` into `dst` (created).
fn copy_stored_reference(which: &str, dst: &Path) {
    let src = checkout().join("reference").join(which);
    std::fs::create_dir_all(dst).unwrap();
    for f in [
        "provenance.json",
        "summary.json",
        "recorder.json",
        "stats.csv",
        "pdf.csv",
    ] {
        std::fs::copy(src.join(f), dst.join(f)).unwrap();
    }
}

#[test]
fn the_index_tells_a_reference_no_code_can_make_from_one_under_way() {
    use bilayer::codes::Code;
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("reference");
    // s46-physics: the stored native reference; a LIGGGHTS plan with no chunk done; YADE
    // cannot express the capped spring without a dashpot.
    copy_stored_reference("s46-physics/native", &root.join("s46-physics/native"));
    let scene = bilayer::valid::ValidScene::load("s46-physics").unwrap();
    let plan_dir = root.join("s46-physics/.liggghts.plan");
    bilayer::jobs::Plan::create(&plan_dir, &scene, &[Code::Liggghts], 16).unwrap();
    let index = bilayer::report::index::reference_index(&root);
    let line = |code: &str| {
        let head = format!("- s46-physics {code}: ");
        index
            .lines()
            .find(|l| l.starts_with(&head))
            .unwrap_or_else(|| panic!("no line for {code}:\n{index}"))
            .to_string()
    };
    let yade = line("yade");
    assert!(
        yade.contains("none can exist (YADE cannot express contact.lower_lower"),
        "{yade}"
    );
    let liggghts = line("liggghts");
    assert!(
        liggghts.contains(&format!(
            "under way: 0 of 16 runs done in {}",
            plan_dir.display()
        )),
        "{liggghts}"
    );
    let yade_row = index
        .lines()
        .find(|l| l.starts_with("| s46-physics | yade |"))
        .unwrap();
    assert!(
        yade_row.ends_with("| — (the code cannot express the scene) |"),
        "{yade_row}"
    );
}

/// The reference report shows the sensitivity studies the paper's open questions need: each
/// point's values against the preset's stored native reference, the difference in the tracer's
/// F with its z, the figure of a numeric sweep and the command that made each study.
#[test]
fn the_reference_report_shows_the_sensitivity_findings_with_their_commands() {
    use bilayer::report::document::Block;
    use bilayer::report::sensitivity::sensitivity_findings;
    let root = checkout().join("reference");
    let blocks = sensitivity_findings(&root);
    let md = bilayer::report::markdown::render(&blocks);
    for study in [
        "peak_s46_16x24",
        "friction_tracer_16x24",
        "peak_friction_tracer_16x24",
        "coverage_curve",
    ] {
        let section = md
            .split(&format!("### {study}\n"))
            .nth(1)
            .unwrap_or_else(|| panic!("no section for {study}:\n{md}"));
        let section = section.split("\n### ").next().unwrap();
        assert!(!section.contains("Not shown"), "{study}: {section}");
        assert!(
            section.contains("Made with `")
                && section.contains(" sweep ")
                && section.contains(&format!("--out reference/sensitivity/{study}")),
            "{study}: the command that made it: {section}"
        );
    }
    // The peak point, read from its own result, against the stored s46 reference.
    let peak = ResultDir::load(&root.join("sensitivity/peak_s46_16x24/points/p00/result")).unwrap();
    let base = ResultDir::load(&root.join("s46/native")).unwrap();
    let tracer_f = |r: &ResultDir| {
        let o = bilayer::report::figures::sweep::Observables::of(&r.summary, Species::Tracer);
        (o.flatness, o.flatness_err.unwrap())
    };
    let ((f, e), (f0, e0)) = (tracer_f(&peak), tracer_f(&base));
    let row = md
        .lines()
        .find(|l| l.starts_with("| drive.gamma_kind=peak |"))
        .expect("the peak point's row");
    let cells: Vec<&str> = row.trim_matches('|').split(" | ").map(str::trim).collect();
    assert_eq!(
        cells[2],
        bilayer::report::format::value_pm(f, Some(e)),
        "{row}"
    );
    let z = (f - f0) / e.hypot(e0);
    assert!(
        cells[3].starts_with(&format!("{:+.3} (z ", f - f0))
            && cells[3].contains(&bilayer::report::format::z_score(z)),
        "{row}"
    );
    let figures: Vec<&str> = blocks
        .iter()
        .filter_map(|b| match b {
            Block::Figure(f) => Some(f.file_name.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(
        figures,
        ["sensitivity-coverage_curve.svg"],
        "one numeric sweep of three or more points"
    );
}

/// A stored study is untrusted: a point directory that is not a plain name is refused in the
/// study's place, naming the point, and nothing outside the study is read.
#[test]
fn a_sensitivity_study_naming_a_point_outside_itself_is_refused_in_its_place() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("reference");
    copy_stored_reference("s46/native", &root.join("s46/native"));
    let study = root.join("sensitivity/peak_s46_16x24");
    std::fs::create_dir_all(&study).unwrap();
    let stored = checkout().join("reference/sensitivity/peak_s46_16x24/sweep.json");
    let mut manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(stored).unwrap()).unwrap();
    manifest["points"][0]["dir"] = "../../s46".into();
    std::fs::write(study.join("sweep.json"), manifest.to_string()).unwrap();
    let md = bilayer::report::markdown::render(
        &bilayer::report::sensitivity::sensitivity_findings(&root),
    );
    let section = md.split("### peak_s46_16x24\n").nth(1).unwrap();
    let section = section.split("\n### ").next().unwrap();
    assert!(
        section.contains("Not shown: point 0 of its sweep.json names the directory")
            && section.contains("not a plain name"),
        "{section}"
    );
    let other = md.split("### coverage_curve\n").nth(1).unwrap();
    assert!(
        other.contains("Not shown: `"),
        "an absent study says so: {other}"
    );
}
