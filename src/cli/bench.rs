//! `bilayer bench`: the cost of each code on the same scene and dt, the native/other ratios,
//! the saving of each specialisation and the ensemble throughput.

use super::{note, out, outln};
use bilayer::codes::Code;
use bilayer::timing::{self, BenchRow};
use bilayer::valid::ValidScene;
use std::path::Path;

/// What `bilayer bench` measures.
pub struct BenchArgs<'a> {
    pub scenes: &'a [String],
    pub codes: &'a [Code],
    pub seconds: f64,
    pub repeats: usize,
    pub variants: bool,
    pub scaling: &'a [usize],
    pub scaling_layout: timing::ScalingLayout,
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
    let mut scenes = Vec::with_capacity(args.scenes.len());
    for name in args.scenes {
        let mut scene = ValidScene::load(name)?.into_scene();
        args.flags.apply_to(&mut scene);
        let scene = ValidScene::new(scene)?;
        // The timed scene (settle = --seconds) must itself be a valid scene: bounded steps.
        timing::timing_scene(&scene, args.seconds).validate()?;
        scenes.push(scene);
    }
    let Some(first) = scenes.first() else {
        anyhow::bail!("no scene to time; name at least one preset or scene file");
    };
    let load_start = timing::load_averages();
    let mut rows: Vec<BenchRow> = Vec::new();
    for scene in &scenes {
        time_scene(&args, scene, &mut rows)?;
    }
    let scaling = time_scaling(&args)?;
    rows.extend(scaling.iter().cloned());
    let throughput = if args.throughput_runs > 0 {
        note!(
            "timing an ensemble of {} native runs of {} ...",
            args.throughput_runs,
            first.name
        );
        Some(timing::ensemble_throughput(
            first,
            args.seconds,
            args.throughput_runs,
        )?)
    } else {
        None
    };
    let load_end = timing::load_averages();
    if let Some(dir) = args.out {
        if let Some(t) = &throughput {
            bilayer::output::write_json(&dir.join("throughput.json"), t)?;
        }
        bilayer::output::write_json(&dir.join("bench.json"), &rows)?;
        bilayer::output::write_csv(&dir.join("bench.csv"), &rows)?;
        note!("wrote bench.json and bench.csv in {}", dir.display());
    }
    /// `bilayer bench --json`: the rows of bench.json, the throughput.json record and the load.
    #[derive(serde::Serialize)]
    struct BenchJson<'a, T: serde::Serialize> {
        rows: &'a [BenchRow],
        throughput: Option<&'a T>,
        load_average_start: Option<[f64; 3]>,
        load_average_end: Option<[f64; 3]>,
    }
    let summary = BenchJson {
        rows: &rows,
        throughput: throughput.as_ref(),
        load_average_start: load_start,
        load_average_end: load_end,
    };
    if args.flags.print_json(&summary)? {
        return Ok(());
    }
    out!("{}", timing::table(&rows))?;
    if !scaling.is_empty() {
        out!(
            "scaling series ({}, {} simulated s each):\n{}",
            args.scaling_layout.describe(),
            args.seconds,
            timing::scaling_table(&scaling)
        )?;
    }
    outln!(
        "load average (1, 5, 15 min) at the start: {}; at the end: {} (on {} cores; above that the \
         wall times are inflated: compare the ratios, not the figures)",
        load_text(load_start),
        load_text(load_end),
        std::thread::available_parallelism().map_or(0, |n| n.get())
    )?;
    for scene in &scenes {
        print_ratios(&rows, &scene.name)?;
    }
    if let Some(t) = &throughput {
        outln!(
            "ensemble ({}): {} runs on {} threads: {:.3} wall s (one run alone {:.3} s), {:.2} simulated s per wall s, speed-up {:.2}",
            first.name, t.runs, t.threads, t.ensemble_wall_seconds, t.single_wall_seconds,
            t.simulated_per_wall_second, t.speedup
        )?;
    }
    Ok(())
}

fn load_text(load: Option<[f64; 3]>) -> String {
    load.map_or_else(
        || "unknown".to_string(),
        |[a, b, c]| format!("{a:.2} {b:.2} {c:.2}"),
    )
}

/// Times every code of `args` on `scene` (and, for native, its variants), appending rows.
fn time_scene(
    args: &BenchArgs,
    scene: &ValidScene,
    rows: &mut Vec<BenchRow>,
) -> anyhow::Result<()> {
    let cases = if args.variants {
        timing::specialisation_variants(scene)?
    } else {
        vec![(scene.name.clone(), scene.clone())]
    };
    let s = args.seconds;
    for &code in args.codes {
        if code.capabilities().in_process {
            for (case, variant) in &cases {
                note!(
                    "timing {} {case} for {s} simulated s x {} ...",
                    code.name(),
                    args.repeats
                );
                rows.push(timing::native(variant, case, s, args.repeats)?);
            }
        } else {
            note!(
                "timing {} {} for {s} simulated s ...",
                code.name(),
                scene.name
            );
            rows.push(timing::external(code, scene, &scene.name, s)?);
        }
    }
    Ok(())
}

/// Times the native engine on the scaling series `--scaling` (every box checked first).
fn time_scaling(args: &BenchArgs) -> anyhow::Result<Vec<BenchRow>> {
    let mut boxes = Vec::with_capacity(args.scaling.len());
    for &n in args.scaling {
        let scene = timing::scaling_box(args.scaling_layout, n)
            .map_err(|e| anyhow::anyhow!("--scaling {n}: {e}"))?;
        timing::timing_scene(&scene, args.seconds).validate()?;
        boxes.push(scene);
    }
    let mut rows = Vec::with_capacity(boxes.len());
    for scene in &boxes {
        note!(
            "timing native {} ({} spheres) for {} simulated s x {} ...",
            scene.name,
            timing::mobile_count(scene),
            args.seconds,
            args.repeats
        );
        rows.push(timing::native(
            scene,
            &scene.name,
            args.seconds,
            args.repeats,
        )?);
    }
    Ok(rows)
}

/// Prints the cost ratios of the in-process engine to every other code for the unmodified
/// scene `case`.
fn print_ratios(rows: &[BenchRow], case: &str) -> anyhow::Result<()> {
    let find = |code: Code| {
        rows.iter()
            .find(|r| r.code == code.name() && r.case == case)
    };
    let (own, others): (Vec<Code>, Vec<Code>) = Code::ALL
        .into_iter()
        .partition(|c| c.capabilities().in_process);
    for own in own {
        let Some(mine) = find(own) else { continue };
        for other in others.iter().filter_map(|&c| find(c)) {
            outln!(
                "{case}: {}/{} cost ratio (wall s per simulated s): {:.4} ({:.1}x faster)",
                own.name(),
                other.code,
                timing::ratio(mine, other),
                1.0 / timing::ratio(mine, other)
            )?;
        }
    }
    Ok(())
}
