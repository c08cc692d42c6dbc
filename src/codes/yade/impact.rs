//! The binary-impact benchmark ([`crate::impact::setup`]) in YADE: every setup in one YADE
//! process (start-up takes seconds), each a fresh scene without gravity. One of the runners
//! of the contact ladder ([`crate::impact`]), which reaches it through
//! [`crate::codes::SimCode::impacts`].
//!
//! Body 2 sits below with its surface at z = 0 (a sphere, an infinite `Wall` for the plate and
//! the floor as in a circular cell, a large facet for the side wall); sphere 1 starts a gap of
//! 0.02 r1 above it moving at -v_n along z and v_t along x, set back along x by its drift
//! during the approach so that the centres align when contact begins (a truly head-on normal). The normal is n = +z (from body 2
//! to sphere 1), the tangent t = +x, spin is about n x t. The script prints every step's gap,
//! normal force and velocities; the outcome is measured here, and YADE's contact constants
//! (`phys.kn`, `cn`, `ks`, `cs`) are read back so the inversion of [`super::pairs`] is checked.

use super::emit::{Script, DONE_MARKER};
use super::pairs::{check_setting, reduced_mass, yade_pair, YadePair};
use super::run::check_completed;
use super::{write_script, YADE};
use crate::codes::error::CodeError;
use crate::contact::PairKind;
use crate::impact::setup::{ImpactOutcome, ImpactSetup};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Duration;

/// Gap between the surfaces at the start, as a fraction of r1.
const GAP: f64 = 0.02;
/// Wall-clock limit of the impact process.
const TIME_LIMIT: Duration = Duration::from_secs(300);
const SCRIPT_FILE: &str = "impacts.py";

/// YADE's constants of a contact as it created them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YadePhys {
    /// Normal stiffness (N/m).
    pub kn: f64,
    /// Normal damping (N s/m).
    pub cn: f64,
    /// Shear stiffness (N/m).
    pub ks: f64,
    /// Shear damping (N s/m).
    pub cs: f64,
    /// tan of the friction angle, the Coulomb coefficient.
    pub tan_friction: f64,
}

/// One impact as YADE ran it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YadeImpact {
    /// The measured collision.
    pub outcome: ImpactOutcome,
    /// The constants YADE's `Ip2` computed (None if no contact was ever made).
    pub phys: Option<YadePhys>,
    /// What YADE was handed and the constants it should compute from it.
    pub pair: YadePair,
}

/// One step of an impact, as the script prints it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    time: f64,
    gap: f64,
    force_n: f64,
    v1: [f64; 3],
    w1: [f64; 3],
    v2: [f64; 3],
    w2: [f64; 3],
}

/// Runs one impact in YADE.
pub fn run_impact(binary: &Path, setup: &ImpactSetup) -> Result<ImpactOutcome, CodeError> {
    Ok(run_impacts(binary, std::slice::from_ref(setup))?[0].outcome)
}

/// Runs every impact of `setups` in one YADE process, in order.
pub fn run_impacts(binary: &Path, setups: &[ImpactSetup]) -> Result<Vec<YadeImpact>, CodeError> {
    let pairs = setups.iter().map(pair_of).collect::<Result<Vec<_>, _>>()?;
    let script = impact_script(setups, &pairs);
    let dir = tempfile::Builder::new()
        .prefix("bilayer-yade-impact-")
        .tempdir()
        .map_err(|e| CodeError::io(&std::env::temp_dir(), e))?;
    let removed_on_exit = crate::codes::process_group::remove_on_exit(dir.path());
    let result = run_in(binary, dir.path(), &script, setups, pairs);
    drop(removed_on_exit);
    if result.is_err() {
        let _ = dir.keep(); // the error names the log inside it
    }
    result
}

