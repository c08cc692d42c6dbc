//! The binary-impact benchmark in LIGGGHTS: two spheres, or a sphere and a primitive plane
//! wall, no gravity, a frame dumped every step, the outcome measured from the frames. One of
//! the runners of the contact ladder ([`crate::impact`]), which reaches it through
//! [`crate::codes::SimCode::impacts`].
//!
//! Geometry: the normal n is +z (sphere 2 or the wall z = 0 below sphere 1), the tangent t is
//! +x; sphere 1 starts 3.5 steps' travel above contact moving at (v_t, 0, -v_n), sphere 2 at
//! rest. A sphere 2 of infinite mass (a frozen lower sphere) is not integrated.
//!
//! Measurement: the contact starts where the gap, interpolated linearly between the last
//! frame without force and the first with, crosses zero. It ends (clipped setting) where the
//! normal force, extrapolated linearly from its last two non-zero frames, reaches zero, or
//! (attractive setting) where the gap crosses zero again. Restitution and tangential ratio
//! come from the velocities after the force has vanished.

use super::materials::{self, number};
use super::run::check_output;
use super::{DumpFrame, DumpReader, LIGGGHTS};
use crate::codes::error::CodeError;
use crate::contact::formulas::collision_of;
use crate::contact::NormalCoefficients;
use crate::impact::setup::{ImpactOutcome, ImpactSetup};
use crate::scene::NormalForceSetting;
use nalgebra::Vector3;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

const DECK: &str = "in.impact";
const DATA: &str = "impact.data";
const DUMP: &str = "dump.impact";
/// Columns read besides id, x, y, z, vx, vy, vz: force on the atom (N), spin (rad/s).
const EXTRA: [&str; 6] = ["fx", "fy", "fz", "omegax", "omegay", "omegaz"];
/// Steps of free flight before contact: a half-integer, so the contact begins mid-step (at a
/// whole step LIGGGHTS may or may not count the touching frame, by rounding, and the
/// damping force gamma_n v_n it then applies at zero overlap shifts e by several per cent).
const APPROACH_STEPS: f64 = 3.5;

/// Runs the impact `setup` with the LIGGGHTS `binary` (in a temporary directory, kept on
/// failure) and measures its outcome. `tangential_ratio` is NaN for a head-on impact
/// (tangential speed 0: there is nothing to take a ratio of); `spin` is about +y = n x t.
pub fn run_impact(binary: &Path, setup: &ImpactSetup) -> Result<ImpactOutcome, CodeError> {
    let pair = setup.kind.field();
    super::materials::liggghts_tangential(setup.tangential_law)
        .map_err(|m| LIGGGHTS.unsupported(m))?;
    let coeff = NormalCoefficients {
        kn: setup.params.kn,
        gamma_n: setup.params.gamma_n,
    };
    let (_, t_c) = collision_of(coeff, setup.params.m_eff, setup.setting).ok_or_else(|| {
        CodeError::Impact {
            code: LIGGGHTS.name,
            pair,
            detail: "the contact is overdamped: there is no collision to measure".into(),
            log: String::new(),
        }
    })?;
    let steps = (APPROACH_STEPS + (2.0 * t_c / setup.dt).ceil() + 10.0) as u64;
    let temp = tempfile::Builder::new()
        .prefix("bilayer-impact-")
        .tempdir()
        .map_err(|e| CodeError::io(&std::env::temp_dir(), e))?;
    let removed_on_exit = crate::codes::process_group::remove_on_exit(temp.path());
    let result = run_in(binary, setup, steps, temp.path());
    drop(removed_on_exit);
    if result.is_err() {
        let _ = temp.keep();
    }
    result
}

fn run_in(
    binary: &Path,
    setup: &ImpactSetup,
    steps: u64,
    dir: &Path,
) -> Result<ImpactOutcome, CodeError> {
    let deck = deck(setup, steps);
    for (name, text) in [(DECK, deck.as_str()), (DATA, &data(setup, steps))] {
        let path = dir.join(name);
        crate::files::write_nofollow(&path, text.as_bytes())
            .map_err(|e| CodeError::io(&path, e))?;
    }
    let args = ["-in", DECK, "-echo", "screen", "-log", "log.liggghts"];
    let output = LIGGGHTS.run(
        binary,
        &args,
        dir,
        Duration::from_secs(60),
        "screen.log",
        crate::codes::bounds::IMPACT_RUN_BYTES,
    )?;
    check_output(&output, &deck, dir)?;
    let log = output.log_path.display().to_string();
    let atoms = if setup.radius2.is_some() { 2 } else { 1 };
    let frames = read_frames(&dir.join(DUMP), atoms, steps)?;
    measure(setup, &frames).map_err(|detail| CodeError::Impact {
        code: LIGGGHTS.name,
        pair: setup.kind.field(),
        detail,
        log,
    })
}

