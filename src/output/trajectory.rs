//! Trajectory files of `bilayer run --trajectory`: run 0's camera frames as CSV
//! (`trajectory.csv`, for pandas or gnuplot), as a LAMMPS/LIGGGHTS text dump
//! (`trajectory.lammpstrj`, which OVITO opens) and as a VTK series (`trajectory.pvd` indexing
//! one `trajectory_vtu/frame_NNNNNN.vtu` per frame, which ParaView opens with the simulated
//! time as its time axis). Every value is written in Rust's shortest round-trip form, so a
//! reader gets back exactly the numbers the code produced.

use crate::scene::Geometry;
use crate::trajectory::{Frame, FrameError, FrameSink, TrajectoryHeader};
use serde::Serialize;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A format of `--trajectory`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum TrajectoryFormat {
    /// trajectory.csv: one row per particle and frame.
    Csv,
    /// trajectory.lammpstrj: LAMMPS-style text dump (OVITO, VMD).
    Lammps,
    /// trajectory.pvd + trajectory_vtu/frame_NNNNNN.vtu: a VTK series (ParaView).
    Vtk,
}

/// The file of the CSV trajectory.
pub const TRAJECTORY_CSV: &str = "trajectory.csv";
/// The file of the LAMMPS-style dump.
pub const TRAJECTORY_LAMMPS: &str = "trajectory.lammpstrj";
/// The index of the VTK series.
pub const TRAJECTORY_PVD: &str = "trajectory.pvd";
/// The directory of the VTK series' frames (only `frame_NNNNNN.vtu` files).
pub const TRAJECTORY_VTU_DIR: &str = "trajectory_vtu";

impl TrajectoryFormat {
    /// The file (or index file) this format writes into the result directory.
    pub fn file_name(self) -> &'static str {
        match self {
            TrajectoryFormat::Csv => TRAJECTORY_CSV,
            TrajectoryFormat::Lammps => TRAJECTORY_LAMMPS,
            TrajectoryFormat::Vtk => TRAJECTORY_PVD,
        }
    }
}

/// Whether `name` is a frame file of the VTK series, `frame_<digits>.vtu`.
pub fn is_vtu_frame_name(name: &str) -> bool {
    name.strip_prefix("frame_")
        .and_then(|n| n.strip_suffix(".vtu"))
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Radii (m) of a lower sphere and of the tracer: the particle sizes a visualiser draws.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Radii {
    /// Radius of a lower-layer sphere (m).
    pub lower: f64,
    /// Radius of the tracer (m).
    pub tracer: f64,
}

impl Radii {
    /// The radii of a scene's species.
    pub fn of(scene: &crate::scene::Scene) -> Radii {
        Radii {
            lower: scene.species.lower.radius(),
            tracer: scene.species.tracer.radius(),
        }
    }

    fn of_particle(&self, header: &TrajectoryHeader, id: usize) -> f64 {
        if id < header.n_lower {
            self.lower
        } else {
            self.tracer
        }
    }
}

/// One row of trajectory.csv; the header is these field names.
#[derive(Serialize)]
struct CsvRow {
    time_s: f64,
    step: u64,
    id: usize,
    species: &'static str,
    x_m: f64,
    y_m: f64,
    z_m: f64,
    vx_m_s: f64,
    vy_m_s: f64,
    vz_m_s: f64,
}

/// A frame sink writing every particle of every frame as CSV rows
/// `time_s,step,id,species,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s` (pandas/gnuplot-ready; id from
/// 0, lower spheres first, species `lower` or `tracer`).
pub struct TrajectoryCsv<W: Write> {
    out: csv::Writer<W>,
    rows: u64,
    error: Option<csv::Error>,
}

impl<W: Write> TrajectoryCsv<W> {
    /// A writer into `out`; the header line comes with the first frame, or at
    /// [`TrajectoryCsv::finish`] for a run without frames.
    pub fn new(out: W) -> std::io::Result<Self> {
        Ok(TrajectoryCsv {
            out: csv::Writer::from_writer(out),
            rows: 0,
            error: None,
        })
    }

    /// Flushes and reports the first write error, if any.
    pub fn finish(mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(std::io::Error::other(e));
        }
        if self.rows == 0 {
            // No frame: still the header, so that the file says what it would hold.
            self.out
                .write_record([
                    "time_s", "step", "id", "species", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s",
                    "vz_m_s",
                ])
                .map_err(std::io::Error::other)?;
        }
        self.out.flush()
    }
}

