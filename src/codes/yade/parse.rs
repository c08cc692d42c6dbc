//! The script's `frames.csv` -> [`Frame`]s, streamed to a [`FrameSink`] one frame at a time.
//!
//! Format: a header naming the columns `step,time,id,x,y,z,vx,vy,vz` (any order), then one
//! row per particle per frame, the rows of a frame in particle order (lower spheres 0..n_lower,
//! then the tracer). In a periodic cell x and y are wrapped into [0, L) here, since YADE does
//! not wrap positions; unwrapping across frames is the statistics' job.
//!
//! The file is untrusted: lines are of bounded length, at most the frames the scene implies
//! are read, values must be finite, steps and times must increase from frame to frame, and
//! every position and velocity must be one a run of the scene can produce ([`OutputBounds`]).

use crate::codes::bounds::{self, LineError, OutputBounds};
use crate::codes::error::CodeError;
use crate::scene::Geometry;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use std::io::BufRead;

/// The columns a frame file must have.
pub const COLUMNS: [&str; 9] = ["step", "time", "id", "x", "y", "z", "vx", "vy", "vz"];

/// A frame file that does not parse: which file, which line, what is wrong (the file's own
/// text it quotes made printable).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}:{line}: {}", crate::files::printable(&problem.to_string()))]
pub struct ParseError {
    /// The file being read.
    pub file: String,
    /// Line number, 1-based (the header is line 1).
    pub line: u64,
    /// What is wrong there.
    pub problem: Problem,
}

impl From<ParseError> for CodeError {
    fn from(e: ParseError) -> CodeError {
        CodeError::Malformed(Box::new(e))
    }
}

/// What is wrong with a line of a frame file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// No header line.
    #[error("the file is empty: no header line")]
    Empty,
    /// The header does not name this column.
    #[error("the header lacks column `{0}` (expected step,time,id,x,y,z,vx,vy,vz)")]
    MissingColumn(&'static str),
    /// A row has a different number of fields than the header.
    #[error("{found} fields where the header has {expected}")]
    FieldCount {
        /// Fields in the row.
        found: usize,
        /// Fields in the header.
        expected: usize,
    },
    /// A field does not parse as a finite number (an integer for step and id).
    #[error("column `{column}` holds {value:?}, not a finite number")]
    NotNumeric {
        /// The column.
        column: &'static str,
        /// The text found.
        value: String,
    },
    /// Rows of a frame are not in particle order.
    #[error("particle id {found} where {expected} was expected (a frame lists particles 0..{particles} in order)")]
    UnexpectedId {
        /// The id found.
        found: u64,
        /// The id due.
        expected: u64,
        /// Particles per frame.
        particles: usize,
    },
    /// A frame ended (a new step began) before all particles were listed.
    #[error("the frame at step {step} has {found} particles, expected {expected}")]
    WrongCount {
        /// Step of the short frame.
        step: u64,
        /// Particles it has.
        found: usize,
        /// Particles per frame.
        expected: usize,
    },
    /// The file ends in the middle of a frame.
    #[error("the file ends inside the frame at step {step}: {found} of {expected} particles (truncated output)")]
    Truncated {
        /// Step of the last, incomplete frame.
        step: u64,
        /// Particles it has.
        found: usize,
        /// Particles per frame.
        expected: usize,
    },
    /// A frame's step or time is not after the previous frame's.
    #[error("step {step} at t = {time} s does not follow step {previous_step} at t = {previous_time} s: time must increase")]
    NotIncreasing {
        /// Step of the new frame.
        step: u64,
        /// Its time (s).
        time: f64,
        /// Step of the previous frame.
        previous_step: u64,
        /// Its time (s).
        previous_time: f64,
    },
    /// Rows of one frame disagree on its time.
    #[error("time {found} s in the frame at step {step}, whose first row says {expected} s")]
    TimeChanged {
        /// Step of the frame.
        step: u64,
        /// Time of its first row (s).
        expected: f64,
        /// Time of this row (s).
        found: f64,
    },
    /// More frames than the run writes.
    #[error("more than {max} frames: the run writes {expected}")]
    TooManyFrames {
        /// Frames the run writes.
        expected: u64,
        /// Most frames read.
        max: u64,
    },
    /// A value no run of the scene can produce.
    #[error("{0}")]
    Impossible(String),
    /// A line that is not text, or too long to be a row.
    #[error("{0}")]
    BadLine(LineError),
    /// The system could not read the file.
    #[error("read error: {0}")]
    Io(String),
    /// The frame sink refused the frame that ends here.
    #[error("{0}")]
    Refused(FrameError),
}

impl From<LineError> for Problem {
    fn from(e: LineError) -> Problem {
        match e {
            LineError::Io(message) => Problem::Io(message),
            other => Problem::BadLine(other),
        }
    }
}

/// Column positions found in the header.
struct Layout {
    index: [usize; 9],
    fields: usize,
}

/// One parsed row.
struct Row {
    step: u64,
    time: f64,
    id: u64,
    position: [f64; 3],
    velocity: [f64; 3],
}