fn deck(setup: &ImpactSetup, steps: u64) -> String {
    let mut s = format!(
        "# bilayer impact benchmark: {}, v_n = {} m/s, v_t = {} m/s, no gravity\n",
        setup.kind.field(),
        number(setup.normal_speed),
        number(setup.tangential_speed)
    );
    let _ = writeln!(
        s,
        "# types: 1 sphere 1, 2 sphere 2 or wall; every pair has the pair's values"
    );
    let _ = writeln!(
        s,
        "atom_style granular\natom_modify map array\nboundary f f f"
    );
    let _ = writeln!(
        s,
        "newton off\ncommunicate single vel yes\nunits si\nread_data {DATA}"
    );
    let _ = writeln!(
        s,
        "neighbor {} bin\nneigh_modify delay 0",
        number(0.5 * setup.radius1)
    );
    for (i, property) in materials::PROPERTIES.iter().enumerate() {
        let line = materials::matrix_line(&format!("m{}", i + 1), property, 2, |_, _| {
            Some(&setup.params)
        });
        let _ = writeln!(s, "{line}");
    }
    let (model, options) = materials::model_options(setup.setting, setup.tangential_law);
    let _ = writeln!(s, "pair_style gran {model} {options}\npair_coeff * *");
    let _ = writeln!(s, "timestep {}", number(setup.dt));
    let moving = match setup.radius2 {
        None => {
            let _ = writeln!(
                s,
                "fix wall all wall/gran {model} primitive type 2 zplane 0.0 {options}"
            );
            "1"
        }
        Some(_) if setup.mass2.is_infinite() => "1",
        Some(_) => "1 2",
    };
    let _ = writeln!(
        s,
        "group moving id {moving}\n{}",
        super::emit::integrate_fix("moving", setup.rotation)
    );
    let _ = writeln!(
        s,
        "dump d all custom 1 {DUMP} id x y z vx vy vz {}",
        EXTRA.join(" ")
    );
    let _ = writeln!(
        s,
        "dump_modify d sort id format \"%d{}\"",
        " %.17g".repeat(12)
    );
    let _ = writeln!(s, "run {steps}");
    s
}

/// Data file: sphere 1 above sphere 2 (centre at the origin) or above the wall z = 0.
fn data(setup: &ImpactSetup, steps: u64) -> String {
    let r1 = setup.radius1;
    let gap = APPROACH_STEPS * setup.dt * setup.normal_speed;
    let below = setup.radius2.unwrap_or(0.0);
    let z1 = below + r1 + gap;
    let travel = setup.tangential_speed * steps as f64 * setup.dt + 4.0 * r1.max(below);
    let density = |m: f64, r: f64| m / (4.0 / 3.0 * std::f64::consts::PI * r.powi(3));
    let mut s = String::from("bilayer impact\n\n");
    let n = if setup.radius2.is_some() { 2 } else { 1 };
    let _ = writeln!(s, "{n} atoms\n2 atom types\n");
    let _ = writeln!(s, "{} {} xlo xhi", number(-travel), number(travel));
    let _ = writeln!(s, "{} {} ylo yhi", number(-travel), number(travel));
    let _ = writeln!(
        s,
        "{} {} zlo zhi",
        number(-2.0 * below - r1),
        number(z1 + 4.0 * r1)
    );
    let _ = writeln!(s, "\nAtoms\n");
    let rho1 = density(setup.mass1, r1);
    let _ = writeln!(
        s,
        "1 1 {} {} 0 0 {}",
        number(2.0 * r1),
        number(rho1),
        number(z1)
    );
    if let Some(r2) = setup.radius2 {
        // An infinitely heavy sphere is not integrated; its density never enters.
        let rho2 = if setup.mass2.is_finite() {
            density(setup.mass2, r2)
        } else {
            rho1
        };
        let _ = writeln!(s, "2 2 {} {} 0 0 0", number(2.0 * r2), number(rho2));
    }
    let _ = writeln!(s, "\nVelocities\n");
    let (vt, vn) = (number(setup.tangential_speed), number(-setup.normal_speed));
    let _ = writeln!(s, "1 {vt} 0 {vn} 0 0 0");
    if setup.radius2.is_some() {
        let _ = writeln!(s, "2 0 0 0 0 0 0");
    }
    s
}

fn read_frames(path: &Path, atoms: usize, steps: u64) -> Result<Vec<DumpFrame>, CodeError> {
    let file = std::fs::File::open(path).map_err(|e| CodeError::io(path, e))?;
    let name = path.display().to_string();
    // One frame per step, the first at step 0.
    let mut reader = DumpReader::new(std::io::BufReader::new(file), &name, atoms)
        .with_max_frames(steps + 1)
        .with_extra_columns(&EXTRA);
    let mut frames = Vec::new();
    let mut frame = DumpFrame::default();
    while reader.read_frame(&mut frame)? {
        frames.push(frame.clone());
    }
    Ok(frames)
}

