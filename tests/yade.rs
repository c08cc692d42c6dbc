//! YADE: emitted scripts (snapshot, committed copies, refusals), the frame parser (round trip
//! and every error), and live runs (tests with `yade` in the name need the binary).

use crate::support;
use bilayer::codes::yade::{self, emit, parse_frames, ParseError, YADE};
use bilayer::contact::impact::ImpactSetup;
use bilayer::contact::PairKind;
use bilayer::scene::{placement, presets, NormalForceSetting, Scene};
use std::path::PathBuf;

/// Set to regenerate `yade_scripts/` from the generator.
const REGENERATE: &str = "BILAYER_REGENERATE_YADE_SCRIPTS";

fn preset(name: &str) -> Scene {
    presets::load(name).unwrap()
}

fn script_of(scene: &Scene) -> yade::Script {
    emit(scene, &placement::place(scene, 0)).unwrap()
}

#[test]
fn committed_yade_scripts_match_the_generator() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("yade_scripts");
    for name in presets::NAMES {
        let script = script_of(&preset(name));
        if std::env::var_os(REGENERATE).is_some() {
            yade::write_script(&dir, &script).unwrap();
        }
        let path = dir.join(script.main_file());
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == script.main_text(),
            "{} differs from what the generator emits for preset {name}; regenerate with \
             `{REGENERATE}=1 cargo test committed_yade_scripts`",
            path.display()
        );
    }
}

#[test]
fn s46_script_snapshot() {
    insta::assert_snapshot!(script_of(&preset("s46")).main_text());
}

/// Onset phases tried per pair: the contact begins this fraction of a step after a step.
const ONSET_PHASES: [f64; 4] = [0.0, 0.25, 0.5, 0.75];

/// The s46 impacts, head-on at about 0.1 m/s, per pair kind and onset phase: the normal speed
/// is raised slightly so that the 0.02 r1 approach lasts a fractional number of steps.
fn s46_impacts() -> (Scene, Vec<ImpactSetup>) {
    let scene = preset("s46");
    let mut setups = Vec::new();
    for kind in PairKind::ALL {
        let base = ImpactSetup::from_scene(&scene, kind, 0.1, 0.0);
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
fn yade_binary_collisions_match_set_restitution() {
    let Some(binary) = support::require(&YADE) else {
        return;
    };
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
