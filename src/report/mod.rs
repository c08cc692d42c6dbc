//! `bilayer report`: tables, SVG figures and provenance of result directories of `bilayer run`
//! and of stored references ([`reference`]: the whole reproducibility report),
//! written as `report.html` (self-contained), `report.md` and `figures/*.svg`.
//!
//! The pipeline: [`load`] each directory -> [`group`] results by scene -> per scene the
//! [`tables`] of each code, the [`comparison`] of codes, the [`figures`] (hand-written [`svg`])
//! and the provenance with the committed [`inputs`] -> a [`document`] of blocks ->
//! [`markdown`] and [`html`] -> [`mod@write`].

pub mod build;
pub mod comparison;
pub mod document;
pub mod error;
pub mod figures;
pub mod format;
pub mod group;
pub mod html;
pub mod index;
pub mod inputs;
pub mod load;
pub mod markdown;
pub mod paper_table;
pub mod physics;
pub mod reference;
pub mod runs;
pub mod sensitivity;
pub mod svg;
pub mod tables;
pub mod write;

pub use build::{build, Report};
pub use error::ReportError;
pub use load::ResultDir;
pub use reference::build_reference;
pub use write::write_report;
