//! What a scene allows an external code's output to hold. The output is untrusted: parsers
//! bound every size by what the scene implies before allocating anything, read lines of bounded
//! length, and refuse values no run of the scene can produce.

use crate::scene::{Geometry, Scene};
use std::io::BufRead;

/// Longest line a parser reads (bytes): an atom line of a dump or a row of a frame file is a
/// few hundred bytes; anything longer is not output of a run.
pub const MAX_LINE_BYTES: usize = 64 * 1024;

/// Frames a run may write beyond those its sample phase implies, before the parser stops: the
/// run's own length check then reports the exact count.
pub const FRAME_SLACK: u64 = 2;

/// Factor between the speed bound and the drive's speed scale (see [`OutputBounds::max_speed`]).
pub const SPEED_FACTOR: f64 = 100.0;

/// Bytes of one record of a run's output that [`OutputBounds::max_run_bytes`] allows: an atom
/// line of a dump, a row of a frame file, a header line (a few hundred bytes each).
pub const RECORD_BYTES: u64 = 1024;

/// Bytes a run may write besides its records: the echoed input, thermo lines, banners,
/// warnings and logs of a run are far smaller.
pub const RUN_SLACK_BYTES: u64 = 64 << 20;

/// Bytes an impact run may write in its directory (a frame every step of a few hundred steps
/// per impact): far beyond that, and far below what exhausts memory or disk.
pub const IMPACT_RUN_BYTES: u64 = 256 << 20;

/// The limits a scene puts on a run's recorded frames.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputBounds {
    /// Particles per frame: the lower layer and the tracer.
    pub particles: usize,
    /// Frames the sample phase writes: one at its start, then one every stride.
    pub frames: u64,
    /// Most frames a parser reads: `frames + FRAME_SLACK`.
    pub max_frames: u64,
    /// Largest speed any particle can have (m/s): `SPEED_FACTOR` (A w + sqrt(g d)), at least
    /// 1 m/s, with A w the plate's peak speed and d the larger diameter. A particle gains
    /// energy only from the plate and from falling; a hundred times their speed scale is far
    /// beyond any collision sequence and far below a numerical blow-up.
    pub max_speed: f64,
    /// The cell; positions may lie outside it by at most `slack`.
    pub geometry: Geometry,
    /// The larger diameter (m): how far a centre may lie outside the cell.
    pub slack: f64,
    /// Lowest possible centre height (m): the plate's lowest point, -A, less a diameter
    /// (valid in the lab frame and the plate frame alike).
    pub z_min: f64,
    /// Highest possible centre height (m): A + d + max_speed^2 / (2 g) (infinite without
    /// gravity).
    pub z_max: f64,
}

impl OutputBounds {
    /// The bounds of `scene`'s sample phase.
    pub fn for_scene(scene: &Scene) -> OutputBounds {
        let frames = scene.steps_for(scene.time.sample) / scene.frame_stride() + 1;
        let d = scene
            .species
            .lower
            .diameter
            .max(scene.species.tracer.diameter);
        let amplitude = scene.drive.amplitude(scene.gravity);
        let scale = amplitude * scene.drive.omega() + (scene.gravity * d).sqrt();
        let max_speed = (SPEED_FACTOR * scale).max(1.0);
        let z_max = if scene.gravity > 0.0 {
            amplitude + d + max_speed * max_speed / (2.0 * scene.gravity)
        } else {
            f64::INFINITY
        };
        OutputBounds {
            particles: scene.lower_count() + 1,
            frames,
            max_frames: frames.saturating_add(FRAME_SLACK),
            max_speed,
            geometry: scene.geometry.clone(),
            slack: d,
            z_min: -amplitude - d,
            z_max,
        }
    }

    /// Most bytes a run of the scene may write in its run directory (output, logs, dumps):
    /// twice its frames at [`RECORD_BYTES`] per particle and per header line, plus
    /// [`RUN_SLACK_BYTES`]. An external run past it is stopped.
    pub fn max_run_bytes(&self) -> u64 {
        let lines = (self.particles as u64).saturating_add(10);
        self.max_frames
            .saturating_mul(lines)
            .saturating_mul(2 * RECORD_BYTES)
            .saturating_add(RUN_SLACK_BYTES)
    }

    /// Why particle `index` at `position` (m) with `velocity` (m/s) cannot be output of a run
    /// of the scene, if it cannot.
    pub fn check(&self, index: usize, position: [f64; 3], velocity: [f64; 3]) -> Option<String> {
        let [x, y, z] = position;
        if let Some(bad) = position.iter().chain(&velocity).find(|v| !v.is_finite()) {
            return Some(format!("particle {index}: {bad} is not a finite number"));
        }
        let outside = match self.geometry {
            Geometry::Circular { radius, .. } => x.hypot(y) > radius + self.slack,
            Geometry::Periodic { lx, ly } => {
                let out = |c: f64, l: f64| c < -self.slack || c > l + self.slack;
                out(x, lx) || out(y, ly)
            }
        };
        if outside || z < self.z_min || z > self.z_max {
            return Some(format!(
                "particle {index} at ({x}, {y}, {z}) m lies outside the cell by more than a \
                 diameter ({} m; z from {} to {} m)",
                self.slack, self.z_min, self.z_max
            ));
        }
        let speed = velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
        if speed > self.max_speed {
            return Some(format!(
                "particle {index} moves at {speed:e} m/s, beyond the scene's bound of {:.3} m/s \
                 ({SPEED_FACTOR} x (A w + sqrt(g d)))",
                self.max_speed
            ));
        }
        None
    }
}

/// Why a line could not be read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum LineError {
    /// The line is longer than [`MAX_LINE_BYTES`].
    #[error("the line is longer than {MAX_LINE_BYTES} bytes")]
    TooLong,
    /// The line is not UTF-8 text.
    #[error("the line is not UTF-8 text")]
    NotText,
    /// The system could not read.
    #[error("read error: {0}")]
    Io(String),
}

/// Reads one line (newline included) into `buf`, reading at most [`MAX_LINE_BYTES`] + 1 bytes
/// whatever the input holds. Returns false at the end of the input.
pub fn read_line(input: &mut impl BufRead, buf: &mut String) -> Result<bool, LineError> {
    buf.clear();
    let mut bytes = Vec::new();
    let limit = MAX_LINE_BYTES as u64 + 1;
    let n = std::io::Read::take(input, limit)
        .read_until(b'\n', &mut bytes)
        .map_err(|e| LineError::Io(e.to_string()))?;
    if n as u64 == limit && bytes.last() != Some(&b'\n') {
        return Err(LineError::TooLong);
    }
    buf.push_str(std::str::from_utf8(&bytes).map_err(|_| LineError::NotText)?);
    Ok(n > 0)
}
