//! `--trajectory` files read back: the LAMMPS-style dump by the LIGGGHTS dump parser, the VTK
//! series by its index and arrays, the CSV by the csv crate; every value exactly as written.

use crate::support::run_tiny;
use bilayer::codes::liggghts::{DumpFrame, DumpReader};
use bilayer::output::{Radii, TrajectoryCsv, TrajectoryLammps, TrajectoryVtk};
use bilayer::scene::Geometry;
use bilayer::trajectory::{Frame, FrameSink, TrajectoryHeader};
use proptest::prelude::*;

const RADII: Radii = Radii {
    lower: 0.0016,
    tracer: 0.00238,
};

fn frames_strategy() -> impl Strategy<Value = (TrajectoryHeader, Vec<Frame>)> {
    let geometry = prop_oneof![
        (0.005f64..0.05).prop_map(|radius| Geometry::Circular {
            radius,
            side_faces: None
        }),
        (0.005f64..0.05, 0.005f64..0.05).prop_map(|(lx, ly)| Geometry::Periodic { lx, ly }),
    ];
    (geometry, 0usize..6, 1usize..4).prop_flat_map(|(geometry, n_lower, n_frames)| {
        let n = n_lower + 1;
        let vec3 = || prop::array::uniform3(-1.0f64..1.0);
        let frame = (
            prop::collection::vec(vec3(), n),
            prop::collection::vec(vec3(), n),
        );
        (
            Just(TrajectoryHeader {
                n_lower,
                frame_interval: 1.0 / 955.0,
                geometry: geometry.clone(),
            }),
            prop::collection::vec(frame, n_frames).prop_map(|frames| {
                frames
                    .into_iter()
                    .enumerate()
                    .map(|(k, (positions, velocities))| Frame {
                        step: 52 * k as u64 + 7,
                        time: (52 * k as u64 + 7) as f64 * 2e-5 / 25.0,
                        positions,
                        velocities,
                    })
                    .collect()
            }),
        )
    })
}

fn radius(header: &TrajectoryHeader, id: usize) -> f64 {
    if id < header.n_lower {
        RADII.lower
    } else {
        RADII.tracer
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn the_lammps_dump_parses_back_to_the_frames((header, frames) in frames_strategy()) {
        let mut bytes = Vec::new();
        let mut dump = TrajectoryLammps::new(&mut bytes, RADII);
        for frame in &frames {
            dump.frame(&header, frame).unwrap();
        }
        dump.finish().unwrap();
        let n = header.n_lower + 1;
        let mut reader = DumpReader::new(&bytes[..], "trajectory.lammpstrj", n)
            .with_extra_columns(&["type", "radius"]);
        let mut parsed = DumpFrame::default();
        for frame in &frames {
            prop_assert!(reader.read_frame(&mut parsed).unwrap());
            prop_assert_eq!(parsed.step, frame.step);
            prop_assert_eq!(&parsed.positions, &frame.positions);
            prop_assert_eq!(&parsed.velocities, &frame.velocities);
            for id in 0..n {
                let kind = if id < header.n_lower { 1.0 } else { 2.0 };
                prop_assert_eq!(parsed.extra[2 * id], kind);
                prop_assert_eq!(parsed.extra[2 * id + 1], radius(&header, id));
            }
            let [x, y, z] = parsed.box_bounds;
            match header.geometry {
                Geometry::Circular { radius, .. } => {
                    prop_assert_eq!(x, [-radius, radius]);
                    prop_assert_eq!(y, [-radius, radius]);
                }
                Geometry::Periodic { lx, ly } => {
                    prop_assert_eq!(x, [0.0, lx]);
                    prop_assert_eq!(y, [0.0, ly]);
                }
            }
            for (id, p) in frame.positions.iter().enumerate() {
                prop_assert!(z[0] <= p[2] - radius(&header, id));
                prop_assert!(z[1] >= p[2] + radius(&header, id));
            }
        }
        prop_assert!(!reader.read_frame(&mut parsed).unwrap(), "a frame too many");
    }

    #[test]
    fn the_csv_parses_back_to_the_frames((header, frames) in frames_strategy()) {
        let mut bytes = Vec::new();
        let mut csv = TrajectoryCsv::new(&mut bytes).unwrap();
        for frame in &frames {
            csv.frame(&header, frame).unwrap();
        }
        csv.finish().unwrap();
        let mut reader = csv::Reader::from_reader(&bytes[..]);
        prop_assert_eq!(
            reader.headers().unwrap().iter().collect::<Vec<_>>(),
            ["time_s", "step", "id", "species", "x_m", "y_m", "z_m", "vx_m_s", "vy_m_s", "vz_m_s"]
        );
        let rows: Vec<csv::StringRecord> = reader.records().map(Result::unwrap).collect();
        let n = header.n_lower + 1;
        prop_assert_eq!(rows.len(), n * frames.len());
        for (k, row) in rows.iter().enumerate() {
            let (frame, id) = (&frames[k / n], k % n);
            let number = |i: usize| row[i].parse::<f64>().unwrap();
            prop_assert_eq!(number(0), frame.time);
            prop_assert_eq!(row[1].parse::<u64>().unwrap(), frame.step);
            prop_assert_eq!(row[2].parse::<usize>().unwrap(), id);
            prop_assert_eq!(&row[3], if id < header.n_lower { "lower" } else { "tracer" });
            prop_assert_eq!([number(4), number(5), number(6)], frame.positions[id]);
            prop_assert_eq!([number(7), number(8), number(9)], frame.velocities[id]);
        }
    }
}

/// The numbers of the `<DataArray ... Name="name" ...>` of a .vtu file.
fn vtu_array(text: &str, name: &str) -> Vec<f64> {
    let start = text
        .find(&format!("Name=\"{name}\""))
        .unwrap_or_else(|| panic!("no array {name}"));
    let body = &text[start..];
    let body = &body[body.find('>').unwrap() + 1..body.find("</DataArray>").unwrap()];
    body.split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect()
}

#[test]
fn the_vtk_series_indexes_every_frame_with_its_time_and_holds_its_particles() {
    let dir = tempfile::tempdir().unwrap();
    let header = TrajectoryHeader {
        n_lower: 2,
        frame_interval: 0.001,
        geometry: Geometry::Circular {
            radius: 0.0127,
            side_faces: None,
        },
    };
    let frames: Vec<Frame> = (0..3)
        .map(|k| Frame {
            step: 10 * k,
            time: 0.001 * k as f64,
            positions: vec![
                [0.001, 0.002, 0.003],
                [-0.004, 0.005, 0.0016],
                [0.0, 0.0, 0.1 * k as f64],
            ],
            velocities: vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6], [0.7, 0.8, 0.9 + k as f64]],
        })
        .collect();
    let mut vtk = TrajectoryVtk::new(dir.path(), RADII).unwrap();
    for frame in &frames {
        vtk.frame(&header, frame).unwrap();
    }
    vtk.finish().unwrap();
    let pvd = std::fs::read_to_string(dir.path().join("trajectory.pvd")).unwrap();
    let datasets: Vec<&str> = pvd.lines().filter(|l| l.contains("<DataSet")).collect();
    assert_eq!(datasets.len(), 3, "{pvd}");
    for (k, (line, frame)) in datasets.iter().zip(&frames).enumerate() {
        let file = format!("trajectory_vtu/frame_{k:06}.vtu");
        assert!(
            line.contains(&format!("timestep=\"{}\"", frame.time)),
            "{line}"
        );
        assert!(line.contains(&format!("file=\"{file}\"")), "{line}");
        let text = std::fs::read_to_string(dir.path().join(&file)).unwrap();
        assert!(text.contains("NumberOfPoints=\"3\""), "{text}");
        let flat = |v: &[[f64; 3]]| v.iter().flatten().copied().collect::<Vec<f64>>();
        assert_eq!(vtu_array(&text, "position"), flat(&frame.positions));
        assert_eq!(vtu_array(&text, "velocity"), flat(&frame.velocities));
        assert_eq!(
            vtu_array(&text, "radius"),
            [RADII.lower, RADII.lower, RADII.tracer]
        );
        assert_eq!(vtu_array(&text, "type"), [1.0, 1.0, 2.0]);
        assert_eq!(vtu_array(&text, "types"), [1.0, 1.0, 1.0]);
        assert_eq!(vtu_array(&text, "offsets"), [1.0, 2.0, 3.0]);
    }
}

