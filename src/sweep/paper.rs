//! The paper's flatness values the sweeps are measured against, in one place.
//!
//! Combs, Olafsen, Burdeau & Viot, "Thermostatistics of a single particle on a granular dimer
//! lattice: influence of defects" (the project's PAPER.md): Figure 5's caption gives the experiment's
//! averages (bottom layer 8.15, top layer 3.42); the simulation section gives the tracer's
//! F = 3.25 +- 1 % in the full cell and 3.2 +- 1 % in the central half disc for N = 46 (s46),
//! 3.2 +- 1 % for N = 52 (s52), and F = 3 +- 1 % on a hexagonal layer in a periodic box (ph).

/// One published value of the full-cell flatness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperValue {
    /// What it is, for legends.
    pub label: &'static str,
    /// The species it is for: true for the tracer, false for the lower layer.
    pub tracer: bool,
    /// The flatness F (dimensionless).
    pub flatness: f64,
    /// Measured in the experiment (true) or the paper's simulation (false).
    pub experiment: bool,
}

/// The s46 values the sweep figures mark: the paper's simulation for the tracer (full cell)
/// and the experiment's tracer and lower-layer averages (Figure 5).
pub const S46: [PaperValue; 3] = [
    PaperValue {
        label: "paper simulation, tracer (full cell)",
        tracer: true,
        flatness: 3.25,
        experiment: false,
    },
    PaperValue {
        label: "experiment, tracer",
        tracer: true,
        flatness: 3.42,
        experiment: true,
    },
    PaperValue {
        label: "experiment, lower layer",
        tracer: false,
        flatness: 8.15,
        experiment: true,
    },
];
