//! The scene: everything a run needs, in SI units, validated once.
//!
//! A [`Scene`] is read from TOML (`deny_unknown_fields`, so a typo is an error) or taken from
//! one of the built-in presets in [`presets`]. Every code (native, LIGGGHTS, YADE) is driven
//! from the same validated scene and the same derived contact table ([`crate::contact::ContactTable`]).

mod model;
pub mod overrides;
pub mod placement;
pub mod presets;
mod show;
mod valid;
mod validate;

pub use model::*;
pub use overrides::{Override, OverrideError};
pub use valid::{Domain, ValidScene};
pub use validate::{
    check_description, check_name, drive_amplitude_error, SceneError, MAX_CELL_DIAMETERS,
    MAX_DESCRIPTION_LEN, MAX_NAME_LEN, MAX_PDF_BIN_WIDTH, MAX_STEPS, MIN_PDF_BIN_WIDTH,
    MIN_STEPS_PER_DRIVE_PERIOD,
};

use std::path::Path;

impl ValidScene {
    /// Parses and validates a scene from TOML text. `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<ValidScene, SceneError> {
        ValidScene::new(Scene::parse_toml(text, origin)?)
    }

    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<ValidScene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        ValidScene::from_toml_str(&text, &path.display().to_string())
    }

    /// Resolves a command-line scene argument, a preset name or a path to a TOML file, and
    /// validates it.
    pub fn load(name_or_path: &str) -> Result<ValidScene, SceneError> {
        if let Some(text) = presets::text(name_or_path) {
            return ValidScene::from_toml_str(text, &format!("preset {name_or_path}"));
        }
        let path = Path::new(name_or_path);
        if path.exists() {
            return ValidScene::from_file(path);
        }
        Err(SceneError::UnknownScene {
            name: name_or_path.to_string(),
            presets: presets::NAMES.iter().map(|s| s.to_string()).collect(),
        })
    }
}

impl Scene {
    /// Parses and validates a scene from TOML text. `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scene, SceneError> {
        Ok(ValidScene::from_toml_str(text, origin)?.into_scene())
    }

    /// Parses a scene from TOML text without validating it.
    fn parse_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
        })
    }

    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        Ok(ValidScene::from_file(path)?.into_scene())
    }

    /// Resolves a command-line scene argument: a preset name, or a path to a TOML file.
    pub fn load(name_or_path: &str) -> Result<Scene, SceneError> {
        Ok(ValidScene::load(name_or_path)?.into_scene())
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
