//! Result directories grouped by scene, each labelled by its code, so that codes which ran
//! the same scene are compared.

use super::load::ResultDir;

/// The results of one scene: equal scenes apart from the sample duration and the seed (a
/// longer or differently seeded run samples the same physics).
#[derive(Debug, Clone)]
pub struct SceneGroup<'a> {
    /// Identifier used in file names: the scene name, with a hash prefix if two groups share
    /// a name.
    pub id: String,
    /// The scene of the first result (its name, geometry and cuts hold for all).
    pub scene_name: String,
    /// Radius R of a circular cell (m); None in a periodic box.
    pub cell_radius: Option<f64>,
    /// Results in the order given, labelled.
    pub results: Vec<Labelled<'a>>,
}

/// A result with the label it has in tables and legends.
#[derive(Debug, Clone, Copy)]
pub struct Labelled<'a> {
    /// The code's name, followed by the directory's name when one code ran the scene twice.
    pub label: &'a str,
    /// The result.
    pub result: &'a ResultDir,
}

/// The physics key of a result: the SHA-256 of its scene with `time.sample` and `seed` zeroed.
pub fn physics_key(result: &ResultDir) -> String {
    let mut scene = result.scene.scene().clone();
    scene.time.sample = 0.0;
    scene.seed = 0;
    scene.hash_hex()
}

/// The label of each result (same order as `results`): its code, or its code and its
/// directory's name where another result of the same physics key has the same code.
pub fn labels(results: &[ResultDir]) -> Vec<String> {
    let keys: Vec<String> = results.iter().map(physics_key).collect();
    results
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let repeated = results
                .iter()
                .enumerate()
                .any(|(j, o)| j != i && keys[j] == keys[i] && o.run.code == r.run.code);
            if repeated {
                format!("{} ({})", r.run.code, dir_name(r))
            } else {
                r.run.code.clone()
            }
        })
        .collect()
}

/// Groups `results` (labelled by `labels`) by physics key, in order of first appearance.
pub fn group_by_scene<'a>(results: &'a [ResultDir], labels: &'a [String]) -> Vec<SceneGroup<'a>> {
    let keys: Vec<String> = results.iter().map(physics_key).collect();
    let mut groups: Vec<(String, SceneGroup)> = Vec::new();
    for (i, r) in results.iter().enumerate() {
        let entry = Labelled {
            label: &labels[i],
            result: r,
        };
        match groups.iter_mut().find(|(k, _)| *k == keys[i]) {
            Some((_, g)) => g.results.push(entry),
            None => groups.push((keys[i].clone(), new_group(r, entry))),
        }
    }
    let names: Vec<String> = groups.iter().map(|(_, g)| g.scene_name.clone()).collect();
    groups
        .into_iter()
        .map(|(key, mut g)| {
            if names.iter().filter(|n| **n == g.scene_name).count() > 1 {
                g.id = format!("{}-{}", g.scene_name, &key[..8]);
            }
            g
        })
        .collect()
}

fn new_group<'a>(r: &'a ResultDir, entry: Labelled<'a>) -> SceneGroup<'a> {
    SceneGroup {
        id: r.scene.name.clone(),
        scene_name: r.scene.name.clone(),
        cell_radius: r.scene.cell_radius(),
        results: vec![entry],
    }
}

/// The last component of the result's directory path ("." if it has none).
pub fn dir_name(r: &ResultDir) -> String {
    r.path
        .file_name()
        .map_or(".".to_string(), |n| n.to_string_lossy().into_owned())
}
