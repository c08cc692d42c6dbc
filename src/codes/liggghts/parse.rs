//! Streaming parser of LIGGGHTS/LAMMPS `dump custom` text.
//!
//! A frame is nine header lines (`ITEM: TIMESTEP`, the step, `ITEM: NUMBER OF ATOMS`, the
//! count, `ITEM: BOX BOUNDS ...`, three bound lines, `ITEM: ATOMS <columns>`) and one line per
//! atom. The `ITEM: ATOMS` line is the schema: columns may come in any order, extra columns
//! are ignored, a trailing space is allowed. Atoms are put in id order (id k -> particle k - 1).
//! Positions are taken as written (wrapped in a periodic box); unwrapping is the statistics'
//! job. Every error names the file and line.
//!
//! The dump is untrusted: the atom count must be the one the caller expects (checked before
//! anything is allocated), lines are of bounded length, time steps must increase, values must
//! be finite numbers, and [`read_dump`] also bounds the frame count and every position and
//! velocity by what the scene allows ([`OutputBounds`]).

use crate::codes::bounds::{self, LineError, OutputBounds};
use crate::codes::error::CodeError;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use std::io::BufRead;
use std::path::Path;

/// The columns a frame must have, in the order they are stored.
const REQUIRED: [&str; 7] = ["id", "x", "y", "z", "vx", "vy", "vz"];

/// A malformed dump: where, and what is wrong (the dump's own text it quotes made printable).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}:{line}: {}", crate::files::printable(&kind.to_string()))]
pub struct DumpError {
    /// The dump file.
    pub path: String,
    /// 1-based line number (the line after the last one for an early end of file).
    pub line: usize,
    /// What is wrong.
    pub kind: DumpErrorKind,
}

impl From<DumpError> for CodeError {
    fn from(e: DumpError) -> CodeError {
        CodeError::Malformed(Box::new(e))
    }
}

/// What is wrong with a dump line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DumpErrorKind {
    /// The file ended inside a frame.
    #[error("the file ends inside a frame (expected {expected}): the last frame is truncated")]
    Truncated {
        /// What the next line should have been.
        expected: String,
    },
    /// A header line is not the `ITEM:` line that belongs there.
    #[error("expected `{expected}`, found `{found}`")]
    UnexpectedLine {
        /// The expected item.
        expected: &'static str,
        /// The line found.
        found: String,
    },
    /// The `ITEM: ATOMS` header lacks a needed column.
    #[error("the ITEM: ATOMS header `{header}` has no `{column}` column")]
    MissingColumn {
        /// The missing column.
        column: String,
        /// The header line.
        header: String,
    },
    /// A value is not a finite number.
    #[error("column `{column}`: `{value}` is not a number")]
    NotANumber {
        /// Column (or header field) the value belongs to.
        column: String,
        /// The text found.
        value: String,
    },
    /// An atom line has another number of fields than the header names.
    #[error("{found} fields, the ITEM: ATOMS header names {expected}")]
    FieldCount {
        /// Columns of the header.
        expected: usize,
        /// Fields of the line.
        found: usize,
    },
    /// A frame holds another number of atoms than the run has (refused before reading them).
    #[error("frame has {found} atoms, the run has {expected}")]
    WrongAtomCount {
        /// Atoms of the run.
        expected: usize,
        /// Atoms the frame claims (as written).
        found: String,
    },
    /// A time step not after the previous frame's.
    #[error("time step {found} does not follow step {previous}: time must increase")]
    StepNotIncreasing {
        /// The previous frame's step.
        previous: u64,
        /// This frame's step.
        found: u64,
    },
    /// More frames than the run can write.
    #[error("more than {max} frames, more than the run writes")]
    TooManyFrames {
        /// Most frames read.
        max: u64,
    },
    /// A value no run of the scene can produce.
    #[error("{0}")]
    Impossible(String),
    /// A line that is not text, or too long to be a dump line.
    #[error("{0}")]
    BadLine(LineError),
    /// An atom id outside 1..=N.
    #[error("atom id {id} is outside 1..={n}")]
    IdOutOfRange {
        /// The id found.
        id: u64,
        /// Atoms of the frame.
        n: usize,
    },
    /// An atom id seen twice in one frame.
    #[error("atom id {id} appears twice in one frame")]
    DuplicateId {
        /// The id.
        id: u64,
    },
    /// The file could not be read.
    #[error("read error: {0}")]
    Io(String),
    /// The frame sink refused the frame that ends here.
    #[error("{0}")]
    Refused(FrameError),
}

