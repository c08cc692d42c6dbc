//! The scene: everything a run needs, in SI units, validated once.
//!
//! A [`Scene`] is read from TOML (`deny_unknown_fields`, so a typo is an error) or taken from
//! one of the built-in presets in [`presets`]. Every code (native, LIGGGHTS, YADE) is driven
//! from the same validated scene and the same derived contact table ([`crate::contact::ContactTable`]).

mod model;
pub mod overrides;
pub mod placement;
pub mod presets;
mod validate;

pub use model::*;
pub use overrides::{Override, OverrideError};
pub use validate::{
    check_description, check_name, drive_amplitude_error, SceneError, MAX_CELL_DIAMETERS,
    MAX_DESCRIPTION_LEN, MAX_NAME_LEN, MAX_PDF_BIN_WIDTH, MAX_STEPS, MIN_PDF_BIN_WIDTH,
    MIN_STEPS_PER_DRIVE_PERIOD,
};

use std::path::Path;

impl Scene {
    /// Parses and validates a scene from TOML text. `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scene, SceneError> {
        let scene: Scene = toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        scene.validate()?;
        Ok(scene)
    }

    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Scene::from_toml_str(&text, &path.display().to_string())
    }

    /// Resolves a command-line scene argument: a preset name, or a path to a TOML file.
    pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
        if let Some(text) = presets::text(name_or_path) {
            return Scene::from_toml_str(text, &format!("preset {name_or_path}"));
        }
        let path = Path::new(name_or_path);
        if path.exists() {
            return Scene::from_file(path);
        }
        Err(SceneError::UnknownScene {
            name: name_or_path.to_string(),
            presets: presets::NAMES.iter().map(|s| s.to_string()).collect(),
        })
    }

    /// The scene as TOML text (what `bilayer scene show` prints for a loaded file).
    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("a Scene always serialises")
    }

    /// SHA-256 of the canonical TOML serialisation, used in provenance records.
    pub fn hash_hex(&self) -> String {
        use sha2::{Digest, Sha256};
        let digest = Sha256::digest(self.to_toml_string().as_bytes());
        digest.iter().map(|b| format!("{b:02x}")).collect()
    }
}
