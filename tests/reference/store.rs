//! Storing a reference: complete sets only, a crash between the renames recovered, only dead
//! writers' temporaries removed, no silent replacement of a reference made from another scene
//! or of a directory that is not a reference, and no scene name leading out of the root.

use crate::outputs::{dead_pid, names, Live};
use bilayer::codes::Code;
use bilayer::reference::{
    generate, load, reference_dir, scene_for, store, Generated, ReferenceError,
};

/// A native "reference" of s46 cut down to a fraction of a second (runs in well under a
/// second): enough to exercise the files.
fn tiny(sample_s: f64) -> Generated {
    let mut scene = scene_for("s46", sample_s).unwrap().into_scene();
    scene.time.settle = 0.01;
    scene.time.transient = 0.01;
    scene.validate().unwrap();
    generate(&scene.validated().unwrap(), Code::Native, 1, &|_| {}).unwrap()
}

#[test]
fn store_writes_a_complete_set_and_load_reads_it_back() {
    let root = tempfile::tempdir().unwrap();
    let g = tiny(0.05);
    let dir = store(root.path(), &g, false).unwrap();
    assert_eq!(
        dir,
        reference_dir(root.path(), "s46", Code::Native).unwrap()
    );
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
    let dead = dead_pid();
    let (old, new) = (format!(".native.old-{dead}"), format!(".native.new-{dead}"));
    std::fs::rename(&dir, parent.join(&old)).unwrap();
    std::fs::create_dir(parent.join(&new)).unwrap();
    std::fs::write(parent.join(&new).join("stats.csv"), "partial").unwrap();
    // The next store of a different scene must see the recovered old reference and refuse.
    let other = tiny(0.06);
    let refused = store(root.path(), &other, false).unwrap_err().to_string();
    assert!(refused.contains("--force"), "{refused}");
    let recovered = load(&dir).unwrap().provenance;
    assert_eq!(
        recovered.scene_sha256, first.provenance.scene_sha256,
        "old set not recovered"
    );
    assert!(!parent.join(&new).exists(), "partial set not removed");
    assert_eq!(names(&parent), ["native"]);
}

#[test]
fn a_live_regenerations_temporary_is_left_alone_and_a_dead_ones_removed() {
    let root = tempfile::tempdir().unwrap();
    let parent = root.path().join("s46");
    let (live, dead) = (Live::start(), dead_pid());
    for pid in [live.pid(), dead] {
        let temp = parent.join(format!(".native.new-{pid}"));
        std::fs::create_dir_all(&temp).unwrap();
        std::fs::write(temp.join("stats.csv"), "being written").unwrap();
    }
    let g = tiny(0.05);
    store(root.path(), &g, false).unwrap();
    let live_temp = format!(".native.new-{}", live.pid());
    assert_eq!(names(&parent), [live_temp.as_str(), "native"]);
    assert_eq!(
        std::fs::read(parent.join(&live_temp).join("stats.csv")).unwrap(),
        b"being written"
    );
}

#[test]
fn a_directory_that_is_not_a_reference_is_replaced_only_with_force() {
    let root = tempfile::tempdir().unwrap();
    let dir = reference_dir(root.path(), "s46", Code::Native).unwrap();
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    let g = tiny(0.05);
    let err = store(root.path(), &g, false).unwrap_err();
    assert!(
        matches!(err, ReferenceError::NotAReference { .. }),
        "{err:?}"
    );
    let msg = err.to_string();
    assert!(
        msg.contains(&dir.display().to_string()) && msg.contains("provenance.json"),
        "{msg}"
    );
    assert_eq!(names(&dir), ["notes.txt"]);
    assert_eq!(
        names(dir.parent().unwrap()),
        ["native"],
        "lock or temporary left"
    );
    // A reference of another code in this directory is not this code's reference either.
    let mut other_code = g.clone();
    other_code.provenance.code = "yade".to_string();
    std::fs::remove_file(dir.join("notes.txt")).unwrap();
    bilayer::output::write_json(&dir.join("provenance.json"), &other_code.provenance).unwrap();
    let msg = store(root.path(), &g, false).unwrap_err().to_string();
    assert!(msg.contains("of code yade"), "{msg}");
    store(root.path(), &g, true).unwrap();
    assert_eq!(load(&dir).unwrap().provenance.code, "native");
}

#[test]
fn a_scene_named_like_a_path_is_not_stored_outside_the_root() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path().join("reference");
    let mut g = tiny(0.05);
    for name in ["../../escape", "/tmp/escape", "a/b", ".."] {
        g.provenance.scene = name.to_string();
        let err = store(&root, &g, true).unwrap_err().to_string();
        assert!(err.contains("refusing the name"), "{err}");
    }
    assert_eq!(names(tmp.path()), Vec::<String>::new());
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
