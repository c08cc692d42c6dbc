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
    let scene = super::Scene::from_toml_str(text(name)?, name);
    Some(scene.unwrap_or_else(|e| panic!("built-in preset {name} is invalid: {e}")))
}
