//! One integration-test binary (links once); each module is one area of the suite.

mod scene_files;
mod support;
mod yade;
