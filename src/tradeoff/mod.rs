//! The speed/accuracy trade-off: for each time step dt = t_c / n, collision time t_c and scheme,
//! what accuracy a code buys for how much wall time.
//!
//! [`crate::impact::restitution`] measures contact-level errors (restitution of every pair at
//! several onset phases; energy balance of a frictionless elastic impact), [`grid`] adds the
//! statistics of short ensembles and the measured cost and runs the whole grid (the sweep of
//! `bilayer tradeoff`; the parameter sweeps of `bilayer sweep` are [`crate::sweep`]),
//! [`pareto`] marks the points no other point beats on both error and cost, [`plot`] draws
//! error against cost as SVG.
//! [`observables`] measures what users measure: the bias of <v^2> and F of long job plans
//! against a converged reference plan.

pub mod grid;
pub mod observables;
pub mod pareto;

pub use crate::impact::restitution::{ImpactErrors, PairError};
/// The error-against-cost plot (drawn by the report's figure kit, which the report shares).
pub use crate::report::figures::tradeoff::{error_cost_svg, PlotPoint, ERROR_FLOOR};
pub use grid::{run, GridConfig, TradeoffPoint};
pub use pareto::mark_pareto_front;
