//! `bilayer report`: result directories -> report.html, report.md, figures/*.svg.

use super::note;
use bilayer::report::{self, ResultDir};
use std::path::PathBuf;

/// Options of `bilayer report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Result directories of `bilayer run` (each with summary.json, run.json, scene.toml).
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Directory to write report.html, report.md and figures/ into.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// The checkout whose liggghts_inputs/ and yade_scripts/ the provenance lists.
    #[arg(long, default_value = ".")]
    pub inputs: PathBuf,
}

pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let results = args
        .dirs
        .iter()
        .map(|d| ResultDir::load(d))
        .collect::<Result<Vec<_>, _>>()?;
    let report = report::build(&results, &args.inputs);
    let written = report::write_report(&report, &args.out)?;
    note!(
        "wrote {} files in {} (open {})",
        written.len(),
        args.out.display(),
        args.out.join("report.html").display()
    );
    Ok(())
}
