//! bilayer: a DEM of one tracer on a vibrated granular monolayer, and a harness that runs the
//! same scene in LIGGGHTS and YADE and compares their velocity statistics.
//!
//! The pipeline: [`scene`] (one validated description) -> a code ([`dem`] native,
//! [`codes::liggghts`], [`codes::yade`]) -> [`trajectory`] frames -> [`stats`]. The
//! contact-level checks (single impacts in every code against closed forms) are [`impact`].

#![warn(missing_docs)]

pub mod codes;
pub mod compare;
pub mod contact;
pub mod converge;
pub mod dem;
pub mod ensemble;
pub mod files;
pub mod impact;
pub mod jobs;
pub mod output;
pub mod paper;
pub mod reference;
pub mod report;
pub mod scene;
pub mod stats;
pub mod sweep;
pub mod timing;
pub mod tradeoff;
pub mod trajectory;
pub mod valid;
