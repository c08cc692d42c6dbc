//! `plan.json`: the scene and the chunks of a plan, with ids that hash exactly what
//! determines each chunk's result.

use super::{sha256_hex, JobError};
use crate::codes::Code;
use crate::scene::Scene;
use crate::valid::ValidScene;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The plan format this bilayer writes and reads.
pub const FORMAT: u32 = 1;

/// Most chunks of one plan (as `--runs`, per code).
pub const MAX_CHUNKS: u64 = crate::codes::MAX_RUNS;

/// Bytes of pretty JSON one chunk of plan.json can take (index, id, code, run and three
/// durations, every number at its longest, with keys and indentation: about 250).
const CHUNK_ENTRY_BYTES: u64 = 512;

/// The largest plan.json bilayer reads (bytes): its header, its scene's TOML (at most
/// [`crate::valid::MAX_SCENE_BYTES`], escaped in JSON at most twice as long for its quotes
/// and newlines) and at most three codes' [`MAX_CHUNKS`] chunks, the most a plan holds.
pub const MAX_PLAN_BYTES: u64 =
    4096 + 2 * crate::valid::MAX_SCENE_BYTES + 3 * MAX_CHUNKS * CHUNK_ENTRY_BYTES;

/// One chunk: run `run` (seed stream) of the plan's scene with `code`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ChunkSpec {
    /// Position in the plan (the Slurm array index).
    pub index: usize,
    /// Hash of what determines the result ([`chunk_id`]); names `chunks/<id>/`.
    pub id: String,
    /// Which code runs it.
    pub code: Code,
    /// Seed stream (ensemble member).
    pub run: u64,
    /// Settle, transient and sample durations (simulated s), as in the scene.
    pub settle_s: f64,
    /// Transient (simulated s).
    pub transient_s: f64,
    /// Recorded sample (simulated s).
    pub sample_s: f64,
}

/// The manifest as stored.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Manifest {
    format: u32,
    bilayer_version: String,
    plan_id: String,
    scene_sha256: String,
    scene_toml: String,
    chunks: Vec<ChunkSpec>,
}

/// An opened, checked plan.
#[derive(Debug, Clone)]
pub struct Plan {
    dir: PathBuf,
    scene: ValidScene,
    plan_id: String,
    chunks: Vec<ChunkSpec>,
}

/// The id of run `run` of `scene` with `code`: the first 16 hex digits of the SHA-256 of the
/// plan format, the bilayer version, the scene's sha256 (which covers every duration and
/// setting), the code and the seed stream.
pub fn chunk_id(scene_sha256: &str, code: Code, run: u64) -> String {
    let text = format!(
        "bilayer chunk format {FORMAT}\nbilayer {}\nscene {scene_sha256}\ncode {}\nrun {run}\n",
        env!("CARGO_PKG_VERSION"),
        code.name()
    );
    sha256_hex(text.as_bytes())[..16].to_string()
}

fn plan_id(scene_sha256: &str, chunks: &[ChunkSpec]) -> String {
    let mut text = format!("bilayer plan format {FORMAT}\nscene {scene_sha256}\n");
    for c in chunks {
        text.push_str(&c.id);
        text.push('\n');
    }
    sha256_hex(text.as_bytes())[..16].to_string()
}

fn chunks_of(scene: &Scene, sha: &str, codes: &[Code], runs: Range<u64>) -> Vec<ChunkSpec> {
    let mut chunks = Vec::new();
    for &code in codes {
        for run in runs.clone() {
            chunks.push(ChunkSpec {
                index: chunks.len(),
                id: chunk_id(sha, code, run),
                code,
                run,
                settle_s: scene.time.settle,
                transient_s: scene.time.transient,
                sample_s: scene.time.sample,
            });
        }
    }
    chunks
}

