//! `bilayer bench`: the cost of each code on the same scene and dt, the native/other ratios,
//! the saving of each specialisation and the ensemble throughput.

use super::{note, out, outln};
use bilayer::bench::{self, BenchRow};
use bilayer::scene::{Scene, ValidScene};
use std::path::Path;

/// What `bilayer bench` measures.
pub struct BenchArgs<'a> {
    pub scene: &'a str,
    pub codes: &'a [String],
    pub seconds: f64,
    pub repeats: usize,
    pub variants: bool,
    pub throughput_runs: u64,
    pub out: Option<&'a Path>,
    pub external: super::ExternalArgs,
    pub flags: super::RunFlags,
    pub threads: super::ThreadArgs,
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    args.external.apply();
    args.flags.apply();
    args.threads.apply()?;
    let mut scene = Scene::load(args.scene)?;
    args.flags.apply_to(&mut scene);
    let scene = ValidScene::new(scene)?;
    // The timed scene (settle = --seconds) must itself be a valid scene: bounded steps.
    bench::timing_scene(&scene, args.seconds).validate()?;
    let cases = if args.variants {
        bench::specialisation_variants(&scene)?
    } else {
        vec![(scene.name.clone(), scene.clone())]
    };
    let mut rows: Vec<BenchRow> = Vec::new();
    for code in args.codes {
        let s = args.seconds;
        match code.as_str() {
            "native" => {
                for (case, variant) in &cases {
                    note!(
                        "timing native {case} for {s} simulated s x {} ...",
                        args.repeats
                    );
                    rows.push(bench::native(variant, case, s, args.repeats)?);
                }
            }
            "liggghts" => {
                note!("timing LIGGGHTS {} for {s} simulated s ...", scene.name);
                rows.push(bench::liggghts(&scene, &scene.name, s)?);
            }
            "yade" => {
                note!("timing YADE {} for {s} simulated s ...", scene.name);
                rows.push(bench::yade(&scene, &scene.name, s)?);
            }
            other => anyhow::bail!("unknown code '{other}' in --codes; use native, liggghts, yade"),
        }
    }
    let throughput = if args.throughput_runs > 0 {
        note!(
            "timing an ensemble of {} native runs ...",
            args.throughput_runs
        );
        Some(bench::ensemble_throughput(
            &scene,
            args.seconds,
            args.throughput_runs,
        )?)
    } else {
        None
    };
    if let Some(dir) = args.out {
        if let Some(t) = &throughput {
            bilayer::output::write_json(&dir.join("throughput.json"), t)?;
        }
        bilayer::output::write_json(&dir.join("bench.json"), &rows)?;
        bilayer::output::write_csv(&dir.join("bench.csv"), &rows)?;
        note!("wrote bench.json and bench.csv in {}", dir.display());
    }
    /// `bilayer bench --json`: the rows of bench.json and the throughput.json record.
    #[derive(serde::Serialize)]
    struct BenchJson<'a, T: serde::Serialize> {
        rows: &'a [BenchRow],
        throughput: Option<&'a T>,
    }
    let summary = BenchJson {
        rows: &rows,
        throughput: throughput.as_ref(),
    };
    if args.flags.print_json(&summary)? {
        return Ok(());
    }
    out!("{}", bench::table(&rows))?;
    print_ratios(&rows, &scene.name)?;
    if let Some(t) = &throughput {
        outln!(
            "ensemble: {} runs on {} threads: {:.3} wall s (one run alone {:.3} s), {:.2} simulated s per wall s, speed-up {:.2}",
            t.runs, t.threads, t.ensemble_wall_seconds, t.single_wall_seconds,
            t.simulated_per_wall_second, t.speedup
        )?;
    }
    Ok(())
}

/// Prints native / other code cost ratios for the unmodified scene `case`.
fn print_ratios(rows: &[BenchRow], case: &str) -> anyhow::Result<()> {
    let find = |code: &str| rows.iter().find(|r| r.code == code && r.case == case);
    let Some(native) = find("native") else {
        return Ok(());
    };
    for other in ["liggghts", "yade"] {
        if let Some(o) = find(other) {
            outln!(
                "native/{other} cost ratio (wall s per simulated s): {:.4} ({:.1}x faster)",
                bench::ratio(native, o),
                1.0 / bench::ratio(native, o)
            )?;
        }
    }
    Ok(())
}
