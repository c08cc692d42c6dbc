//! A single binary impact, the contact-level benchmark every code runs (Chung & Ooi 2011,
//! Granular Matter 13:643, tests 1-3 and 6): two spheres, or a sphere and a flat wall, meet at
//! a set normal and tangential speed without gravity; the outcome is measured from the
//! velocities after separation.

use crate::contact::{PairKind, PairParams};
use crate::scene::{NormalForceSetting, TangentialLawKind};

/// Everything a code needs to simulate one impact; SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactSetup {
    /// Which pair of the scene this is.
    pub kind: PairKind,
    /// Contact parameters handed to the code.
    pub params: PairParams,
    /// Normal-force setting.
    pub setting: NormalForceSetting,
    /// Tangential law.
    pub tangential_law: TangentialLawKind,
    /// Whether the spheres rotate (`contact.rotation`); false: their spin stays zero.
    pub rotation: bool,
    /// Radius of sphere 1 (m).
    pub radius1: f64,
    /// Mass of sphere 1 (kg).
    pub mass1: f64,
    /// Radius of sphere 2 (m); None for a flat immovable wall.
    pub radius2: Option<f64>,
    /// Mass of sphere 2 (kg); infinite for a wall or a frozen sphere.
    pub mass2: f64,
    /// Normal approach speed (m/s), > 0.
    pub normal_speed: f64,
    /// Tangential speed of sphere 1 relative to 2 at impact (m/s), >= 0 (oblique impacts).
    pub tangential_speed: f64,
    /// Time step (s).
    pub dt: f64,
}

/// What an impact produced.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactOutcome {
    /// Normal restitution -v_n(after) / v_n(before).
    pub restitution: f64,
    /// Duration of the contact (s).
    pub contact_time: f64,
    /// Largest overlap (m).
    pub max_overlap: f64,
    /// Tangential velocity of the contact point after / before (sign kept), for oblique impacts.
    pub tangential_ratio: f64,
    /// Angular speed of sphere 1 after the impact (rad/s), about the axis normal x tangent.
    pub spin: f64,
}
