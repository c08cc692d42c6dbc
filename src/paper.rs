//! The published values bilayer is compared against, from K. Combs, J. S. Olafsen, A. Burdeau
//! and P. Viot, "Thermostatistics of a single particle on a granular dimer lattice: influence
//! of defects" (the paper). Every number here is one the paper states; the paper gives no
//! value of <v^2> (its figures show pdfs normalised by sigma) and no simulated lower-layer
//! flatness, so those have no counterpart.
//!
//! Each simulation value is quoted "+- 1 %", read here as one standard error of 1 % of the
//! value (the paper does not say whether 1 % is one or two standard errors). The experiment's
//! averages (Figure 5's caption) come without an error: a comparison with them has no
//! combined error from the paper's side, only from bilayer's.

use crate::stats::{GroupSummary, Species, Summary, VelocityKind};

/// Where a published value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The paper's DEM simulation (its text after Figure 5).
    Simulation,
    /// The paper's experiment (Figure 5's caption: layer averages over the radial cuts).
    Experiment,
}

impl Source {
    /// "paper simulation" or "experiment".
    pub fn name(self) -> &'static str {
        match self {
            Source::Simulation => "paper simulation",
            Source::Experiment => "experiment",
        }
    }
}

/// Which region a published value describes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Region {
    /// Every sample of the cell ("full cell").
    FullCell,
    /// The samples within r/R of the centre (the paper's "central disc of half the radius" is
    /// r/R = 0.5).
    Within(f64),
    /// The average of the experiment's radial cuts (Figure 5's caption); compared with the
    /// full cell, which pools the same samples.
    CutAverage,
}

/// One published flatness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperValue {
    /// Preset the value belongs to (s46, s52, ph, fz).
    pub scene: &'static str,
    /// Layer.
    pub species: Species,
    /// Region.
    pub region: Region,
    /// Simulation or experiment.
    pub source: Source,
    /// Flatness F = <v^4>/<v^2>^2 (dimensionless).
    pub flatness: f64,
    /// Its standard error (dimensionless): 1 % of the value for the simulation ("+- 1 %"),
    /// None for the experiment (no error quoted).
    pub flatness_err: Option<f64>,
    /// Where in the paper.
    pub citation: &'static str,
}

/// A simulation value "F = x +- 1 %".
const fn sim(
    scene: &'static str,
    region: Region,
    flatness: f64,
    citation: &'static str,
) -> PaperValue {
    PaperValue {
        scene,
        species: Species::Tracer,
        region,
        source: Source::Simulation,
        flatness,
        flatness_err: Some(flatness * 0.01),
        citation,
    }
}

/// An experimental layer average (no error quoted).
const fn exp(species: Species, flatness: f64) -> PaperValue {
    PaperValue {
        scene: "s46",
        species,
        region: Region::CutAverage,
        source: Source::Experiment,
        flatness,
        flatness_err: None,
        citation: "Figure 5 caption: layer average over the radial cuts, 23 dimers (46 monomers)",
    }
}

/// Every published flatness, per preset.
///
/// - s46 (46 lower spheres, the experiment's coverage 0.73): tracer F = 3.2 +- 1 % in the
///   central disc (r/R = 0.5) and 3.25 +- 1 % in the full cell (text after Figure 5); the
///   experiment's averages are tracer 3.42 and lower layer 8.15 (Figure 5's caption). The
///   experiment is the s46 cell (23 dimers = 46 monomers).
/// - s52 (52 lower spheres, coverage 0.82): tracer F = 3.2 +- 1 % in the full cell and in the
///   central half disc (text after Figure 5).
/// - ph (periodic box, hexagonally packed mobile lower layer): tracer F = 3 +- 1 % (text after
///   Figure 5).
/// - fz (frozen hexagonal lower layer moving with the plate): tracer F of order 2.9 +- 1 %
///   (text after Figure 5, citing Prevost, Egolf and Urbach 2002).
pub const VALUES: [PaperValue; 8] = [
    sim(
        "s46",
        Region::Within(0.5),
        3.2,
        "text after Figure 5: central disc of half the radius",
    ),
    sim(
        "s46",
        Region::FullCell,
        3.25,
        "text after Figure 5: full cell, N = 46",
    ),
    exp(Species::Tracer, 3.42),
    exp(Species::Lower, 8.15),
    sim(
        "s52",
        Region::Within(0.5),
        3.2,
        "text after Figure 5: N = 52, central half disc",
    ),
    sim(
        "s52",
        Region::FullCell,
        3.2,
        "text after Figure 5: N = 52, full cell",
    ),
    sim(
        "ph",
        Region::FullCell,
        3.0,
        "text after Figure 5: periodic box, hexagonal lower layer",
    ),
    sim(
        "fz",
        Region::FullCell,
        2.9,
        "text after Figure 5: frozen lattice (of order 2.9)",
    ),
];

