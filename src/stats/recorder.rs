//! The frame sink that streams camera frames into the statistics of every group.

use super::group::GroupAccumulator;
use super::groups::{minimum_image, Cut, Species, StatsConfig, VelocityKind};
use super::integrity::{add_count, CountOverflow};
use super::summary::{RunRecord, Summary};
use crate::scene::Scene;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};

/// Horizontal positions (m) and time (s) of the previous frame, for camera velocities.
#[derive(Debug, Clone)]
struct PreviousFrame {
    time: f64,
    xy: Vec<[f64; 2]>,
}

/// Streams frames into per-group moments, blocking sums and histograms.
///
/// Groups are velocity kind x species x cut, in the order of [`VelocityKind::ALL`],
/// [`Species::ALL`] and [`StatsConfig::cuts`]. A recorder holds one run; [`Recorder::merge`]
/// combines finished runs into an ensemble, which accepts no further frames.
#[derive(Debug, Clone)]
pub struct Recorder {
    config: StatsConfig,
    cuts: Vec<Cut>,
    groups: Vec<GroupAccumulator>,
    previous: Option<PreviousFrame>,
    frames: u64,
    frame_interval: f64,
    /// Moments and own plateau errors of each run per group, filled by merges; empty for a
    /// single run.
    runs: Vec<Vec<RunRecord>>,
}

/// The accumulators of a finished [`Recorder`], every f64 bit for bit
/// ([`super::exact`]): what a job chunk stores so that merging stored chunks gives the same
/// statistics as merging the runs in memory. The configuration is not stored: it is the
/// scene's, given again to [`Recorder::restore`]; nor is the last frame's position, which only
/// a run that continues would need.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct RecorderState {
    groups: Vec<GroupAccumulator>,
    frames: u64,
    #[serde(with = "super::exact")]
    frame_interval: f64,
    runs: Vec<Vec<RunRecord>>,
}

impl Recorder {
    /// The accumulators, for storing (see [`RecorderState`]).
    pub fn state(&self) -> RecorderState {
        RecorderState {
            groups: self.groups.clone(),
            frames: self.frames,
            frame_interval: self.frame_interval,
            runs: self.runs.clone(),
        }
    }

    /// A finished recorder of `scene` from stored accumulators, for merging (it takes no
    /// further frames). Refuses accumulators that do not fit the scene's groups and bins, and
    /// ones bilayer cannot have recorded ([`check_counts`]).
    pub fn restore(scene: &Scene, state: RecorderState) -> Result<Recorder, String> {
        let mut recorder = Recorder::new(scene);
        let n = recorder.groups.len();
        if state.groups.len() != n {
            return Err(format!(
                "{} groups stored, the scene has {n}",
                state.groups.len()
            ));
        }
        let width = recorder.config.pdf_bin_width;
        if let Some(g) = state.groups.iter().position(|g| !g.is_consistent(width)) {
            return Err(format!(
                "group {g}: histogram or open frame does not fit the scene (bins of {width} m/s)"
            ));
        }
        if state.runs.iter().any(|r| r.len() != n) {
            return Err(format!("a run's moments do not have {n} groups"));
        }
        check_counts(&state)?;
        recorder.groups = state.groups;
        recorder.frames = state.frames;
        recorder.frame_interval = state.frame_interval;
        recorder.runs = state.runs;
        Ok(recorder)
    }

    /// A recorder for the scene's geometry, radial cuts and histogram bin width.
    pub fn new(scene: &Scene) -> Recorder {
        Recorder::from_config(StatsConfig::from_scene(scene))
    }

    /// A recorder for an explicit configuration.
    pub fn from_config(config: StatsConfig) -> Recorder {
        let cuts = config.cuts();
        let n_groups = VelocityKind::ALL.len() * Species::ALL.len() * cuts.len();
        Recorder {
            groups: vec![GroupAccumulator::new(config.pdf_bin_width); n_groups],
            cuts,
            config,
            previous: None,
            frames: 0,
            frame_interval: f64::NAN,
            runs: Vec::new(),
        }
    }

    /// The number of groups of `scene` (velocity kinds x species x cuts).
    pub fn group_count(scene: &Scene) -> usize {
        VelocityKind::ALL.len() * Species::ALL.len() * StatsConfig::from_scene(scene).cuts().len()
    }

    /// Frames received (summed over merged runs).
    pub fn frames(&self) -> u64 {
        self.frames
    }

