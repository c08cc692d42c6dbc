//! `sweep.json`: what a sweep is (its base scene, axes, code, runs and points), written when
//! it starts and compared when the same sweep is resumed or extended.

use super::{Axis, Combine};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of `sweep.json`.
pub const FORMAT: u32 = 1;

/// The largest `sweep.json` read (bytes): a generous fixed cap, as its command line and
/// overrides have no better bound here; at most [`super::MAX_POINTS`] points of a few hundred
/// bytes each and a command line (ARG_MAX, 2 MiB) make a few MiB.
pub const MAX_MANIFEST_BYTES: u64 = 64 << 20;

/// `sweep.json`: what the sweep is. A second run of the same sweep must compute the same
/// manifest; `command` (how it was last started) is not compared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: u32,
    /// The base scene's TOML text.
    pub base_scene: String,
    /// Its sha256.
    pub base_scene_sha256: String,
    /// The swept parameters.
    pub axes: Vec<Axis>,
    /// How they combine.
    pub combine: Combine,
    /// The code's name.
    pub code: String,
    /// Runs per point.
    pub runs: u64,
    /// Recorded time of each run (s).
    pub sample_s: f64,
    /// The points, in order.
    pub points: Vec<PointRecord>,
    /// The command line that last started it.
    #[serde(default)]
    pub command: String,
    /// The sweep's run counts before each `--extend`, ascending: the points' runs are staged
    /// 0..e1, e1..e2, ..., ..runs, one plan per stage. Empty for a sweep never extended.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub extended_from: Vec<u64>,
}

/// One point of `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointRecord {
    /// Its directory under `points/`.
    pub dir: String,
    /// Its values, in axis order.
    pub values: Vec<String>,
    /// Its overrides `PATH=VALUE`.
    pub overrides: Vec<String>,
    /// Its scene's sha256.
    pub scene_sha256: String,
}

impl Manifest {
    /// The manifest stored at `path`; an error names the file.
    pub fn load(path: &Path) -> anyhow::Result<Manifest> {
        let text = crate::files::read_text_bounded(path, MAX_MANIFEST_BYTES, "a sweep.json")
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| {
            anyhow::anyhow!(
                "{}: not a sweep manifest of this bilayer ({e}); choose another --out",
                path.display()
            )
        })
    }

    /// The manifest without what a resumed or extended sweep may change: how it was started,
    /// its run count and its extensions.
    fn identity(&self) -> Manifest {
        Manifest {
            command: String::new(),
            runs: 0,
            extended_from: Vec::new(),
            ..self.clone()
        }
    }

    /// The runs of each stage: 0..e1, e1..e2, ..., ..runs.
    pub fn stages(&self) -> Vec<std::ops::Range<u64>> {
        let mut bounds = vec![0];
        bounds.extend(&self.extended_from);
        bounds.push(self.runs);
        bounds.windows(2).map(|w| w[0]..w[1]).collect()
    }

    /// This manifest (made from the command line) as it continues `stored`: the same sweep
    /// resumed, or, with `extend`, grown to more runs; else why not.
    pub fn continuing(
        mut self,
        stored: &Manifest,
        extend: bool,
        out: &Path,
    ) -> anyhow::Result<Manifest> {
        anyhow::ensure!(
            stored.identity() == self.identity(),
            "{} holds a different sweep (started as `{}`): give the same scene, --seed, --set, \
             --grid/--zip, --duration and --code to resume or extend it, or choose another --out",
            out.display(),
            stored.command
        );
        if self.runs == stored.runs {
            self.extended_from = stored.extended_from.clone();
            return Ok(self);
        }
        anyhow::ensure!(
            extend && self.runs > stored.runs,
            "{} holds {} run(s) a point, not {}: give --runs {} to resume it{}",
            out.display(),
            stored.runs,
            self.runs,
            stored.runs,
            if self.runs > stored.runs {
                ", or add --extend to add the runs"
            } else {
                " (a sweep is extended, never shrunk)"
            }
        );
        self.extended_from = stored.extended_from.clone();
        self.extended_from.push(stored.runs);
        Ok(self)
    }
}