impl<W: Write> FrameSink for TrajectoryCsv<W> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        // A write error is kept and reported by `finish`; the run itself goes on.
        if self.error.is_some() {
            return Ok(());
        }
        for (id, (x, v)) in frame.positions.iter().zip(&frame.velocities).enumerate() {
            let row = CsvRow {
                time_s: frame.time,
                step: frame.step,
                id,
                species: if id < header.n_lower {
                    "lower"
                } else {
                    "tracer"
                },
                x_m: x[0],
                y_m: x[1],
                z_m: x[2],
                vx_m_s: v[0],
                vy_m_s: v[1],
                vz_m_s: v[2],
            };
            if let Err(e) = self.out.serialize(row) {
                self.error = Some(e);
                return Ok(());
            }
            self.rows += 1;
        }
        Ok(())
    }
}

/// A frame sink writing a LAMMPS/LIGGGHTS-style text dump: per frame `ITEM: TIMESTEP`,
/// `ITEM: NUMBER OF ATOMS`, `ITEM: BOX BOUNDS` (x and y: the cell, `pp` when periodic, `ff`
/// for a circular cell's bounding square; z: the particles' extent) and
/// `ITEM: ATOMS id type x y z vx vy vz radius` with id from 1 (lower spheres first, the tracer
/// last), type 1 lower, 2 tracer; SI units (m, m/s).
pub struct TrajectoryLammps<W: Write> {
    out: W,
    radii: Radii,
    error: Option<std::io::Error>,
}

impl<W: Write> TrajectoryLammps<W> {
    /// A dump writer into `out` for particles of these radii.
    pub fn new(out: W, radii: Radii) -> Self {
        TrajectoryLammps {
            out,
            radii,
            error: None,
        }
    }

    /// Flushes and reports the first write error, if any.
    pub fn finish(mut self) -> std::io::Result<()> {
        match self.error.take() {
            Some(e) => Err(e),
            None => self.out.flush(),
        }
    }

    fn write_frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> std::io::Result<()> {
        let out = &mut self.out;
        let n = frame.positions.len();
        writeln!(out, "ITEM: TIMESTEP\n{}", frame.step)?;
        writeln!(out, "ITEM: NUMBER OF ATOMS\n{n}")?;
        let (zlo, zhi) = z_extent(header, frame, &self.radii);
        match header.geometry {
            Geometry::Circular { radius, .. } => {
                writeln!(out, "ITEM: BOX BOUNDS ff ff ff")?;
                writeln!(out, "{} {radius}\n{} {radius}", -radius, -radius)?;
            }
            Geometry::Periodic { lx, ly } => {
                writeln!(out, "ITEM: BOX BOUNDS pp pp ff")?;
                writeln!(out, "0 {lx}\n0 {ly}")?;
            }
        }
        writeln!(out, "{zlo} {zhi}")?;
        writeln!(out, "ITEM: ATOMS id type x y z vx vy vz radius")?;
        for (id, (x, v)) in frame.positions.iter().zip(&frame.velocities).enumerate() {
            let kind = if id < header.n_lower { 1 } else { 2 };
            writeln!(
                out,
                "{} {kind} {} {} {} {} {} {} {}",
                id + 1,
                x[0],
                x[1],
                x[2],
                v[0],
                v[1],
                v[2],
                self.radii.of_particle(header, id)
            )?;
        }
        Ok(())
    }
}

