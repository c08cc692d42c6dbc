//! Ensembles: bounded run counts, runs streamed into the merge (bit-identical to merging all
//! recorders at the end, whatever the thread count), and overlaps beyond the scene's limit
//! refused unless the scene opts in.

use super::tiny;
use bilayer::codes::{Code, EnsembleError, MAX_RUNS};
use bilayer::ensemble;
use bilayer::scene::{presets, Scene};
use bilayer::stats::{Recorder, Summary};

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn zero_or_too_many_runs_are_an_error_not_a_panic() {
    let scene = tiny("fz");
    for runs in [0, MAX_RUNS + 1, u64::MAX] {
        match ensemble::run(
            &scene.validated().unwrap(),
            Code::Native,
            runs,
            &|_| {},
            None,
        ) {
            Err(e @ EnsembleError::Runs { .. }) => {
                assert!(e.to_string().contains("1 to 10000"), "{e}")
            }
            Err(other) => panic!("{runs}: {other}"),
            Ok(_) => panic!("{runs} runs accepted"),
        }
    }
}

/// The statistics of `runs` runs merged the old way: every recorder kept, then merged in run
/// order.
fn merged_at_the_end(scene: &Scene, runs: u64) -> Summary {
    let recorders: Vec<Recorder> = (0..runs)
        .map(|k| {
            let mut r = Recorder::new(scene);
            bilayer::dem::run(&scene.validated().unwrap(), k, &mut r, &mut |_| {}).unwrap();
            r
        })
        .collect();
    Summary::of_runs(&recorders).unwrap()
}

#[test]
fn streamed_runs_merge_bit_identically_to_keeping_every_recorder() {
    let mut scene = presets::load("s46").unwrap();
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.01, 0.0, 0.02);
    let valid = scene.validated().unwrap();
    // More runs than the claim window of two workers (2 x 2), so runs wait for their turn.
    let runs = 9;
    let reference = serde_json::to_string(&merged_at_the_end(&scene, runs)).unwrap();
    for threads in [1, 2, 3] {
        let e = on_threads(threads, || {
            ensemble::run(&valid, Code::Native, runs, &|_| {}, None).unwrap()
        });
        assert_eq!(
            serde_json::to_string(&e.summary).unwrap(),
            reference,
            "{threads} thread(s)"
        );
        let order: Vec<u64> = e.runs.iter().map(|r| r.run).collect();
        assert_eq!(order, (0..runs).collect::<Vec<_>>(), "records in run order");
    }
}

/// A run beyond the overlap limit: Gamma_rms = 1000 reaches ~17 % of a radius.
fn violent(runs_of: &str) -> Scene {
    let mut scene = presets::load(runs_of).unwrap();
    scene.drive.gamma_rms = Some(1000.0);
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.05, 0.0, 0.01);
    scene.validate().unwrap();
    scene
}

#[test]
fn gamma_1000_is_an_overlap_error_naming_the_field_and_the_earliest_run() {
    let scene = violent("s46");
    let err = on_threads(2, || {
        ensemble::run(&scene.validated().unwrap(), Code::Native, 4, &|_| {}, None)
            .expect_err("17 % overlaps are not a result")
    });
    match &err {
        EnsembleError::Overlap {
            run, ratio, limit, ..
        } => {
            // Every run overlaps too much; the one reported is the first in run order,
            // whichever thread finished first.
            assert_eq!(*run, 0, "{err}");
            assert!(*ratio > 0.1 && *limit == 0.02, "{err}");
        }
        other => panic!("expected an overlap error, got {other}"),
    }
    let message = err.to_string();
    assert!(
        message.contains("contact.max_overlap_ratio") && message.contains("collision_time"),
        "{message}"
    );
}

#[test]
fn a_scene_that_opts_in_runs_with_its_measured_overlap() {
    let mut scene = violent("s46");
    scene.contact.max_overlap_ratio = Some(0.4);
    scene.validate().unwrap();
    let e = ensemble::run(&scene.validated().unwrap(), Code::Native, 1, &|_| {}, None)
        .expect("opted in");
    let overlap = e.runs[0].max_overlap_ratio.unwrap();
    assert!(overlap > 0.1 && overlap <= 0.4, "{overlap}");
}

#[test]
fn the_presets_stay_far_below_the_overlap_limit() {
    for name in presets::NAMES {
        let mut scene = presets::load(name).unwrap();
        (scene.time.settle, scene.time.transient, scene.time.sample) = (0.3, 0.0, 0.05);
        let e = ensemble::run(&scene.validated().unwrap(), Code::Native, 1, &|_| {}, None).unwrap();
        let overlap = e.runs[0].max_overlap_ratio.unwrap();
        assert!(
            overlap < 0.25 * scene.contact.overlap_limit(),
            "{name}: {overlap}"
        );
    }
}

/// Peak resident memory (kB) of process `pid`, polled until it exits.
#[cfg(target_os = "linux")]
fn peak_rss_kb(child: &mut std::process::Child) -> u64 {
    let mut peak = 0;
    loop {
        if let Ok(status) = std::fs::read_to_string(format!("/proc/{}/status", child.id())) {
            if let Some(kb) = status
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
            {
                peak = peak.max(kb);
            }
        }
        if child.try_wait().unwrap().is_some() {
            return peak;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// Memory does not grow with the number of runs: 300 runs of 10 ms of s46 would keep 300
/// recorders (~1.9 MB each, ~570 MB) if they were merged at the end; streamed, the process
/// stays near its one-run size.
#[cfg(target_os = "linux")]
#[test]
fn memory_does_not_grow_with_the_number_of_runs() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("tiny.toml");
    let mut scene = presets::load("s46").unwrap();
    (scene.time.settle, scene.time.transient, scene.time.sample) = (0.0, 0.0, 0.01);
    scene.validate().unwrap();
    std::fs::write(&file, scene.to_toml_string()).unwrap();
    let peak = |runs: &str| {
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
            .args([
                "run",
                file.to_str().unwrap(),
                "--threads",
                "2",
                "--runs",
                runs,
                "--out",
            ])
            .arg(dir.path().join(format!("out{runs}")))
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let kb = peak_rss_kb(&mut child);
        assert!(child.wait().unwrap().success(), "--runs {runs}");
        kb
    };
    let (few, many) = (peak("4"), peak("300"));
    println!("peak RSS: 4 runs {few} kB, 300 runs {many} kB");
    assert!(
        many < few + 100_000,
        "300 runs peak at {many} kB, 4 runs at {few} kB: memory grows with the runs"
    );
}
