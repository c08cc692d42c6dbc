//! What every code produces: camera frames of all particles, in one format.
//!
//! Particle order is fixed: lower spheres 0..n_lower, then the tracer (index n_lower). x and y
//! are lab-frame horizontal coordinates (wrapped into [0, L) in a periodic box); z is lab-frame
//! in a lab-frame run and plate-relative in a plate-frame run (see [`crate::scene::Frame`]).

use crate::scene::{Geometry, Scene};

/// Facts about a trajectory that the statistics need.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryHeader {
    /// Number of lower-layer spheres; the tracer follows them.
    pub n_lower: usize,
    /// Interval between consecutive frames (s).
    pub frame_interval: f64,
    /// The cell, for radial cuts (circular) and minimum-image unwrapping (periodic).
    pub geometry: Geometry,
}

impl TrajectoryHeader {
    /// The header every code's frames of `scene` share.
    pub fn of(scene: &Scene) -> TrajectoryHeader {
        TrajectoryHeader {
            n_lower: scene.lower_count(),
            frame_interval: scene.frame_interval(),
            geometry: scene.geometry.clone(),
        }
    }
}

/// One camera frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Step number of the code that recorded the frame.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Centre positions (m), in particle order.
    pub positions: Vec<[f64; 3]>,
    /// Instantaneous velocities (m/s), in particle order.
    pub velocities: Vec<[f64; 3]>,
}

impl Frame {
    /// A frame of no particles at step 0 and time 0, to be filled
    /// ([`crate::dem::Engine::fill_frame`]).
    pub fn empty() -> Frame {
        Frame {
            step: 0,
            time: 0.0,
            positions: Vec::new(),
            velocities: Vec::new(),
        }
    }
}

/// Why a sink refused a frame: the frame (by step and time) and what is wrong with it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the frame at step {step} (t = {time} s) was refused: {what}")]
pub struct FrameError {
    /// Step number of the refused frame.
    pub step: u64,
    /// Its time (s).
    pub time: f64,
    /// What is wrong, e.g. "a non-finite position of particle 3".
    pub what: String,
}

impl FrameError {
    /// The refusal of `frame` because of `what`.
    pub fn of(frame: &Frame, what: impl Into<String>) -> FrameError {
        FrameError {
            step: frame.step,
            time: frame.time,
            what: what.into(),
        }
    }
}

/// A consumer of frames, fed in time order: statistics, a CSV writer, a test probe. A sink
/// that cannot take a frame (non-finite, out of order, another particle count) says why; the
/// code that feeds it stops the run with that error.
pub trait FrameSink {
    /// Receives the next frame.
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError>;
}

/// A closure takes every frame.
impl<F: FnMut(&TrajectoryHeader, &Frame)> FrameSink for F {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        self(header, frame);
        Ok(())
    }
}
