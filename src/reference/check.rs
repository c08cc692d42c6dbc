//! Whether a stored reference still describes the current scene and the current generator.

use super::{inputs_sha256, scene_for, ReferenceError, Stored};
use crate::codes::Code;

/// How a stored reference differs from what the current code would make.
#[derive(Debug, thiserror::Error)]
pub enum Drift {
    /// The scene (preset with the reference's recorded time) no longer hashes the same.
    #[error("{dir}: the {scene} scene changed (stored sha256 {stored}, now {current}); regenerate with `{command}`")]
    Scene {
        /// Reference directory.
        dir: String,
        /// Scene name.
        scene: String,
        /// Hash in provenance.json.
        stored: String,
        /// Hash now.
        current: String,
        /// The command that regenerates the reference.
        command: String,
    },
    /// The native scheme the runs record is not the one the scene now runs (a scene file
    /// without `time.free_flight` was stepped before 2026-12-22 and is closed form since).
    #[error("{dir}: its runs were made with the native scheme {stored}, the {scene} scene now runs {current}; regenerate with `{command}`")]
    Scheme {
        /// Reference directory.
        dir: String,
        /// Scene name.
        scene: String,
        /// The scheme(s) the run records name ("none recorded" for a reference without them).
        stored: String,
        /// The scheme the scene runs now ([`crate::dem::scheme_name`]).
        current: String,
        /// The command that regenerates the reference.
        command: String,
    },
    /// The emitted deck or script changed.
    #[error("{dir}: the {code} input generated for {scene} changed (stored sha256 {stored}, now {current}); regenerate with `{command}`")]
    Inputs {
        /// Reference directory.
        dir: String,
        /// Scene name.
        scene: String,
        /// Code name.
        code: String,
        /// Hash in provenance.json (or "none").
        stored: String,
        /// Hash now (or "none").
        current: String,
        /// The command that regenerates the reference.
        command: String,
    },
    /// The scene or the inputs could not be made at all.
    #[error("{dir}: {cause}")]
    Unusable {
        /// Reference directory.
        dir: String,
        /// What failed.
        cause: Box<ReferenceError>,
    },
}

/// Checks `stored` (made from the preset or scene file `name` with `code`) against the
/// current scene and generator. The drift is boxed: it carries the hashes and the command
/// that regenerates the reference, and the `Ok` path should stay small.
pub fn check(stored: &Stored, name: &str, code: Code) -> Result<(), Box<Drift>> {
    let p = &stored.provenance;
    let dir = stored.dir.display().to_string();
    let command = format!(
        "cargo run --release -- reference regenerate --scene {name} --code {} --duration {} --runs {} --force",
        code.name(),
        p.sample_s,
        p.runs
    );
    let unusable = |source| {
        Box::new(Drift::Unusable {
            dir: dir.clone(),
            cause: Box::new(source),
        })
    };
    let scene = scene_for(name, p.sample_s).map_err(unusable)?;
    let current = scene.hash_hex();
    if current != p.scene_sha256 {
        return Err(Box::new(Drift::Scene {
            dir,
            scene: name.to_string(),
            stored: p.scene_sha256.clone(),
            current,
            command,
        }));
    }
    if code.capabilities().records_the_scheme {
        let current = crate::dem::scheme_name(&scene);
        if let Some(stored) = recorded_scheme_other_than(p, &current) {
            return Err(Box::new(Drift::Scheme {
                dir,
                scene: name.to_string(),
                stored,
                current,
                command,
            }));
        }
    }
    let inputs = inputs_sha256(&scene, code, p.runs).map_err(unusable)?;
    if inputs != p.inputs_sha256 {
        let show = |h: &Option<String>| h.clone().unwrap_or_else(|| "none".to_string());
        return Err(Box::new(Drift::Inputs {
            dir,
            scene: name.to_string(),
            code: code.name().to_string(),
            stored: show(&p.inputs_sha256),
            current: show(&inputs),
            command,
        }));
    }
    Ok(())
}

/// The schemes `p`'s run records name (the second `/`-field of their detail), joined, when
/// they are not all `scheme`; "none recorded" when it keeps no run records (it cannot show
/// which scheme made it).
fn recorded_scheme_other_than(p: &super::Provenance, scheme: &str) -> Option<String> {
    let named = p.recorded_schemes();
    match named.as_slice() {
        [only] if *only == scheme => None,
        [] => Some("none recorded".to_string()),
        _ => Some(named.join(", ")),
    }
}
