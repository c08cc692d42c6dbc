//! Comparing the velocity statistics of two codes (or of a code and a stored reference) with
//! tolerances from their error bars.

mod estimate;

pub use estimate::{camera_estimates, camera_estimates_from_json, GroupEstimate};
