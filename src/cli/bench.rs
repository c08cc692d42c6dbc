//! `bilayer bench`: the cost of each code on the same scene and dt.

use bilayer::bench::{self, BenchRow};
use bilayer::scene::Scene;
use std::path::Path;

pub fn run(
    scene: &str,
    codes: &[String],
    seconds: f64,
    repeats: usize,
    variants: bool,
    out: Option<&Path>,
) -> anyhow::Result<()> {
    let scene = Scene::load(scene)?;
    let cases = if variants {
        bench::specialisation_variants(&scene)
    } else {
        vec![(scene.name.clone(), scene.clone())]
    };
    let mut rows: Vec<BenchRow> = Vec::new();
    for code in codes {
        match code.as_str() {
            "native" => {
                for (case, s) in &cases {
                    eprintln!("timing native {case} for {seconds} simulated s x {repeats} ...");
                    rows.push(bench::native(s, case, seconds, repeats)?);
                }
            }
            other => anyhow::bail!("unknown code '{other}' in --codes; use native, liggghts, yade"),
        }
    }
    print!("{}", bench::table(&rows));
    if let Some(dir) = out {
        bilayer::output::write_json(&dir.join("bench.json"), &rows)?;
        bilayer::output::write_csv(&dir.join("bench.csv"), &rows)?;
        eprintln!("wrote {}/bench.json and bench.csv", dir.display());
    }
    Ok(())
}
