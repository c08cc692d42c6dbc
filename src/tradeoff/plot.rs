//! The points of the error-against-cost plot; the plot is drawn by the report's SVG kit.

/// One point of the plot.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotPoint {
    /// Series (scheme or code), e.g. "native onset_resolved".
    pub series: String,
    /// Cost: wall seconds per simulated second.
    pub cost: f64,
    /// Relative error (dimensionless); values below [`ERROR_FLOOR`] are drawn at the floor.
    pub error: f64,
    /// Short label drawn next to the point, e.g. "n=25 tc=2e-5".
    pub label: String,
    /// On the Pareto front.
    pub pareto: bool,
}

/// Smallest error drawn (errors below it, e.g. exact zeros, sit on the bottom edge).
pub const ERROR_FLOOR: f64 = 1e-6;

/// The SVG text: x = cost (wall s per simulated s), y = `y_label` (relative error), log-log;
/// drawn by the report's figure kit ([`crate::report::figures::tradeoff::error_cost_svg`]).
pub fn error_cost_svg(title: &str, y_label: &str, points: &[PlotPoint]) -> String {
    crate::report::figures::tradeoff::error_cost_svg(title, y_label, points)
}
