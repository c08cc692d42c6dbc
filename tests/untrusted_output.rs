//! The output of external codes is untrusted: mutated dumps and frame files never panic,
//! every error names its file and line, sizes are bounded by the scene before anything is
//! allocated, and non-finite or impossible values never reach the statistics.

use crate::liggghts::dump_parser::{parse_all, two_frames, write_dump};
use crate::yade::parse::{frames_csv, header, parse, two_particle_frames};
use bilayer::codes::bounds::{LineError, OutputBounds, MAX_LINE_BYTES};
use bilayer::codes::liggghts::{self, read_dump, DumpErrorKind, DumpFrame, DumpReader};
use bilayer::codes::yade::parse::Problem;
use bilayer::codes::yade::{parse_frames, ParseError};
use bilayer::scene::{presets, Geometry};
use bilayer::stats::Recorder;
use bilayer::trajectory::{Frame, TrajectoryHeader};
use proptest::prelude::*;
use std::io::Read;

/// Bounds that let any small test trajectory through: 100 frames, 1000 m/s, 10 m of slack.
pub(crate) fn lenient_bounds(particles: usize, geometry: Geometry) -> OutputBounds {
    OutputBounds {
        particles,
        frames: 100,
        max_frames: 100,
        max_speed: 1e3,
        geometry,
        slack: 10.0,
        z_min: -10.0,
        z_max: 10.0,
    }
}

/// Two frames of two atoms in a unit circular cell, at most three frames.
fn small_bounds() -> OutputBounds {
    OutputBounds {
        max_frames: 3,
        frames: 2,
        max_speed: 10.0,
        slack: 0.01,
        ..lenient_bounds(
            2,
            Geometry::Circular {
                radius: 1.0,
                side_faces: None,
            },
        )
    }
}

/// A change to a valid output file.
#[derive(Debug, Clone)]
enum Mutation {
    /// Byte `at` (modulo the length) replaced by `byte`.
    Flip { at: usize, byte: u8 },
    /// The file cut after byte `at` (modulo the length).
    Truncate { at: usize },
    /// `text` inserted as a line before line `at` (modulo the line count).
    InsertLine { at: usize, text: String },
    /// The `nth` number-like field (modulo their count) replaced by `text`.
    Number { nth: usize, text: String },
    /// Character `ws` inserted before character `at` (modulo the character count).
    Whitespace { at: usize, ws: char },
}

const ODD_NUMBERS: &[&str] = &[
    "1e308",
    "-1e308",
    "1e309",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "1e300",
    "1000000000000",
    "18446744073709551616",
    "-1",
    "1e-320",
    "0x10",
    "",
];

const ODD_WHITESPACE: &[char] = &['\u{a0}', '\u{3000}', '\u{2003}', '\u{85}', '\u{2028}', '\t'];

fn inserted_line() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "ITEM: TIMESTEP",
            "ITEM: NUMBER OF ATOMS",
            "1000000000000",
            "ITEM: BOX BOUNDS ff ff fm",
            "ITEM: ATOMS id type x y z vx vy vz",
            "\u{3000}ITEM: ATOMS id type x y z vx vy vz",
            "1 1 0 0 0 0 0 0",
            "step,time,id,x,y,z,vx,vy,vz",
            "0,0,0,0,0,0,0,0,0",
            "",
        ])
        .prop_map(String::from),
        "[ -~\u{3000}\u{a0}é]{0,40}",
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(at, byte)| Mutation::Flip { at, byte }),
        any::<usize>().prop_map(|at| Mutation::Truncate { at }),
        (any::<usize>(), inserted_line()).prop_map(|(at, text)| Mutation::InsertLine { at, text }),
        (any::<usize>(), prop::sample::select(ODD_NUMBERS)).prop_map(|(nth, text)| {
            Mutation::Number {
                nth,
                text: text.to_string(),
            }
        }),
        (any::<usize>(), prop::sample::select(ODD_WHITESPACE))
            .prop_map(|(at, ws)| Mutation::Whitespace { at, ws }),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for m in mutations {
        let current = String::from_utf8_lossy(&bytes).into_owned();
        bytes = match m {
            Mutation::Flip { at, byte } => {
                let mut b = bytes.clone();
                if !b.is_empty() {
                    let at = at % b.len();
                    b[at] = *byte;
                }
                b
            }
            Mutation::Truncate { at } => {
                let mut b = bytes.clone();
                b.truncate(at % (b.len() + 1));
                b
            }
            Mutation::InsertLine { at, text } => {
                let mut lines: Vec<&str> = current.split_inclusive('\n').collect();
                let line = format!("{text}\n");
                lines.insert(at % (lines.len() + 1), &line);
                lines.concat().into_bytes()
            }
            Mutation::Number { nth, text } => {
                let is_number = |w: &str| w.parse::<f64>().is_ok();
                let spans: Vec<(usize, usize)> = number_spans(&current, is_number);
                match spans.get(nth % spans.len().max(1)) {
                    Some(&(a, b)) => format!("{}{text}{}", &current[..a], &current[b..]),
                    None => current,
                }
                .into_bytes()
            }
            Mutation::Whitespace { at, ws } => {
                let boundaries: Vec<usize> = current.char_indices().map(|(i, _)| i).collect();
                let i = boundaries
                    .get(at % boundaries.len().max(1))
                    .copied()
                    .unwrap_or(0);
                format!("{}{ws}{}", &current[..i], &current[i..]).into_bytes()
            }
        };
    }
    bytes
}

