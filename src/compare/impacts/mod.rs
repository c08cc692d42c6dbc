//! The contact-level ladder, after Chung & Ooi (2011, Granular Matter 13:643, tests 1-3 and
//! 6): single impacts without gravity through every code, against closed forms.
//!
//! * Normal impacts, sphere-plate and sphere-sphere, e in {0.3, 0.5, 0.7, 0.9}, both normal-force
//!   settings: restitution, contact duration and peak overlap against the damped-oscillator
//!   solution ([`closed_form`]).
//! * Oblique impacts on the plate at incidence angles 5..85 degrees, mu = 0.3: tangential
//!   restitution of the contact point, rebound angle and spin against the Coulomb impulse model
//!   with a compliant tangential spring ([`closed_form::oblique`]).

pub mod benchmarks;
pub mod closed_form;
mod ladder;

pub use benchmarks::{
    normal_benchmarks, oblique_benchmarks, Benchmark, NORMAL_SPEED, OBLIQUE_SPEED,
};
pub use closed_form::{Expected, Oblique, Regime};
pub use ladder::{
    errors_table, ladder_table, outside_tolerance, run_ladder, LadderError, LadderRow, Measured,
    DEFAULT_TOLERANCE,
};