/// One parsed frame: atoms in id order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DumpFrame {
    /// Time step number.
    pub step: u64,
    /// Box bounds [lo, hi] per axis (m).
    pub box_bounds: [[f64; 2]; 3],
    /// Positions (m), index id - 1.
    pub positions: Vec<[f64; 3]>,
    /// Velocities (m/s), index id - 1.
    pub velocities: Vec<[f64; 3]>,
    /// Values of the reader's extra columns, `extra_columns` per atom, atoms in id order.
    pub extra: Vec<f64>,
}

/// Reads frames one at a time from a `dump custom` stream.
pub struct DumpReader<R: BufRead> {
    input: R,
    path: String,
    line_no: usize,
    buf: String,
    atoms: usize,
    max_frames: u64,
    frames: u64,
    previous_step: Option<u64>,
    /// Line of each atom in the current frame (0: not seen yet), index id - 1.
    atom_lines: Vec<usize>,
    extra_columns: Vec<String>,
}

impl<R: BufRead> DumpReader<R> {
    /// A reader of `input` whose every frame holds `atoms` atoms; `path` names it in errors.
    pub fn new(input: R, path: &str, atoms: usize) -> Self {
        DumpReader {
            input,
            path: path.to_string(),
            line_no: 0,
            buf: String::new(),
            atoms,
            max_frames: u64::MAX,
            frames: 0,
            previous_step: None,
            atom_lines: Vec::new(),
            extra_columns: Vec::new(),
        }
    }

    /// Refuses a frame beyond the first `max` (before reading it).
    pub fn with_max_frames(mut self, max: u64) -> Self {
        self.max_frames = max;
        self
    }

    /// The 1-based line of atom `index` (id - 1) in the frame last read (0 if none).
    pub fn line_of_atom(&self, index: usize) -> usize {
        self.atom_lines.get(index).copied().unwrap_or(0)
    }

    /// Also reads these columns (e.g. `fx`, `omegax`) into [`DumpFrame::extra`]; a frame
    /// without one of them is an error.
    pub fn with_extra_columns(mut self, columns: &[&str]) -> Self {
        self.extra_columns = columns.iter().map(|c| c.to_string()).collect();
        self
    }

    /// Reads the next frame into `frame` (buffers reused). Ok(false) at a clean end of file.
    pub fn read_frame(&mut self, frame: &mut DumpFrame) -> Result<bool, DumpError> {
        if !self.next_line()? {
            return Ok(false);
        }
        if self.frames >= self.max_frames {
            return Err(self.error(DumpErrorKind::TooManyFrames {
                max: self.max_frames,
            }));
        }
        self.expect_item("ITEM: TIMESTEP")?;
        frame.step = self.number_line("the time step")?;
        if let Some(previous) = self.previous_step.filter(|&p| frame.step <= p) {
            return Err(self.error(DumpErrorKind::StepNotIncreasing {
                previous,
                found: frame.step,
            }));
        }
        self.previous_step = Some(frame.step);
        self.required_line("ITEM: NUMBER OF ATOMS")?;
        self.expect_item("ITEM: NUMBER OF ATOMS")?;
        self.required_line("the number of atoms")?;
        let count = self.atoms;
        if self.buf.trim().parse::<usize>() != Ok(count) {
            return Err(self.error(DumpErrorKind::WrongAtomCount {
                expected: count,
                found: self.buf.trim().chars().take(40).collect(),
            }));
        }
        self.required_line("ITEM: BOX BOUNDS")?;
        self.expect_item("ITEM: BOX BOUNDS")?;
        for axis in 0..3 {
            frame.box_bounds[axis] = self.bounds_line()?;
        }
        self.required_line("ITEM: ATOMS")?;
        self.expect_item("ITEM: ATOMS")?;
        let schema = self.schema()?;
        frame.positions.clear();
        frame.positions.resize(count, [0.0; 3]);
        frame.velocities.clear();
        frame.velocities.resize(count, [0.0; 3]);
        frame.extra.clear();
        frame.extra.resize(count * self.extra_columns.len(), 0.0);
        self.atom_lines.clear();
        self.atom_lines.resize(count, 0);
        for read in 0..count {
            let what = format!("atom line {} of {count}", read + 1);
            if !self.next_line()? {
                return Err(self.error(DumpErrorKind::Truncated { expected: what }));
            }
            self.atom_line(&schema, frame)?;
        }
        self.frames += 1;
        Ok(true)
    }

