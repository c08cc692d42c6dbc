//! The plans and targets of the stored references, `reference/plans.toml`: per preset (and a
//! `[default]` table for any other scene) and per code, the runs and recorded time of a
//! reference and the largest errors it may quote. The file is embedded in the binary, parsed
//! and checked once ([`plans`]); [`super::default_size`] and `report::index::targets` read it.

use super::sizes::PRESETS;
use crate::codes::Code;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The committed file, relative to the repository, as error messages name it.
pub const PLANS_FILE: &str = "reference/plans.toml";

/// The name of the table that holds the entries of scenes that are not presets.
pub const DEFAULT_TABLE: &str = "default";

const EMBEDDED: &str = include_str!("../../reference/plans.toml");

/// The plan and targets of one reference (one scene, one code).
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanEntry {
    /// Independent runs (seed streams 0..runs).
    pub runs: u64,
    /// Recorded (sample) time per run (s, simulated).
    pub sample_s: f64,
    /// Target: the largest standard error of the tracer's full-cell F (dimensionless).
    pub tracer_flatness_err: f64,
    /// Target: the largest relative standard error of the lower layer's full-cell <v^2>
    /// (dimensionless); None: no target.
    pub lower_v2_rel_err: Option<f64>,
}

/// A plans file that could not be used: the message names the file and the field.
#[derive(Debug, thiserror::Error)]
pub enum PlansFileError {
    /// Not TOML of the expected shape (unknown or missing fields, wrong types).
    #[error("{PLANS_FILE}: {0}")]
    Parse(#[from] toml::de::Error),
    /// A field with a value out of range, or a table or entry missing or unknown.
    #[error("{PLANS_FILE}: `{field}`: {problem}")]
    Invalid {
        /// The field, as `table.code.field` (or the table alone).
        field: String,
        /// What is wrong and what it should be.
        problem: String,
    },
}

/// The checked contents of a plans file: per table, the entries in [`Code::ALL`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct PlansFile {
    tables: BTreeMap<String, Vec<PlanEntry>>,
}

/// The file as written: tables of entries keyed by code name.
type RawTables = BTreeMap<String, BTreeMap<String, PlanEntry>>;

impl PlansFile {
    /// Parses and checks `text`: every preset and `[default]` present and nothing else, an
    /// entry for each code and no other, positive finite sizes and targets.
    pub fn parse(text: &str) -> Result<PlansFile, PlansFileError> {
        let raw: RawTables = toml::from_str(text)?;
        check_table_names(&raw)?;
        let tables = raw
            .into_iter()
            .map(|(name, entries)| {
                let ordered = entries_in_code_order(&name, entries)?;
                Ok((name, ordered))
            })
            .collect::<Result<_, PlansFileError>>()?;
        Ok(PlansFile { tables })
    }

    /// The entry of `scene` (a preset name; any other scene gets `[default]`'s) for `code`.
    pub fn entry(&self, scene: &str, code: Code) -> PlanEntry {
        let table = self
            .tables
            .get(scene)
            .unwrap_or(&self.tables[DEFAULT_TABLE]);
        let index = Code::ALL
            .iter()
            .position(|&c| c == code)
            .expect("Code::ALL lists every code");
        table[index]
    }
}

