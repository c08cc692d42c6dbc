//! The time-step study of a scene (`bilayer converge`): a ladder of
//! `time.steps_per_collision` values run as a sweep ([`crate::sweep`]: the study directory is
//! a sweep directory, resumable and extensible), or existing results read back ([`points`]);
//! each full-cell observable fitted against dt ([`fit`]), judged at the scene's own dt
//! ([`study`]) and drawn ([`figure`]).
//!
//! Units: <v^2> in m^2/s^2, its biases, tolerances and differences relative to the value
//! (fractions); F dimensionless and absolute; dt in s.

pub mod figure;
pub mod fit;
pub mod points;
pub mod study;

pub use points::{LadderPoint, Measured, PointsError};
pub use study::{Study, Tolerance, Verdict};

/// The TOML path the ladder runs over.
pub const LADDER_PATH: &str = "time.steps_per_collision";

/// The four full-cell observables of a study (camera velocities, the rows of stats.csv
/// [`crate::sweep::table`] takes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Observable {
    /// The lower layer's <v^2>.
    LowerV2,
    /// The lower layer's flatness F.
    LowerF,
    /// The tracer's <v^2>.
    TracerV2,
    /// The tracer's flatness F.
    TracerF,
}

impl Observable {
    /// Every observable, in the order of the tables.
    pub const ALL: [Observable; 4] = [
        Observable::LowerV2,
        Observable::LowerF,
        Observable::TracerV2,
        Observable::TracerF,
    ];

    /// The field name: `lower_v2`, `lower_F`, `tracer_v2`, `tracer_F` (as sweep.csv).
    pub fn name(self) -> &'static str {
        match self {
            Observable::LowerV2 => "lower_v2",
            Observable::LowerF => "lower_F",
            Observable::TracerV2 => "tracer_v2",
            Observable::TracerF => "tracer_F",
        }
    }

    /// For people: `lower <v^2>`.
    pub fn label(self) -> &'static str {
        match self {
            Observable::LowerV2 => "lower <v^2>",
            Observable::LowerF => "lower F",
            Observable::TracerV2 => "tracer <v^2>",
            Observable::TracerF => "tracer F",
        }
    }

    /// Whether its biases are relative (<v^2>) rather than absolute (F).
    pub fn relative(self) -> bool {
        matches!(self, Observable::LowerV2 | Observable::TracerV2)
    }

    /// Its position in [`Observable::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}
