//! Synthetic result directories with known values, written as `bilayer run` writes them.

use bilayer::scene::Scene;
use bilayer::stats::histogram::PdfPoint;
use bilayer::stats::{
    Cut, ErrorBars, ErrorSource, ErrorStatus, GroupSummary, Quoted, SeedScatter, Species, Summary,
    VelocityKind,
};
use std::path::Path;

/// The paper's radial cuts r/R.
pub const CUTS: [f64; 5] = [0.409, 0.591, 0.682, 0.773, 0.864];
/// Cell radius of s46 (m).
const RADIUS: f64 = 0.0127;

/// The s46 preset sampled for 2 s with the paper's five cuts.
pub fn scene() -> Scene {
    let mut scene = bilayer::scene::presets::load("s46").expect("s46 preset");
    scene.time.sample = 2.0;
    scene.sampling.radial_cuts = CUTS.to_vec();
    scene
}

/// A non-Gaussian pdf (stretched exponential), zero beyond |v/sigma| = 5.5 and in the bin at
/// v/sigma = -4.1, on the 80 bins of 0.2 sigma that `bilayer run` writes.
fn pdf() -> Vec<PdfPoint> {
    (0..80)
        .map(|j| {
            let x: f64 = -7.9 + 0.2 * j as f64;
            let empty = x.abs() > 5.5 || (x + 4.1).abs() < 1e-9;
            PdfPoint {
                v_over_sigma: x,
                pdf: if empty {
                    0.0
                } else {
                    0.45 * (-x.abs().powf(1.5) / 1.5).exp()
                },
                gaussian: (-0.5 * x * x).exp() / (2.0 * std::f64::consts::PI).sqrt(),
            }
        })
        .collect()
}

fn errors(errs: Option<(f64, f64)>) -> ErrorBars {
    ErrorBars {
        status: match errs {
            Some(_) => ErrorStatus::Reliable,
            None => ErrorStatus::TooFewBlocks,
        },
        tau_int_frames: Some(40.0),
        tau_int_s: Some(0.042),
        block_frames: errs.map(|_| 512),
        block_s: errs.map(|_| 0.536),
        blocks: errs.map(|_| 24),
        mean_v2_err: errs.map(|e| e.0),
        flatness_err: errs.map(|e| e.1),
    }
}

/// The quote of a group with plateau errors `errs` (24 blocks: 23 degrees of freedom).
fn quoted(errs: Option<(f64, f64)>) -> Quoted {
    Quoted {
        source: match errs {
            Some(_) => ErrorSource::Blocking,
            None => ErrorSource::None,
        },
        reason: "fixture".to_string(),
        mean_v2_err: errs.map(|e| e.0),
        flatness_err: errs.map(|e| e.1),
        dof: errs.map(|_| 23.0),
        ..Quoted::default()
    }
}

/// One group: <v^2> (m^2/s^2), F, and errors (of <v^2>, of F) if known.
fn group(
    kind: VelocityKind,
    species: Species,
    cut: Cut,
    v2: f64,
    f: f64,
    errs: Option<(f64, f64)>,
) -> GroupSummary {
    GroupSummary {
        kind,
        species,
        cut,
        samples: 10_000,
        non_finite: 0,
        mean_v: 0.0,
        mean_v2: v2,
        mean_v4: f * v2 * v2,
        flatness: f,
        flatness_undefined: None,
        errors: errors(errs),
        quoted: quoted(errs),
        levels: Vec::new(),
        seeds: SeedScatter {
            mean_v2: None,
            flatness: None,
            per_run: Vec::new(),
        },
        sigma: v2.sqrt(),
        pdf: pdf(),
    }
}

/// Camera groups of both species, full cell then the `cuts` (r/R), with <v^2> falling and F rising
/// with r/R; every F shifted by `f_shift`; errors of (1.5e-6 m^2/s^2, 0.05) for the lower
/// layer and (1.2e-4 m^2/s^2, 0.2) for the tracer if `with_errors`. One instantaneous group
/// follows, which the report must leave out.
pub fn summary(cuts: &[f64], f_shift: f64, with_errors: bool) -> Summary {
    let cuts = std::iter::once(Cut::All).chain(cuts.iter().map(|&f| Cut::Within {
        r_over_radius: f,
        r: f * RADIUS,
    }));
    let mut groups = Vec::new();
    for species in Species::ALL {
        for (k, cut) in cuts.clone().enumerate() {
            let k = k as f64;
            let (v2, f, errs) = match species {
                Species::Lower => (80e-6 - 2e-6 * k, 4.0 + 0.1 * k, (1.5e-6, 0.05)),
                Species::Tracer => (1.7e-3 - 2e-5 * k, 2.8 + 0.02 * k, (1.2e-4, 0.2)),
            };
            let errs = with_errors.then_some(errs);
            groups.push(group(
                VelocityKind::Camera,
                species,
                cut,
                v2,
                f + f_shift,
                errs,
            ));
        }
    }
    groups.push(group(
        VelocityKind::Instantaneous,
        Species::Tracer,
        Cut::All,
        9.9,
        9.9,
        None,
    ));
    Summary {
        frame_interval: 0.0010472,
        frames: 1911,
        runs: 1,
        groups,
    }
}

/// Writes summary.json, run.json (marked complete) and scene.toml of `scene` run by `code`
/// into `dir`.
pub fn write_result(dir: &Path, scene: &Scene, code: &str, summary: &Summary) {
    std::fs::create_dir_all(dir).unwrap();
    bilayer::output::write_statistics(summary, dir).unwrap();
    std::fs::write(dir.join("scene.toml"), scene.to_toml_string()).unwrap();
    let run = serde_json::json!({
        "status": "complete",
        "bilayer_version": "0.1.0",
        "code": code,
        "scene": scene.name,
        "scene_sha256": scene.hash_hex(),
        "runs": [{"run": 0, "detail": format!("{code} engine"), "steps": 6250475, "frames": 1911,
                  "wall_seconds": 3.8, "max_overlap_ratio": null}],
        "dt_s": scene.dt(),
        "frame_interval_s": scene.frame_interval(),
        "settle_s": scene.time.settle,
        "transient_s": scene.time.transient,
        "sample_s": scene.time.sample,
        "wall_seconds": 3.9
    });
    std::fs::write(
        dir.join("run.json"),
        serde_json::to_string_pretty(&run).unwrap(),
    )
    .unwrap();
}
