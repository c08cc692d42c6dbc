//! Comparing the velocity statistics of two codes (or of a code and a stored reference) with
//! tolerances from their error bars: for every camera group (species x cut), the difference
//! of <v^2> and of F, its combined standard error sqrt(err_a^2 + err_b^2), the z-score and a
//! verdict at a threshold corrected for the number of tests of its family: the four full-cell
//! observables are the primary family, the radial cuts a second one ([`threshold`]). A group without a reliable error bar on either side is reported as such.
//!
//! The contact-level ladder (single impacts against closed forms) is in [`crate::impact`].

mod estimate;
pub mod power;
mod summaries;
mod table;
pub mod threshold;

pub use estimate::{camera_estimates, camera_estimates_from_json, GroupEstimate};
pub use summaries::{compare, compare_at, Comparison, Quantity, Row, Verdict};
pub use table::{comparison_table, csv_rows, CsvRow};
pub use threshold::{Family, FamilyThreshold};
