//! `bilayer validate`: three questions, answered apart.
//!
//! (a) **Verification**: do the codes agree with each other at the scene's dt? The scene's
//!     statistics through each code, compared pairwise in two families (the four full-cell
//!     observables, then the radial cuts), with what the runs could have detected.
//! (b) **Implementation**: does each code's contact law match the closed forms at a dt that
//!     resolves the contact (the ladder at t_c / [`resolving_steps`]), where Verlet's error is
//!     well below the tolerance? A miss here is a failure of the code.
//! (c) **Discretisation**: the ladder at the scene's own dt, its errors against the closed forms
//!     as information, never a failure (`bilayer converge` measures the statistics' dt bias).
//!
//! Exit status 0 when (a) agrees and (b) passes; 1 on a disagreement of (a) or a failure of
//! (b); [`NOT_JUDGED_EXIT`] when nothing disagrees or fails but some groups could not be
//! judged (which, and how long to run instead, is printed).

use super::bars::SimulatedBar;
use super::{note, out, outln};
use anyhow::Context;
use bilayer::codes::Code;
use bilayer::compare::power::power_statement;
use bilayer::compare::{camera_estimates, compare, comparison_table, GroupEstimate, Verdict};
use bilayer::ensemble;
use bilayer::impact::benchmarks::{normal_benchmarks, oblique_benchmarks};
use bilayer::impact::ladder::{self, ladder_table, run_ladder, LadderRow, DEFAULT_TOLERANCE};
use bilayer::stats::MIN_RUNS;
use bilayer::valid::ValidScene;

/// Exit status when nothing disagrees but some requested groups could not be judged.
pub const NOT_JUDGED_EXIT: i32 = 2;

/// The error `bilayer validate` returns when it could not judge everything it was asked to;
/// `main` exits with [`NOT_JUDGED_EXIT`] on it.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CouldNotJudge(pub String);

/// Options of `bilayer validate`.
#[derive(Debug, clap::Args)]
pub struct ValidateArgs {
    /// Preset name or scene file.
    #[arg(default_value = "s46")]
    pub scene: String,
    /// Codes to run, comma-separated.
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        default_value = "native,liggghts,yade"
    )]
    pub codes: Vec<Code>,
    /// Recorded time per run for the scene statistics (s, simulated).
    #[arg(long, default_value_t = 10.0, value_parser = super::seconds)]
    pub duration: f64,
    /// Independent runs per code for the scene statistics (1 to 10000): with at least 4 the
    /// error is the runs' scatter (K - 1 degrees of freedom); fewer rely on a blocking plateau.
    #[arg(long, default_value_t = 8, value_parser = super::runs_parser())]
    pub runs: u64,
    /// Accuracy target of the contact ladder: largest relative error of restitution, contact
    /// time, peak overlap and spin (and absolute error of the tangential ratio) that passes at
    /// the resolving dt t_c/(4/tolerance) (at least 1e-4); at the scene's dt the errors are
    /// information.
    #[arg(long, default_value_t = DEFAULT_TOLERANCE)]
    pub tolerance: f64,
    /// Run only the contact ladder.
    #[arg(long)]
    pub impacts_only: bool,
    #[command(flatten)]
    pub external: super::ExternalArgs,
    #[command(flatten)]
    pub flags: super::RunFlags,
    #[command(flatten)]
    pub threads: super::ThreadArgs,
    #[command(flatten)]
    pub overrides: super::SetArgs,
}

/// `bilayer validate --json`: the verdict and its three parts.
#[derive(serde::Serialize)]
struct ValidateJson<'a> {
    scene: &'a str,
    /// "agree", "disagree" or "not_judged" (the exit status says the same).
    verdict: &'static str,
    /// (a) and (b)'s failures: disagreements of the codes, closed-form misses at the
    /// resolving dt.
    disagreements: &'a [String],
    not_judged: &'a [String],
    /// Ladder misses that are known and explained, not failures.
    known: &'a [String],
    /// (b): steps per collision of the resolving ladder.
    implementation_steps_per_collision: f64,
    /// (c): the ladder's misses at the scene's dt, information only.
    discretisation: &'a [String],
    /// (a): the comparisons at the scene's dt.
    comparisons: &'a [bilayer::compare::Comparison],
}

