//! Running a scene with one code over an ensemble of independent runs (seed streams
//! 0..runs), in parallel, and merging their statistics in run order, so the result does not
//! depend on the number of threads.

use crate::codes::{Code, EnsembleError, RunRecord, MAX_RUNS};
use crate::stats::{Recorder, Summary};
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use crate::valid::ValidScene;
use serde::Serialize;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, PoisonError};

/// Merged statistics and per-run records.
#[derive(Debug, Clone, Serialize)]
pub struct Ensemble {
    /// Which code ran.
    pub code: Code,
    /// The merged statistics.
    pub summary: Summary,
    /// One record per run, in run order.
    pub runs: Vec<RunRecord>,
}

/// Runs `runs` independent runs of `scene` with `code`; `progress` is told how many more
/// steps have been done (from any thread). `trajectory`, if given, receives run 0's frames.
///
/// The runs go to `rayon::current_num_threads()` worker threads and are merged into one
/// recorder as soon as every earlier run is merged, in run order, so the statistics are
/// bit-identical whatever the thread count. At most two runs per worker are claimed beyond
/// the oldest unmerged one, which bounds the recorders in memory at any time. A failed run
/// stops further claims; the error of the earliest failed run is returned (the one a
/// sequential loop would have met first).
pub fn run(
    scene: &ValidScene,
    code: Code,
    runs: u64,
    progress: &(dyn Fn(u64) + Sync),
    trajectory: Option<&mut (dyn FrameSink + Send)>,
) -> Result<Ensemble, EnsembleError> {
    let (_, ensemble) = run_until(
        scene,
        code,
        runs,
        progress,
        trajectory,
        &AtomicBool::new(false),
    )?;
    Ok(ensemble)
}

/// [`run`], stopping early once `stop` is set (by a SIGINT handler, say): no run is claimed
/// after that, the runs in progress finish (native) or are ended (external codes under
/// [`crate::codes::process_group::keep_finished_runs`], which return a stopped error), and the
/// ensemble holds runs 0..k, the longest prefix of finished runs (so it is bit-identical to a
/// `k`-run ensemble; runs finished beyond a gap are dropped). Fewer runs than asked for in
/// [`Ensemble::runs`] say it stopped. Stopped before any run finished, it is
/// [`EnsembleError::Stopped`]. The merged recorder (the exact accumulators the statistics are
/// finished from, stored beside a reference as its recorder.json) is returned with it.
pub fn run_until(
    scene: &ValidScene,
    code: Code,
    runs: u64,
    progress: &(dyn Fn(u64) + Sync),
    trajectory: Option<&mut (dyn FrameSink + Send)>,
    stop: &AtomicBool,
) -> Result<(Recorder, Ensemble), EnsembleError> {
    if !(1..=MAX_RUNS).contains(&runs) {
        return Err(EnsembleError::Runs { runs });
    }
    let workers = rayon::current_num_threads().clamp(1, runs.min(1024) as usize);
    let shared = Shared {
        scene,
        code,
        progress,
        stop,
        trajectory: Mutex::new(trajectory),
        state: Mutex::new(Merge {
            runs,
            window: 2 * workers as u64,
            next_claim: 0,
            next_merge: 0,
            pending: BTreeMap::new(),
            merged: None,
            records: Vec::new(),
            failed: None,
            aborted: false,
        }),
        changed: Condvar::new(),
    };
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| shared.work());
        }
    });
    let state = shared
        .state
        .into_inner()
        .unwrap_or_else(PoisonError::into_inner);
    if let Some((_, error)) = state.failed {
        return Err(error);
    }
    let merged = state.merged.ok_or(EnsembleError::Stopped { runs })?;
    let ensemble = Ensemble {
        code,
        summary: merged.finish(),
        runs: state.records,
    };
    Ok((merged, ensemble))
}

/// [`run`] without a trajectory, also returning the merged recorder (see [`run_until`]).
pub fn run_exact(
    scene: &ValidScene,
    code: Code,
    runs: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Recorder, Ensemble), EnsembleError> {
    run_until(scene, code, runs, progress, None, &AtomicBool::new(false))
}

/// What the workers of one ensemble share.
struct Shared<'a, 't> {
    scene: &'a ValidScene,
    code: Code,
    progress: &'a (dyn Fn(u64) + Sync),
    stop: &'a AtomicBool,
    trajectory: Mutex<Option<&'t mut (dyn FrameSink + Send)>>,
    state: Mutex<Merge>,
    changed: Condvar,
}

/// The merge in progress: which runs are claimed, which finished ahead of their turn, and the
/// merged recorder of runs 0..next_merge.
struct Merge {
    runs: u64,
    window: u64,
    next_claim: u64,
    next_merge: u64,
    pending: BTreeMap<u64, (Recorder, RunRecord)>,
    merged: Option<Recorder>,
    records: Vec<RunRecord>,
    failed: Option<(u64, EnsembleError)>,
    aborted: bool,
}