/// The embedded `reference/plans.toml`, parsed and checked on first use.
pub fn plans() -> &'static PlansFile {
    static PLANS: OnceLock<PlansFile> = OnceLock::new();
    PLANS.get_or_init(|| {
        PlansFile::parse(EMBEDDED).unwrap_or_else(|e| {
            panic!("the embedded plans file does not parse (a unit test checks it): {e}")
        })
    })
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> PlansFileError {
    PlansFileError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

fn check_table_names(raw: &RawTables) -> Result<(), PlansFileError> {
    // Every built-in scene may have a table (a physics sibling too); each verification preset
    // and [default] must.
    let known = || crate::scene::presets::all_names().chain([DEFAULT_TABLE]);
    if let Some(unknown) = raw.keys().find(|k| !known().any(|n| n == k.as_str())) {
        let names: Vec<&str> = known().collect();
        return Err(invalid(
            unknown.as_str(),
            format!("not a built-in scene; the tables are {}", names.join(", ")),
        ));
    }
    let required = || PRESETS.iter().copied().chain([DEFAULT_TABLE]);
    match required().find(|n| !raw.contains_key(*n)) {
        Some(missing) => Err(invalid(missing, "missing table; add it")),
        None => Ok(()),
    }
}

fn entries_in_code_order(
    table: &str,
    mut entries: BTreeMap<String, PlanEntry>,
) -> Result<Vec<PlanEntry>, PlansFileError> {
    let is_code = |name: &str| Code::ALL.iter().any(|c| c.name() == name);
    if let Some(unknown) = entries.keys().find(|k| !is_code(k)) {
        let codes: Vec<&str> = Code::ALL.iter().map(|c| c.name()).collect();
        return Err(invalid(
            format!("{table}.{unknown}"),
            format!("not a code; the codes are {}", codes.join(", ")),
        ));
    }
    Code::ALL
        .iter()
        .map(|code| {
            let field = format!("{table}.{}", code.name());
            let entry = entries
                .remove(code.name())
                .ok_or_else(|| invalid(field.as_str(), "missing entry; add it"))?;
            check_entry(&field, &entry)?;
            Ok(entry)
        })
        .collect()
}

fn check_entry(field: &str, entry: &PlanEntry) -> Result<(), PlansFileError> {
    if entry.runs == 0 {
        return Err(invalid(format!("{field}.runs"), "0; give at least 1 run"));
    }
    let positive = [
        ("sample_s", Some(entry.sample_s)),
        ("tracer_flatness_err", Some(entry.tracer_flatness_err)),
        ("lower_v2_rel_err", entry.lower_v2_rel_err),
    ];
    for (name, value) in positive {
        if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(invalid(
                format!("{field}.{name}"),
                format!("{v}; give a positive finite number"),
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The embedded file with `from` replaced by `to` (which must occur).
    fn edited(from: &str, to: &str) -> String {
        assert!(EMBEDDED.contains(from), "{from}");
        EMBEDDED.replacen(from, to, 1)
    }

    fn message(text: &str) -> String {
        PlansFile::parse(text).unwrap_err().to_string()
    }

    #[test]
    fn the_embedded_file_parses_and_covers_every_preset_and_code() {
        let plans = PlansFile::parse(EMBEDDED).unwrap();
        for scene in PRESETS.iter().chain(&["a scene of ones own"]) {
            for code in Code::ALL {
                let entry = plans.entry(scene, code);
                assert!(entry.runs > 0 && entry.sample_s > 0.0, "{scene} {code:?}");
            }
        }
        assert_eq!(plans.entry("s46", Code::Native).runs, 20);
        assert_eq!(plans.entry("elsewhere", Code::Yade).runs, 8);
    }

    #[test]
    fn an_unknown_field_is_named() {
        let text = edited("native = { runs = 20,", "native = { runs = 20, rnus = 20,");
        let m = message(&text);
        assert!(
            m.starts_with(PLANS_FILE) && m.contains("unknown field `rnus`"),
            "{m}"
        );
    }

    #[test]
    fn a_zero_run_plan_is_refused_naming_the_field() {
        let m = message(&edited("native = { runs = 80,", "native = { runs = 0,"));
        assert!(m.contains("`fz.native.runs`: 0"), "{m}");
    }

    #[test]
    fn a_negative_target_is_refused_naming_the_field() {
        let text = edited("lower_v2_rel_err = 0.03", "lower_v2_rel_err = -0.03");
        let m = message(&text);
        assert!(m.contains("`s52.native.lower_v2_rel_err`: -0.03"), "{m}");
    }

    #[test]
    fn an_unknown_code_or_table_is_named() {
        let m = message(&edited("\nyade = { runs = 16,", "\nyda = { runs = 16,"));
        assert!(m.contains("`fz.yda`: not a code"), "{m}");
        let m = message(&edited("[s52]", "[s25]"));
        assert!(m.contains("`s25`: not a built-in scene"), "{m}");
    }

    #[test]
    fn a_missing_table_or_entry_is_named() {
        let fz_at = EMBEDDED.find("[fz]").unwrap();
        let m = message(&EMBEDDED[..fz_at]);
        assert!(m.contains("`fz`: missing table"), "{m}");
        let m = message(&edited("\nyade = { runs = 16,", "\n# yade = { runs = 16,"));
        assert!(m.contains("`fz.yade`: missing entry"), "{m}");
    }
}
