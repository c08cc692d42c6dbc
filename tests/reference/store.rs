//! Storing a reference: complete sets only, a crash between the renames recovered, and no
//! silent replacement of a reference made from another scene.

use bilayer::ensemble::Code;
use bilayer::reference::{generate, load, reference_dir, scene_for, store, Generated};

/// A native "reference" of s46 cut down to a fraction of a second (runs in well under a
/// second): enough to exercise the files.
fn tiny(sample_s: f64) -> Generated {
    let mut scene = scene_for("s46", sample_s).unwrap();
    scene.time.settle = 0.01;
    scene.time.transient = 0.01;
    scene.validate().unwrap();
    generate(&scene, Code::Native, 1, &|_| {}).unwrap()
}

#[test]
fn store_writes_a_complete_set_and_load_reads_it_back() {
    let root = tempfile::tempdir().unwrap();
    let g = tiny(0.05);
    let dir = store(root.path(), &g, false).unwrap();
    assert_eq!(dir, reference_dir(root.path(), "s46", Code::Native));
    for file in ["stats.csv", "summary.json", "provenance.json"] {
        assert!(dir.join(file).is_file(), "{file} missing");
    }
    let stored = load(&dir).unwrap();
    // serde_json parses floats to within an ulp (no float_roundtrip feature): compare the
    // exact fields exactly and the numbers to 1e-12.
    let (p, q) = (&stored.provenance, &g.provenance);
    assert_eq!(
        (&p.scene_sha256, &p.scene_toml, &p.date_utc, p.runs),
        (&q.scene_sha256, &q.scene_toml, &q.date_utc, q.runs)
    );
    assert!((p.sample_s - q.sample_s).abs() < 1e-12 && (p.dt_s - q.dt_s).abs() < 1e-18);
    let ours = bilayer::compare::camera_estimates(&g.ensemble.summary);
    assert_eq!(stored.estimates.len(), ours.len());
    for (a, b) in stored.estimates.iter().zip(&ours) {
        assert_eq!(
            (a.species, a.samples, a.source, a.dof),
            (b.species, b.samples, b.source, b.dof)
        );
        assert!(
            (a.flatness - b.flatness).abs() <= 1e-12 * b.flatness.abs(),
            "{a:?} vs {b:?}"
        );
    }
    let leftovers: Vec<_> = std::fs::read_dir(dir.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        leftovers,
        vec!["native"],
        "temporary directories left behind"
    );
}

#[test]
fn a_crash_between_the_renames_keeps_the_old_set_and_the_next_store_recovers_it() {
    let root = tempfile::tempdir().unwrap();
    let first = tiny(0.05);
    let dir = store(root.path(), &first, false).unwrap();
    // What a crash after "old -> .old-PID" and before "new -> target" leaves behind.
    let parent = dir.parent().unwrap().to_path_buf();
    std::fs::rename(&dir, parent.join(".native.old-999")).unwrap();
    std::fs::create_dir(parent.join(".native.new-999")).unwrap();
    std::fs::write(parent.join(".native.new-999/stats.csv"), "partial").unwrap();
    // The next store of a different scene must see the recovered old reference and refuse.
    let other = tiny(0.06);
    let refused = store(root.path(), &other, false).unwrap_err().to_string();
    assert!(refused.contains("--force"), "{refused}");
    let recovered = load(&dir).unwrap().provenance;
    assert_eq!(
        recovered.scene_sha256, first.provenance.scene_sha256,
        "old set not recovered"
    );
    assert!(
        !parent.join(".native.new-999").exists(),
        "partial set not removed"
    );
}

#[test]
fn a_reference_of_another_scene_is_replaced_only_with_force() {
    let root = tempfile::tempdir().unwrap();
    store(root.path(), &tiny(0.05), false).unwrap();
    let other = tiny(0.06);
    let err = store(root.path(), &other, false).unwrap_err().to_string();
    assert!(
        err.contains("different") || err.contains("--force"),
        "{err}"
    );
    let dir = store(root.path(), &other, true).unwrap();
    assert_eq!(
        load(&dir).unwrap().provenance.scene_sha256,
        other.provenance.scene_sha256
    );
}

#[test]
fn a_damaged_provenance_names_the_file() {
    let root = tempfile::tempdir().unwrap();
    let dir = store(root.path(), &tiny(0.05), false).unwrap();
    std::fs::write(dir.join("provenance.json"), "{\"code\": 3}").unwrap();
    let err = load(&dir).unwrap_err().to_string();
    assert!(
        err.contains("provenance.json") && err.contains("regenerate"),
        "{err}"
    );
}
