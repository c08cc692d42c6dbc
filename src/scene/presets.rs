//! Built-in scenes, embedded TOML files (`bilayer scene show NAME` prints one to copy and edit).

/// Names of the presets, in the order the paper discusses them.
pub const NAMES: [&str; 4] = ["s46", "s52", "ph", "fz"];

/// The TOML text of a preset, or None for an unknown name.
pub fn text(name: &str) -> Option<&'static str> {
    match name {
        "s46" => Some(include_str!("presets/s46.toml")),
        "s52" => Some(include_str!("presets/s52.toml")),
        "ph" => Some(include_str!("presets/ph.toml")),
        "fz" => Some(include_str!("presets/fz.toml")),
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