impl Plan {
    /// Writes a new plan into `dir` (created; it must not hold a plan already): runs 0..`runs`
    /// of the (validated) `scene` with each of `codes`.
    pub fn create(dir: &Path, scene: &Scene, codes: &[Code], runs: u64) -> Result<Plan, JobError> {
        if !(1..=MAX_CHUNKS).contains(&runs) {
            return Err(JobError::BadPlan {
                path: dir.join("plan.json"),
                why: format!("--chunks must be 1 to {MAX_CHUNKS}, got {runs}"),
            });
        }
        Plan::create_runs(dir, scene, codes, 0..runs)
    }

    /// [`Plan::create`] of the runs (seed streams) `runs` only, e.g. the runs that extend a
    /// stored ensemble of runs 0..`runs.start`: each chunk is the one a plan of 0..`runs.end`
    /// has for that run (same id, same result).
    pub fn create_runs(
        dir: &Path,
        scene: &Scene,
        codes: &[Code],
        runs: Range<u64>,
    ) -> Result<Plan, JobError> {
        let bad = |why: String| JobError::BadPlan {
            path: dir.join("plan.json"),
            why,
        };
        scene
            .validate()
            .map_err(|e| bad(format!("the scene does not validate: {e}")))?;
        if runs.is_empty() || runs.end > MAX_CHUNKS {
            return Err(bad(format!(
                "runs {}..{}: a plan needs at least one run, and runs below {MAX_CHUNKS}",
                runs.start, runs.end
            )));
        }
        if codes.is_empty() {
            return Err(bad("no code given".to_string()));
        }
        if codes
            .iter()
            .enumerate()
            .any(|(i, c)| codes[..i].contains(c))
        {
            return Err(bad("a code is given twice".to_string()));
        }
        let manifest = dir.join("plan.json");
        if manifest.exists() {
            return Err(bad(
                "a plan already exists here: run, check or merge it, or choose another --out"
                    .to_string(),
            ));
        }
        let sha = scene.hash_hex();
        let chunks = chunks_of(scene, &sha, codes, runs);
        let stored = Manifest {
            format: FORMAT,
            bilayer_version: env!("CARGO_PKG_VERSION").to_string(),
            plan_id: plan_id(&sha, &chunks),
            scene_sha256: sha,
            scene_toml: scene.to_toml_string(),
            chunks,
        };
        make_work_dirs(dir)?;
        crate::output::write_json_atomic(&manifest, &stored).map_err(JobError::io(&manifest))?;
        Plan::open(dir)
    }

