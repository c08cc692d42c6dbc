//! What every code produces: camera frames of all particles, in one format.
//!
//! Particle order is fixed: lower spheres 0..n_lower, then the tracer (index n_lower). x and y
//! are lab-frame horizontal coordinates (wrapped into [0, L) in a periodic box); z is lab-frame
//! in a lab-frame run and plate-relative in a plate-frame run (see [`crate::scene::Frame`]).

use crate::scene::Geometry;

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

/// A consumer of frames, fed in time order: statistics, a CSV writer, a test probe.
pub trait FrameSink {
    /// Receives the next frame.
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame);
}

impl<F: FnMut(&TrajectoryHeader, &Frame)> FrameSink for F {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) {
        self(header, frame)
    }
}
