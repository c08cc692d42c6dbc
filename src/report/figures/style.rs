//! Colours and symbols: the paper's colours for the radial cuts (its Figures 2-4), one colour
//! per code, and the paper's symbols per species (its Figure 5).

use crate::report::svg::Shape;
use crate::stats::Species;

/// The paper's cut colours: orange 0.409, green 0.591, red 0.682, blue 0.773, black 0.864.
const PAPER_CUTS: [(f64, &str); 5] = [
    (0.409, "#f28e1c"),
    (0.591, "#2ca02c"),
    (0.682, "#d62728"),
    (0.773, "#1f4fd6"),
    (0.864, "#000000"),
];
/// Colours of cuts the paper does not use, in the order they appear.
const OTHER_CUTS: [&str; 4] = ["#8e44ad", "#8c6d31", "#17becf", "#e377c2"];
/// Colour of the full cell.
pub const FULL_CELL: &str = "#7f7f7f";
/// Colour of the Gaussian reference curve.
pub const GAUSSIAN: &str = "#555555";
/// Code colours (native, LIGGGHTS, YADE), then colours for further results.
const CODES: [(&str, &str); 3] = [
    ("native", "#000000"),
    ("liggghts", "#d95f02"),
    ("yade", "#1b9e77"),
];
const OTHER_RESULTS: [&str; 4] = ["#7570b3", "#e7298a", "#66a61e", "#a6761d"];

/// The colour of radial cut r/R; `others` are the scene's cuts that are not the paper's, in
/// order, each getting the next spare colour.
pub fn cut_colour(r_over_radius: f64, others: &[f64]) -> &'static str {
    let close = |a: f64, b: f64| (a - b).abs() < 5e-4;
    if let Some((_, c)) = PAPER_CUTS.iter().find(|(r, _)| close(*r, r_over_radius)) {
        return c;
    }
    let k = others
        .iter()
        .position(|&r| close(r, r_over_radius))
        .unwrap_or(0);
    OTHER_CUTS[k % OTHER_CUTS.len()]
}

/// The cuts among `cuts` that are not the paper's (they take the spare colours).
pub fn non_paper_cuts(cuts: &[f64]) -> Vec<f64> {
    cuts.iter()
        .copied()
        .filter(|&c| !PAPER_CUTS.iter().any(|(r, _)| (r - c).abs() < 5e-4))
        .collect()
}

/// The colour of each result of a scene, given their codes' names in order: a code's own
/// colour for its first result, a spare colour for a repeated or unknown code.
pub fn result_colours(codes: &[&str]) -> Vec<&'static str> {
    let mut spare = 0;
    codes
        .iter()
        .enumerate()
        .map(|(i, code)| {
            let first = !codes[..i].contains(code);
            match CODES.iter().find(|(name, _)| name == code) {
                Some((_, colour)) if first => *colour,
                _ => {
                    spare += 1;
                    OTHER_RESULTS[(spare - 1) % OTHER_RESULTS.len()]
                }
            }
        })
        .collect()
}

/// The colour of each result of a scene group, in its order ([`result_colours`] of their codes).
pub fn group_colours(group: &crate::report::group::SceneGroup) -> Vec<&'static str> {
    let codes: Vec<&str> = group
        .results
        .iter()
        .map(|r| r.result.run.code.as_str())
        .collect();
    result_colours(&codes)
}

/// The paper's symbol of a species: triangles for the lower layer, circles for the tracer.
pub fn species_shape(species: Species) -> Shape {
    match species {
        Species::Lower => Shape::Triangle,
        Species::Tracer => Shape::Circle,
    }
}

/// How a species is named in titles and legends.
pub fn species_title(species: Species) -> &'static str {
    match species {
        Species::Lower => "lower layer",
        Species::Tracer => "tracer",
    }
}