fn run_in(
    binary: &Path,
    dir: &Path,
    script: &Script,
    setups: &[ImpactSetup],
    pairs: Vec<YadePair>,
) -> Result<Vec<YadeImpact>, CodeError> {
    write_script(dir, script)?;
    let out = YADE.run(
        binary,
        &["-n", "-j1", "-x", SCRIPT_FILE],
        dir,
        TIME_LIMIT,
        "yade.log",
        crate::codes::bounds::IMPACT_RUN_BYTES,
    )?;
    check_completed(&out)?;
    let log = out.log_path.display().to_string();
    let stdout = tagged_lines(&out);
    setups
        .iter()
        .zip(pairs)
        .enumerate()
        .map(|(k, (setup, pair))| {
            let rows = rows_of(&stdout, k);
            let outcome = measure(setup, &rows).ok_or_else(|| CodeError::Impact {
                code: YADE.name,
                pair: setup.kind.field(),
                detail: format!("the rows of impact {k} hold no complete collision"),
                log: log.clone(),
            })?;
            Ok(YadeImpact {
                outcome,
                phys: phys_of(&stdout, k),
                pair,
            })
        })
        .collect()
}

fn pair_of(setup: &ImpactSetup) -> Result<YadePair, CodeError> {
    check_setting(setup.setting)?;
    super::pairs::check_tangential_law(setup.tangential_law)?;
    let (vn, vt, dt) = (setup.normal_speed, setup.tangential_speed, setup.dt);
    if !(vn > 0.0 && vn.is_finite() && vt >= 0.0 && vt.is_finite() && dt > 0.0 && dt.is_finite()) {
        return Err(CodeError::Pair {
            code: YADE.name,
            pair: setup.kind.field(),
            message: format!(
                "an impact needs a normal speed > 0, a tangential speed >= 0 and dt > 0, all \
                 finite; got v_n = {vn} m/s, v_t = {vt} m/s, dt = {dt} s"
            ),
        });
    }
    yade_pair(
        setup.kind,
        &setup.params,
        reduced_mass(setup.mass1, setup.mass2),
    )
}

/// What body 2 is in YADE.
fn body2(kind: PairKind) -> &'static str {
    match kind {
        PairKind::LowerLower | PairKind::LowerTracer => "sphere",
        PairKind::LowerPlate | PairKind::TracerPlate | PairKind::TracerFloor => "wall",
        PairKind::LowerWall | PairKind::TracerWall => "facet",
    }
}

/// The impact script: one data entry per setup, then the fixed body `impact_body.py`.
fn impact_script(setups: &[ImpactSetup], pairs: &[YadePair]) -> Script {
    let py = |x: f64| format!("{x:?}");
    let mass = |m: f64| {
        py(if m.is_finite() {
            m
        } else {
            super::pairs::WALL_MASS
        })
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# YADE binary impacts generated by bilayer (src/codes/yade/impact.rs). SI units."
    );
    let _ = writeln!(s, "GAP = {}  # initial gap / r1", py(GAP));
    let _ = writeln!(s, "IMPACTS = [");
    for (setup, pair) in setups.iter().zip(pairs) {
        let _ =
            writeln!(
            s,
            "    dict(kind=\"{}\", body2=\"{}\", r1={}, m1={}, r2={}, m2={}, fixed2={}, dt={}, \
             vn={}, vt={}, tc={}, en={}, et={}, fa={}, rotation={}),",
            setup.kind.field(),
            body2(setup.kind),
            py(setup.radius1),
            py(setup.mass1),
            setup.radius2.map_or("None".to_string(), py),
            mass(setup.mass2),
            if setup.mass2.is_finite() { "False" } else { "True" },
            py(setup.dt),
            py(setup.normal_speed),
            py(setup.tangential_speed),
            py(pair.tc),
            py(pair.en),
            py(pair.et),
            py(pair.friction_angle),
            if setup.rotation { "True" } else { "False" }
        );
    }
    let _ = writeln!(s, "]");
    s.push_str(include_str!("impact_body.py"));
    debug_assert!(s.contains(DONE_MARKER));
    Script {
        files: vec![(SCRIPT_FILE.to_string(), s)],
    }
}

/// The finite numbers of `rest`; None if any field is not one (the line is then ignored).
fn numbers(rest: &str) -> Option<Vec<f64>> {
    rest.split_whitespace()
        .map(|v| v.parse().ok().filter(|x: &f64| x.is_finite()))
        .collect()
}