/// Lowest bottom and highest top of the frame's spheres (m); (0, 0) without particles.
fn z_extent(header: &TrajectoryHeader, frame: &Frame, radii: &Radii) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for (id, x) in frame.positions.iter().enumerate() {
        let r = radii.of_particle(header, id);
        lo = lo.min(x[2] - r);
        hi = hi.max(x[2] + r);
    }
    if lo <= hi {
        (lo, hi)
    } else {
        (0.0, 0.0)
    }
}

impl<W: Write> FrameSink for TrajectoryLammps<W> {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        if self.error.is_none() {
            if let Err(e) = self.write_frame(header, frame) {
                self.error = Some(e);
            }
        }
        Ok(())
    }
}

/// A frame sink writing a VTK series for ParaView: one ASCII UnstructuredGrid
/// (`trajectory_vtu/frame_NNNNNN.vtu`, particles as vertex cells with point data `id`,
/// `type` (1 lower, 2 tracer), `radius` (m) and `velocity` (m/s); points in m) per frame and,
/// at [`TrajectoryVtk::finish`], the index `trajectory.pvd` giving each frame's simulated time
/// (s).
pub struct TrajectoryVtk {
    dir: PathBuf,
    radii: Radii,
    /// (time s, file name relative to the result directory) of each frame written.
    frames: Vec<(f64, String)>,
    error: Option<std::io::Error>,
}

impl TrajectoryVtk {
    /// A series written into `result_dir` (the frames into its `trajectory_vtu/`, created
    /// now).
    pub fn new(result_dir: &Path, radii: Radii) -> std::io::Result<Self> {
        crate::files::ensure_dir(&result_dir.join(TRAJECTORY_VTU_DIR))?;
        Ok(TrajectoryVtk {
            dir: result_dir.to_path_buf(),
            radii,
            frames: Vec::new(),
            error: None,
        })
    }

    /// Writes the index and reports the first write error, if any.
    pub fn finish(mut self) -> std::io::Result<()> {
        if let Some(e) = self.error.take() {
            return Err(e);
        }
        let mut pvd = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n  \
             <Collection>\n",
        );
        for (time, file) in &self.frames {
            pvd.push_str(&format!(
                "    <DataSet timestep=\"{time}\" part=\"0\" file=\"{file}\"/>\n"
            ));
        }
        pvd.push_str("  </Collection>\n</VTKFile>\n");
        super::write_atomic(&self.dir.join(TRAJECTORY_PVD), pvd.as_bytes())
    }

    fn write_frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> std::io::Result<()> {
        let name = format!("{TRAJECTORY_VTU_DIR}/frame_{:06}.vtu", self.frames.len());
        let mut out = BufWriter::new(create(&self.dir.join(&name))?);
        let n = frame.positions.len();
        writeln!(
            out,
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" \
             byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"{n}\" \
             NumberOfCells=\"{n}\">"
        )?;
        writeln!(out, "<PointData Scalars=\"radius\" Vectors=\"velocity\">")?;
        let array = |out: &mut BufWriter<File>, kind: &str, name: &str, comps: usize| {
            writeln!(
                out,
                "<DataArray type=\"{kind}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" \
                 format=\"ascii\">"
            )
        };
        array(&mut out, "Int64", "id", 1)?;
        for id in 0..n {
            write!(out, "{} ", id + 1)?;
        }
        writeln!(out, "\n</DataArray>")?;
        array(&mut out, "Int32", "type", 1)?;
        for id in 0..n {
            write!(out, "{} ", if id < header.n_lower { 1 } else { 2 })?;
        }
        writeln!(out, "\n</DataArray>")?;
        array(&mut out, "Float64", "radius", 1)?;
        for id in 0..n {
            write!(out, "{} ", self.radii.of_particle(header, id))?;
        }
        writeln!(out, "\n</DataArray>")?;
        array(&mut out, "Float64", "velocity", 3)?;
        for v in &frame.velocities {
            write!(out, "{} {} {} ", v[0], v[1], v[2])?;
        }
        writeln!(out, "\n</DataArray>\n</PointData>\n<Points>")?;
        array(&mut out, "Float64", "position", 3)?;
        for x in &frame.positions {
            write!(out, "{} {} {} ", x[0], x[1], x[2])?;
        }
        writeln!(out, "\n</DataArray>\n</Points>\n<Cells>")?;
        array(&mut out, "Int64", "connectivity", 1)?;
        for id in 0..n {
            write!(out, "{id} ")?;
        }
        writeln!(out, "\n</DataArray>")?;
        array(&mut out, "Int64", "offsets", 1)?;
        for id in 0..n {
            write!(out, "{} ", id + 1)?;
        }
        writeln!(out, "\n</DataArray>")?;
        array(&mut out, "UInt8", "types", 1)?;
        for _ in 0..n {
            write!(out, "1 ")?; // VTK_VERTEX
        }
        writeln!(
            out,
            "\n</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>"
        )?;
        out.flush()?;
        self.frames.push((frame.time, name));
        Ok(())
    }
}

