//! The report's figures, as SVG text: velocity pdfs per radial cut ([`pdf`]) and flatness and
//! <v^2> against r/R ([`radial`]).

pub mod pdf;
pub mod radial;
pub mod runs;
pub mod style;
pub mod sweep;
pub mod tradeoff;

/// A finished figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File name under `figures/` (`<scene>-pdf-tracer.svg`, ...).
    pub file_name: String,
    /// One-sentence caption.
    pub caption: String,
    /// The SVG document.
    pub svg: String,
}