/// Byte ranges of the fields (split at whitespace and commas) that `keep` accepts.
fn number_spans(text: &str, keep: impl Fn(&str) -> bool) -> Vec<(usize, usize)> {
    let mut spans = Vec::new();
    let mut start = None;
    for (i, c) in text.char_indices().chain([(text.len(), ' ')]) {
        let separator = c.is_whitespace() || c == ',';
        match (start, separator) {
            (None, false) => start = Some(i),
            (Some(s), true) => {
                if keep(&text[s..i]) {
                    spans.push((s, i));
                }
                start = None;
            }
            _ => {}
        }
    }
    spans
}

/// An error must name a line of the file (or the one after its end) and say it.
fn assert_names_a_line(message: String, line: u64, bytes: &[u8]) {
    let lines = bytes.split(|&b| b == b'\n').count() as u64;
    assert!(
        line >= 1 && line <= lines + 1,
        "line {line} of {lines}: {message}"
    );
    assert!(message.contains(&format!(":{line}: ")), "{message}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_dumps_never_panic_and_errors_name_the_line(
        mutations in prop::collection::vec(mutation(), 1..4)
    ) {
        let bytes = apply(&two_frames(), &mutations);
        let bounds = small_bounds();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("dump");
        std::fs::write(&path, &bytes).unwrap();
        let header = TrajectoryHeader {
            n_lower: 1,
            frame_interval: 1e-3,
            geometry: bounds.geometry.clone(),
        };
        let mut frames = 0;
        let mut sink = |_: &TrajectoryHeader, f: &Frame| {
            assert_eq!(f.positions.len(), 2);
            assert!(f.positions.iter().chain(&f.velocities).flatten().all(|v| v.is_finite()));
            frames += 1;
        };
        match read_dump(&path, &bounds, &header, 1e-4, |_| {}, &mut sink) {
            Ok(n) => prop_assert!(n <= bounds.max_frames),
            Err(e) => assert_names_a_line(e.to_string(), e.line as u64, &bytes),
        }
        prop_assert!(frames <= bounds.max_frames);
    }

    #[test]
    fn mutated_yade_frames_never_panic_and_errors_name_the_line(
        mutations in prop::collection::vec(mutation(), 1..4)
    ) {
        let bytes = apply(&frames_csv(&two_particle_frames()), &mutations);
        let header = header(1, Geometry::Circular { radius: 0.01, side_faces: None });
        let bounds = OutputBounds {
            max_frames: 3,
            frames: 2,
            max_speed: 10.0,
            slack: 0.005,
            z_min: -0.01,
            z_max: 1.0,
            ..lenient_bounds(2, header.geometry.clone())
        };
        let mut sink = |_: &TrajectoryHeader, f: &Frame| {
            assert_eq!(f.positions.len(), 2);
            assert!(f.positions.iter().chain(&f.velocities).flatten().all(|v| v.is_finite()));
        };
        match parse_frames(&bytes[..], "frames.csv", &bounds, &header, &mut sink) {
            Ok(n) => prop_assert!(n <= bounds.max_frames),
            Err(e) => assert_names_a_line(e.to_string(), e.line, &bytes),
        }
    }
}

fn dump_error(text: &str) -> bilayer::codes::liggghts::DumpError {
    parse_all(text, 2).unwrap_err()
}