    /// Opens and checks the plan in `dir`: its format, its bilayer version, the scene (which
    /// must validate and match its sha256) and every chunk id.
    pub fn open(dir: &Path) -> Result<Plan, JobError> {
        let path = dir.join("plan.json");
        let bad = |why: String| JobError::BadPlan {
            path: path.clone(),
            why,
        };
        let text = crate::files::read_text_bounded(&path, MAX_PLAN_BYTES, "a plan.json")
            .map_err(JobError::io(&path))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| bad(format!("not JSON ({e}); is this a plan directory?")))?;
        let format = value.get("format");
        if format.and_then(|f| f.as_u64()) != Some(u64::from(FORMAT)) {
            return Err(JobError::Format {
                path,
                found: format.map_or("(none)".to_string(), |f| f.to_string()),
                writer: value
                    .get("bilayer_version")
                    .and_then(|v| v.as_str())
                    .unwrap_or("unknown")
                    .to_string(),
            });
        }
        let stored: Manifest =
            serde_json::from_value(value).map_err(|e| bad(format!("malformed plan: {e}")))?;
        if stored.bilayer_version != env!("CARGO_PKG_VERSION") {
            return Err(bad(format!(
                "made by bilayer {}, this is bilayer {}: results of another engine version do \
                 not merge; make the plan again with `bilayer jobs plan`",
                stored.bilayer_version,
                env!("CARGO_PKG_VERSION")
            )));
        }
        let scene = ValidScene::from_toml_str(&stored.scene_toml, &path.display().to_string())
            .map_err(|e| bad(format!("its scene does not validate: {e}")))?;
        let sha = scene.hash_hex();
        if sha != stored.scene_sha256 {
            return Err(bad(format!(
                "scene sha256 {sha} differs from the recorded {}: plan.json was edited",
                stored.scene_sha256
            )));
        }
        if stored.chunks.is_empty() || stored.chunks.len() as u64 > 3 * MAX_CHUNKS {
            return Err(bad(format!("{} chunks", stored.chunks.len())));
        }
        for (i, c) in stored.chunks.iter().enumerate() {
            let expected = chunk_id(&sha, c.code, c.run);
            let durations = [c.settle_s, c.transient_s, c.sample_s];
            let scene_durations = [scene.time.settle, scene.time.transient, scene.time.sample];
            let same_durations = durations
                .iter()
                .zip(scene_durations)
                .all(|(a, b)| a.to_bits() == b.to_bits());
            if c.index != i || c.id != expected || !same_durations {
                return Err(bad(format!(
                    "chunk {i} (index {}, id {}, expected {expected}) does not match the \
                     scene: plan.json was edited",
                    c.index, c.id
                )));
            }
            if stored.chunks[..i]
                .iter()
                .any(|d| d.code == c.code && d.run == c.run)
            {
                return Err(bad(format!(
                    "chunk {i} repeats {} run {}",
                    c.code.name(),
                    c.run
                )));
            }
        }
        if plan_id(&sha, &stored.chunks) != stored.plan_id {
            return Err(bad(
                "plan id does not match its chunks: plan.json was edited".into(),
            ));
        }
        Ok(Plan {
            dir: dir.to_path_buf(),
            scene,
            plan_id: stored.plan_id,
            chunks: stored.chunks,
        })
    }

    /// Creates the plan's working folders (`chunks/`, `state/`, `logs/`) where they are
    /// missing: a plan committed to git (as the references' plans are) carries its manifest and
    /// finished chunks but not its empty `state/` and `logs/`, and an executor resuming it in a
    /// fresh clone needs them.
    pub fn make_work_dirs(&self) -> Result<(), JobError> {
        make_work_dirs(&self.dir)
    }

    /// The plan directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The scene every chunk runs.
    pub fn scene(&self) -> &ValidScene {
        &self.scene
    }

    /// Hash of the scene and the chunk ids.
    pub fn id(&self) -> &str {
        &self.plan_id
    }

    /// The chunks, by index.
    pub fn chunks(&self) -> &[ChunkSpec] {
        &self.chunks
    }

    /// The codes of the plan, in order of first appearance.
    pub fn codes(&self) -> Vec<Code> {
        let mut codes: Vec<Code> = Vec::new();
        for c in &self.chunks {
            if !codes.contains(&c.code) {
                codes.push(c.code);
            }
        }
        codes
    }

    /// `chunks/<id>/` of a chunk.
    pub fn chunk_dir(&self, chunk: &ChunkSpec) -> PathBuf {
        self.dir.join("chunks").join(&chunk.id)
    }

    /// `state/<id>.<suffix>` of a chunk.
    pub fn state_file(&self, chunk: &ChunkSpec, suffix: &str) -> PathBuf {
        self.dir
            .join("state")
            .join(format!("{}.{suffix}", chunk.id))
    }

    /// The local executor's log of a chunk, `logs/chunk-<index>-<id>.log`.
    pub fn log_file(&self, chunk: &ChunkSpec) -> PathBuf {
        self.dir
            .join("logs")
            .join(format!("chunk-{}-{}.log", chunk.index, chunk.id))
    }
}

/// Makes the plan directory `dir` (if missing) and its `chunks/`, `state/` and `logs/`,
/// refusing any that is a symbolic link (results, state and logs would be written wherever it
/// points).
fn make_work_dirs(dir: &Path) -> Result<(), JobError> {
    crate::files::ensure_dir(dir).map_err(JobError::io(dir))?;
    for sub in ["chunks", "state", "logs"] {
        let path = dir.join(sub);
        crate::files::ensure_dir(&path).map_err(JobError::io(&path))?;
    }
    Ok(())
}
