//! Single impacts: the contact-level checks, apart from the layer. Two spheres, or a sphere and
//! a flat wall, meet without gravity; what they leave with is measured in every code and held
//! against the closed forms. The ladder reads, in this folder's order:
//!
//! 1. **What an impact is** ([`setup`]): the [`setup::ImpactSetup`] every code is handed and
//!    the [`setup::ImpactOutcome`] it returns (built from a scene by
//!    [`crate::valid::ValidScene::impact_setup`]).
//! 2. **The closed forms** ([`closed_form`]): restitution, contact time and peak overlap of
//!    the damped oscillator; tangential restitution, spin and rebound angle of an oblique
//!    impact.
//! 3. **The runner of each code**, each reached through [`crate::codes::SimCode::impacts`]:
//!    the native engine here ([`native`], and [`native::multi`] for several bodies at once);
//!    LIGGGHTS in `codes/liggghts/impact.rs` (a deck, a dump every step) and YADE in
//!    `codes/yade/impact.rs` with the fixed script body `codes/yade/impact_body.py` (every
//!    impact in one process). Those two stay in `codes/`: they are LIGGGHTS's and YADE's own
//!    emit, run and parse steps (materials, fixes, dump columns, the scene script's helpers),
//!    and `codes/`' [`crate::codes::SimCode`] implementations call them, so here they would
//!    make `codes/` import this folder and this folder import `codes/` back.
//! 4. **The comparison**: [`benchmarks`] builds the ladder's impacts from a scene, after Chung
//!    & Ooi (2011, Granular Matter 13:643, tests 1-3 and 6), and [`ladder`] runs them through
//!    a code and measures the errors against the closed forms (`bilayer validate`, the
//!    reference report):
//!    * Normal impacts, sphere-plate and sphere-sphere, e in {0.3, 0.5, 0.7, 0.9}, both
//!      normal-force settings: restitution, contact duration and peak overlap against the
//!      damped-oscillator solution ([`closed_form`]).
//!    * Oblique impacts on the plate at incidence angles 5..85 degrees, mu = 0.3: tangential
//!      restitution of the contact point, rebound angle and spin against the Coulomb impulse
//!      model with a compliant tangential spring ([`closed_form::oblique`]).
//!
//!    [`restitution`] measures the restitution of every pair a scene uses at several onset
//!    phases, and the energy balance of an elastic impact: the contact-level errors of one
//!    point of `bilayer tradeoff` ([`crate::tradeoff`]).
//! 5. **The accuracy sweep** ([`accuracy`], `bilayer tradeoff --impacts`): how the errors of
//!    each native scheme fall with the steps per collision, binary and multi-contact, with the
//!    measured order.
//!
//! The stages sit at their own places in the crate's pipeline (`tests/layering.rs`): the
//! setup, the closed forms and the native runner come before `codes/` (which runs impacts
//! with them), the comparison after it, the accuracy sweep after `tradeoff/` (whose dt grid it
//! names its schemes by). So this file re-exports nothing: every use names its stage.

pub mod accuracy;
pub mod benchmarks;
pub mod closed_form;
pub mod ladder;
pub mod native;
pub mod restitution;
pub mod setup;
