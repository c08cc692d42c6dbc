//! The speed/accuracy trade-off: for each time step dt = t_c / n, collision time t_c and scheme,
//! what accuracy a code buys for how much wall time.
//!
//! [`impacts`] measures contact-level errors (restitution of every pair at several onset
//! phases; energy balance of a frictionless elastic impact), [`sweep`] adds the statistics of
//! short ensembles and the measured cost and runs the whole grid, [`pareto`] marks the points
//! no other point beats on both error and cost, [`plot`] draws error against cost as SVG.
//! [`observables`] measures what users measure: the bias of <v^2> and F of long job plans
//! against a converged reference plan.

pub mod accuracy;
pub mod impacts;
pub mod observables;
pub mod pareto;
pub mod plot;
pub mod sweep;

pub use impacts::{ImpactErrors, PairError};
pub use pareto::mark_pareto_front;
pub use plot::error_cost_svg;
pub use sweep::{run, SweepConfig, TradeoffPoint};