/// Steps per collision of the implementation ladder: Verlet's impact errors are about
/// 0.2 / n to 2 / n (measured: at most 0.25 % at n = 400, 0.05 % at 4000), so n = 4 /
/// tolerance keeps them below the tolerance with a margin, and never coarser than the scene.
pub fn resolving_steps(tolerance: f64, scene_steps: f64) -> f64 {
    (4.0 / tolerance).ceil().max(scene_steps)
}

/// The finest ladder run: a tolerance below 4 / MAX_RESOLVING_STEPS is refused.
const MAX_RESOLVING_STEPS: f64 = 40_000.0;

/// The ladder of `base` (every normal and oblique impact) through every code.
fn ladder(args: &ValidateArgs, base: &bilayer::scene::Scene) -> anyhow::Result<Vec<LadderRow>> {
    let mut benchmarks = normal_benchmarks(base)?;
    benchmarks.extend(oblique_benchmarks(base)?);
    let mut rows = Vec::new();
    for &code in &args.codes {
        check_binary(code)?;
        rows.extend(run_ladder(code, &benchmarks)?);
    }
    Ok(rows)
}

/// "native plate e=0.5 clipped: restitution error +0.0218 beyond 0.0100" per miss of `rows`,
/// with the known model difference if any.
fn misses(rows: &[LadderRow], tolerance: f64) -> Vec<(String, Option<&'static str>)> {
    rows.iter()
        .flat_map(|row| {
            ladder::outside_tolerance(row, tolerance)
                .into_iter()
                .map(move |miss| {
                    let what = format!(
                        "{} {}: {} error {:+.4} beyond {:.4}",
                        row.code.name(),
                        row.benchmark.name,
                        miss.check,
                        miss.error,
                        miss.tolerance
                    );
                    (what, miss.known)
                })
        })
        .collect()
}

/// The worst relative error of restitution, contact time and peak overlap of `rows`
/// (information on the scene dt's discretisation), as "restitution +2.94 % (native plate
/// e=0.5 attractive)".
fn worst_error(rows: &[LadderRow]) -> String {
    let mut worst: Option<(f64, String)> = None;
    for row in rows {
        let Ok(m) = &row.result else { continue };
        for (check, e) in [
            ("restitution", m.restitution_err),
            ("contact time", m.contact_time_err),
            ("peak overlap", m.overlap_err),
        ] {
            if e.is_finite() && worst.as_ref().is_none_or(|(w, _)| e.abs() > w.abs()) {
                let what = format!(
                    "{check} {:+.2} % ({} {})",
                    100.0 * e,
                    row.code.name(),
                    row.benchmark.name
                );
                worst = Some((e, what));
            }
        }
    }
    worst.map_or("no impact ran".to_string(), |(_, w)| w)
}