impl Merge {
    fn finished_claiming(&self) -> bool {
        self.next_claim >= self.runs || self.failed.is_some() || self.aborted
    }

    /// Takes in run `k`'s outcome and merges every run whose turn has come.
    fn deliver(&mut self, k: u64, outcome: Result<(Recorder, RunRecord), EnsembleError>) {
        match outcome {
            Ok(done) => {
                self.pending.insert(k, done);
            }
            // Ended by the stop: unfinished, so it and every later run are left out, and no
            // run is claimed after it (whether or not the caller's stop flag is set).
            Err(error) if error.is_stopped() => self.aborted = true,
            Err(error) => {
                if self.failed.as_ref().is_none_or(|(first, _)| k < *first) {
                    self.failed = Some((k, error));
                }
            }
        }
        while let Some((recorder, record)) = self.pending.remove(&self.next_merge) {
            match &mut self.merged {
                None => self.merged = Some(recorder),
                Some(merged) => merged
                    .merge(&recorder)
                    .expect("recorders of live runs count far below u64::MAX"),
            }
            self.records.push(record);
            self.next_merge += 1;
        }
    }
}

/// Wakes the other workers if this one unwinds, so none waits for a run that will never be
/// merged; the panic then propagates out of the scope.
struct AbortOnPanic<'s>(&'s Mutex<Merge>, &'s Condvar);

impl Drop for AbortOnPanic<'_> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .aborted = true;
            self.1.notify_all();
        }
    }
}

impl Shared<'_, '_> {
    fn lock(&self) -> MutexGuard<'_, Merge> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Claims runs in order and delivers them until none is left (or one failed).
    fn work(&self) {
        let _wake_others = AbortOnPanic(&self.state, &self.changed);
        loop {
            let k = {
                let mut state = self.lock();
                loop {
                    if state.finished_claiming() || self.stop.load(Ordering::SeqCst) {
                        return;
                    }
                    if state.next_claim < state.next_merge + state.window {
                        break;
                    }
                    state = self
                        .changed
                        .wait(state)
                        .unwrap_or_else(PoisonError::into_inner);
                }
                state.next_claim += 1;
                state.next_claim - 1
            };
            let outcome = self.member(k);
            self.lock().deliver(k, outcome);
            self.changed.notify_all();
        }
    }

    /// Runs ensemble member `k` into a fresh recorder (run 0 also into the trajectory sink).
    fn member(&self, k: u64) -> Result<(Recorder, RunRecord), EnsembleError> {
        let (scene, code, progress) = (self.scene, self.code, self.progress);
        let mut recorder = Recorder::new(scene);
        let record = if k == 0 {
            let mut guard = self
                .trajectory
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            match guard.as_deref_mut() {
                Some(extra) => run_one(scene, code, k, &mut Tee(&mut recorder, extra), progress),
                None => run_one(scene, code, k, &mut recorder, progress),
            }
        } else {
            run_one(scene, code, k, &mut recorder, progress)
        }?;
        Ok((recorder, record))
    }
}

/// Runs member `k` (seed stream `k`) of `scene`'s ensemble with `code` into `sink`;
/// `progress` is told how many more steps have been done. Everything the run's result depends
/// on is the scene, the code (and its version) and `k`.
pub fn run_one(
    scene: &ValidScene,
    code: Code,
    k: u64,
    sink: &mut dyn FrameSink,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<RunRecord, EnsembleError> {
    let mut done = 0u64;
    let mut report = |step: u64| {
        progress(step.saturating_sub(done));
        done = step.max(done);
    };
    code.sim().run(scene, k, sink, &mut report)
}

/// Feeds every frame to two sinks.
struct Tee<'a>(&'a mut dyn FrameSink, &'a mut dyn FrameSink);

impl FrameSink for Tee<'_> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self.0.frame(header, frame)?;
        self.1.frame(header, frame)
    }
}

/// Runs the independent runs `runs` (seed streams) of `scene` with `code` in parallel and
/// returns their recorders and records in run order, unmerged: `bilayer run --target-error`
/// adds batches of runs to an ensemble until its errors are small enough.
pub fn run_batch(
    scene: &ValidScene,
    code: Code,
    runs: std::ops::Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<(Recorder, RunRecord)>, EnsembleError> {
    use rayon::prelude::*;
    runs.into_par_iter()
        .map(|k| {
            let mut recorder = Recorder::new(scene);
            let record = run_one(scene, code, k, &mut recorder, progress)?;
            Ok((recorder, record))
        })
        .collect()
}
