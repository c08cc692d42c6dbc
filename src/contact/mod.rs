//! Contact physics: the restitution -> stiffness/damping formulas shared by every code, the
//! per-pair table derived from a scene, and the force laws of the native engine.

pub mod formulas;
pub mod normal;
mod table;
pub mod tangential;

/// Re-exported: every contact table is indexed by the scene's pair kinds.
pub use crate::scene::PairKind;
pub use formulas::{normal_coefficients, NormalCoefficients};
pub use table::{ContactTable, PairParams};
