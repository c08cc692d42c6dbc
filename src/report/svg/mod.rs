//! The figures' drawing kit, on the `plotters` crate and its SVG backend: a canvas, axis
//! scales and ticks, panels (plotters' mesh, tick labels and axis descriptions), data series
//! (plotters' lines, dashed lines, markers and error bars) and legends (plotters' series
//! labels). No fonts are needed to write or view the figures: the backend writes `<text>`.
//!
//! What plotters does not do, and this kit keeps:
//! - the choice of ticks ([`axis`]): a tick at every decade of a log axis, round steps on a
//!   linear one, and ticks a figure names itself (codes, the full cell); a log axis is drawn as
//!   a linear one over log10 of the value, so all panels share one coordinate type;
//! - exponents as Unicode superscripts (`10⁻³`), since a plotters label is one plain `<text>`;
//! - lines cut at points that cannot be shown, open markers and clipped error bars
//!   ([`series`]);
//! - the layout in pixels: panels' frames, the legend's place beside or below the panels, and
//!   titles ([`canvas::text`]).
//!
//! plotters writes no `class` attributes, so a test finds a series by its colour (the
//! `stroke` of its `<polyline>`s) and a label by its text.

pub mod axis;
pub mod canvas;
pub mod legend;
pub mod panel;
pub mod series;

pub use axis::{Scale, Tick};
pub use canvas::{render, text, Anchor, Area, DrawError, Stroke};
pub use legend::{Entry, Symbol};
pub use panel::{Chart, Frame, Panel};
pub use series::Shape;
