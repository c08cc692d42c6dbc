//! Binary impacts in YADE against the set restitution, collision time and Coulomb friction.

use super::{preset, yade_lock};
use crate::support;
use bilayer::codes::yade::{self, YADE};
use bilayer::contact::PairKind;
use bilayer::impact::setup::ImpactSetup;
use bilayer::scene::Scene;

/// Onset phases tried per pair: the contact begins this fraction of a step after a step.
const ONSET_PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];

/// The s46 impacts, head-on at about 0.1 m/s, per pair kind and onset phase: the normal speed
/// is raised slightly so that the 0.02 r1 approach lasts a fractional number of steps.
fn s46_impacts() -> (Scene, Vec<ImpactSetup>) {
    let scene = preset("s46");
    let mut setups = Vec::new();
    for kind in PairKind::ALL {
        let base = scene.validated().unwrap().impact_setup(kind, 0.1, 0.0);
        let approach_steps = 0.02 * base.radius1 / (base.normal_speed * base.dt);
        for phase in ONSET_PHASES {
            let normal_speed = base.normal_speed * approach_steps / (approach_steps - phase);
            setups.push(ImpactSetup {
                normal_speed,
                ..base
            });
        }
    }
    (scene, setups)
}

/// Restitution error a step dt explains for a pair: the leapfrog samples the spring force at
/// step starts, so the impulse of the partial step at the onset and at the release of the
/// contact is wrong by up to k_n v dt^2 each, i.e. |e - e_set| <= 2 k_n dt^2 / m_eff.
fn restitution_tolerance(setup: &ImpactSetup) -> f64 {
    2.0 * setup.params.kn * setup.dt * setup.dt / setup.params.m_eff
}

#[test]
#[ignore = "needs yade"]
fn yade_binary_collisions_match_set_restitution() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let (scene, setups) = s46_impacts();
    let impacts = yade::run_impacts(&binary, &setups).unwrap();
    let (t_c, dt) = (scene.contact.collision_time, scene.dt());
    let mut table = String::new();
    for (setup, impact) in setups.iter().zip(&impacts) {
        let o = impact.outcome;
        table += &format!(
            "{:?} v_n {:.6}: e set {:.4} YADE {:.4} (tol {:.4}); t_c YADE {:.4e} s; max overlap {:.3e} m\n",
            setup.kind,
            setup.normal_speed,
            setup.params.restitution,
            o.restitution,
            restitution_tolerance(setup),
            o.contact_time,
            o.max_overlap
        );
    }
    eprintln!("{table}");
    for (setup, impact) in setups.iter().zip(&impacts) {
        let phys = impact.phys.expect("every impact makes contact");
        let p = &setup.params;
        for (what, ours, theirs) in [
            ("kn", p.kn, phys.kn),
            ("gamma_n", p.gamma_n, phys.cn),
            ("kt", p.kt, phys.ks),
            ("gamma_t", p.gamma_t, phys.cs),
            ("mu", p.mu, phys.tan_friction),
        ] {
            assert!(
                ((theirs - ours) / ours).abs() < 1e-9,
                "{:?}: YADE's {what} = {theirs:e}, ours {ours:e}",
                setup.kind
            );
        }
        let o = impact.outcome;
        let (e, tol) = (p.restitution, restitution_tolerance(setup));
        assert!(
            (o.restitution - e).abs() <= tol,
            "{:?}: YADE e = {:.5}, set {e} (tolerance {tol:.4})\n{table}",
            setup.kind,
            o.restitution
        );
        assert!(
            (o.contact_time - t_c).abs() <= dt,
            "{:?}: YADE t_c = {:.4e} s, set {t_c:e} s (tolerance dt = {dt:e} s)\n{table}",
            setup.kind,
            o.contact_time
        );
    }
}

#[test]
#[ignore = "needs yade"]
fn yade_sliding_impact_obeys_coulomb() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
    let _one = yade_lock();
    let scene = preset("s46");
    // Tangential 1 m/s against normal 0.1 m/s: the contact slides throughout, so the
    // tangential impulse is mu times the normal one, m v_n (1 + e). For a solid sphere on an
    // immovable plane the contact point then slows by 7/2 of the centre's change.
    let kinds = [
        PairKind::LowerPlate,
        PairKind::TracerFloor,
        PairKind::LowerWall,
    ];
    let setups: Vec<_> = kinds
        .iter()
        .map(|&k| scene.validated().unwrap().impact_setup(k, 0.1, 1.0))
        .collect();
    let impacts = yade::run_impacts(&binary, &setups).unwrap();
    for (setup, impact) in setups.iter().zip(&impacts) {
        let o = impact.outcome;
        let (mu, vn, vt) = (setup.params.mu, setup.normal_speed, setup.tangential_speed);
        let normal_impulse = vn * (1.0 + o.restitution); // per unit mass
        let ratio = 1.0 - 3.5 * mu * normal_impulse / vt;
        let spin = 2.5 * mu * normal_impulse / setup.radius1;
        eprintln!(
            "{:?}: tangential ratio YADE {:.5} Coulomb {ratio:.5}; spin YADE {:.3} Coulomb {spin:.3} rad/s",
            setup.kind, o.tangential_ratio, o.spin
        );
        assert!(
            (o.tangential_ratio - ratio).abs() < 1e-3,
            "{:?}: tangential ratio {} vs {ratio}",
            setup.kind,
            o.tangential_ratio
        );
        assert!(
            (o.spin / spin - 1.0).abs() < 1e-3,
            "{:?}: spin {} vs {spin}",
            setup.kind,
            o.spin
        );
    }
}

#[test]
fn impact_without_normal_speed_is_refused_before_yade_starts() {
    let scene = preset("s46");
    let setup = scene
        .validated()
        .unwrap()
        .impact_setup(PairKind::LowerPlate, 0.0, 0.0);
    let err = yade::run_impact(std::path::Path::new("/nonexistent/yade"), &setup).unwrap_err();
    assert!(err.to_string().contains("normal speed > 0"), "{err}");
}
