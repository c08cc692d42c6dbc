//! One integration-test binary (links once); each module is one area of the suite.

mod cli_flags;
mod compare;
mod extremes;
mod free_flight;
mod impact_accuracy;
mod jobs;
mod layering;
mod liggghts;
mod native_impacts;
mod native_physics;
mod native_runs;
mod normal_laws;
mod outputs;
mod processes;
mod reference;
mod report;
mod scene_files;
mod stats;
mod stats_coverage;
mod support;
mod sweep;
mod tradeoff;
mod trajectory_files;
mod untrusted;
mod untrusted_output;
mod yade;
