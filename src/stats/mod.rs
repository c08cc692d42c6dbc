//! Velocity statistics of camera frames: moments, flatness, pdfs, radial cuts and honest error
//! bars, streamed with memory independent of the run length and merged exactly over runs.
//!
//! Frames enter a [`Recorder`] (a [`crate::trajectory::FrameSink`]); each sample goes to the
//! groups velocity kind x species x cut it belongs to. Per group: compensated [`moments`],
//! [`blocking`] of per-frame totals (delta-method errors of <v^2> and F), the block length and
//! correlation time from the blocking curve's plateau and the quoted error (independent runs
//! first) in [`plateau`], and a [`histogram`] rebinned to P(v/sigma).
//! [`Recorder::finish`] gives a [`Summary`]; [`output`] writes it for pandas and gnuplot.

pub mod blocking;
pub mod exact;
mod group;
mod groups;
pub mod histogram;
pub mod integrity;
mod median;
pub mod moments;
pub mod output;
pub mod plateau;
mod recorder;
mod sum;
mod summary;

pub use groups::{minimum_image, Cut, Species, StatsConfig, VelocityKind, FULL_CELL};
pub use integrity::{check_summary_json, recorder_json_bound, summary_json_bound, CountOverflow};
pub use median::median;
pub use output::{table, table_of};
pub use plateau::{ErrorSource, MergedMoments, Quoted, BLOCK_OVER_TAU, MIN_BLOCKS, MIN_RUNS};
pub use recorder::{Recorder, RecorderState};
pub use sum::NeumaierSum;
pub use summary::{
    errors_and_quote, ErrorBars, ErrorStatus, GroupSummary, RunValues, SeedScatter, Summary,
};
