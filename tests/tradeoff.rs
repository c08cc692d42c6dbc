//! The speed/accuracy sweep on a small grid: errors fall with the step, the onset-resolved
//! scheme beats velocity Verlet at the same dt, every point has a measured cost, the front is
//! marked. No timing is asserted, only that a cost was measured.

use bilayer::codes::Code;
use bilayer::jobs::{self, Plan};
use bilayer::scene::{presets, Integrator};
use bilayer::tradeoff::{self, observables, GridConfig, TradeoffPoint};

fn small_config(external: Vec<Code>) -> GridConfig {
    GridConfig {
        steps_per_collision: vec![10.0, 50.0],
        collision_times: vec![2e-5],
        integrators: vec![Integrator::VelocityVerlet, Integrator::OnsetResolved],
        phases: 3,
        cost_seconds: 0.002,
        ensemble_settle: 0.0,
        ensemble_sample: 0.0,
        ensemble_runs: 0,
        external,
        external_cost_seconds: 0.002,
    }
}

fn find<'a>(points: &'a [TradeoffPoint], code: &str, scheme: &str, n: f64) -> &'a TradeoffPoint {
    points
        .iter()
        .find(|p| p.code == code && p.scheme == scheme && p.steps_per_collision == n)
        .unwrap_or_else(|| panic!("no point {code} {scheme} n = {n}"))
}

#[test]
fn native_sweep_errors_fall_with_the_step_and_onset_resolved_beats_verlet() {
    let scene = presets::load("s46").unwrap();
    let points = tradeoff::run(&scene, &small_config(vec![]), &mut |_| {}).unwrap();
    assert_eq!(points.len(), 4);
    let worst = |scheme, n| {
        find(&points, "native", scheme, n)
            .restitution_worst
            .unwrap()
    };
    assert!(worst("velocity_verlet", 50.0) < worst("velocity_verlet", 10.0));
    for n in [10.0, 50.0] {
        assert!(
            worst("onset_resolved", n) < worst("velocity_verlet", n),
            "n = {n}: onset {} vs verlet {}",
            worst("onset_resolved", n),
            worst("velocity_verlet", n)
        );
    }
    // The documented accuracy of the onset-resolved clipped scheme at t_c/10.
    assert!(
        worst("onset_resolved", 10.0) < 0.01,
        "{}",
        worst("onset_resolved", 10.0)
    );
    for p in &points {
        assert!(p.note.is_empty(), "{}", p.note);
        assert!(p.cost.unwrap() > 0.0);
        assert!(p.energy_error.unwrap() < 0.02, "{:?}", p.energy_error);
        assert!(p.restitution_rms.unwrap() <= p.restitution_worst.unwrap());
    }
    assert!(points.iter().any(|p| p.pareto));
    let csv = bilayer::output::csv_text(&points).unwrap();
    assert_eq!(csv.lines().count(), points.len() + 1);
}

#[test]
fn a_refused_point_keeps_its_reason_and_the_sweep_goes_on() {
    let scene = presets::load("s46").unwrap();
    let mut config = small_config(vec![]);
    config.steps_per_collision = vec![0.5, 10.0]; // dt = 2 t_c: beyond the stability limit
    config.integrators = vec![Integrator::VelocityVerlet];
    let points = tradeoff::run(&scene, &config, &mut |_| {}).unwrap();
    assert!(
        points[0].note.contains("stability limit"),
        "{}",
        points[0].note
    );
    assert!(points[0].restitution_worst.is_none() && !points[0].pareto);
    assert!(points[1].note.is_empty() && points[1].restitution_worst.is_some());
}

