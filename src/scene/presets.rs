//! Built-in scenes, embedded TOML files (`bilayer scene show NAME` prints one to copy and edit).
//!
//! Two sets. The *verification set* ([`NAMES`]) is the paper's model as the three codes share
//! it, at the dt every stored cross-code reference uses: it tests that the codes agree, and it
//! stays as it is. The *physics set* ([`PHYSICS`]) holds, for a preset, a sibling named
//! `<preset>-physics` that differs from it only where the physics needs it: a tangential law
//! that respects Coulomb at every step, and a dt at which the measured bias of every judged
//! observable is below half a paper-grade standard error (docs/physics.md says how each was
//! chosen).

/// Names of the verification presets, in the order the paper discusses them.
pub const NAMES: [&str; 4] = ["s46", "s52", "ph", "fz"];

/// A physics sibling: its name, the verification preset it is the sibling of, and the stored
/// dt study its time step was chosen from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sibling {
    /// The sibling's name, `<of>-physics`.
    pub name: &'static str,
    /// The verification preset it differs from.
    pub of: &'static str,
    /// The `bilayer converge` study of the sibling's law (a directory of the repository,
    /// holding `converge.json`) whose largest converged dt the sibling takes.
    pub study: &'static str,
}

/// The physics set: the verification presets that have a sibling so far (the others need
/// their dt ladder under the Coulomb-respecting law first: docs/physics.md).
pub const PHYSICS: [Sibling; 1] = [Sibling {
    name: "s46-physics",
    of: "s46",
    study: "reference/converge/capped_s46",
}];

/// The fields in which a physics sibling may differ from its verification preset (TOML
/// paths), besides its name and description.
pub const SIBLING_MAY_DIFFER: [&str; 3] = [
    "contact.tangential_damping_ratio",
    "time.steps_per_collision",
    "time.free_flight",
];

/// Every built-in scene: the verification presets, then the physics siblings.
pub fn all_names() -> impl Iterator<Item = &'static str> {
    NAMES.into_iter().chain(PHYSICS.iter().map(|s| s.name))
}

/// The TOML text of a built-in scene (a verification preset or a physics sibling), or None
/// for an unknown name.
pub fn text(name: &str) -> Option<&'static str> {
    match name {
        "s46" => Some(include_str!("presets/s46.toml")),
        "s52" => Some(include_str!("presets/s52.toml")),
        "ph" => Some(include_str!("presets/ph.toml")),
        "fz" => Some(include_str!("presets/fz.toml")),
        "s46-physics" => Some(include_str!("presets/s46-physics.toml")),
        _ => None,
    }
}

/// A preset, parsed and validated.
pub fn load(name: &str) -> Option<super::Scene> {
    let scene = super::Scene::parse_toml(text(name)?, name).and_then(|s| s.validate().map(|()| s));
    Some(scene.unwrap_or_else(|e| panic!("built-in preset {name} is invalid: {e}")))
}

/// The `ph` preset with its close-packed lattice grown to n x n spheres in a periodic box that
/// holds it exactly (side n spacing by n spacing sqrt(3)/2, m), named "ph-hex<n>": the
/// scaling series' boxes. Not validated: `n` must be even (a periodic hexagonal lattice has an
/// even number of rows), which the scene's validation checks.
pub fn ph_hexagonal_box(n: usize) -> super::Scene {
    let mut scene = load("ph").expect("the ph preset exists");
    let super::Arrangement::Hexagonal { spacing, .. } = scene.lower_layer.arrangement else {
        unreachable!("ph is a hexagonal lattice")
    };
    scene.name = format!("ph-hex{n}");
    scene.description =
        format!("periodic {n} x {n} hexagonal close-packed mobile lower layer, one Delrin tracer");
    scene.lower_layer.arrangement = super::Arrangement::Hexagonal {
        nx: n,
        ny: n,
        spacing,
    };
    let side = n as f64 * spacing;
    scene.geometry = super::Geometry::Periodic {
        lx: side,
        ly: side * 3f64.sqrt() / 2.0,
    };
    scene
}
