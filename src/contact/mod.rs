//! Contact physics: the restitution -> stiffness/damping formulas shared by every code, the
//! per-pair table derived from a scene, and the force laws of the native engine.

pub mod formulas;
pub mod geometry;
pub mod normal;
pub mod species;
mod table;
pub mod tangential;

/// Re-exported: every contact table is indexed by the scene's pair kinds.
pub use crate::scene::PairKind;
pub use formulas::{normal_coefficients, NormalCoefficients};
pub use geometry::{ContactGeom, LawParams, NormalStep};
pub use species::{SpeciesProps, SpeciesTable, Surface};
pub use table::{ContactTable, PairParams};
