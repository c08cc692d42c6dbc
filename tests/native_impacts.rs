//! Binary impacts in the native engine against the closed form of the contact formulas.

use bilayer::contact::PairKind;
use bilayer::impact::native::run_impact;
use bilayer::scene::{presets, Integrator, NormalForceSetting, Scene};

/// s46 with every pair's restitution set to `e`, the normal-force `setting` and dt = t_c / n.
fn scene_with(
    e: f64,
    setting: NormalForceSetting,
    steps_per_collision: f64,
    integrator: Integrator,
) -> Scene {
    let mut scene = presets::load("s46").unwrap();
    scene.contact.normal_force = setting;
    for kind in PairKind::ALL {
        scene.contact.pair_mut(kind).restitution = e;
    }
    scene.time.steps_per_collision = Some(steps_per_collision);
    scene.time.integrator = integrator;
    scene.validate().unwrap();
    scene
}

/// Every head-on impact of s46's pairs at 0.1 m/s: (integrator, setting, e, n, kind, outcome).
fn sweep(integrators: &[Integrator], steps: &[f64]) -> Vec<(String, f64, f64)> {
    let mut rows = Vec::new();
    for &integrator in integrators {
        for setting in [NormalForceSetting::Clipped, NormalForceSetting::Attractive] {
            for e in [0.3, 0.5, 0.7, 0.9] {
                for &n in steps {
                    let scene = scene_with(e, setting, n, integrator);
                    for kind in PairKind::ALL {
                        let setup = scene.validated().unwrap().impact_setup(kind, 0.1, 0.0);
                        let out = run_impact(&scene.validated().unwrap(), &setup).unwrap();
                        let label = format!("{integrator:?} {setting:?} e={e} dt=tc/{n} {kind:?}");
                        rows.push((
                            label,
                            out.restitution / e - 1.0,
                            out.contact_time / 2e-5 - 1.0,
                        ));
                    }
                }
            }
        }
    }
    for (label, de, dt) in &rows {
        println!(
            "{label}: restitution {:+.3}%, contact time {:+.3}%",
            100.0 * de,
            100.0 * dt
        );
    }
    rows
}

fn worst<'a>(rows: &'a [(String, f64, f64)], select: &str) -> (&'a str, f64) {
    rows.iter()
        .filter(|r| r.0.contains(select))
        .map(|r| (r.0.as_str(), r.1.abs()))
        .fold(("", 0.0), |a, b| if b.1 > a.1 { b } else { a })
}

/// Plain velocity Verlet (as LIGGGHTS and YADE): the error is first order in dt and depends
/// on where in a step the contact starts; at the presets' dt = t_c/25 it stays within 10%.
#[test]
fn velocity_verlet_restitution_error_is_bounded_at_the_default_dt() {
    let rows = sweep(&[Integrator::VelocityVerlet], &[25.0, 100.0]);
    let (label, err) = worst(&rows, "tc/25 ");
    assert!(
        err < 0.10,
        "worst restitution error at t_c/25: {label} {:+.2}%",
        100.0 * err
    );
    let (label, err) = worst(&rows, "tc/100 ");
    assert!(
        err < 0.025,
        "worst restitution error at t_c/100: {label} {:+.2}%",
        100.0 * err
    );
}

/// bilayer's onset-resolved scheme keeps the clipped model's restitution within 0.5% at
/// dt = t_c/10 and its contact time within 1%.
#[test]
fn onset_resolved_clipped_restitution_within_half_a_percent_at_tenth_of_tc() {
    let rows = sweep(&[Integrator::OnsetResolved], &[10.0]);
    let clipped: Vec<_> = rows
        .into_iter()
        .filter(|r| r.0.contains("Clipped"))
        .collect();
    let (label, err) = worst(&clipped, "tc/10 ");
    assert!(
        err < 0.005,
        "worst clipped restitution error at t_c/10: {label} {:+.3}%",
        100.0 * err
    );
    let time_err = clipped.iter().map(|r| r.2.abs()).fold(0.0, f64::max);
    assert!(
        time_err < 0.01,
        "worst clipped contact-time error at t_c/10: {:+.3}%",
        100.0 * time_err
    );
}