    fn group_index(&self, kind: VelocityKind, species: Species, cut: usize) -> usize {
        let k = kind as usize;
        let s = species as usize;
        (k * Species::ALL.len() + s) * self.cuts.len() + cut
    }

    /// Adds the samples vx, vy (m/s) of a particle at (x, y) (m) to every cut containing it.
    fn add_particle(&mut self, kind: VelocityKind, species: Species, xy: [f64; 2], v: [f64; 2]) {
        for c in 0..self.cuts.len() {
            if self.cuts[c].contains(xy[0], xy[1]) {
                let g = self.group_index(kind, species, c);
                self.groups[g].add_sample(v[0]);
                self.groups[g].add_sample(v[1]);
            }
        }
    }

    fn close_frame(&mut self, kind: VelocityKind) {
        for species in Species::ALL {
            for c in 0..self.cuts.len() {
                let g = self.group_index(kind, species, c);
                self.groups[g].close_frame();
            }
        }
    }

    fn record_instantaneous(&mut self, n_lower: usize, frame: &Frame) {
        for (i, (p, v)) in frame.positions.iter().zip(&frame.velocities).enumerate() {
            let species = Species::of_particle(i, n_lower);
            self.add_particle(
                VelocityKind::Instantaneous,
                species,
                [p[0], p[1]],
                [v[0], v[1]],
            );
        }
        self.close_frame(VelocityKind::Instantaneous);
    }

    /// Camera velocities between the previous frame and this one, attributed to the midpoints
    /// (not wrapped: they only select radial cuts, which periodic boxes do not have).
    fn record_camera(&mut self, n_lower: usize, previous: &PreviousFrame, frame: &Frame) {
        let dt = frame.time - previous.time;
        for (i, (a, b)) in previous.xy.iter().zip(&frame.positions).enumerate() {
            let (dx, dy) = minimum_image(&self.config.geometry, b[0] - a[0], b[1] - a[1]);
            let mid = [a[0] + 0.5 * dx, a[1] + 0.5 * dy];
            let species = Species::of_particle(i, n_lower);
            self.add_particle(VelocityKind::Camera, species, mid, [dx / dt, dy / dt]);
        }
        self.close_frame(VelocityKind::Camera);
    }

    /// Combines a finished independent run (in the caller's run order): counts, sums,
    /// histograms and correlation sums add; complete blocks of both runs are kept as
    /// independent blocks and partial blocks are dropped. Every count is added with checked
    /// arithmetic: a count that would overflow u64 (only accumulators read from a tampered
    /// file can come near) is refused, and this recorder is then partly merged and is to be
    /// dropped.
    ///
    /// # Panics
    /// If the two recorders have different configurations.
    pub fn merge(&mut self, other: &Recorder) -> Result<(), CountOverflow> {
        assert_eq!(
            self.config, other.config,
            "merging recorders of different configurations"
        );
        let mut runs = self.run_moments();
        runs.extend(other.run_moments());
        for (mine, theirs) in self.groups.iter_mut().zip(&other.groups) {
            mine.merge(theirs)?;
        }
        if self.frame_interval.is_nan() {
            self.frame_interval = other.frame_interval;
        }
        add_count(&mut self.frames, other.frames, "frames")?;
        self.previous = None;
        self.runs = runs;
        Ok(())
    }

    /// The moments and own errors of each run, per group.
    /// Independent runs merged into this recorder (1 for a recorder of one run).
    pub fn runs(&self) -> u64 {
        self.runs.len().max(1) as u64
    }

    fn run_moments(&self) -> Vec<Vec<RunRecord>> {
        if self.runs.is_empty() {
            vec![self.groups.iter().map(RunRecord::of).collect()]
        } else {
            self.runs.clone()
        }
    }

    /// The statistics of everything recorded so far (the recorder is unchanged).
    pub fn finish(&self) -> Summary {
        let runs = self.run_moments();
        let mut groups = Vec::with_capacity(self.groups.len());
        for kind in VelocityKind::ALL {
            for species in Species::ALL {
                for (c, &cut) in self.cuts.iter().enumerate() {
                    let g = self.group_index(kind, species, c);
                    let per_run: Vec<&RunRecord> = runs.iter().map(|r| &r[g]).collect();
                    let labels = super::summary::GroupLabels { kind, species, cut };
                    groups.push(super::summary::summarise(
                        labels,
                        &self.groups[g],
                        &per_run,
                        self.frame_interval,
                    ));
                }
            }
        }
        Summary {
            frame_interval: self.frame_interval,
            frames: self.frames,
            runs: runs.len(),
            groups,
        }
    }
}

