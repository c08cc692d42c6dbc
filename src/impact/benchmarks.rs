//! The impacts of the ladder, built from a scene.

use super::closed_form::{expected, slip_mass_ratio, Expected};
use crate::contact::PairKind;
use crate::impact::setup::ImpactSetup;
use crate::scene::{NormalForceSetting, PairSpec, Scene, SceneError};
use crate::valid::ValidScene;

/// Normal approach speed of the head-on impacts (m/s), a typical lower-layer speed.
pub const NORMAL_SPEED: f64 = 0.1;
/// Impact speed of the oblique impacts (m/s), split into normal and tangential parts.
pub const OBLIQUE_SPEED: f64 = 0.2;
/// Restitutions of the head-on impacts.
pub const RESTITUTIONS: [f64; 4] = [0.3, 0.5, 0.7, 0.9];
/// Incidence angles of the oblique impacts, from the normal (degrees).
pub const INCIDENCE_DEG: [f64; 9] = [5.0, 15.0, 25.0, 35.0, 45.0, 55.0, 65.0, 75.0, 85.0];
/// Friction of the oblique impacts.
pub const OBLIQUE_FRICTION: f64 = 0.3;

/// One impact of the ladder with its closed-form outcome.
#[derive(Debug, Clone)]
pub struct Benchmark {
    /// Short label, e.g. "plate e=0.5 clipped" or "oblique 35 deg".
    pub name: String,
    /// The scene the impact's pair comes from (native impacts read it).
    pub scene: ValidScene,
    /// The impact.
    pub setup: ImpactSetup,
    /// Its closed-form outcome.
    pub expected: Expected,
    /// Incidence angle from the normal (degrees), for oblique impacts.
    pub incidence_deg: Option<f64>,
}

/// Head-on impacts: lower sphere on the plate and lower sphere on lower sphere, for every
/// e in [`RESTITUTIONS`] and both normal-force settings, at `base`'s dt and t_c.
pub fn normal_benchmarks(base: &Scene) -> Result<Vec<Benchmark>, SceneError> {
    let mut out = Vec::new();
    for setting in [NormalForceSetting::Clipped, NormalForceSetting::Attractive] {
        for e in RESTITUTIONS {
            let scene = with_pairs(base, setting, |p| p.restitution = e)?;
            for (label, kind) in [
                ("plate", PairKind::LowerPlate),
                ("sphere", PairKind::LowerLower),
            ] {
                let setup = scene.impact_setup(kind, NORMAL_SPEED, 0.0);
                out.push(benchmark(
                    format!("{label} e={e} {}", setting_name(setting)),
                    &scene,
                    setup,
                    None,
                ));
            }
        }
    }
    Ok(out)
}

/// Oblique impacts of a lower sphere on the plate at [`INCIDENCE_DEG`], speed
/// [`OBLIQUE_SPEED`], friction [`OBLIQUE_FRICTION`] and `base`'s restitution and setting.
pub fn oblique_benchmarks(base: &Scene) -> Result<Vec<Benchmark>, SceneError> {
    let scene = with_pairs(base, base.contact.normal_force, |p| {
        p.friction = OBLIQUE_FRICTION
    })?;
    Ok(INCIDENCE_DEG
        .iter()
        .map(|&deg| {
            let (vt, vn) = (
                OBLIQUE_SPEED * deg.to_radians().sin(),
                OBLIQUE_SPEED * deg.to_radians().cos(),
            );
            let setup = scene.impact_setup(PairKind::LowerPlate, vn, vt);
            benchmark(format!("oblique {deg} deg"), &scene, setup, Some(deg))
        })
        .collect())
}

fn benchmark(
    name: String,
    scene: &ValidScene,
    setup: ImpactSetup,
    incidence_deg: Option<f64>,
) -> Benchmark {
    let c = &scene.contact;
    // The scaled-oscillator closed forms need k_t/k_n = gamma_t/gamma_n = m_t / m.
    let fraction = 1.0 / slip_mass_ratio(c.rotation);
    let matched = (c.tangential_stiffness_ratio - fraction).abs() < 1e-12
        && (c.tangential_damping_ratio - fraction).abs() < 1e-12;
    Benchmark {
        name,
        scene: scene.clone(),
        expected: expected(&setup, matched).expect("validated pairs are underdamped"),
        setup,
        incidence_deg,
    }
}

/// `base` with `setting` and `change` applied to every pair, validated. A frozen lower layer
/// is made mobile: its spheres are kinematic in the scene, but the ladder impacts a free lower
/// sphere to test the contact law itself (a frozen sphere would ignore its initial velocity).
/// Bodies (`lower_layer.body`) are dropped for the same reason: the ladder's two lower spheres
/// would be one dimer's members, which never touch (a rigid dimer) or are tethered.
fn with_pairs(
    base: &Scene,
    setting: NormalForceSetting,
    change: impl Fn(&mut PairSpec),
) -> Result<ValidScene, SceneError> {
    let mut scene = base.clone();
    scene.lower_layer.frozen = false;
    scene.lower_layer.body = None;
    scene.contact.normal_force = setting;
    let c = &mut scene.contact;
    for pair in [
        &mut c.lower_lower,
        &mut c.lower_tracer,
        &mut c.lower_plate,
        &mut c.tracer_plate,
        &mut c.lower_wall,
        &mut c.tracer_wall,
        &mut c.tracer_floor,
    ] {
        change(pair);
    }
    scene.validated()
}

/// "clipped" or "attractive".
pub fn setting_name(setting: NormalForceSetting) -> &'static str {
    match setting {
        NormalForceSetting::Clipped => "clipped",
        NormalForceSetting::Attractive => "attractive",
    }
}
