//! The library's top-level modules form a pipeline: each imports only modules before it
//! (scene -> contact -> valid -> dem/codes -> ensemble -> ... -> report), never one that
//! imports it back. This test reads `src/` and fails on any cycle between top-level modules,
//! naming the `use` that closes it. Inside `codes/` the submodules form layers the same way
//! (`process` -> `error` -> `code` -> `external` -> the implementations -> `select`), and
//! outside it nothing decides by matching on the code: it asks the code's implementation.
//!
//! `impact/` (single impacts, every code against the closed forms) is one folder whose stages
//! sit at their own places in the pipeline: its setup and native runner before `codes/`
//! (whose `SimCode` runs impacts with them), its comparison after it. So each stage of
//! `impact/` is a node of the graph of its own (`impact::setup`, `impact::ladder`, ...): the
//! check then covers the stages' imports of each other too, and every use of `impact/` names
//! its stage (its `mod.rs` re-exports nothing).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The top-level folder whose stages are nodes of their own (module documentation).
const STAGED: &str = "impact";

/// Top-level module of a file under `src/` (`src/scene/model.rs` -> `scene`), or its stage of
/// [`STAGED`] (`src/impact/native/multi.rs` -> `impact::native`); None for the crate roots,
/// the command line, which may import anything, and `impact/mod.rs`, the module tree itself.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let mut parts = rel
        .components()
        .map(|c| c.as_os_str().to_str().unwrap_or(""));
    let first = parts.next()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    match name {
        "lib" | "main" | "cli" => None,
        STAGED => {
            let stage = parts.next()?;
            let stage = stage.strip_suffix(".rs").unwrap_or(stage);
            (stage != "mod").then(|| format!("{STAGED}::{stage}"))
        }
        _ => Some(name.to_string()),
    }
}

/// `crate::<module>` references in code (whole-line comments and doc comments skipped; a
/// trailing comment counts, erring towards a cycle reported): the module, or the stage of
/// [`STAGED`] (`crate::impact::ladder::x` -> `impact::ladder`), and one line that makes the
/// reference, per module referenced. `crate::impact` without a stage stays `impact`.
fn references(text: &str) -> BTreeMap<String, String> {
    let mut found = references_after(text, "crate::");
    let staged = references_after(text, &format!("crate::{STAGED}::"));
    if !staged.is_empty() {
        found.remove(STAGED);
    }
    for (stage, line) in staged {
        found.entry(format!("{STAGED}::{stage}")).or_insert(line);
    }
    found
}

/// The references of a file of [`STAGED`] at `depth` (1: `impact/x.rs`, 2: `impact/x/y.rs`):
/// those of [`references`], and its sibling stages named relatively (`super::x` at depth 1,
/// `super::super::x` at depth 2).
fn stage_references(text: &str, depth: usize) -> BTreeMap<String, String> {
    let mut found = references(text);
    for (stage, line) in relative_references(text, depth) {
        found.entry(format!("{STAGED}::{stage}")).or_insert(line);
    }
    found
}

/// The siblings a file at `depth` below a folder names relatively: `super::x` at depth 1,
/// `super::super::x` at depth 2.
fn relative_references(text: &str, depth: usize) -> BTreeMap<String, String> {
    let relative = if depth == 1 {
        "super::"
    } else {
        "super::super::"
    };
    let mut found = references_after(text, relative);
    found.remove("super");
    found
}

/// The names that follow `prefix` in code (`crate::` -> `scene`; `use super::{a, b}` -> `a`
/// and `b`), whole-line comments skipped, each with one line that names it.
fn references_after(text: &str, prefix: &str) -> BTreeMap<String, String> {
    let mut found = BTreeMap::new();
    for line in text.lines() {
        let code = line.trim_start();
        if code.starts_with("//") {
            continue;
        }
        let mut rest = code;
        while let Some(at) = rest.find(prefix) {
            let after = &rest[at + prefix.len()..];
            for name in names_at(after) {
                found.entry(name).or_insert_with(|| code.to_string());
            }
            rest = after;
        }
    }
    found
}

/// The first name of a path (`scene::Scene` -> `scene`), or each first name of a brace list
/// (`{a::X, b}` -> `a`, `b`).
fn names_at(text: &str) -> Vec<String> {
    let ident = |t: &str| -> String {
        t.trim_start()
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let names = match text.strip_prefix('{') {
        Some(list) => list
            .split('}')
            .next()
            .unwrap_or("")
            .split(',')
            .map(ident)
            .collect(),
        None => vec![ident(text)],
    };
    names.into_iter().filter(|n| !n.is_empty()).collect()
}

/// Module (or stage of [`STAGED`]) -> (imported module or stage -> an example line, with its
/// file).
fn import_graph() -> BTreeMap<String, BTreeMap<String, String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let staged = src.join(STAGED);
    let depth = |file: &Path| {
        file.strip_prefix(&staged)
            .map_or(0, |r| r.components().count())
    };
    let mut graph = graph_of(
        &src,
        |file| module_of(&src, file).filter(|_| depth(file) == 0),
        references,
    );
    // Files of a stage name a sibling stage as super::x, files one folder down as super::super::x.
    for nested in [1, 2] {
        let part = graph_of(
            &staged,
            |file| module_of(&src, file).filter(|_| depth(file) == nested),
            |text| stage_references(text, nested),
        );
        merge(&mut graph, part);
    }
    graph
}