#[test]
#[ignore = "needs liggghts and yade"]
fn liggghts_and_yade_live_sweep_points_have_restitution_errors_and_cost() {
    let (Some(_), Some(_)) = (
        crate::support::require(&bilayer::codes::liggghts::LIGGGHTS),
        crate::support::require(&bilayer::codes::yade::YADE),
    ) else {
        return;
    };
    let scene = presets::load("s46").unwrap();
    let mut config = small_config(vec![Code::Liggghts, Code::Yade]);
    config.steps_per_collision = vec![25.0];
    config.integrators = vec![];
    let points = tradeoff::run(&scene, &config, &mut |_| {}).unwrap();
    for p in &points {
        assert!(p.note.is_empty(), "{}: {}", p.code, p.note);
        // Both codes are velocity Verlet: a few per cent at t_c/25, as the native scheme.
        assert!(
            p.restitution_worst.unwrap() < 0.1,
            "{}: {:?}",
            p.code,
            p.restitution_worst
        );
        assert!(p.cost.unwrap() > 0.0);
    }
}

/// A plan of `runs` short s46 runs at n steps per collision with `integrator`, run to the end.
fn short_plan(dir: &std::path::Path, n: f64, integrator: Integrator, runs: u64) -> Plan {
    let mut scene = presets::load("s46").unwrap();
    scene.time.steps_per_collision = Some(n);
    scene.time.integrator = integrator;
    scene.time.settle = 0.02;
    scene.time.transient = 0.0;
    scene.time.sample = 0.1;
    scene.validate().unwrap();
    let plan = Plan::create(dir, &scene, &[Code::Native], runs).unwrap();
    for chunk in plan.chunks() {
        jobs::run_chunk(&plan, chunk, None, &|_| {}).unwrap();
    }
    plan
}

#[test]
fn observable_trade_of_plans_reports_every_bias_with_its_error_and_a_cost() {
    let tmp = tempfile::tempdir().unwrap();
    let (reference, coarse) = (tmp.path().join("ref"), tmp.path().join("coarse"));
    short_plan(&reference, 25.0, Integrator::VelocityVerlet, 4);
    short_plan(&coarse, 10.0, Integrator::OnsetResolved, 4);
    std::fs::write(coarse.join("load.txt"), "0.5\n1.5\n").unwrap();
    let rows = observables::observe(
        &[reference.clone(), coarse.clone()],
        &reference,
        &|d: &std::path::Path| {
            std::fs::read_to_string(d.join("load.txt"))
                .ok()
                .map(|_| 1.0)
        },
        2,
    )
    .unwrap();
    assert_eq!(rows.len(), 2);
    // The reference against itself: no bias, an error band, never "biased".
    let r = &rows[0];
    assert_eq!(
        (
            r.lower_v2_bias,
            r.lower_f_bias,
            r.tracer_v2_bias,
            r.tracer_f_bias
        ),
        (0.0, 0.0, 0.0, 0.0)
    );
    assert!(r.lower_f_bias_err > 0.0 && r.tracer_f_bias_err > 0.0);
    assert_ne!(r.verdict, observables::Verdict::Biased);
    assert!(r.loaded, "no recorded load: marked loaded");
    let c = &rows[1];
    assert_eq!(
        (c.scheme.as_str(), c.steps_per_collision, c.runs),
        ("onset_resolved", 10.0, 4)
    );
    for v in [
        c.lower_v2_bias,
        c.lower_v2_bias_err,
        c.tracer_f_bias,
        c.tracer_f_bias_err,
        c.cost,
        c.wall_to_paper_grade,
    ] {
        assert!(v.is_finite(), "{c:?}");
    }
    assert!(c.cost > 0.0 && c.cost_min <= c.cost && c.cost <= c.cost_max);
    assert_eq!((c.load_average, c.loaded), (Some(1.0), false));
    let table = observables::table(&rows);
    assert!(table.contains("onset_resolved") && table.contains("velocity_verlet"));
    // An unfinished plan is refused, saying how to finish it.
    let unfinished = tmp.path().join("unfinished");
    let mut scene = presets::load("s46").unwrap();
    scene.time.sample = 0.1;
    Plan::create(&unfinished, &scene, &[Code::Native], 2).unwrap();
    let err = observables::observe(&[unfinished], &reference, &|_| None, 2)
        .unwrap_err()
        .to_string();
    assert!(err.contains("jobs run"), "{err}");
}
