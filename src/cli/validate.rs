//! `bilayer validate`: the contact ladder, then short scene statistics through each code,
//! compared pairwise; a non-zero exit status on disagreement.

use super::{note, out, outln};
use anyhow::Context;
use bilayer::codes::{liggghts::LIGGGHTS, yade::YADE};
use bilayer::compare::impacts::{self, ladder_table, run_ladder, LadderRow};
use bilayer::compare::{camera_estimates, compare, comparison_table};
use bilayer::ensemble::{self, Code};
use bilayer::scene::Scene;
use std::path::PathBuf;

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
    /// Recorded time per run for the scene statistics (s, simulated). Reliable error bars need
    /// about 9 s (16 blocks of 10 correlation times); shorter runs are reported as "no error bar".
    #[arg(long, default_value_t = 10.0, value_parser = super::seconds)]
    pub duration: f64,
    /// Independent runs per code for the scene statistics; 1 to 10000.
    #[arg(long, default_value_t = 1, value_parser = super::runs_parser())]
    pub runs: u64,
    /// Run only the contact ladder.
    #[arg(long)]
    pub impacts_only: bool,
    #[command(flatten)]
    pub external: super::ExternalArgs,
}

pub fn run(args: ValidateArgs) -> anyhow::Result<()> {
    args.external.apply();
    let base = Scene::load(&args.scene)?;
    let mut failures = Vec::new();
    let mut benchmarks = impacts::normal_benchmarks(&base)?;
    benchmarks.extend(impacts::oblique_benchmarks(&base)?);
    let mut rows: Vec<LadderRow> = Vec::new();
    for &code in &args.codes {
        let binary = binary_of(code)?;
        rows.extend(run_ladder(code, binary.as_deref(), &benchmarks)?);
    }
    out!("{}", ladder_table(&rows))?;
    for row in &rows {
        for miss in impacts::outside_tolerance(row) {
            let what = format!(
                "{} {}: {} error {:+.4} beyond {:.3}",
                row.code.name(),
                row.benchmark.name,
                miss.check,
                miss.error,
                miss.tolerance
            );
            match miss.known {
                Some(reason) => outln!("KNOWN {what} ({reason})")?,
                None => failures.push(what),
            }
        }
    }
    let mut unjudged = 0;
    if !args.impacts_only {
        let (disagreements, without_error_bar) = scene_statistics(&args)?;
        failures.extend(disagreements);
        unjudged = without_error_bar;
    }
    if failures.is_empty() {
        outln!(
            "validate {}: no disagreement; {unjudged} statistics comparison(s) had no error bar and were not judged{}",
            args.scene,
            if unjudged > 0 { " (run longer: --duration)" } else { "" }
        )?;
        return Ok(());
    }
    for f in &failures {
        note!("DISAGREE {f}");
    }
    anyhow::bail!("{} disagreement(s) on {}", failures.len(), args.scene)
}

fn binary_of(code: Code) -> anyhow::Result<Option<PathBuf>> {
    Ok(match code {
        Code::Native => None,
        Code::Liggghts => Some(
            LIGGGHTS
                .locate()
                .context("bilayer validate --codes liggghts")?,
        ),
        Code::Yade => Some(YADE.locate().context("bilayer validate --codes yade")?),
    })
}

/// Runs the scene through each code and compares every pair; returns the disagreements and
/// the number of rows without an error bar.
fn scene_statistics(args: &ValidateArgs) -> anyhow::Result<(Vec<String>, usize)> {
    let mut scene = Scene::load(&args.scene)?;
    scene.time.sample = args.duration;
    scene.validate()?;
    let mut estimates = Vec::new();
    for &code in &args.codes {
        note!(
            "{}: running {} x {} s with {}",
            scene.name,
            args.runs,
            args.duration,
            code.name()
        );
        let e = ensemble::run(&scene, code, args.runs, &|_| {}, None)?;
        estimates.push((code, camera_estimates(&e.summary)));
    }
    let mut failures = Vec::new();
    let mut unjudged = 0;
    for (i, (ca, a)) in estimates.iter().enumerate() {
        for (cb, b) in &estimates[i + 1..] {
            let c = compare(ca.name(), a, cb.name(), b);
            out!("{}", comparison_table(&c))?;
            unjudged += c.without_error_bar().count();
            failures.extend(c.disagreements().map(|r| {
                format!(
                    "{} vs {}: {} {} {} z = {:+.2}",
                    ca.name(),
                    cb.name(),
                    r.species.name(),
                    r.cut.map_or("all".to_string(), |f| f.to_string()),
                    r.quantity.name(),
                    r.z.unwrap_or(f64::NAN)
                )
            }));
        }
    }
    Ok((failures, unjudged))
}
