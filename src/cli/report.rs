//! `bilayer report`: result directories or the stored references -> report.html, report.md,
//! figures/*.svg.

use super::note;
use bilayer::report::{self, ResultDir};
use std::path::PathBuf;

/// Options of `bilayer report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Result directories: output of `bilayer run` (summary.json, run.json, scene.toml) or
    /// stored references (provenance.json, summary.json).
    #[arg(required_unless_present = "reference", conflicts_with = "reference")]
    pub dirs: Vec<PathBuf>,
    /// The whole reproducibility report of the stored references under --root: these scenes
    /// (default: every scene found), with the paper's values, the contact ladder and the
    /// speed/accuracy trade-off.
    #[arg(long, num_args = 0.., value_name = "SCENE")]
    pub reference: Option<Vec<String>>,
    /// Directory holding the references (`<root>/<scene>/<code>/`), for --reference.
    #[arg(long, default_value = "reference", requires = "reference")]
    pub root: PathBuf,
    /// With --reference: leave out the contact ladder (which runs the native impacts).
    #[arg(long, requires = "reference")]
    pub no_ladder: bool,
    /// Directory to write report.html, report.md and figures/ into.
    #[arg(long, default_value = "report")]
    pub out: PathBuf,
    /// The checkout whose liggghts_inputs/ and yade_scripts/ the provenance lists.
    #[arg(long, default_value = ".")]
    pub inputs: PathBuf,
}

pub fn run(args: ReportArgs) -> anyhow::Result<()> {
    let report = match &args.reference {
        Some(scenes) => {
            anyhow::ensure!(
                args.root.is_dir(),
                "{}: no such directory; give the references' directory with --root",
                args.root.display()
            );
            report::build_reference(&args.root, scenes, &args.inputs, !args.no_ladder)
        }
        None => {
            let results = args
                .dirs
                .iter()
                .map(|d| ResultDir::load(d))
                .collect::<Result<Vec<_>, _>>()?;
            report::build(&results, &args.inputs)
        }
    };
    let written = report::write_report(&report, &args.out)?;
    note!(
        "wrote {} files in {} (open {})",
        written.len(),
        args.out.display(),
        args.out.join("report.html").display()
    );
    Ok(())
}