/// The published values of preset `scene` (none for a scene the paper does not simulate).
pub fn values_for(scene: &str) -> impl Iterator<Item = &'static PaperValue> + '_ {
    VALUES.iter().filter(move |v| v.scene == scene)
}

impl PaperValue {
    /// The r/R of the bilayer cut this value is compared with: None for the full cell (and
    /// for the experiment's cut average, which pools the full cell's samples).
    pub fn cut(&self) -> Option<f64> {
        match self.region {
            Region::Within(r) => Some(r),
            Region::FullCell | Region::CutAverage => None,
        }
    }

    /// The camera group of `summary` this value describes: its species and cut, the full
    /// cell for the experiment's cut average.
    pub fn group<'a>(&self, summary: &'a Summary) -> Option<&'a GroupSummary> {
        summary.groups.iter().find(|g| {
            g.kind == VelocityKind::Camera
                && g.species == self.species
                && match (self.cut(), g.cut.r_over_radius()) {
                    (None, None) => true,
                    (Some(a), Some(b)) => (a - b).abs() < 5e-4,
                    _ => false,
                }
        })
    }

    /// The region in words: "full cell", "r/R = 0.5", "average of the cuts".
    pub fn region_name(&self) -> String {
        match self.region {
            Region::FullCell => crate::stats::FULL_CELL.to_string(),
            Region::Within(r) => format!("r/R = {r}"),
            Region::CutAverage => "average of the cuts".to_string(),
        }
    }

    /// z = (value - published) / combined error, with `err` bilayer's standard error of F;
    /// None when either side has no error: without bilayer's the published error alone would
    /// call a noisy estimate precise, and without the published one (the experiment's
    /// averages) bilayer's small error would turn any difference into hundreds of sigma. Show
    /// [`PaperValue::difference`] instead.
    pub fn z(&self, flatness: f64, err: Option<f64>) -> Option<f64> {
        let err = err.filter(|e| e.is_finite() && *e > 0.0)?;
        let published_err = self.flatness_err?;
        let combined = (err * err + published_err * published_err).sqrt();
        flatness
            .is_finite()
            .then(|| (flatness - self.flatness) / combined)
    }

    /// (bilayer - published, (bilayer - published) / published): the difference to show
    /// where no z can be formed; None for a non-finite `flatness`.
    pub fn difference(&self, flatness: f64) -> Option<(f64, f64)> {
        let diff = flatness - self.flatness;
        diff.is_finite().then(|| (diff, diff / self.flatness))
    }

    /// z against the published value ("z = +1.23"), or where the published value has no error
    /// the difference ("diff -4.150 (-50.9 %), no z: no error quoted"), or why neither.
    pub fn z_or_difference(&self, flatness: f64, err: Option<f64>) -> String {
        if let Some(z) = self.z(flatness, err) {
            return format!("z = {z:+.2}");
        }
        match (self.flatness_err, self.difference(flatness)) {
            (None, Some((diff, rel))) => format!(
                "diff {diff:+.3} ({:+.1} %), no z: no error quoted for the {}",
                100.0 * rel,
                self.source.name()
            ),
            _ => "z not judged (no error on bilayer's side)".to_string(),
        }
    }
}

