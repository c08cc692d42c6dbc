//! The committed inputs of a scene for the external codes (`liggghts_inputs/<scene>/`,
//! `yade_scripts/<scene>.py`) and whether they were made from the scene a result ran.

use std::path::{Path, PathBuf};

/// A committed input file and how it relates to a result's scene.
#[derive(Debug, Clone, PartialEq)]
pub struct CommittedInput {
    /// Path relative to the checkout.
    pub path: PathBuf,
    /// What was found.
    pub status: InputStatus,
}

/// What is known of a committed input.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputStatus {
    /// Not in the checkout.
    Missing,
    /// Present; the file records no scene hash (a data file).
    Present,
    /// Generated from exactly the result's scene (same SHA-256).
    SameScene,
    /// Generated from another scene (usually the preset's full sample duration).
    OtherScene {
        /// The scene SHA-256 the file records.
        sha256: String,
    },
}

/// The committed inputs of scene `name` under `root`, checked against the SHA-256 `scene_sha`.
pub fn committed_inputs(root: &Path, name: &str, scene_sha: &str) -> Vec<CommittedInput> {
    let deck = Path::new("liggghts_inputs").join(name);
    [
        deck.join("in.bilayer"),
        deck.join("atoms.data"),
        Path::new("yade_scripts").join(format!("{name}.py")),
    ]
    .into_iter()
    .map(|path| CommittedInput {
        status: status(&root.join(&path), scene_sha),
        path,
    })
    .collect()
}

fn status(path: &Path, scene_sha: &str) -> InputStatus {
    // An emitted deck or script is a few KB; its header lines are all that is read.
    let Ok(text) = crate::files::read_text_bounded(path, 16 << 20, "a committed input") else {
        return InputStatus::Missing;
    };
    match recorded_sha(&text) {
        None => InputStatus::Present,
        Some(sha) if sha == scene_sha => InputStatus::SameScene,
        Some(sha) => InputStatus::OtherScene { sha256: sha },
    }
}

/// The first 64-digit hexadecimal word after "sha256" in the file's header lines.
fn recorded_sha(text: &str) -> Option<String> {
    text.lines().take(5).find_map(|line| {
        let (_, after) = line.split_once("sha256")?;
        after
            .split(|c: char| !c.is_ascii_hexdigit())
            .find(|w| w.len() == 64)
            .map(str::to_string)
    })
}

impl CommittedInput {
    /// The code the input is for, as its `bilayer` subcommand is named.
    fn code(&self) -> &'static str {
        if self.path.starts_with("yade_scripts") {
            "yade"
        } else {
            "liggghts"
        }
    }

    /// One line for the report: the path in backticks and what it is.
    pub fn describe(&self) -> String {
        let path = self.path.display();
        match &self.status {
            InputStatus::Missing => format!("`{path}`: not in this checkout"),
            InputStatus::Present => format!("`{path}`: present"),
            InputStatus::SameScene => {
                format!("`{path}`: generated from this scene (same sha256)")
            }
            InputStatus::OtherScene { sha256 } => format!(
                "`{path}`: generated from scene sha256 {}…, not this run's scene \
                 (`bilayer {} emit scene.toml` writes this run's)",
                &sha256[..12],
                self.code()
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recorded_hash_is_found_in_either_header_style() {
        let sha = "2237c0aaca5c49f1dab1807833508ec9af16d4fefa444e96965dd53bc213ee24";
        let deck = format!("# LIGGGHTS deck\n# scene sha256 {sha}\n");
        let script = format!("# YADE script for scene \"s46\" (sha256 {sha}).\n");
        assert_eq!(recorded_sha(&deck).as_deref(), Some(sha));
        assert_eq!(recorded_sha(&script).as_deref(), Some(sha));
        assert_eq!(recorded_sha("47 atoms\n"), None);
    }
}