/// The graph of the Rust files under `dir`: `node_of` says which node a file belongs to
/// (None: none), `references_in` which nodes its text names (with a line naming each).
fn graph_of(
    dir: &Path,
    node_of: impl Fn(&Path) -> Option<String>,
    references_in: impl Fn(&str) -> BTreeMap<String, String>,
) -> BTreeMap<String, BTreeMap<String, String>> {
    let mut files = Vec::new();
    crate::support::rust_files(dir, &mut files);
    let mut graph: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for file in files {
        let Some(module) = node_of(&file) else {
            continue;
        };
        let text = std::fs::read_to_string(&file).unwrap();
        for (target, line) in references_in(&text) {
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
    assert_no_cycle(&import_graph(), ("valid", "contact"), "top-level modules");
}

#[test]
fn the_stages_of_impact_import_each_other_in_one_direction_only() {
    let graph = import_graph();
    // The graph is read stage by stage: the stages sit on both sides of codes/.
    for (from, to) in [
        ("codes", "impact::setup"),
        ("codes", "impact::native"),
        ("impact::ladder", "codes"),
        ("impact::ladder", "impact::benchmarks"),
        ("impact::accuracy", "impact::native"),
    ] {
        assert!(
            graph.get(from).is_some_and(|m| m.contains_key(to)),
            "the import graph has no edge {from} -> {to}: {graph:?}"
        );
    }
    let unstaged: Vec<&String> = graph
        .values()
        .filter_map(|targets| targets.get(STAGED))
        .collect();
    assert!(
        unstaged.is_empty(),
        "uses of {STAGED}/ that name no stage (name it, e.g. crate::impact::ladder):\n{unstaged:?}"
    );
    let stages: BTreeMap<String, BTreeMap<String, String>> = graph
        .into_iter()
        .filter(|(module, _)| module.starts_with("impact::"))
        .map(|(module, targets)| {
            let inside = targets
                .into_iter()
                .filter(|(t, _)| t.starts_with("impact::"))
                .collect();
            (module, inside)
        })
        .collect();
    assert_no_cycle(
        &stages,
        ("impact::ladder", "impact::benchmarks"),
        "stages of impact/",
    );
}

/// Fails on any cycle of `graph` (of `what`), after checking that it holds the edge `known`
/// (else the graph was read wrong and would find no cycle either).
fn assert_no_cycle(
    graph: &BTreeMap<String, BTreeMap<String, String>>,
    known: (&str, &str),
    what: &str,
) {
    assert!(
        graph.get(known.0).is_some_and(|m| m.contains_key(known.1)),
        "the import graph of {what} looks empty or wrong: {graph:?}"
    );
    let cycles = cycles(graph);
    assert!(
        cycles.is_empty(),
        "{what} import each other in a cycle:\n{}",
        cycles.join("\n")
    );
}

/// Every edge of `graph` that a path leads back from, as "a -> b -> a  (closed by ...)".
fn cycles(graph: &BTreeMap<String, BTreeMap<String, String>>) -> Vec<String> {
    let mut cycles = Vec::new();
    for (module, targets) in graph {
        for (target, line) in targets {
            if let Some(back) = path_between(graph, target, module) {
                cycles.push(format!(
                    "{module} -> {}  (closed by {line})",
                    back.join(" -> ")
                ));
            }
        }
    }
    cycles
}

/// The submodule of `codes/` a file belongs to (`src/codes/liggghts/run.rs` -> `liggghts`);
/// None for `codes/mod.rs`, the module tree itself.
fn codes_submodule(codes: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(codes).ok()?;
    let first = rel.components().next()?.as_os_str().to_str()?;
    let name = first.strip_suffix(".rs").unwrap_or(first);
    (name != "mod").then(|| name.to_string())
}

/// The submodules of `codes/` a file at `depth` names: `crate::codes::x` anywhere,
/// `super::x` in `codes/*.rs`, `super::super::x` in `codes/*/*.rs`.
fn codes_references(text: &str, depth: usize) -> BTreeMap<String, String> {
    let mut found = references_after(text, "crate::codes::");
    for (name, line) in relative_references(text, depth) {
        found.entry(name).or_insert(line);
    }
    found
}

/// Submodule of `codes/` -> (submodule it names -> an example line, with its file).
fn codes_graph() -> BTreeMap<String, BTreeMap<String, String>> {
    let codes = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/codes");
    let depth = |file: &Path| {
        file.strip_prefix(&codes)
            .map_or(0, |r| r.components().count())
    };
    // Files in codes/ name a sibling as super::x, files one folder down as super::super::x.
    let mut graph = BTreeMap::new();
    for nested in [1, 2] {
        let part = graph_of(
            &codes,
            |file| codes_submodule(&codes, file).filter(|_| depth(file) == nested),
            |text| codes_references(text, nested),
        );
        merge(&mut graph, part);
    }
    graph
}

/// Adds the edges of `part` to `graph` (an edge already there keeps its example line).
fn merge(
    graph: &mut BTreeMap<String, BTreeMap<String, String>>,
    part: BTreeMap<String, BTreeMap<String, String>>,
) {
    for (module, targets) in part {
        let into = graph.entry(module).or_default();
        for (target, line) in targets {
            into.entry(target).or_insert(line);
        }
    }
}

#[test]
fn the_submodules_of_codes_import_each_other_in_one_direction_only() {
    assert_no_cycle(
        &codes_graph(),
        ("liggghts", "process"),
        "submodules of codes/",
    );
}

/// Lines of `text` that decide by which code runs: a match arm whose pattern names a `Code`
/// variant or a code's name, or a comparison with one (whole-line comments skipped).
fn code_decisions(text: &str) -> Vec<String> {
    const VARIANTS: [&str; 3] = ["Code::Native", "Code::Liggghts", "Code::Yade"];
    const NAMES: [&str; 3] = ["\"native\"", "\"liggghts\"", "\"yade\""];
    let names_one = |text: &str| VARIANTS.iter().chain(&NAMES).any(|v| text.contains(v));
    text.lines()
        .map(str::trim)
        .filter(|line| !line.starts_with("//"))
        .filter(|line| {
            let pattern = line.split_once("=>").map(|(pattern, _)| pattern);
            let compared = VARIANTS.iter().chain(&NAMES).any(|v| {
                ["==", "!="].iter().any(|op| {
                    line.contains(&format!("{op} {v}")) || line.contains(&format!("{v} {op}"))
                })
            });
            pattern.is_some_and(names_one)
                || compared
                || (line.contains("matches!(") && names_one(line))
        })
        .map(str::to_string)
        .collect()
}

/// Files whose matches on the code are data about each code (reference plan sizes, accuracy
/// targets), not decisions: they are to move into a data file.
const CODE_DATA_FILES: [&str; 2] = ["src/reference/sizes.rs", "src/report/index.rs"];

#[test]
fn nothing_outside_codes_matches_on_the_code() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    crate::support::rust_files(&root.join("src"), &mut files);
    let mut found = Vec::new();
    for file in files {
        let rel = file
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .to_string();
        if rel.starts_with("src/codes/") || CODE_DATA_FILES.contains(&rel.as_str()) {
            continue;
        }
        let text = std::fs::read_to_string(&file).unwrap();
        found.extend(
            code_decisions(&text)
                .into_iter()
                .map(|l| format!("{rel}: {l}")),
        );
    }
    assert!(
        found.is_empty(),
        "code-specific decisions outside codes/ (ask the code's SimCode, e.g. \
         code.capabilities(), instead):\n{}",
        found.join("\n")
    );
}

#[test]
fn the_code_check_sees_a_match_and_a_comparison() {
    let text = "match code {\n    Code::Yade => 1,\n    Code::Native | Code::Liggghts => 2,\n}\n\
                if code == Code::Native {}\n\"liggghts\" => x,\n// Code::Yade => comment\n\
                Command::Yade { action } => action.run(Code::Yade),\nlet all = [Code::Native];";
    assert_eq!(
        code_decisions(text),
        vec![
            "Code::Yade => 1,",
            "Code::Native | Code::Liggghts => 2,",
            "if code == Code::Native {}",
            "\"liggghts\" => x,",
        ]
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
        references_after(
            "use super::{code::Code, error};\nx(super::native::f)",
            "super::"
        )
        .keys()
        .cloned()
        .collect::<Vec<_>>(),
        vec![
            "code".to_string(),
            "error".to_string(),
            "native".to_string()
        ]
    );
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
    assert_eq!(
        references("use crate::impact::{ladder::Row, setup};\nx(crate::scene::f)")
            .keys()
            .cloned()
            .collect::<Vec<_>>(),
        vec![
            "impact::ladder".to_string(),
            "impact::setup".to_string(),
            "scene".to_string()
        ]
    );
}