/// The lines `bilayer run` prints after its table: for every published value of preset
/// `scene` the matching camera group's F with its error, the published value and z; then what
/// has no published counterpart. A scene the paper does not simulate gets one line saying so.
/// The scene is matched by name: a preset changed by the user is still compared, so the
/// header says which scene name was matched.
pub fn beside(scene: &str, summary: &Summary) -> String {
    let values: Vec<&PaperValue> = values_for(scene).collect();
    if values.is_empty() {
        return format!(
            "paper: scene {scene} is none of the paper's (s46, s52, ph, fz): no published value \
             to compare with\n"
        );
    }
    let mut out = format!(
        "paper (Combs, Olafsen, Burdeau, Viot), scene {scene}; z = (bilayer - paper) / combined \
         error, the simulation's +-1 % read as one standard error; against a value without an \
         error (the experiment's) the difference, never a z:\n"
    );
    for v in &values {
        let group = v.group(summary);
        let published = match v.flatness_err {
            Some(e) => format!("{} +- {e:.3}", v.flatness),
            None => format!("{} (no error quoted)", v.flatness),
        };
        let ours = match group.filter(|g| g.samples > 0) {
            None => "no such group in this run".to_string(),
            Some(g) => {
                let value = match g.quoted.flatness_err {
                    Some(e) => format!("F = {:.3} +- {e:.3}", g.flatness),
                    None => format!("F = {:.3} (no error)", g.flatness),
                };
                let verdict = v.z_or_difference(g.flatness, g.quoted.flatness_err);
                format!("{value}  {verdict}")
            }
        };
        out.push_str(&format!(
            "  {:<7} {:<20} {:<17} {:<24} bilayer {ours}\n",
            v.species.name(),
            v.region_name(),
            v.source.name(),
            published
        ));
    }
    out.push_str(
        "  no published counterpart: <v^2> (the paper gives none), the simulated lower-layer F, \
         and the other radial cuts\n",
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_has_a_tracer_value_and_the_experiment_is_s46() {
        for scene in ["s46", "s52", "ph", "fz"] {
            assert!(
                values_for(scene).any(|v| v.species == Species::Tracer),
                "{scene} has no published tracer flatness"
            );
        }
        let exp: Vec<_> = VALUES
            .iter()
            .filter(|v| v.source == Source::Experiment)
            .map(|v| (v.scene, v.flatness))
            .collect();
        assert_eq!(exp, [("s46", 3.42), ("s46", 8.15)]);
    }

    #[test]
    fn z_combines_both_errors_and_needs_bilayers() {
        let v = &VALUES[1]; // s46 full cell 3.25 +- 0.0325
        let z = v.z(3.25 + 0.05, Some(0.03)).unwrap();
        let expected = 0.05 / (0.03f64.powi(2) + 0.0325f64.powi(2)).sqrt();
        assert!((z - expected).abs() < 1e-12, "z = {z}, expected {expected}");
        assert_eq!(v.z(3.3, None), None);
        assert_eq!(v.z(f64::NAN, Some(0.1)), None);
    }

    /// The experiment's lower-layer 8.15 has no error: a run's 4.0 +- 0.05 was z = -83; it is
    /// a difference of -4.15 (-50.9 %), and no z anywhere.
    #[test]
    fn a_value_without_an_error_gets_a_difference_not_a_z() {
        let lower = VALUES
            .iter()
            .find(|v| v.source == Source::Experiment && v.species == Species::Lower)
            .unwrap();
        assert_eq!(lower.z(4.0, Some(0.05)), None);
        let (diff, rel) = lower.difference(4.0).unwrap();
        assert!((diff + 4.15).abs() < 1e-12 && (rel + 4.15 / 8.15).abs() < 1e-12);
        let shown = lower.z_or_difference(4.0, Some(0.05));
        assert_eq!(
            shown,
            "diff -4.150 (-50.9 %), no z: no error quoted for the experiment"
        );
        assert!(!shown.contains("z ="), "{shown}");
    }
}
