//! The `dump custom` parser: round trip of arbitrary frames, and each malformed input.

use bilayer::codes::liggghts::{read_dump, DumpErrorKind, DumpFrame, DumpReader};
use bilayer::scene::Geometry;
use bilayer::trajectory::{Frame, TrajectoryHeader};
use proptest::prelude::*;

/// Writes frames as LIGGGHTS does: columns in `columns` order (any of id type x y z vx vy
/// vz), trailing space after the header and each atom line, atoms in `order`.
pub(crate) fn write_dump(frames: &[DumpFrame], columns: &[&str], order: &[usize]) -> String {
    let mut s = String::new();
    for f in frames {
        s += &format!(
            "ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n",
            f.step,
            f.positions.len()
        );
        s += "ITEM: BOX BOUNDS pp pp fm\n";
        for b in f.box_bounds {
            s += &format!("{} {}\n", b[0], b[1]);
        }
        s += &format!("ITEM: ATOMS {} \n", columns.join(" "));
        for &i in order {
            let (p, v) = (f.positions[i], f.velocities[i]);
            for c in columns {
                let field = match *c {
                    "id" => (i + 1).to_string(),
                    "type" => if i + 1 == order.len() { "2" } else { "1" }.to_string(),
                    "x" => p[0].to_string(),
                    "y" => p[1].to_string(),
                    "z" => p[2].to_string(),
                    "vx" => v[0].to_string(),
                    "vy" => v[1].to_string(),
                    _ => v[2].to_string(),
                };
                s += &field;
                s.push(' ');
            }
            s.push('\n');
        }
    }
    s
}

pub(crate) fn parse_all(
    text: &str,
    atoms: usize,
) -> Result<Vec<DumpFrame>, bilayer::codes::liggghts::DumpError> {
    let mut reader = DumpReader::new(text.as_bytes(), "test.dump", atoms);
    let mut frames = Vec::new();
    let mut f = DumpFrame::default();
    while reader.read_frame(&mut f)? {
        frames.push(f.clone());
    }
    Ok(frames)
}

fn vec3() -> impl Strategy<Value = [f64; 3]> {
    prop::array::uniform3(-1e3f64..1e3)
}

fn frames_strategy() -> impl Strategy<Value = (Vec<DumpFrame>, Vec<usize>, Vec<&'static str>)> {
    (1usize..8, 1usize..5).prop_flat_map(|(n, count)| {
        let frame = (
            0u64..1_000,
            prop::collection::vec(vec3(), n),
            prop::collection::vec(vec3(), n),
            prop::array::uniform3((-1.0f64..0.0, 0.0f64..1.0)),
        )
            .prop_map(|(step, positions, velocities, bounds)| DumpFrame {
                step,
                box_bounds: bounds.map(|(lo, hi)| [lo, hi]),
                positions,
                velocities,
                extra: Vec::new(),
            });
        let order = Just((0..n).collect::<Vec<_>>()).prop_shuffle();
        let columns = Just(vec!["id", "type", "x", "y", "z", "vx", "vy", "vz"]).prop_shuffle();
        // Steps increase from frame to frame, as LIGGGHTS writes them.
        let frames = prop::collection::vec(frame, count).prop_map(|mut frames| {
            for k in 1..frames.len() {
                frames[k].step += frames[k - 1].step + 1;
            }
            frames
        });
        (frames, order, columns)
    })
}

proptest! {
    #[test]
    fn written_frames_parse_back_equal((frames, order, columns) in frames_strategy()) {
        let text = write_dump(&frames, &columns, &order);
        let parsed = parse_all(&text, order.len()).unwrap();
        prop_assert_eq!(parsed, frames);
    }
}

pub(crate) fn two_frames() -> String {
    let f = |step| DumpFrame {
        step,
        box_bounds: [[0.0, 1.0]; 3],
        positions: vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
        velocities: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
        extra: Vec::new(),
    };
    write_dump(
        &[f(0), f(10)],
        &["id", "type", "x", "y", "z", "vx", "vy", "vz"],
        &[1, 0],
    )
}

