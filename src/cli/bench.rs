//! `bilayer bench`: the cost of each code on the same scene and dt, the native/other ratios,
//! the saving of each specialisation and the ensemble throughput.

use super::{note, out, outln};
use bilayer::bench::{self, BenchRow};
use bilayer::scene::ValidScene;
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
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    args.external.apply();
    let scene = ValidScene::load(args.scene)?;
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
    out!("{}", bench::table(&rows))?;
    print_ratios(&rows, &scene.name)?;
    if args.throughput_runs > 0 {
        note!(
            "timing an ensemble of {} native runs ...",
            args.throughput_runs
        );
        let t = bench::ensemble_throughput(&scene, args.seconds, args.throughput_runs)?;
        outln!(
            "ensemble: {} runs on {} threads: {:.3} wall s (one run alone {:.3} s), {:.2} simulated s per wall s, speed-up {:.2}",
            t.runs, t.threads, t.ensemble_wall_seconds, t.single_wall_seconds,
            t.simulated_per_wall_second, t.speedup
        )?;
        if let Some(dir) = args.out {
            bilayer::output::write_json(&dir.join("throughput.json"), &t)?;
        }
    }
    if let Some(dir) = args.out {
        bilayer::output::write_json(&dir.join("bench.json"), &rows)?;
        bilayer::output::write_csv(&dir.join("bench.csv"), &rows)?;
        note!("wrote bench.json and bench.csv in {}", dir.display());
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