    fn error(&self, kind: DumpErrorKind) -> DumpError {
        DumpError {
            path: self.path.clone(),
            line: self.line_no,
            kind,
        }
    }

    /// Reads a line into the buffer; false at end of file.
    fn next_line(&mut self) -> Result<bool, DumpError> {
        self.line_no += 1;
        bounds::read_line(&mut self.input, &mut self.buf).map_err(|e| match e {
            LineError::Io(message) => self.error(DumpErrorKind::Io(message)),
            other => self.error(DumpErrorKind::BadLine(other)),
        })
    }

    fn required_line(&mut self, expected: &str) -> Result<(), DumpError> {
        if self.next_line()? {
            Ok(())
        } else {
            Err(self.error(DumpErrorKind::Truncated {
                expected: format!("`{expected}`"),
            }))
        }
    }

    fn expect_item(&self, expected: &'static str) -> Result<(), DumpError> {
        if self.buf.trim_start().starts_with(expected) {
            Ok(())
        } else {
            Err(self.error(DumpErrorKind::UnexpectedLine {
                expected,
                found: self.buf.trim_end().chars().take(80).collect(),
            }))
        }
    }

    fn number_line<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, DumpError> {
        self.required_line(what)?;
        let text = self.buf.trim();
        text.parse().map_err(|_| {
            self.error(DumpErrorKind::NotANumber {
                column: what.to_string(),
                value: text.to_string(),
            })
        })
    }

    fn bounds_line(&mut self) -> Result<[f64; 2], DumpError> {
        self.required_line("a box bounds line")?;
        let mut fields = self.buf.split_whitespace();
        let mut bound = [0.0; 2];
        for (slot, name) in bound.iter_mut().zip(["box lo", "box hi"]) {
            let text = fields.next().unwrap_or("");
            *slot = parse_field(text, name).map_err(|k| self.error(k))?;
        }
        Ok(bound)
    }

    /// Where the columns are in the `ITEM: ATOMS` line.
    fn schema(&self) -> Result<Schema, DumpError> {
        let header = self.buf.trim();
        let names: Vec<&str> = header
            .strip_prefix("ITEM: ATOMS")
            .unwrap_or_default()
            .split_whitespace()
            .collect();
        let find = |column: &str| {
            names.iter().position(|n| *n == column).ok_or_else(|| {
                self.error(DumpErrorKind::MissingColumn {
                    column: column.to_string(),
                    header: header.to_string(),
                })
            })
        };
        let mut required = [0; 7];
        for (slot, column) in required.iter_mut().zip(REQUIRED) {
            *slot = find(column)?;
        }
        let extra = self
            .extra_columns
            .iter()
            .map(|c| find(c))
            .collect::<Result<_, _>>()?;
        Ok(Schema {
            required,
            extra,
            width: names.len(),
        })
    }