pub fn run(args: ValidateArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    args.threads.apply()?;
    anyhow::ensure!(
        args.tolerance.is_finite() && args.tolerance >= 4.0 / MAX_RESOLVING_STEPS,
        "--tolerance must be a number of at least {} (the ladder that checks it runs at \
         t_c/{MAX_RESOLVING_STEPS} at the finest), got {}",
        4.0 / MAX_RESOLVING_STEPS,
        args.tolerance
    );
    let mut base = args.overrides.load(&args.scene)?;
    args.flags.apply_to(&mut base);
    // The statistics' scene (--duration included) is checked before the ladder runs.
    let statistics_scene = match args.impacts_only {
        true => None,
        false => Some(statistics_scene(&args)?),
    };
    let scene_steps = base.contact.collision_time / base.dt();
    let steps = resolving_steps(args.tolerance, scene_steps);
    let mut fine = base.clone();
    fine.time.dt = None;
    fine.time.steps_per_collision = Some(steps);
    let implementation = ladder(&args, &fine)?;
    let discretisation = ladder(&args, &base)?;
    let text = !args.flags.json;
    if text {
        outln!(
            "(b) implementation: each code's contact law against the closed forms at a \
             resolving dt = t_c/{steps:.0} (a miss here is a failure of the code)"
        )?;
        out!("{}", ladder_table(&implementation, args.tolerance))?;
    }
    let mut failures = Vec::new();
    let mut known = Vec::new();
    for (what, why) in misses(&implementation, args.tolerance) {
        match why {
            Some(reason) if text => outln!("KNOWN {what} ({reason})")?,
            Some(reason) => known.push(format!("{what} ({reason})")),
            None => failures.push(format!("implementation: {what}")),
        }
    }
    let coarse: Vec<String> = misses(&discretisation, args.tolerance)
        .into_iter()
        .filter(|(_, why)| why.is_none())
        .map(|(what, _)| what)
        .collect();
    if text {
        outln!(
            "\n(c) discretisation at the scene's own dt = t_c/{scene_steps:.0} (information, \
             never a failure): {} check(s) beyond {:.2} %, worst {}; the statistics' dt bias: \
             `bilayer converge {}`",
            coarse.len(),
            100.0 * args.tolerance,
            worst_error(&discretisation),
            args.scene
        )?;
        out!("{}", ladder::errors_table(&discretisation, args.tolerance))?;
    }
    let mut unjudged = Vec::new();
    let mut comparisons = Vec::new();
    if !args.impacts_only && args.codes.len() < 2 {
        unjudged.push(format!(
            "scene statistics: {} code(s) requested, a comparison needs two (--codes a,b)",
            args.codes.len()
        ));
    } else if let Some(scene) = &statistics_scene {
        let (disagreements, not_judged, compared) = scene_statistics(&args, scene)?;
        failures.extend(disagreements);
        unjudged = not_judged;
        comparisons = compared;
    }
    args.flags.print_json(&ValidateJson {
        scene: &base.name,
        verdict: match (failures.is_empty(), unjudged.is_empty()) {
            (false, _) => "disagree",
            (true, false) => "not_judged",
            (true, true) => "agree",
        },
        disagreements: &failures,
        not_judged: &unjudged,
        known: &known,
        implementation_steps_per_collision: steps,
        discretisation: &coarse,
        comparisons: &comparisons,
    })?;
    for f in &failures {
        note!("DISAGREE {f}");
    }
    for u in &unjudged {
        note!("NOT JUDGED {u}");
    }
    if !failures.is_empty() {
        anyhow::bail!("{} disagreement(s) on {}", failures.len(), args.scene);
    }
    if !unjudged.is_empty() {
        return Err(CouldNotJudge(format!(
            "{} comparison(s) on {} could not be judged (see NOT JUDGED above); nothing disagreed",
            unjudged.len(),
            args.scene
        ))
        .into());
    }
    if text {
        outln!(
            "validate {}: every requested comparison was judged and agrees, and every code \
             matches the closed forms at t_c/{steps:.0}",
            args.scene
        )?;
    }
    Ok(())
}

/// Refuses, before any impact runs, a code whose binary is missing (the error says how to
/// install or point to it).
fn check_binary(code: Code) -> anyhow::Result<()> {
    let context = || format!("bilayer validate --codes {}", code.name());
    code.sim().locate().map(drop).with_context(context)
}

/// Why a group of one side has no usable error, and what would give it one.
fn advice(side: &str, g: &GroupEstimate, frame_interval: f64, args: &ValidateArgs) -> String {
    let longer = g.frames_needed.map_or(String::new(), |f| {
        format!(
            ", or --duration {:.0} with --runs {}",
            (f * frame_interval).ceil().max(args.duration),
            args.runs
        )
    });
    format!(
        "{side}: {}; run --runs {}{longer}",
        g.reason,
        MIN_RUNS.max(args.runs as usize)
    )
}

