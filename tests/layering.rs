//! The library's top-level modules form a pipeline: each imports only modules before it
//! (scene -> contact -> valid -> dem/codes -> ensemble -> ... -> report), never one that
//! imports it back. This test reads `src/` and fails on any cycle between top-level modules,
//! naming the `use` that closes it.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// Top-level module of a file under `src/` (`src/scene/model.rs` -> `scene`); None for the
/// crate roots and the command line, which may import anything.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    match name {
        "lib" | "main" | "cli" => None,
        _ => Some(name.to_string()),
    }
}

/// `crate::<module>` references in code (whole-line comments and doc comments skipped; a
/// trailing comment counts, erring towards a cycle reported): the module
/// and one line that makes the reference, per module referenced.
fn references(text: &str) -> BTreeMap<String, String> {
    let mut found = BTreeMap::new();
    for line in text.lines() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(at) = rest.find("crate::") {
            let after = &rest[at + "crate::".len()..];
            let name: String = after
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                found.entry(name).or_insert_with(|| code.to_string());
            }
            rest = after;
        }
    }
    found
}

/// Module -> (imported module -> an example line, with its file).
fn import_graph() -> BTreeMap<String, BTreeMap<String, String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    crate::support::rust_files(&src, &mut files);
    let mut graph: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for file in files {
        let Some(module) = module_of(&src, &file) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        for (target, line) in references(&text) {
            if target != module {
                graph
                    .entry(module.clone())
                    .or_default()
                    .entry(target)
                    .or_insert_with(|| format!("{}: {line}", file.display()));
            }
        }
    }
    graph
}

/// A path from `from` back to `to` through the graph, if any.
fn path_between(
    graph: &BTreeMap<String, BTreeMap<String, String>>,
    from: &str,
    to: &str,
) -> Option<Vec<String>> {
    let mut stack = vec![vec![from.to_string()]];
    let mut seen = BTreeSet::new();
    while let Some(path) = stack.pop() {
        let last = path.last().unwrap().clone();
        if last == to {
            return Some(path);
        }
        if !seen.insert(last.clone()) {
            continue;
        }
        for next in graph.get(&last).into_iter().flat_map(|m| m.keys()) {
            let mut longer = path.clone();
            longer.push(next.clone());
            stack.push(longer);
        }
    }
    None
}

#[test]
fn top_level_modules_import_each_other_in_one_direction_only() {
    let graph = import_graph();
    assert!(
        graph.contains_key("valid") && graph["valid"].contains_key("contact"),
        "the import graph looks empty or wrong: {graph:?}"
    );
    let mut cycles = Vec::new();
    for (module, targets) in &graph {
        for (target, line) in targets {
            if let Some(back) = path_between(&graph, target, module) {
                cycles.push(format!(
                    "{module} -> {}  (closed by {line})",
                    back.join(" -> ")
                ));
            }
        }
    }
    assert!(
        cycles.is_empty(),
        "top-level modules import each other in a cycle:\n{}",
        cycles.join("\n")
    );
}

#[test]
fn the_cycle_check_sees_a_cycle() {
    let mut graph: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    graph
        .entry("scene".into())
        .or_default()
        .insert("contact".into(), "use crate::contact::X;".into());
    graph
        .entry("contact".into())
        .or_default()
        .insert("scene".into(), "use crate::scene::Y;".into());
    assert_eq!(
        path_between(&graph, "contact", "scene"),
        Some(vec!["contact".to_string(), "scene".to_string()])
    );
    assert_eq!(
        references("use crate::scene::{A, B}; // crate::dem\n/// crate::jobs\nx(crate::stats::f)")
            .keys()
            .cloned()
            .collect::<Vec<_>>(),
        vec!["dem".to_string(), "scene".to_string(), "stats".to_string()]
    );
}
