//! The comparison of statistics (synthetic summaries) and the contact ladder (native, and live
//! LIGGGHTS and YADE).

mod ladder;
mod synthetic;
mod trajectories;
mod validate_exit;