/// The disagreements, the rows that could not be judged and the comparisons.
type Outcome = (Vec<String>, Vec<String>, Vec<bilayer::compare::Comparison>);

/// The scene of the statistics: the scene with its overrides and --seed, recorded for
/// --duration, validated (a duration beyond the scene's step bound is refused here).
fn statistics_scene(args: &ValidateArgs) -> anyhow::Result<ValidScene> {
    let mut scene = args.overrides.load(&args.scene)?;
    args.flags.apply_to(&mut scene);
    scene.time.sample = args.duration;
    scene.validated().map_err(|e| {
        let (plain, short) = (args.duration.to_string(), format!("{:e}", args.duration));
        let shown = if short.len() < plain.len() {
            short
        } else {
            plain
        };
        anyhow::anyhow!("--duration {shown}: {e}")
    })
}

/// Runs the scene through each code and compares every pair; returns the disagreements and
/// the rows that could not be judged, each with why and how long to run instead, and the
/// comparisons.
fn scene_statistics(args: &ValidateArgs, scene: &ValidScene) -> anyhow::Result<Outcome> {
    let dt = scene.frame_interval();
    let mut estimates = Vec::new();
    for &code in &args.codes {
        note!(
            "{}: running {} x {} s with {}",
            scene.name,
            args.runs,
            args.duration,
            code.name()
        );
        let steps = bilayer::dem::total_steps(scene) * args.runs;
        let bar = SimulatedBar::new(steps, scene.dt(), super::run::runs_label(code, args.runs));
        let e = ensemble::run(scene, code, args.runs, &|n| bar.advance(n, ""), None);
        bar.finish();
        let e = e?;
        estimates.push((code, camera_estimates(&e.summary)));
    }
    let mut failures = Vec::new();
    let mut unjudged = Vec::new();
    let mut comparisons = Vec::new();
    for (i, (ca, a)) in estimates.iter().enumerate() {
        for (cb, b) in &estimates[i + 1..] {
            let c = compare(ca.name(), a, cb.name(), b);
            if !args.flags.json {
                outln!(
                    "\n(a) verification: do {} and {} agree at the scene's dt? (decides the exit \
                     status)",
                    ca.name(),
                    cb.name()
                )?;
                out!("{}", comparison_table(&c))?;
                out!("{}", power_statement(&c, args.runs, args.duration))?;
            }
            for r in &c.rows {
                let label = format!(
                    "{} vs {}: {} {} {}",
                    ca.name(),
                    cb.name(),
                    r.species.name(),
                    r.cut
                        .map_or(bilayer::stats::FULL_CELL.to_string(), |f| f.to_string()),
                    r.quantity.name(),
                );
                let find = |side: &[GroupEstimate]| {
                    side.iter()
                        .find(|g| g.species == r.species && g.cut == r.cut)
                        .cloned()
                };
                match r.verdict {
                    Verdict::Agree => {}
                    Verdict::Disagree => failures.push(format!(
                        "verification: {label} ({}) z = {:+.2} beyond {:.2}",
                        r.family.name(),
                        r.z.unwrap_or(f64::NAN),
                        r.critical.unwrap_or(f64::NAN)
                    )),
                    Verdict::NotJudged => {
                        let mut why = Vec::new();
                        for (name, side, err) in [(ca, find(a), r.err_a), (cb, find(b), r.err_b)] {
                            if let (Some(g), None) = (side, err) {
                                why.push(advice(name.name(), &g, dt, args));
                            }
                        }
                        why.dedup();
                        if why.is_empty() {
                            why.push(format!(
                                "combined error has {:.1} degrees of freedom (fewer than 3): run --runs {}",
                                r.dof.unwrap_or(f64::NAN),
                                MIN_RUNS
                            ));
                        }
                        unjudged.push(format!("{label}: {}", why.join("; ")));
                    }
                }
            }
            comparisons.push(c);
        }
    }
    Ok((failures, unjudged, comparisons))
}