/// The lines `<marker> k ...` of impact k, as numbers after k.
/// The `IMPACT_` lines the script printed on stdout, read streaming (bounded by the run's
/// output bound).
fn tagged_lines(out: &crate::codes::process::RunOutput) -> String {
    let mut text = String::new();
    for line in out.stdout_lines().filter(|l| l.starts_with("IMPACT_")) {
        text.push_str(&line);
        text.push('\n');
    }
    text
}

fn tagged<'a>(stdout: &'a str, marker: &'a str, k: usize) -> impl Iterator<Item = Vec<f64>> + 'a {
    stdout.lines().filter_map(move |line| {
        let rest = line.strip_prefix(marker)?.trim_start();
        let (id, rest) = rest.split_once(' ')?;
        (id.parse::<usize>().ok()? == k)
            .then(|| numbers(rest))
            .flatten()
    })
}

fn rows_of(stdout: &str, k: usize) -> Vec<Row> {
    let v3 = |v: &[f64]| [v[0], v[1], v[2]];
    tagged(stdout, "IMPACT_ROW", k)
        .filter(|v| v.len() == 16)
        .map(|v| Row {
            time: v[1],
            gap: v[2],
            force_n: v[3],
            v1: v3(&v[4..7]),
            w1: v3(&v[7..10]),
            v2: v3(&v[10..13]),
            w2: v3(&v[13..16]),
        })
        .collect()
}

fn phys_of(stdout: &str, k: usize) -> Option<YadePhys> {
    let v = tagged(stdout, "IMPACT_PHYS", k).find(|v| v.len() == 5)?;
    Some(YadePhys {
        kn: v[0],
        cn: v[1],
        ks: v[2],
        cs: v[3],
        tan_friction: v[4],
    })
}

/// Contact-point velocity of sphere 1 relative to body 2 with n = +z:
/// v1 - v2 - (r1 w1 + r2 w2) x n.
fn contact_velocity(setup: &ImpactSetup, row: &Row) -> [f64; 3] {
    let r2 = setup.radius2.unwrap_or(0.0);
    let s: [f64; 3] = std::array::from_fn(|i| setup.radius1 * row.w1[i] + r2 * row.w2[i]);
    // s x z = (s_y, -s_x, 0)
    [
        row.v1[0] - row.v2[0] - s[1],
        row.v1[1] - row.v2[1] + s[0],
        row.v1[2] - row.v2[2],
    ]
}

/// The outcome from the step rows, or None if the contact never began or never ended.
/// Contact starts when the gap crosses zero and ends when the (clipped) normal force returns
/// to zero, both interpolated linearly within the step. The force a row reports was computed
/// from the positions at the start of that step, one dt before the row's time.
fn measure(setup: &ImpactSetup, rows: &[Row]) -> Option<ImpactOutcome> {
    let before = contact_velocity(setup, rows.first()?);
    let mut start = None;
    let mut end = None;
    let mut max_overlap = 0.0f64;
    let (mut prev_gap, mut prev_force) = (setup.radius1 * GAP, 0.0f64);
    let mut prev_time = rows[0].time - setup.dt;
    for row in rows {
        if start.is_none() && row.gap < 0.0 {
            start = Some(row.time - setup.dt * row.gap / (row.gap - prev_gap));
        }
        if start.is_some() {
            max_overlap = max_overlap.max(-row.gap);
            if end.is_none() && prev_force > 0.0 && row.force_n <= 0.0 {
                let force_time = prev_time; // this row's force belongs to the step's start
                end = Some(force_time - setup.dt * row.force_n / (row.force_n - prev_force));
            }
        }
        prev_gap = row.gap;
        prev_force = row.force_n;
        prev_time = row.time;
    }
    let after = contact_velocity(setup, rows.last()?);
    let (start, end) = (start?, end?);
    Some(ImpactOutcome {
        restitution: after[2] / before[2].abs(),
        contact_time: end - start,
        max_overlap,
        tangential_ratio: if before[0] != 0.0 {
            after[0] / before[0]
        } else {
            0.0
        },
        spin: rows.last()?.w1[1],
    })
}