/// Per-frame geometry of the contact.
struct Sample {
    /// Gap between the surfaces (m); negative = overlap.
    gap: f64,
    /// Unit normal from sphere 2 (or the wall) to sphere 1.
    normal: Vector3<f64>,
    /// Force on sphere 1 along the normal (N).
    normal_force: f64,
    /// Any force at all on sphere 1.
    touching: bool,
}

fn sample(setup: &ImpactSetup, f: &DumpFrame) -> Sample {
    let p1 = Vector3::from(f.positions[0]);
    let (gap, normal) = match setup.radius2 {
        None => (p1.z - setup.radius1, Vector3::z()),
        Some(r2) => {
            let d = p1 - Vector3::from(f.positions[1]);
            let len = d.norm();
            (len - setup.radius1 - r2, d / len)
        }
    };
    let force = Vector3::new(f.extra[0], f.extra[1], f.extra[2]);
    Sample {
        gap,
        normal,
        normal_force: force.dot(&normal),
        touching: force != Vector3::zeros(),
    }
}

fn measure(setup: &ImpactSetup, frames: &[DumpFrame]) -> Result<ImpactOutcome, String> {
    let samples: Vec<Sample> = frames.iter().map(|f| sample(setup, f)).collect();
    let first = samples
        .iter()
        .position(|s| s.touching)
        .ok_or("the spheres never touched")?;
    let last = samples.len() - 1 - samples.iter().rev().position(|s| s.touching).unwrap();
    if first == 0 || last + 3 > samples.len() {
        return Err(format!(
            "contact over frames {first}..={last} of {}: not a complete collision",
            samples.len()
        ));
    }
    let dt = setup.dt;
    let (before, at) = (&samples[first - 1], &samples[first]);
    let start = (first - 1) as f64 * dt + dt * crossing(before.gap, at.gap);
    let end = match setup.setting {
        NormalForceSetting::Clipped => {
            let (f0, f1) = (samples[last - 1].normal_force, samples[last].normal_force);
            last as f64 * dt + dt * (f1 / (f0 - f1)).clamp(0.0, 1.0)
        }
        NormalForceSetting::Attractive => {
            let (g0, g1) = (samples[last].gap, samples[last + 1].gap);
            last as f64 * dt + dt * crossing(g0, g1)
        }
    };
    let max_overlap = samples.iter().map(|s| -s.gap).fold(0.0, f64::max);
    let (f0, fe) = (&frames[0], &frames[frames.len() - 1]);
    let n_end = samples[samples.len() - 1].normal;
    let v_before = relative_velocity(setup, f0);
    let v_after = relative_velocity(setup, fe);
    let restitution = -v_after.dot(&n_end) / v_before.z;
    let slip_after = contact_point_velocity(setup, fe, n_end);
    let slip_after = slip_after - n_end * slip_after.dot(&n_end);
    let tangential_ratio = if setup.tangential_speed > 0.0 {
        slip_after.x / setup.tangential_speed
    } else {
        f64::NAN
    };
    Ok(ImpactOutcome {
        restitution,
        contact_time: end - start,
        max_overlap,
        tangential_ratio,
        spin: fe.extra[4],
    })
}

/// Fraction of a step, from a value `a` to `b` of opposite sign (or b = 0), where the linear
/// interpolation crosses zero.
fn crossing(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a / (a - b)).clamp(0.0, 1.0)
    }
}

fn relative_velocity(setup: &ImpactSetup, f: &DumpFrame) -> Vector3<f64> {
    let v1 = Vector3::from(f.velocities[0]);
    match setup.radius2 {
        None => v1,
        Some(_) => v1 - Vector3::from(f.velocities[1]),
    }
}

/// Velocity of sphere 1's contact point relative to sphere 2's (or the wall's) (m/s).
fn contact_point_velocity(setup: &ImpactSetup, f: &DumpFrame, n: Vector3<f64>) -> Vector3<f64> {
    let spin = |atom: usize| {
        let k = EXTRA.len() * atom;
        Vector3::new(f.extra[k + 3], f.extra[k + 4], f.extra[k + 5])
    };
    let mut v = relative_velocity(setup, f);
    // sphere 1's contact point is at -r1 n, sphere 2's at +r2 n.
    v -= spin(0).cross(&n) * setup.radius1;
    if let Some(r2) = setup.radius2 {
        v -= spin(1).cross(&n) * r2;
    }
    v
}