    fn atom_line(&mut self, schema: &Schema, frame: &mut DumpFrame) -> Result<(), DumpError> {
        let index = &schema.required;
        let fields: Vec<&str> = self.buf.split_whitespace().collect();
        if fields.len() != schema.width {
            return Err(self.error(DumpErrorKind::FieldCount {
                expected: schema.width,
                found: fields.len(),
            }));
        }
        let id: u64 = fields[index[0]].parse().map_err(|_| {
            self.error(DumpErrorKind::NotANumber {
                column: "id".into(),
                value: fields[index[0]].into(),
            })
        })?;
        let n = frame.positions.len();
        let slot = match usize::try_from(id) {
            Ok(k) if (1..=n).contains(&k) => k - 1,
            _ => return Err(self.error(DumpErrorKind::IdOutOfRange { id, n })),
        };
        if std::mem::replace(&mut self.atom_lines[slot], self.line_no) != 0 {
            return Err(self.error(DumpErrorKind::DuplicateId { id }));
        }
        let mut values = [0.0; 6];
        for (k, value) in values.iter_mut().enumerate() {
            *value =
                parse_field(fields[index[k + 1]], REQUIRED[k + 1]).map_err(|e| self.error(e))?;
        }
        frame.positions[slot] = [values[0], values[1], values[2]];
        frame.velocities[slot] = [values[3], values[4], values[5]];
        let k = schema.extra.len();
        for (j, &field) in schema.extra.iter().enumerate() {
            frame.extra[slot * k + j] =
                parse_field(fields[field], &self.extra_columns[j]).map_err(|e| self.error(e))?;
        }
        Ok(())
    }
}

/// Field positions of a frame's columns.
struct Schema {
    /// Index of each of [`REQUIRED`].
    required: [usize; 7],
    /// Index of each extra column.
    extra: Vec<usize>,
    /// Number of fields per atom line.
    width: usize,
}

fn parse_field(text: &str, column: &str) -> Result<f64, DumpErrorKind> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(DumpErrorKind::NotANumber {
            column: column.to_string(),
            value: text.to_string(),
        }),
    }
}

/// Streams the dump at `path` into `sink` as trajectory frames (time = step * dt, dt in s),
/// applying `adjust` to each frame first (e.g. plate frame -> lab frame). Every frame must hold
/// `bounds.particles` atoms, there may be at most `bounds.max_frames` frames, and every
/// position and velocity (after `adjust`) must be within `bounds`. Returns the number of frames
/// delivered.
pub fn read_dump(
    path: &Path,
    bounds: &OutputBounds,
    header: &TrajectoryHeader,
    dt: f64,
    mut adjust: impl FnMut(&mut Frame),
    sink: &mut impl FrameSink,
) -> Result<u64, DumpError> {
    let name = path.display().to_string();
    let file = std::fs::File::open(path).map_err(|e| DumpError {
        path: name.clone(),
        line: 0,
        kind: DumpErrorKind::Io(e.to_string()),
    })?;
    let mut reader = DumpReader::new(std::io::BufReader::new(file), &name, bounds.particles)
        .with_max_frames(bounds.max_frames);
    let mut parsed = DumpFrame::default();
    let mut frame = Frame {
        step: 0,
        time: 0.0,
        positions: Vec::new(),
        velocities: Vec::new(),
    };
    let mut count = 0;
    while reader.read_frame(&mut parsed)? {
        frame.step = parsed.step;
        frame.time = parsed.step as f64 * dt;
        std::mem::swap(&mut frame.positions, &mut parsed.positions);
        std::mem::swap(&mut frame.velocities, &mut parsed.velocities);
        adjust(&mut frame);
        let particles = frame.positions.iter().zip(&frame.velocities).enumerate();
        for (i, (&p, &v)) in particles {
            if let Some(problem) = bounds.check(i, p, v) {
                return Err(DumpError {
                    path: name,
                    line: reader.line_of_atom(i),
                    kind: DumpErrorKind::Impossible(problem),
                });
            }
        }
        if let Err(refused) = sink.frame(header, &frame) {
            return Err(DumpError {
                line: reader.line_of_atom(frame.positions.len().saturating_sub(1)),
                path: name,
                kind: DumpErrorKind::Refused(refused),
            });
        }
        count += 1;
    }
    Ok(count)
}
