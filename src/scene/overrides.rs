//! Scene overrides by TOML path: `PATH=VALUE`, e.g. `contact.lower_lower.friction=0.1`,
//! `drive.gamma_rms=2.5`, `lower_layer.arrangement.count=40`, `time.steps_per_collision=50`.
//!
//! An override edits the scene's TOML value tree (the canonical serialisation of a
//! [`Scene`]), and the edited tree is parsed and validated again, so an override is refused,
//! naming its path, exactly when a scene file with that value would be: an unknown path (with
//! the keys that exist where the path went wrong), a value of the wrong type (the parser's
//! message), or an invalid value (the validator's message). Overrides apply in order and the
//! result is validated once at the end, so a change that needs two fields (a circular cell
//! made periodic needs `geometry.kind`, `geometry.lx` and `geometry.ly`) can be given as
//! several overrides.
//!
//! A VALUE is read as a TOML value (`0.1`, `40`, `true`, `"lab"`, `[0.5, 0.6]`,
//! `{ restitution = 0.5, friction = 0.1 }`); anything that is not one is taken as a string,
//! so `drive.frame=plate` needs no quotes.

use super::{Scene, SceneError};

/// One `PATH=VALUE` override.
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The dotted TOML path, e.g. `contact.lower_lower.friction`.
    pub path: String,
    /// The value, as TOML.
    pub value: toml::Value,
    /// The text as given (for messages and provenance).
    pub text: String,
}

/// Why an override cannot be applied.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OverrideError {
    /// Not of the form `PATH=VALUE`.
    #[error("--set {text}: expected PATH=VALUE, e.g. contact.lower_lower.friction=0.1")]
    Syntax {
        /// What was given.
        text: String,
    },
    /// A control character (a line break, tab, escape, ...) in the override: the scene is
    /// edited as TOML text, where a line break would start a line the override does not name.
    #[error(
        "--set {shown}: character {position} is {found:?}, a control character; an override is \
         one line of text (give each field its own --set)"
    )]
    ControlCharacter {
        /// The override as given, its control characters made visible.
        shown: String,
        /// Which character (1-based).
        position: usize,
        /// The control character.
        found: char,
    },
    /// A key of the path does not exist.
    #[error(
        "--set {text}: the scene has no `{path}`; the keys of `{parent}` are: {}",
        keys.join(", ")
    )]
    UnknownPath {
        /// The override as given.
        text: String,
        /// The path up to and including the unknown key.
        path: String,
        /// Where the path went wrong (`(top level)` for the first key).
        parent: String,
        /// The keys that exist there.
        keys: Vec<String>,
    },
    /// A key of the path is a value, not a table, so the path cannot go on.
    #[error("--set {text}: `{path}` is a value, not a table; it has no `{rest}`")]
    NotATable {
        /// The override as given.
        text: String,
        /// The path up to the value.
        path: String,
        /// What remained of the path.
        rest: String,
    },
    /// The edited scene does not parse (wrong type, missing or unknown field).
    #[error("--set {overrides}: {message}")]
    Parse {
        /// The overrides applied, space separated.
        overrides: String,
        /// The parser's message.
        message: String,
    },
    /// The edited scene parses but is invalid.
    #[error("--set {overrides}: {error}")]
    Invalid {
        /// The overrides applied, space separated.
        overrides: String,
        /// The validator's error, naming the field.
        error: SceneError,
    },
    /// The value's TOML type is not the field's.
    #[error("--set {text}: `{path}` takes {expected} (the scene has {current}), got {given}")]
    WrongType {
        /// The override as given.
        text: String,
        /// The field's path.
        path: String,
        /// The field's type, e.g. "an integer".
        expected: &'static str,
        /// The field's current value.
        current: String,
        /// The value given.
        given: String,
    },
}

impl std::str::FromStr for Override {
    type Err = OverrideError;