/// `bilayer run --trajectory=csv,lammps,vtk` writes all three, frame counts agreeing with
/// the run; a second run into the same --out with only csv leaves none of the first run's
/// dump or VTK files beside its own.
#[test]
fn a_run_writes_every_trajectory_format_and_a_rerun_leaves_no_stale_ones() {
    let dir = tempfile::tempdir().unwrap();
    let run = |formats: &str| {
        let out = run_tiny(dir.path(), "r", &[&format!("--trajectory={formats}")]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let lower_count = bilayer::scene::presets::load("s46").unwrap().lower_count();
    run("csv,lammps,vtk");
    let r = dir.path().join("r");
    let dump = std::fs::read_to_string(r.join("trajectory.lammpstrj")).unwrap();
    let frames = dump.matches("ITEM: TIMESTEP").count();
    assert!(frames >= 5, "{frames} frames in 0.01 s at 955 fps");
    let csv_rows = std::fs::read_to_string(r.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(csv_rows, 1 + frames * (lower_count + 1));
    let vtu = std::fs::read_dir(r.join("trajectory_vtu")).unwrap().count();
    assert_eq!(vtu, frames);
    let pvd = std::fs::read_to_string(r.join("trajectory.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), frames);

    run("csv");
    let mut names: Vec<String> = std::fs::read_dir(&r)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "pdf.csv",
            "run.json",
            "scene.toml",
            "stats.csv",
            "summary.json",
            "trajectory.csv"
        ]
    );
}

/// A frame directory with a file bilayer did not write makes the directory foreign.
#[test]
fn a_foreign_file_in_the_vtk_frame_directory_protects_the_result() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("r");
    std::fs::create_dir_all(target.join("trajectory_vtu")).unwrap();
    std::fs::write(target.join("trajectory_vtu/frame_000000.vtu"), "x").unwrap();
    bilayer::output::ensure_result_target(&target).unwrap();
    std::fs::write(target.join("trajectory_vtu/notes.txt"), "mine").unwrap();
    let e = bilayer::output::ensure_result_target(&target).unwrap_err();
    assert!(e.to_string().contains("trajectory_vtu/notes.txt"), "{e}");
}