impl FrameSink for TrajectoryVtk {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        if self.error.is_none() {
            if let Err(e) = self.write_frame(header, frame) {
                self.error = Some(e);
            }
        }
        Ok(())
    }
}

/// Creates (or truncates) the trajectory file `path`, never through a symbolic link.
fn create(path: &Path) -> std::io::Result<File> {
    crate::files::open_for_write(path, crate::files::WriteMode::Truncate)
}

/// The trajectory files of one run, in each format asked for; a frame sink feeding all.
pub struct TrajectoryFiles {
    csv: Option<TrajectoryCsv<BufWriter<File>>>,
    lammps: Option<TrajectoryLammps<BufWriter<File>>>,
    vtk: Option<TrajectoryVtk>,
}

impl TrajectoryFiles {
    /// Creates the files of `formats` in `dir` (a staged result directory).
    pub fn create(dir: &Path, formats: &[TrajectoryFormat], radii: Radii) -> std::io::Result<Self> {
        let open = |name: &str| -> std::io::Result<BufWriter<File>> {
            Ok(BufWriter::new(create(&dir.join(name))?))
        };
        Ok(TrajectoryFiles {
            csv: match formats.contains(&TrajectoryFormat::Csv) {
                true => Some(TrajectoryCsv::new(open(TRAJECTORY_CSV)?)?),
                false => None,
            },
            lammps: match formats.contains(&TrajectoryFormat::Lammps) {
                true => Some(TrajectoryLammps::new(open(TRAJECTORY_LAMMPS)?, radii)),
                false => None,
            },
            vtk: match formats.contains(&TrajectoryFormat::Vtk) {
                true => Some(TrajectoryVtk::new(dir, radii)?),
                false => None,
            },
        })
    }

    /// Flushes every file (and writes the VTK index); the first error, if any.
    pub fn finish(self) -> std::io::Result<()> {
        if let Some(csv) = self.csv {
            csv.finish()?;
        }
        if let Some(lammps) = self.lammps {
            lammps.finish()?;
        }
        if let Some(vtk) = self.vtk {
            vtk.finish()?;
        }
        Ok(())
    }
}

impl FrameSink for TrajectoryFiles {
    fn frame(&mut self, header: &TrajectoryHeader, frame: &Frame) -> Result<(), FrameError> {
        if let Some(csv) = &mut self.csv {
            csv.frame(header, frame)?;
        }
        if let Some(lammps) = &mut self.lammps {
            lammps.frame(header, frame)?;
        }
        if let Some(vtk) = &mut self.vtk {
            vtk.frame(header, frame)?;
        }
        Ok(())
    }
}
