//! `cargo bench`: the short version of `bilayer bench s46 --codes native,liggghts,yade
//! --variants` — cost per particle-step and per simulated second of each specialisation, the
//! native/LIGGGHTS and native/YADE ratios, and the ensemble throughput. Prints a table; asserts
//! nothing about time. `BILAYER_BENCH_SECONDS` sets the simulated seconds per case (default 0.2).

use bilayer::codes::Code;
use bilayer::scene::presets;
use bilayer::timing::{self, BenchRow};
use bilayer::valid::ValidScene;

fn main() -> anyhow::Result<()> {
    let seconds: f64 = match std::env::var("BILAYER_BENCH_SECONDS") {
        Ok(text) => text.parse()?,
        Err(_) => 0.2,
    };
    let mut rows: Vec<BenchRow> = Vec::new();
    for name in ["s46", "fz"] {
        let scene = presets::load(name).expect("preset");
        for (case, variant) in timing::specialisation_variants(&scene)? {
            rows.push(timing::native(&variant, &case, seconds, 1)?);
        }
    }
    let s46 = ValidScene::load("s46")?;
    for code in [Code::Liggghts, Code::Yade] {
        match code.sim().locate() {
            Ok(_) => rows.push(timing::external(code, &s46, "s46", seconds)?),
            Err(e) => eprintln!("{} not timed: {e}", code.name()),
        }
    }
    print!("{}", timing::table(&rows));
    let native = rows.iter().find(|r| r.code == "native" && r.case == "s46");
    for other in rows.iter().filter(|r| r.code != "native") {
        if let Some(n) = native {
            println!(
                "native/{} cost ratio: {:.4}",
                other.code,
                timing::ratio(n, other)
            );
        }
    }
    let t = timing::ensemble_throughput(&s46, seconds, 2)?;
    println!(
        "ensemble of {} on {} threads: {:.2} simulated s per wall s, speed-up {:.2} over one after another",
        t.runs, t.threads, t.simulated_per_wall_second, t.speedup
    );
    Ok(())
}
