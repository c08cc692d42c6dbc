//! The scene: everything a run needs, in SI units, as the user wrote it.
//!
//! A [`Scene`] is read from TOML (`deny_unknown_fields`, so a typo is an error) or taken from
//! one of the built-in presets in [`presets`]; its fields are checked here one by one. The
//! pipeline then runs one way: [`crate::contact`] derives the contact table from the scene,
//! and [`crate::valid::ValidScene`] (scene + table + dt + domain) is what every code (native,
//! LIGGGHTS, YADE) is handed. Nothing here imports the stages after it.

mod model;
pub mod overrides;
mod pairs;
pub mod placement;
pub mod presets;
mod show;
mod validate;

pub use model::*;
pub use overrides::{Override, OverrideError};
pub use pairs::PairKind;
pub(crate) use validate::invalid;
pub use validate::{
    check_description, check_name, check_radial_cuts, drive_amplitude_error, SceneError,
    MAX_CELL_DIAMETERS, MAX_DESCRIPTION_LEN, MAX_NAME_LEN, MAX_PDF_BIN_WIDTH, MAX_RADIAL_CUTS,
    MAX_SCENE_BYTES, MAX_SEED, MAX_SIDE_FACES, MAX_STEPS, MIN_PDF_BIN_WIDTH,
    MIN_STEPS_PER_DRIVE_PERIOD,
};

impl Scene {
    /// Parses a scene from TOML text without validating it (see [`crate::valid::ValidScene`]).
    pub(crate) fn parse_toml(text: &str, origin: &str) -> Result<Scene, SceneError> {
        toml::from_str(text).map_err(|e| SceneError::Parse {
            origin: origin.to_string(),
            message: e.to_string(),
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