#[test]
fn dump_claiming_10_to_the_12_atoms_is_refused_before_reading_them() {
    let text = two_frames().replacen(
        "ITEM: NUMBER OF ATOMS\n2\n",
        "ITEM: NUMBER OF ATOMS\n1000000000000\n",
        1,
    );
    // An endless stream of atom lines after the header: the reader must stop at the count.
    let head: String = text.lines().take(9).map(|l| format!("{l}\n")).collect();
    let endless = head.as_bytes().chain(std::io::repeat(b'1'));
    let mut reader = DumpReader::new(std::io::BufReader::new(endless), "huge.dump", 2);
    let err = reader.read_frame(&mut DumpFrame::default()).unwrap_err();
    assert_eq!(err.line, 4, "{err}");
    assert_eq!(
        err.kind,
        DumpErrorKind::WrongAtomCount {
            expected: 2,
            found: "1000000000000".into()
        }
    );
    assert!(err.to_string().starts_with("huge.dump:4: "), "{err}");
}

#[test]
fn endless_dump_line_is_refused_after_a_bounded_read() {
    let endless = "ITEM: TIMESTEP\n".as_bytes().chain(std::io::repeat(b'7'));
    let mut reader = DumpReader::new(std::io::BufReader::new(endless), "long.dump", 2);
    let err = reader.read_frame(&mut DumpFrame::default()).unwrap_err();
    assert_eq!(err.line, 2, "{err}");
    assert_eq!(err.kind, DumpErrorKind::BadLine(LineError::TooLong));
    let long = format!("ITEM: TIMESTEP\n{}\n", "7".repeat(MAX_LINE_BYTES));
    assert!(dump_error(&long).kind != DumpErrorKind::BadLine(LineError::TooLong));
}

#[test]
fn multibyte_whitespace_around_dump_items_parses() {
    let plain = parse_all(&two_frames(), 2).unwrap();
    for ws in ODD_WHITESPACE {
        let text = two_frames()
            .replace("ITEM: ATOMS", &format!("{ws}{ws}ITEM: ATOMS"))
            .replace("ITEM: TIMESTEP", &format!("{ws}ITEM: TIMESTEP"));
        assert_eq!(parse_all(&text, 2).unwrap(), plain, "{ws:?}");
    }
}

#[test]
fn dump_that_is_not_utf8_names_the_line() {
    let mut bytes = two_frames().into_bytes();
    bytes[39] = 0xff; // line 4, the atom count
    let mut reader = DumpReader::new(&bytes[..], "bin.dump", 2);
    let err = reader.read_frame(&mut DumpFrame::default()).unwrap_err();
    assert_eq!(
        (err.line, err.kind.clone()),
        (4, DumpErrorKind::BadLine(LineError::NotText)),
        "{err}"
    );
}

#[test]
fn repeated_or_backward_dump_step_is_refused() {
    for second in ["0", "9999999"] {
        let text = two_frames().replacen(
            "ITEM: TIMESTEP\n10\n",
            &format!("ITEM: TIMESTEP\n{second}\n"),
            1,
        );
        let text = if second == "0" {
            text
        } else {
            text.replacen("ITEM: TIMESTEP\n0\n", "ITEM: TIMESTEP\n10000000\n", 1)
        };
        let err = dump_error(&text);
        assert_eq!(err.line, 13, "{err}");
        assert!(
            matches!(err.kind, DumpErrorKind::StepNotIncreasing { .. }),
            "{err}"
        );
        assert!(err.to_string().contains("time must increase"), "{err}");
    }
}

/// A dump of `frames` frames of two atoms (steps 0, 10, ...), with `edit` applied to each.
fn dump_of(frames: u64, edit: impl Fn(&mut DumpFrame)) -> String {
    let all: Vec<DumpFrame> = (0..frames)
        .map(|k| {
            let mut f = DumpFrame {
                step: 10 * k,
                box_bounds: [[-1.0, 1.0]; 3],
                positions: vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
                velocities: vec![[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]],
                extra: Vec::new(),
            };
            edit(&mut f);
            f
        })
        .collect();
    write_dump(
        &all,
        &["id", "type", "x", "y", "z", "vx", "vy", "vz"],
        &[0, 1],
    )
}

fn read_dump_error(text: &str) -> bilayer::codes::liggghts::DumpError {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dump");
    std::fs::write(&path, text).unwrap();
    let bounds = small_bounds();
    let header = TrajectoryHeader {
        n_lower: 1,
        frame_interval: 1e-3,
        geometry: bounds.geometry.clone(),
    };
    let mut sink = |_: &TrajectoryHeader, _: &Frame| {};
    read_dump(&path, &bounds, &header, 1e-4, |_| {}, &mut sink).unwrap_err()
}

