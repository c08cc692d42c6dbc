//! The physics set: each sibling differs from its verification preset only where the physics
//! needs it, respects Coulomb at every step, and takes a dt its stored dt study shows converged.

use bilayer::scene::presets::{self, Sibling, PHYSICS, SIBLING_MAY_DIFFER};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Every leaf of a TOML table as (dotted path, value).
fn leaves(prefix: &str, value: &toml::Value, out: &mut BTreeMap<String, toml::Value>) {
    match value {
        toml::Value::Table(table) => {
            for (key, v) in table {
                let path = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                leaves(&path, v, out);
            }
        }
        leaf => {
            out.insert(prefix.to_string(), leaf.clone());
        }
    }
}

/// The leaves of a scene as bilayer writes it back with every default filled in.
fn scene_leaves(text: &str, what: &str) -> BTreeMap<String, toml::Value> {
    let scene = bilayer::valid::ValidScene::from_toml_str(text, what).unwrap();
    let value: toml::Value = toml::from_str(&scene.documented_toml()).unwrap();
    let mut out = BTreeMap::new();
    leaves("", &value, &mut out);
    out
}

/// The paths in which two scenes differ (present in one only, or with other values).
fn differing(a: &BTreeMap<String, toml::Value>, b: &BTreeMap<String, toml::Value>) -> Vec<String> {
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    keys.into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect()
}

fn sibling_leaves(s: &Sibling) -> BTreeMap<String, toml::Value> {
    scene_leaves(presets::text(s.name).unwrap(), s.name)
}

#[test]
fn a_sibling_differs_from_its_preset_only_where_the_physics_needs_it() {
    for s in PHYSICS {
        assert_eq!(s.name, format!("{}-physics", s.of));
        let of = scene_leaves(presets::text(s.of).unwrap(), s.of);
        let differ = differing(&of, &sibling_leaves(&s));
        let unexpected: Vec<&String> = differ
            .iter()
            .filter(|p| !SIBLING_MAY_DIFFER.contains(&p.as_str()))
            .filter(|p| !["name", "description"].contains(&p.as_str()))
            .collect();
        assert!(
            unexpected.is_empty(),
            "{} differs from {} in {unexpected:?}",
            s.name,
            s.of
        );
        assert!(differ.iter().any(|p| p == "time.steps_per_collision"));
    }
}

#[test]
fn a_sibling_respects_coulomb_at_every_step() {
    // The capped spring with no tangential dashpot: the whole tangential force is the spring's,
    // and the cap holds it within mu |F_n| (the elastic-part test of the verification set caps
    // the spring only, so spring + dashpot can exceed it).
    for s in PHYSICS {
        let scene = presets::load(s.name).unwrap();
        assert_eq!(scene.contact.tangential_damping_ratio, 0.0, "{}", s.name);
    }
}

/// The repository's root.
fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn a_sibling_takes_a_dt_its_stored_study_shows_converged() {
    for s in PHYSICS {
        let study = repo().join(s.study).join("converge.json");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&study).unwrap()).unwrap();
        // The study is of the sibling's physics: its points' scenes differ from the sibling
        // only in the dt, the free-flight scheme (the same map as plain Verlet) and the
        // recorded length (`--duration`).
        for point in json["points"].as_array().unwrap() {
            let dir = repo().join(point["source"].as_str().unwrap());
            let text = std::fs::read_to_string(dir.join("scene.toml")).unwrap();
            let differ = differing(&scene_leaves(&text, "study point"), &sibling_leaves(&s));
            let unexpected: Vec<&String> = differ
                .iter()
                .filter(|p| {
                    ![
                        "time.steps_per_collision",
                        "time.free_flight",
                        "time.sample",
                        "name",
                        "description",
                    ]
                    .contains(&p.as_str())
                })
                .collect();
            assert!(
                unexpected.is_empty(),
                "{}: study point {} is of another scene: {unexpected:?}",
                s.name,
                dir.display()
            );
        }
        let n = presets::load(s.name)
            .unwrap()
            .time
            .steps_per_collision
            .unwrap();
        let observables = json["observables"].as_array().unwrap();
        assert_eq!(observables.len(), 4, "every primary observable is studied");
        for o in observables {
            let name = o["observable"].as_str().unwrap();
            let needed = o["smallest_steps_per_collision"].as_f64();
            let finest = o["finest_steps_per_collision"].as_f64().unwrap();
            let needed = needed
                .unwrap_or_else(|| panic!("{}: {name}: the study finds no converged dt", s.name));
            assert!(
                needed <= n,
                "{}: {name} needs n >= {needed}, the sibling has {n}",
                s.name
            );
            assert!(
                n <= finest,
                "{}: n = {n} beyond the study's finest point {finest}: an extrapolation",
                s.name
            );
        }
    }
}

#[test]
fn a_siblings_native_reference_is_stored_and_meets_its_targets() {
    use bilayer::codes::Code;
    use bilayer::stats::Species;
    for s in PHYSICS {
        let dir =
            bilayer::reference::reference_dir(&repo().join("reference"), s.name, Code::Native)
                .unwrap();
        let stored =
            bilayer::reference::load(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        // Of the sibling as it is now (its scene at the recorded length), by this commit's
        // engine where that matters: the check the verification references pass.
        if let Err(drift) = bilayer::reference::check(&stored, s.name, Code::Native) {
            panic!("{}: {drift}", dir.display());
        }
        let targets = bilayer::report::index::targets(s.name, Code::Native, false);
        let full = |species: Species| {
            stored
                .estimates
                .iter()
                .find(|g| g.species == species && g.cut.is_none())
                .unwrap_or_else(|| panic!("{}: no full-cell {species:?} group", dir.display()))
        };
        let tracer = full(Species::Tracer);
        let tracer_err = tracer.flatness_err.expect("the tracer's F has an error");
        assert!(
            tracer_err <= targets.tracer_flatness_err,
            "{}: tracer F +- {tracer_err} beyond its target {}",
            s.name,
            targets.tracer_flatness_err
        );
        let lower = full(Species::Lower);
        let lower_rel = lower.mean_v2_err.expect("the lower <v^2> has an error") / lower.mean_v2;
        let lower_target = targets
            .lower_v2_rel_err
            .expect("a mobile lower layer has a target");
        assert!(
            lower_rel <= lower_target,
            "{}: lower <v^2> +- {lower_rel} beyond its target {lower_target}",
            s.name
        );
    }
}