#[test]
fn truncated_last_frame_names_file_and_line() {
    let text = two_frames();
    let cut: String = text.lines().take(20).map(|l| format!("{l}\n")).collect();
    let err = parse_all(&cut, 2).unwrap_err();
    assert_eq!((err.path.as_str(), err.line), ("test.dump", 21), "{err}");
    assert!(matches!(err.kind, DumpErrorKind::Truncated { .. }), "{err}");
    assert!(err.to_string().contains("truncated"), "{err}");
}

#[test]
fn missing_column_is_named() {
    let text = two_frames().replace(
        "ITEM: ATOMS id type x y z vx vy vz",
        "ITEM: ATOMS id type x y z vx vy q",
    );
    let err = parse_all(&text, 2).unwrap_err();
    assert_eq!(err.line, 9, "{err}");
    assert!(
        matches!(&err.kind, DumpErrorKind::MissingColumn { column, .. } if column == "vz"),
        "{err}"
    );
}

#[test]
fn non_numeric_value_names_column_and_line() {
    let text = two_frames().replacen("0.5 ", "0.5x ", 1);
    let err = parse_all(&text, 2).unwrap_err();
    assert_eq!(err.line, 10, "{err}");
    assert!(
        matches!(&err.kind, DumpErrorKind::NotANumber { column, value } if column == "y" && value == "0.5x"),
        "{err}"
    );
}

#[test]
fn changed_atom_count_is_refused() {
    let text = two_frames();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[14] = "1"; // second frame's NUMBER OF ATOMS
    lines.remove(21);
    let err = parse_all(&(lines.join("\n") + "\n"), 2).unwrap_err();
    assert_eq!(err.line, 15, "{err}");
    assert_eq!(
        err.kind,
        DumpErrorKind::WrongAtomCount {
            expected: 2,
            found: "1".into()
        }
    );
}

#[test]
fn duplicate_and_out_of_range_ids_are_refused() {
    let text = two_frames();
    let dup = text.replacen("\n1 1 ", "\n2 1 ", 1);
    assert_eq!(
        parse_all(&dup, 2).unwrap_err().kind,
        DumpErrorKind::DuplicateId { id: 2 }
    );
    let far = text.replacen("\n1 1 ", "\n7 1 ", 1);
    assert_eq!(
        parse_all(&far, 2).unwrap_err().kind,
        DumpErrorKind::IdOutOfRange { id: 7, n: 2 }
    );
}

#[test]
fn read_dump_gives_timed_frames_in_id_order_and_checks_the_scene_count() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d");
    std::fs::write(&path, two_frames()).unwrap();
    let geometry = Geometry::Circular {
        radius: 1.0,
        side_faces: None,
    };
    let header = |n_lower| TrajectoryHeader {
        n_lower,
        frame_interval: 1e-3,
        geometry: geometry.clone(),
    };
    let bounds =
        |n_lower: usize| crate::untrusted_output::lenient_bounds(n_lower + 1, geometry.clone());
    let mut seen: Vec<Frame> = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| seen.push(f.clone());
    let n = read_dump(
        &path,
        &bounds(1),
        &header(1),
        1e-4,
        |f| f.positions[0][2] += 1.0,
        &mut sink,
    )
    .unwrap();
    assert_eq!(n, 2);
    assert_eq!((seen[1].step, seen[1].time), (10, 10.0 * 1e-4));
    assert_eq!(seen[0].positions, vec![[0.1, 0.2, 1.3], [0.4, 0.5, 0.6]]);
    assert_eq!(seen[0].velocities[1], [4.0, 5.0, 6.0]);
    let err = read_dump(
        &path,
        &bounds(2),
        &header(2),
        1e-4,
        |_| {},
        &mut |_: &TrajectoryHeader, _: &Frame| {},
    )
    .unwrap_err();
    assert_eq!(
        err.kind,
        DumpErrorKind::WrongAtomCount {
            expected: 3,
            found: "2".into()
        }
    );
}
