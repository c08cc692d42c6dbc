//! A plan's done chunks merged into the files `bilayer run` writes, with the plans recorded
//! in run.json: `bilayer jobs merge`, and each sweep point's result (its first plan and the
//! plans that extended it).

use crate::codes::Code;
use crate::ensemble::Ensemble;
use crate::jobs::Plan;
use crate::output::RunOutput;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// What `run.json` of a merged result adds: the plan it came from, and the plans that
/// extended it with more runs (an extended sweep point), in run order.
#[derive(Serialize)]
struct MergedFrom {
    plan: PlanRecord,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    extended_by: Vec<PlanRecord>,
}

#[derive(Serialize)]
struct PlanRecord {
    dir: String,
    id: String,
    chunks: Vec<String>,
}

impl PlanRecord {
    fn of(plan: &Plan, code: Code) -> PlanRecord {
        PlanRecord {
            dir: plan.dir().display().to_string(),
            id: plan.id().to_string(),
            chunks: plan
                .chunks()
                .iter()
                .filter(|c| c.code == code)
                .map(|c| c.id.clone())
                .collect(),
        }
    }
}

/// Merges the done chunks of `code` into `target` (the files `bilayer run` writes, with the
/// plan recorded in run.json); returns the ensemble and the directory written.
pub fn merge_into(plan: &Plan, code: Code, target: &Path) -> anyhow::Result<(Ensemble, PathBuf)> {
    merge_stages_into(std::slice::from_ref(plan), code, target)
}

/// [`merge_into`] for plans of consecutive runs of one scene (the first, then the ones that
/// extended it: [`crate::jobs::merge_stages`]), all recorded in run.json.
pub fn merge_stages_into(
    plans: &[Plan],
    code: Code,
    target: &Path,
) -> anyhow::Result<(Ensemble, PathBuf)> {
    let started = std::time::Instant::now();
    let ensemble = crate::jobs::merge_stages(plans, code)?;
    let (first, later) = plans.split_first().expect("merge_stages refuses no plans");
    let staged = RunOutput::begin(target)?;
    let record = MergedFrom {
        plan: PlanRecord::of(first, code),
        extended_by: later.iter().map(|p| PlanRecord::of(p, code)).collect(),
    };
    let provenance = crate::reference::Provenance::of_run(
        first.scene(),
        &ensemble,
        started.elapsed().as_secs_f64(),
    );
    crate::output::write_results(
        first.scene(),
        &ensemble.summary,
        &provenance,
        staged.path(),
        Some(record),
    )?;
    Ok((ensemble, staged.commit()?))
}
