//! The kinds of pair contact a scene sets (`contact.<pair>` fields), and the lookup of each
//! pair's restitution and friction. The contact table ([`crate::contact::ContactTable`]) is
//! indexed by the same kinds.

use super::{ContactSpec, PairSpec};

/// The kinds of contact a scene can contain.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum PairKind {
    /// Two lower spheres.
    LowerLower,
    /// A lower sphere and the tracer.
    LowerTracer,
    /// A lower sphere and the plate.
    LowerPlate,
    /// The tracer and the plate.
    TracerPlate,
    /// A lower sphere and the side wall.
    LowerWall,
    /// The tracer and the side wall.
    TracerWall,
    /// The tracer and the virtual floor.
    TracerFloor,
}

impl PairKind {
    /// All kinds, in table order.
    pub const ALL: [PairKind; 7] = [
        PairKind::LowerLower,
        PairKind::LowerTracer,
        PairKind::LowerPlate,
        PairKind::TracerPlate,
        PairKind::LowerWall,
        PairKind::TracerWall,
        PairKind::TracerFloor,
    ];

    /// The scene field (`contact.<name>`) that sets this pair.
    pub fn field(self) -> &'static str {
        match self {
            PairKind::LowerLower => "lower_lower",
            PairKind::LowerTracer => "lower_tracer",
            PairKind::LowerPlate => "lower_plate",
            PairKind::TracerPlate => "tracer_plate",
            PairKind::LowerWall => "lower_wall",
            PairKind::TracerWall => "tracer_wall",
            PairKind::TracerFloor => "tracer_floor",
        }
    }
}

impl ContactSpec {
    /// The scene's restitution and friction for one pair kind.
    pub fn pair(&self, kind: PairKind) -> &PairSpec {
        match kind {
            PairKind::LowerLower => &self.lower_lower,
            PairKind::LowerTracer => &self.lower_tracer,
            PairKind::LowerPlate => &self.lower_plate,
            PairKind::TracerPlate => &self.tracer_plate,
            PairKind::LowerWall => &self.lower_wall,
            PairKind::TracerWall => &self.tracer_wall,
            PairKind::TracerFloor => &self.tracer_floor,
        }
    }

    /// Mutable access to one pair kind's parameters.
    pub fn pair_mut(&mut self, kind: PairKind) -> &mut PairSpec {
        match kind {
            PairKind::LowerLower => &mut self.lower_lower,
            PairKind::LowerTracer => &mut self.lower_tracer,
            PairKind::LowerPlate => &mut self.lower_plate,
            PairKind::TracerPlate => &mut self.tracer_plate,
            PairKind::LowerWall => &mut self.lower_wall,
            PairKind::TracerWall => &mut self.tracer_wall,
            PairKind::TracerFloor => &mut self.tracer_floor,
        }
    }
}