impl FrameSink for Recorder {
    /// Refuses (and records nothing of) a frame sent to a merged ensemble, a frame whose arrays
    /// differ in length from each other or from the previous frame's, one with a non-finite
    /// time or position (positions choose the groups), and one not after the previous frame. A
    /// non-finite velocity is not refused: its samples are counted as non-finite and kept out
    /// of the moments ([`super::GroupSummary::non_finite`]).
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self.check(frame)?;
        self.frame_interval = header.frame_interval;
        self.record_instantaneous(header.n_lower, frame);
        let previous = self.previous.take();
        if let Some(p) = &previous {
            self.record_camera(header.n_lower, p, frame);
        }
        let mut next = previous.unwrap_or(PreviousFrame {
            time: frame.time,
            xy: Vec::new(),
        });
        next.time = frame.time;
        next.xy.clear();
        next.xy.extend(frame.positions.iter().map(|p| [p[0], p[1]]));
        self.previous = Some(next);
        self.frames += 1;
        Ok(())
    }
}

impl Recorder {
    /// Why `frame` cannot be recorded next, if it cannot.
    fn check(&self, frame: &Frame) -> Result<(), FrameError> {
        let refuse = |what: String| Err(FrameError::of(frame, what));
        if !self.runs.is_empty() {
            return refuse("a merged recorder holds finished runs and takes no frames".into());
        }
        let n = frame.positions.len();
        if frame.velocities.len() != n {
            return refuse(format!(
                "{n} positions but {} velocities",
                frame.velocities.len()
            ));
        }
        if !frame.time.is_finite() {
            return refuse(format!("the time {} s is not finite", frame.time));
        }
        if let Some(i) = frame
            .positions
            .iter()
            .position(|p| !p.iter().all(|x| x.is_finite()))
        {
            return refuse(format!(
                "particle {i}'s position {:?} m is not finite",
                frame.positions[i]
            ));
        }
        if let Some(p) = &self.previous {
            if p.xy.len() != n {
                return refuse(format!(
                    "{n} particles, the previous frame had {}",
                    p.xy.len()
                ));
            }
            if frame.time <= p.time {
                return refuse(format!(
                    "its time does not follow the previous frame's, t = {} s: frames must come \
                     in time order",
                    p.time
                ));
            }
        }
        Ok(())
    }
}

impl Summary {
    /// The summary of independent runs, merged in the order given; None for no runs.
    pub fn of_runs(runs: &[Recorder]) -> Option<Summary> {
        let (first, rest) = runs.split_first()?;
        let mut ensemble = first.clone();
        for r in rest {
            ensemble
                .merge(r)
                .expect("recorders of live runs count far below u64::MAX");
        }
        Some(ensemble.finish())
    }
}

/// Refuses stored accumulators that bilayer cannot have recorded: a group whose moments,
/// blocking or histogram are implausible ([`GroupAccumulator::implausible`]), runs whose
/// sample counts do not add up (without overflow) to the merged group's, a run's moments or
/// own errors that are not plausible, and frames without a positive finite frame interval.
fn check_counts(state: &RecorderState) -> Result<(), String> {
    for (g, group) in state.groups.iter().enumerate() {
        if let Some(why) = group.implausible() {
            return Err(format!("group {g}: {why}"));
        }
    }
    for (k, run) in state.runs.iter().enumerate() {
        if let Some((g, why)) = run
            .iter()
            .enumerate()
            .find_map(|(g, r)| Some((g, r.implausible()?)))
        {
            return Err(format!("run {k}, group {g}: {why}"));
        }
    }
    if !state.runs.is_empty() {
        for (g, group) in state.groups.iter().enumerate() {
            let total = state
                .runs
                .iter()
                .try_fold(0u64, |total, run| total.checked_add(run[g].moments.count));
            if total != Some(group.moments.count) {
                return Err(format!(
                    "group {g}: its runs' sample counts {} the merged count {}",
                    total.map_or("overflow u64, unlike".to_string(), |t| format!(
                        "add up to {t}, not"
                    )),
                    group.moments.count
                ));
            }
        }
    }
    let dt = state.frame_interval;
    if state.frames > 0 && !(dt.is_finite() && dt > 0.0) {
        return Err(format!(
            "{} frames with a frame interval of {dt} s",
            state.frames
        ));
    }
    Ok(())
}