/// Reads every frame of `reader` (named `file` in errors) and hands each, complete, to `sink`.
/// Every frame holds `bounds.particles` rows, there are at most `bounds.max_frames` frames, and
/// every value is within `bounds`. Returns the number of frames. On an error the sink may
/// already have received the frames before it; the caller must discard them.
pub fn parse_frames<R: BufRead>(
    mut reader: R,
    file: &str,
    bounds: &OutputBounds,
    header: &TrajectoryHeader,
    sink: &mut dyn FrameSink,
) -> Result<u64, ParseError> {
    let particles = bounds.particles;
    let fail = |line: u64, problem: Problem| ParseError {
        file: file.to_string(),
        line,
        problem,
    };
    let mut line = String::new();
    if !bounds::read_line(&mut reader, &mut line).map_err(|e| fail(1, e.into()))? {
        return Err(fail(1, Problem::Empty));
    }
    let layout = layout(&line).map_err(|p| fail(1, p))?;
    let mut frame = empty_frame(particles);
    let mut previous: Option<(u64, f64)> = None;
    let mut frames = 0u64;
    let mut line_no = 1u64;
    loop {
        let at = line_no + 1;
        if !bounds::read_line(&mut reader, &mut line).map_err(|e| fail(at, e.into()))? {
            break;
        }
        line_no = at;
        if line.trim().is_empty() {
            continue;
        }
        let row = parse_row(&line, &layout).map_err(|p| fail(line_no, p))?;
        let filled = frame.positions.len();
        if filled == 0 {
            check_new_frame(&row, previous, frames, bounds).map_err(|p| fail(line_no, p))?;
        } else if row.step != frame.step {
            return Err(fail(
                line_no,
                Problem::WrongCount {
                    step: frame.step,
                    found: filled,
                    expected: particles,
                },
            ));
        } else if row.time != frame.time {
            return Err(fail(
                line_no,
                Problem::TimeChanged {
                    step: frame.step,
                    expected: frame.time,
                    found: row.time,
                },
            ));
        }
        if row.id != filled as u64 {
            return Err(fail(
                line_no,
                Problem::UnexpectedId {
                    found: row.id,
                    expected: filled as u64,
                    particles,
                },
            ));
        }
        // YADE does not wrap: a periodic position is checked once wrapped into the cell.
        let position = wrap(row.position, &header.geometry);
        if let Some(problem) = bounds.check(filled, position, row.velocity) {
            return Err(fail(line_no, Problem::Impossible(problem)));
        }
        frame.step = row.step;
        frame.time = row.time;
        frame.positions.push(position);
        frame.velocities.push(row.velocity);
        if frame.positions.len() == particles {
            sink.frame(header, &frame)
                .map_err(|e| fail(line_no, Problem::Refused(e)))?;
            frames += 1;
            previous = Some((frame.step, frame.time));
            frame.positions.clear();
            frame.velocities.clear();
        }
    }
    if !frame.positions.is_empty() {
        return Err(fail(
            line_no,
            Problem::Truncated {
                step: frame.step,
                found: frame.positions.len(),
                expected: particles,
            },
        ));
    }
    Ok(frames)
}

/// The first row of a frame must come after the previous frame, and within the frame count.
fn check_new_frame(
    row: &Row,
    previous: Option<(u64, f64)>,
    frames: u64,
    bounds: &OutputBounds,
) -> Result<(), Problem> {
    if frames >= bounds.max_frames {
        return Err(Problem::TooManyFrames {
            expected: bounds.frames,
            max: bounds.max_frames,
        });
    }
    match previous {
        Some((step, time)) if row.step <= step || row.time <= time => Err(Problem::NotIncreasing {
            step: row.step,
            time: row.time,
            previous_step: step,
            previous_time: time,
        }),
        _ => Ok(()),
    }
}

fn empty_frame(particles: usize) -> Frame {
    Frame {
        step: 0,
        time: 0.0,
        positions: Vec::with_capacity(particles),
        velocities: Vec::with_capacity(particles),
    }
}

fn layout(header: &str) -> Result<Layout, Problem> {
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut index = [0; 9];
    for (slot, column) in index.iter_mut().zip(COLUMNS) {
        *slot = names
            .iter()
            .position(|n| *n == column)
            .ok_or(Problem::MissingColumn(column))?;
    }
    Ok(Layout {
        index,
        fields: names.len(),
    })
}

fn parse_row(line: &str, layout: &Layout) -> Result<Row, Problem> {
    let fields: Vec<&str> = line.split(',').map(str::trim).collect();
    if fields.len() != layout.fields {
        return Err(Problem::FieldCount {
            found: fields.len(),
            expected: layout.fields,
        });
    }
    let number = |k: usize| -> Result<f64, Problem> {
        let value = fields[layout.index[k]];
        match value.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(Problem::NotNumeric {
                column: COLUMNS[k],
                value: value.chars().take(40).collect(),
            }),
        }
    };
    let integer = |k: usize| -> Result<u64, Problem> {
        let value = fields[layout.index[k]];
        value.parse::<u64>().map_err(|_| Problem::NotNumeric {
            column: COLUMNS[k],
            value: value.chars().take(40).collect(),
        })
    };
    Ok(Row {
        step: integer(0)?,
        time: number(1)?,
        id: integer(2)?,
        position: [number(3)?, number(4)?, number(5)?],
        velocity: [number(6)?, number(7)?, number(8)?],
    })
}

/// x, y wrapped into [0, L) in a periodic cell; unchanged in a circular one.
fn wrap(p: [f64; 3], geometry: &Geometry) -> [f64; 3] {
    match *geometry {
        Geometry::Circular { .. } => p,
        Geometry::Periodic { lx, ly } => [wrap_into(p[0], lx), wrap_into(p[1], ly), p[2]],
    }
}

fn wrap_into(x: f64, period: f64) -> f64 {
    let w = x - period * (x / period).floor();
    // Rounding can land a tiny negative x exactly on `period`.
    if w >= period {
        0.0
    } else {
        w
    }
}
