//! Hand-written SVG: a document, axis scales and ticks, panels, data series and legends.
//! No fonts or libraries are needed to write or view the figures.

pub mod axis;
pub mod doc;
pub mod legend;
pub mod panel;
pub mod series;

pub use axis::{Scale, Tick};
pub use doc::{Anchor, Label, Stroke, Svg};
pub use legend::{Entry, Symbol};
pub use panel::{Frame, Panel};
pub use series::Shape;
