//! A log-log SVG of error against cost, one colour per series, the Pareto front joined and
//! ringed.

use std::fmt::Write;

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

const WIDTH: f64 = 900.0;
const HEIGHT: f64 = 620.0;
const MARGIN: [f64; 4] = [80.0, 30.0, 40.0, 70.0]; // left, right, top, bottom
const COLOURS: [&str; 6] = [
    "#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
];

/// Log-scale axis: decades covering [lo, hi].
struct Axis {
    lo: f64,
    hi: f64,
}

impl Axis {
    fn covering(values: impl Iterator<Item = f64>) -> Axis {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.filter(|v| v.is_finite() && *v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            return Axis { lo: 1e-3, hi: 1.0 };
        }
        let lo = 10f64.powf(lo.log10().floor());
        let hi = 10f64.powf(hi.log10().ceil()).max(lo * 10.0);
        Axis { lo, hi }
    }
    fn fraction(&self, v: f64) -> f64 {
        (v.log10() - self.lo.log10()) / (self.hi.log10() - self.lo.log10())
    }
    fn decades(&self) -> impl Iterator<Item = f64> {
        let (a, b) = (
            self.lo.log10().round() as i32,
            self.hi.log10().round() as i32,
        );
        (a..=b).map(|k| 10f64.powi(k))
    }
}

/// The SVG text: x = cost (wall s per simulated s), y = `y_label` (relative error), log-log.
pub fn error_cost_svg(title: &str, y_label: &str, points: &[PlotPoint]) -> String {
    let shown = |p: &PlotPoint| p.error.max(ERROR_FLOOR);
    let x_axis = Axis::covering(points.iter().map(|p| p.cost));
    let y_axis = Axis::covering(points.iter().filter(|p| p.error.is_finite()).map(shown));
    let (l, r, t, b) = (MARGIN[0], MARGIN[1], MARGIN[2], MARGIN[3]);
    let (pw, ph) = (WIDTH - l - r, HEIGHT - t - b);
    let x = |v: f64| l + pw * x_axis.fraction(v);
    let y = |v: f64| t + ph * (1.0 - y_axis.fraction(v));
    let mut svg = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{WIDTH}\" height=\"{HEIGHT}\" \
         font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        WIDTH / 2.0,
        escape(title)
    );
    draw_grid(&mut svg, &x_axis, &y_axis, &x, &y, [l, t, pw, ph]);
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">cost: wall seconds per simulated second</text>\n\
         <text transform=\"translate(18 {}) rotate(-90)\" text-anchor=\"middle\">{}</text>",
        l + pw / 2.0,
        HEIGHT - 20.0,
        t + ph / 2.0,
        escape(y_label)
    );
    draw_front(&mut svg, points, &x, &|v| y(v.max(ERROR_FLOOR)));
    let series = series_names(points);
    for (k, name) in series.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()];
        for p in points
            .iter()
            .filter(|p| &p.series == name && p.error.is_finite())
        {
            let (px, py) = (x(p.cost), y(shown(p)));
            let _ = writeln!(
                svg,
                "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"4\" fill=\"{colour}\"><title>{} {}: error {:.3e}, cost {:.3e}</title></circle>",
                escape(name),
                escape(&p.label),
                p.error,
                p.cost
            );
        }
        // Legend in the lower left corner: cheap and accurate at once is what no point reaches.
        let row = t + ph - 16.0 * (series.len() - k) as f64 - 14.0;
        let _ = writeln!(
            svg,
            "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{colour}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            l + 14.0,
            row - 4.0,
            l + 24.0,
            row,
            escape(name)
        );
    }
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\">ringed, joined: Pareto front</text>\n</svg>",
        l + 14.0,
        t + ph - 14.0
    );
    svg
}

fn draw_grid(
    svg: &mut String,
    x_axis: &Axis,
    y_axis: &Axis,
    x: &dyn Fn(f64) -> f64,
    y: &dyn Fn(f64) -> f64,
    [l, t, pw, ph]: [f64; 4],
) {
    let _ = writeln!(
        svg,
        "<rect x=\"{l}\" y=\"{t}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"black\"/>"
    );
    for v in x_axis.decades() {
        let px = x(v);
        let _ = writeln!(
            svg,
            "<line x1=\"{px:.1}\" y1=\"{t}\" x2=\"{px:.1}\" y2=\"{}\" stroke=\"#ddd\"/>\
             <text x=\"{px:.1}\" y=\"{}\" text-anchor=\"middle\">{v:.0e}</text>",
            t + ph,
            t + ph + 16.0
        );
    }
    for v in y_axis.decades() {
        let py = y(v);
        let _ = writeln!(
            svg,
            "<line x1=\"{l}\" y1=\"{py:.1}\" x2=\"{}\" y2=\"{py:.1}\" stroke=\"#ddd\"/>\
             <text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{v:.0e}</text>",
            l + pw,
            l - 6.0,
            py + 4.0
        );
    }
}

fn draw_front(
    svg: &mut String,
    points: &[PlotPoint],
    x: &dyn Fn(f64) -> f64,
    y: &dyn Fn(f64) -> f64,
) {
    let mut front: Vec<&PlotPoint> = points.iter().filter(|p| p.pareto).collect();
    front.sort_by(|a, b| a.cost.total_cmp(&b.cost));
    let path: Vec<String> = front
        .iter()
        .map(|p| format!("{:.1},{:.1}", x(p.cost), y(p.error)))
        .collect();
    let _ = writeln!(
        svg,
        "<polyline points=\"{}\" fill=\"none\" stroke=\"black\" stroke-dasharray=\"4 3\"/>",
        path.join(" ")
    );
    for p in front {
        let _ = writeln!(
            svg,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"8\" fill=\"none\" stroke=\"black\"/>",
            x(p.cost),
            y(p.error)
        );
    }
}

fn series_names(points: &[PlotPoint]) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for p in points {
        if !names.contains(&p.series) {
            names.push(p.series.clone());
        }
    }
    names
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_and_front_member_is_drawn() {
        let p = |series: &str, cost, error, pareto| PlotPoint {
            series: series.into(),
            cost,
            error,
            label: "n=10".into(),
            pareto,
        };
        let svg = error_cost_svg(
            "t",
            "e",
            &[
                p("a", 1.0, 0.1, true),
                p("a", 3.0, 0.2, false),
                p("b", 10.0, 0.0, true),
            ],
        );
        assert_eq!(svg.matches("r=\"4\" fill").count(), 3 + 2, "{svg}");
        assert_eq!(svg.matches("r=\"8\"").count(), 2);
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    }
}
