//! The frame parser: round trip (proptest) and every error, named by file and line.

use bilayer::codes::yade::parse::Problem;
use bilayer::codes::yade::{parse_frames, ParseError};
use bilayer::scene::Geometry;
use bilayer::trajectory::{Frame, TrajectoryHeader};
use proptest::prelude::*;

/// A frame file in the script's format.
pub(crate) fn frames_csv(frames: &[Frame]) -> String {
    let mut s = String::from("step,time,id,x,y,z,vx,vy,vz\n");
    for f in frames {
        for (id, (p, v)) in f.positions.iter().zip(&f.velocities).enumerate() {
            s += &format!(
                "{},{:?},{id},{:?},{:?},{:?},{:?},{:?},{:?}\n",
                f.step, f.time, p[0], p[1], p[2], v[0], v[1], v[2]
            );
        }
    }
    s
}

pub(crate) fn header(n_lower: usize, geometry: Geometry) -> TrajectoryHeader {
    TrajectoryHeader {
        n_lower,
        frame_interval: 1e-3,
        geometry,
    }
}

pub(crate) fn parse(text: &str, header: &TrajectoryHeader) -> Result<Vec<Frame>, ParseError> {
    let mut frames = Vec::new();
    let mut sink = |_: &TrajectoryHeader, f: &Frame| frames.push(f.clone());
    let bounds =
        crate::untrusted_output::lenient_bounds(header.n_lower + 1, header.geometry.clone());
    parse_frames(text.as_bytes(), "frames.csv", &bounds, header, &mut sink)?;
    Ok(frames)
}

fn frame_strategy(particles: usize, lx: f64, ly: f64) -> impl Strategy<Value = Frame> {
    let point = (0.0..lx, 0.0..ly, -0.1..0.1f64);
    let velocity = (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64);
    (
        0u64..1 << 40,
        0.0..1e3f64,
        prop::collection::vec((point, velocity), particles),
    )
        .prop_map(|(step, time, rows)| Frame {
            step,
            time,
            positions: rows.iter().map(|((x, y, z), _)| [*x, *y, *z]).collect(),
            velocities: rows.iter().map(|(_, (a, b, c))| [*a, *b, *c]).collect(),
        })
}

fn trajectory_strategy() -> impl Strategy<Value = (TrajectoryHeader, Vec<Frame>)> {
    (0usize..6, any::<bool>(), 1e-3..1.0f64, 1e-3..1.0f64).prop_flat_map(
        |(n_lower, periodic, lx, ly)| {
            let geometry = if periodic {
                Geometry::Periodic { lx, ly }
            } else {
                Geometry::Circular {
                    radius: lx,
                    side_faces: None,
                }
            };
            let frames = prop::collection::vec(frame_strategy(n_lower + 1, lx, ly), 0..5)
                // Steps and times increase from frame to frame, as the script writes them.
                .prop_map(|mut frames| {
                    for (k, f) in frames.iter_mut().enumerate() {
                        f.step = k as u64 * 1309;
                        f.time += k as f64 * 1e3;
                    }
                    frames
                });
            (Just(header(n_lower, geometry)), frames)
        },
    )
}

proptest! {
    #[test]
    fn parsed_frames_equal_written_frames((header, frames) in trajectory_strategy()) {
        let parsed = parse(&frames_csv(&frames), &header).unwrap();
        prop_assert_eq!(parsed, frames);
    }
}

pub(crate) fn two_particle_frames() -> Vec<Frame> {
    (0..2)
        .map(|k| Frame {
            step: 10 * k,
            time: 1e-5 * k as f64,
            positions: vec![[0.001, 0.002, 0.003], [0.004, 0.005, 0.006]],
            velocities: vec![[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]],
        })
        .collect()
}

fn parse_error(text: &str) -> ParseError {
    parse(
        text,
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
fn periodic_positions_are_wrapped_into_the_cell() {
    let mut frames = two_particle_frames();
    frames[1].positions[0] = [0.013, -0.001, 0.003];
    let geometry = Geometry::Periodic { lx: 0.01, ly: 0.01 };
    let parsed = parse(&frames_csv(&frames), &header(1, geometry)).unwrap();
    let [x, y, z] = parsed[1].positions[0];
    assert!(
        (x - 0.003).abs() < 1e-15 && (y - 0.009).abs() < 1e-15 && z == 0.003,
        "{x} {y} {z}"
    );
}

#[test]
fn truncated_last_frame_is_an_error_naming_the_line() {
    let text = frames_csv(&two_particle_frames());
    let cut: Vec<&str> = text.lines().take(4).collect();
    let err = parse_error(&cut.join("\n"));
    assert_eq!((err.line, err.file.as_str()), (4, "frames.csv"), "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::Truncated {
                step: 10,
                found: 1,
                expected: 2
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("truncated"), "{err}");
}

#[test]
fn missing_column_is_an_error() {
    let text = frames_csv(&two_particle_frames()).replacen("vy,", "", 1);
    let err = parse_error(&text);
    assert_eq!(err.line, 1);
    assert_eq!(err.problem, Problem::MissingColumn("vy"), "{err}");
}

#[test]
fn non_numeric_value_is_an_error_naming_the_column() {
    let text = frames_csv(&two_particle_frames()).replacen("0.005", "nan?", 1);
    let err = parse_error(&text);
    assert_eq!(err.line, 3, "{err}");
    assert!(
        matches!(&err.problem, Problem::NotNumeric { column: "y", value } if value == "nan?"),
        "{err}"
    );
}

#[test]
fn frame_with_a_missing_particle_is_an_error() {
    let text = frames_csv(&two_particle_frames());
    let mut lines: Vec<&str> = text.lines().collect();
    lines.remove(2); // frame 0 loses the tracer
    let err = parse_error(&lines.join("\n"));
    assert_eq!(err.line, 3, "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::WrongCount {
                step: 0,
                found: 1,
                expected: 2
            }
        ),
        "{err}"
    );
}

#[test]
fn out_of_order_particle_is_an_error() {
    let text = frames_csv(&two_particle_frames());
    let mut lines: Vec<&str> = text.lines().collect();
    lines.swap(1, 2);
    let err = parse_error(&lines.join("\n"));
    assert_eq!(err.line, 2, "{err}");
    assert!(
        matches!(
            err.problem,
            Problem::UnexpectedId {
                found: 1,
                expected: 0,
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn row_with_too_few_fields_and_empty_file_are_errors() {
    let text = frames_csv(&two_particle_frames()).replacen(",0.6\n", "\n", 1);
    let err = parse_error(&text);
    assert!(
        matches!(
            err.problem,
            Problem::FieldCount {
                found: 8,
                expected: 9
            }
        ),
        "{err}"
    );
    assert_eq!(parse_error("").problem, Problem::Empty);
}
