//! `bilayer validate`: the contact ladder, then scene statistics through each code, compared
//! pairwise. Exit status 0 only when every requested comparison was judged and agrees; 1 on
//! a disagreement (ladder or statistics); [`NOT_JUDGED_EXIT`] when nothing disagrees but some
//! groups could not be judged (which, and how long to run instead, is printed).

use super::bars::SimulatedBar;
use super::{note, out, outln};
use anyhow::Context;
use bilayer::compare::impacts::{self, ladder_table, run_ladder, LadderRow, DEFAULT_TOLERANCE};
use bilayer::compare::{camera_estimates, compare, comparison_table, GroupEstimate, Verdict};
use bilayer::ensemble::{self, Code};
use bilayer::stats::MIN_RUNS;
use bilayer::valid::ValidScene;
use std::path::PathBuf;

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
    /// time, peak overlap and spin (and absolute error of the tangential ratio) that passes.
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

/// `bilayer validate --json`: the verdict and every comparison.
#[derive(serde::Serialize)]
struct ValidateJson<'a> {
    scene: &'a str,
    /// "agree", "disagree" or "not_judged" (the exit status says the same).
    verdict: &'static str,
    disagreements: &'a [String],
    not_judged: &'a [String],
    /// Ladder misses that are known and explained, not failures.
    known: &'a [String],
    comparisons: &'a [bilayer::compare::Comparison],
}

pub fn run(args: ValidateArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    args.threads.apply()?;
    anyhow::ensure!(
        args.tolerance > 0.0 && args.tolerance.is_finite(),
        "--tolerance must be a positive number, got {}",
        args.tolerance
    );
    let mut base = args.overrides.load(&args.scene)?;
    args.flags.apply_to(&mut base);
    // The statistics' scene (--duration included) is checked before the ladder runs.
    let statistics_scene = match args.impacts_only {
        true => None,
        false => Some(statistics_scene(&args)?),
    };
    let mut failures = Vec::new();
    let mut known = Vec::new();
    let mut benchmarks = impacts::normal_benchmarks(&base)?;
    benchmarks.extend(impacts::oblique_benchmarks(&base)?);
    let mut rows: Vec<LadderRow> = Vec::new();
    for &code in &args.codes {
        let binary = binary_of(code)?;
        rows.extend(run_ladder(code, binary.as_deref(), &benchmarks)?);
    }
    if !args.flags.json {
        out!("{}", ladder_table(&rows, args.tolerance))?;
    }
    for row in &rows {
        for miss in impacts::outside_tolerance(row, args.tolerance) {
            let what = format!(
                "{} {}: {} error {:+.4} beyond {:.4}",
                row.code.name(),
                row.benchmark.name,
                miss.check,
                miss.error,
                miss.tolerance
            );
            match miss.known {
                Some(reason) if args.flags.json => known.push(format!("{what} ({reason})")),
                Some(reason) => outln!("KNOWN {what} ({reason})")?,
                None => failures.push(what),
            }
        }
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
    if !args.flags.json {
        outln!(
            "validate {}: every requested comparison was judged and agrees",
            args.scene
        )?;
    }
    Ok(())
}

fn binary_of(code: Code) -> anyhow::Result<Option<PathBuf>> {
    let context = || format!("bilayer validate --codes {}", code.name());
    code.sim().locate().with_context(context)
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
                out!("{}", comparison_table(&c))?;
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
                        "{label} z = {:+.2} beyond {:.2}",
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