#[test]
fn dump_with_more_frames_than_the_run_writes_is_refused() {
    // 11 lines per frame: the fourth frame starts on line 34.
    let err = read_dump_error(&dump_of(10, |_| {}));
    assert_eq!(err.line, 34, "{err}");
    assert_eq!(err.kind, DumpErrorKind::TooManyFrames { max: 3 });
}

#[test]
fn impossible_dump_values_are_refused_with_the_atom_line() {
    let fast = read_dump_error(&dump_of(2, |f| f.velocities[1] = [0.0, 0.0, 1e300]));
    assert_eq!(fast.line, 11, "{fast}");
    assert!(
        fast.to_string().contains("beyond the scene's bound"),
        "{fast}"
    );
    let outside = read_dump_error(&dump_of(2, |f| f.positions[0] = [2.0, 0.0, 0.0]));
    assert_eq!(outside.line, 10, "{outside}");
    assert!(
        outside.to_string().contains("outside the cell"),
        "{outside}"
    );
    let deep = read_dump_error(&dump_of(2, |f| f.positions[1][2] = -20.0));
    assert_eq!(deep.line, 11, "{deep}");
    let nan = dump_error(&dump_of(2, |f| f.velocities[0][1] = f64::NAN));
    assert_eq!(nan.line, 10, "{nan}");
    assert!(
        matches!(nan.kind, DumpErrorKind::NotANumber { .. }),
        "{nan}"
    );
}

fn yade_error(frames: &[Frame]) -> ParseError {
    parse(
        &frames_csv(frames),
        &header(
            1,
            Geometry::Circular {
                radius: 0.01,
                side_faces: None,
            },
        ),
    )
    .unwrap_err()
}

#[test]
fn non_finite_yade_values_are_refused() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut frames = two_particle_frames();
        frames[1].velocities[1] = [bad; 3];
        let err = yade_error(&frames);
        assert_eq!(err.line, 5, "{err}");
        assert!(
            matches!(err.problem, Problem::NotNumeric { column: "vx", .. }),
            "{err}"
        );
        let mut frames = two_particle_frames();
        frames[0].time = bad;
        assert_eq!(yade_error(&frames).line, 2);
    }
}

#[test]
fn all_nan_tracer_never_reaches_the_statistics() {
    let scene = presets::load("s46").unwrap();
    let bounds = OutputBounds::for_scene(&scene);
    let header = TrajectoryHeader {
        n_lower: scene.lower_count(),
        frame_interval: scene.frame_interval(),
        geometry: scene.geometry.clone(),
    };
    let placed = bilayer::scene::placement::place(&scene, 0);
    let frame = |k: u64, tracer: [f64; 3]| {
        let mut velocities = vec![[0.0; 3]; bounds.particles];
        velocities[bounds.particles - 1] = tracer;
        Frame {
            step: k * scene.frame_stride(),
            time: k as f64 * scene.frame_interval(),
            positions: placed.positions.clone(),
            velocities,
        }
    };
    let frames = vec![frame(0, [0.01; 3]), frame(1, [f64::NAN; 3])];
    let mut recorder = Recorder::new(&scene);
    let err = parse_frames(
        frames_csv(&frames).as_bytes(),
        "frames.csv",
        &bounds,
        &header,
        &mut recorder,
    )
    .unwrap_err();
    // Header, one frame of 47 rows, then the second frame's tracer row.
    assert_eq!(err.line, 1 + 47 + 47, "{err}");
    assert_eq!(
        recorder.frames(),
        1,
        "only the finite frame reached the recorder"
    );
}

#[test]
fn impossible_yade_values_are_refused_with_the_line() {
    let mut frames = two_particle_frames();
    frames[1].velocities[0] = [1e300, 0.0, 0.0];
    let err = yade_error(&frames);
    assert_eq!(err.line, 4, "{err}");
    assert!(matches!(err.problem, Problem::Impossible(_)), "{err}");
    let mut frames = two_particle_frames();
    frames[0].positions[1] = [50.0, 0.0, 0.0];
    let err = yade_error(&frames);
    assert_eq!(err.line, 3, "{err}");
    assert!(err.to_string().contains("outside the cell"), "{err}");
}