    /// Parses `PATH=VALUE` (the first `=` separates them).
    fn from_str(text: &str) -> Result<Override, OverrideError> {
        if let Some((i, found)) = text.chars().enumerate().find(|(_, c)| c.is_control()) {
            return Err(OverrideError::ControlCharacter {
                shown: crate::files::printable_line(text),
                position: i + 1,
                found,
            });
        }
        let syntax = || OverrideError::Syntax {
            text: text.to_string(),
        };
        let (path, value) = text.split_once('=').ok_or_else(syntax)?;
        let path = path.trim();
        let segments_ok = path
            .split('.')
            .all(|s| !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'));
        if !segments_ok {
            return Err(syntax());
        }
        Ok(Override {
            path: path.to_string(),
            value: parse_value(value.trim()),
            text: text.to_string(),
        })
    }
}

/// Reads `text` as a TOML value, or as a bare string when it is not one.
pub fn parse_value(text: &str) -> toml::Value {
    match toml::from_str::<toml::Table>(&format!("v = {text}")) {
        Ok(mut table) => table
            .remove("v")
            .unwrap_or(toml::Value::String(text.into())),
        Err(_) => toml::Value::String(text.to_string()),
    }
}

/// The scene with `overrides` applied in order, parsed and validated again. No override
/// returns the scene unchanged.
pub fn apply(scene: &Scene, overrides: &[Override]) -> Result<Scene, OverrideError> {
    if overrides.is_empty() {
        return Ok(scene.clone());
    }
    let mut tree = toml::Value::try_from(scene).expect("a Scene always serialises");
    for o in overrides {
        set(&mut tree, o)?;
    }
    let joined = || {
        overrides
            .iter()
            .map(|o| o.text.as_str())
            .collect::<Vec<_>>()
            .join(" ")
    };
    let edited: Scene = tree
        .try_into()
        .map_err(|e: toml::de::Error| OverrideError::Parse {
            overrides: joined(),
            message: e.message().trim().to_string(),
        })?;
    edited.validate().map_err(|error| OverrideError::Invalid {
        overrides: joined(),
        error,
    })?;
    Ok(edited)
}

/// Sets one override in the tree. Every key but the last must exist; the last may be new
/// only in a table whose other keys exist (an optional field left out of the canonical TOML,
/// such as `time.dt` or `contact.max_overlap_ratio`), and the parser refuses it if the scene
/// has no such field.
fn set(tree: &mut toml::Value, o: &Override) -> Result<(), OverrideError> {
    let keys: Vec<&str> = o.path.split('.').collect();
    migrate_legacy(tree, &keys);
    let mut node = tree;
    for (i, key) in keys.iter().enumerate() {
        let here = keys[..i].join(".");
        let last = i + 1 == keys.len();
        let table = match node {
            toml::Value::Table(t) => t,
            _ => {
                return Err(OverrideError::NotATable {
                    text: o.text.clone(),
                    path: here,
                    rest: keys[i..].join("."),
                })
            }
        };
        if last {
            let value = typed_like(table.get(*key), &o.value).ok_or_else(|| {
                let current = table.get(*key).expect("typed_like accepts a new key");
                OverrideError::WrongType {
                    text: o.text.clone(),
                    path: o.path.clone(),
                    expected: type_name(current),
                    current: current.to_string(),
                    given: o.value.to_string(),
                }
            })?;
            table.insert(key.to_string(), value);
            return Ok(());
        }
        if !table.contains_key(*key) {
            return Err(OverrideError::UnknownPath {
                text: o.text.clone(),
                path: keys[..=i].join("."),
                parent: if here.is_empty() {
                    "(top level)".to_string()
                } else {
                    here
                },
                keys: table.keys().cloned().collect(),
            });
        }
        node = table.get_mut(*key).expect("checked");
    }
    Ok(())
}

/// The value to store for a field that now holds `current`: the value itself when the TOML
/// types agree (or the field is new), an integer as a float for a float field, None when
/// the types differ. A string may replace a string or a table (an enum such as
/// `lower_layer.arrangement` is refused by the parser if the variant needs fields).
fn typed_like(current: Option<&toml::Value>, value: &toml::Value) -> Option<toml::Value> {
    use toml::Value as V;
    let Some(current) = current else {
        return Some(value.clone());
    };
    match (current, value) {
        (V::Float(_), V::Integer(i)) => Some(V::Float(*i as f64)),
        (V::Table(_), V::String(_)) => Some(value.clone()),
        (a, b) if std::mem::discriminant(a) == std::mem::discriminant(b) => Some(value.clone()),
        _ => None,
    }
}

/// "a float", "an integer", ... for messages.
fn type_name(value: &toml::Value) -> &'static str {
    match value {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "true or false",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

/// A scene written with `drive.gamma_rms = x` means `drive.gamma = x` with
/// `drive.gamma_kind = "rms"` (the same amplitude, [`super::Drive::amplitude`]); an override
/// of `drive.gamma` or `drive.gamma_kind` first rewrites it so, as the two forms cannot be
/// mixed.
fn migrate_legacy(tree: &mut toml::Value, keys: &[&str]) {
    let ["drive", "gamma" | "gamma_kind"] = keys else {
        return;
    };
    let Some(drive) = tree.get_mut("drive").and_then(|d| d.as_table_mut()) else {
        return;
    };
    if let Some(rms) = drive.remove("gamma_rms") {
        drive.insert("gamma".into(), rms);
        drive
            .entry("gamma_kind")
            .or_insert(toml::Value::String("rms".into()));
    }
}

/// Reads the value at a dotted `path` of the scene's TOML tree (None if there is none).
pub fn get(scene: &Scene, path: &str) -> Option<toml::Value> {
    let tree = toml::Value::try_from(scene).ok()?;
    let mut node = &tree;
    for key in path.split('.') {
        node = node.get(key)?;
    }
    Some(node.clone())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn s46() -> Scene {
        crate::scene::presets::load("s46").unwrap()
    }

    fn one(text: &str) -> Result<Scene, OverrideError> {
        apply(&s46(), &[text.parse()?])
    }

    #[test]
    fn the_brief_s_examples_apply() {
        let s = one("contact.lower_lower.friction=0.1").unwrap();
        assert_eq!(s.contact.lower_lower.friction, 0.1);
        assert_eq!(s.contact.lower_tracer.friction, 0.3);
        let s = one("drive.gamma_rms=2.5").unwrap();
        assert_eq!(s.drive.gamma_rms, Some(2.5));
        let s = one("lower_layer.arrangement.count=40").unwrap();
        assert_eq!(s.lower_count(), 40);
        let s = one("time.steps_per_collision=50").unwrap();
        assert_eq!(s.time.steps_per_collision, Some(50.0));
        let s = one("drive.frame=plate").unwrap();
        assert_eq!(s.drive.frame, crate::scene::Frame::Plate);
    }

    #[test]
    fn an_unknown_path_is_refused_naming_the_keys_nearby() {
        let e = one("contact.lower_lowr.friction=0.1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`contact.lower_lowr`"), "{e}");
        assert!(e.contains("lower_lower"), "{e}");
        let e = one("contact.lower_lower.fricton=0.1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("fricton"), "{e}");
        assert!(e.contains("friction"), "{e}");
        let e = one("gravity.x=1").unwrap_err().to_string();
        assert!(e.contains("`gravity` is a value"), "{e}");
    }

    #[test]
    fn a_wrong_type_and_an_invalid_value_are_refused_naming_the_path() {
        let e = one("lower_layer.arrangement.count=40.5")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`lower_layer.arrangement.count` takes an integer"),
            "{e}"
        );
        let e = one("contact.lower_lower.friction=abc")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("`contact.lower_lower.friction` takes a number"),
            "{e}"
        );
        let e = one("drive.gamma_kind=peek").unwrap_err().to_string();
        assert!(
            e.contains("drive.gamma_kind=peek") && e.contains("peak"),
            "{e}"
        );
        // An integer is a float where the field is one.
        assert_eq!(one("gravity=10").unwrap().gravity, 10.0);
        let e = one("contact.lower_lower.friction=-1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("`contact.lower_lower.friction`"), "{e}");
        assert!(matches!(
            "friction".parse::<Override>(),
            Err(OverrideError::Syntax { .. })
        ));
    }

    #[test]
    fn no_override_or_the_same_value_keeps_the_scene_and_its_hash() {
        let s = s46();
        assert_eq!(apply(&s, &[]).unwrap(), s);
        let same = one("contact.lower_lower.friction=0.3").unwrap();
        assert_eq!(same.hash_hex(), s.hash_hex());
    }

    proptest! {
        /// Setting a numeric field and reading it back gives the value set.
        #[test]
        fn an_override_then_a_read_gives_the_value(
            mu in 0.0f64..2.0, e in 0.14f64..1.0, count in 1usize..56,
        ) {
            let o: Vec<Override> = [
                format!("contact.lower_tracer.friction={mu:?}"),
                format!("contact.tracer_plate.restitution={e:?}"),
                format!("lower_layer.arrangement.count={count}"),
            ].iter().map(|t| t.parse().unwrap()).collect();
            let s = apply(&s46(), &o).unwrap();
            prop_assert_eq!(s.contact.lower_tracer.friction, mu);
            prop_assert_eq!(s.contact.tracer_plate.restitution, e);
            prop_assert_eq!(s.lower_count(), count);
            prop_assert_eq!(get(&s, "contact.lower_tracer.friction"), Some(toml::Value::Float(mu)));
        }

        /// An invalid value (negative friction, restitution beyond 1) never yields a scene.
        #[test]
        fn an_invalid_override_never_yields_a_scene(
            mu in -10.0f64..-1e-9, e in 1.0001f64..10.0, key in "[a-z]{1,8}",
        ) {
            let negative = format!("contact.lower_lower.friction={mu:?}");
            prop_assert!(one(&negative).is_err());
            let beyond = format!("contact.lower_plate.restitution={e:?}");
            prop_assert!(one(&beyond).is_err());
            let unknown = format!("contact.lower_lower.{key}x=0.1");
            prop_assert!(one(&unknown).is_err());
        }
    }
}