#[test]
fn yade_time_going_backwards_or_repeated_is_refused() {
    let mut frames = two_particle_frames();
    frames[1].time = frames[0].time;
    let err = yade_error(&frames);
    assert_eq!(err.line, 4, "{err}");
    assert!(
        matches!(err.problem, Problem::NotIncreasing { .. }),
        "{err}"
    );
    let mut frames = two_particle_frames();
    frames[1].step = 0;
    assert!(matches!(
        yade_error(&frames).problem,
        Problem::NotIncreasing { .. }
    ));
    let text = frames_csv(&two_particle_frames()).replacen("10,1e-5,1,", "10,0.5,1,", 1);
    let err = parse(
        &text,
        &header(
            1,
            Geometry::Circular {
                radius: 0.01,
                side_faces: None,
            },
        ),
    )
    .unwrap_err();
    assert!(matches!(err.problem, Problem::TimeChanged { .. }), "{err}");
}

#[test]
fn yade_file_with_more_frames_than_the_run_writes_is_refused() {
    let frames: Vec<Frame> = (0..5)
        .map(|k| Frame {
            step: 10 * k,
            time: 1e-5 * k as f64,
            ..two_particle_frames()[0].clone()
        })
        .collect();
    let header = header(
        1,
        Geometry::Circular {
            radius: 0.01,
            side_faces: None,
        },
    );
    let bounds = OutputBounds {
        frames: 2,
        max_frames: 4,
        ..lenient_bounds(2, header.geometry.clone())
    };
    let mut sink = |_: &TrajectoryHeader, _: &Frame| {};
    let err = parse_frames(
        frames_csv(&frames).as_bytes(),
        "f.csv",
        &bounds,
        &header,
        &mut sink,
    )
    .unwrap_err();
    assert_eq!(err.line, 1 + 4 * 2 + 1, "{err}");
    assert_eq!(
        err.problem,
        Problem::TooManyFrames {
            expected: 2,
            max: 4
        }
    );
}

#[test]
fn endless_or_binary_yade_line_is_refused() {
    let header = header(
        1,
        Geometry::Circular {
            radius: 0.01,
            side_faces: None,
        },
    );
    let bounds = lenient_bounds(2, header.geometry.clone());
    let mut sink = |_: &TrajectoryHeader, _: &Frame| {};
    let endless = "step,time,id,x,y,z,vx,vy,vz\n"
        .as_bytes()
        .chain(std::io::repeat(b'0'));
    let err = parse_frames(
        std::io::BufReader::new(endless),
        "f.csv",
        &bounds,
        &header,
        &mut sink,
    )
    .unwrap_err();
    assert_eq!(
        (err.line, err.problem),
        (2, Problem::BadLine(LineError::TooLong))
    );
    let mut bytes = frames_csv(&two_particle_frames()).into_bytes();
    let at = bytes.iter().position(|&b| b == b'\n').unwrap() + 3;
    bytes[at] = 0xc3; // a lone UTF-8 lead byte in line 2
    let err = parse_frames(&bytes[..], "f.csv", &bounds, &header, &mut sink).unwrap_err();
    assert_eq!(
        (err.line, err.problem),
        (2, Problem::BadLine(LineError::NotText))
    );
}

#[test]
fn scene_bounds_follow_the_scene() {
    let scene = presets::load("s46").unwrap();
    let b = OutputBounds::for_scene(&scene);
    assert_eq!(b.particles, 47);
    assert_eq!(b.frames, liggghts::expected_frames(&scene));
    assert_eq!(b.max_frames, b.frames + 2);
    let a = scene.drive.amplitude(scene.gravity);
    let d = scene
        .species
        .tracer
        .diameter
        .max(scene.species.lower.diameter);
    let expected = 100.0 * (a * scene.drive.omega() + (scene.gravity * d).sqrt());
    assert!(
        (b.max_speed - expected).abs() < 1e-12 * expected,
        "{}",
        b.max_speed
    );
    // A real run's speeds are well under 1 m/s; the bound must not be near them.
    assert!(b.max_speed > 10.0 && b.max_speed < 100.0, "{}", b.max_speed);
    assert_eq!(b.z_min, -a - d);
    assert!(b.check(0, [0.0, 0.0, 0.0], [0.5, 0.0, -0.5]).is_none());
    assert!(b.check(0, [0.0127 + 0.9 * d, 0.0, 0.0], [0.0; 3]).is_none());
    assert!(b.check(0, [0.0127 + 1.1 * d, 0.0, 0.0], [0.0; 3]).is_some());
    assert!(b.check(0, [0.0, 0.0, f64::NAN], [0.0; 3]).is_some());
}
