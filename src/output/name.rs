//! Joining a name that comes from data (a scene's name in a scene file or a result directory,
//! a figure's file name) onto a directory, so that no input can make bilayer write, replace or
//! read anything outside the directory it was given.

use std::path::{Component, Path, PathBuf};

/// A name from data that is not one plain path component.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{}: refusing the name {name:?} from the input: {reason}; a file or directory name that \
     bilayer derives from a scene or a result must be one plain path component \
     (letters, digits, '-', '_', '.'; not starting with '.')",
    path.display()
)]
pub struct UnsafeName {
    /// The path the name would have made (`root` joined with the name, as text).
    pub path: PathBuf,
    /// The name as given.
    pub name: String,
    /// What is wrong with it.
    pub reason: &'static str,
}

/// Longest name accepted (bytes): the usual file-system limit of one component.
const NAME_MAX: usize = 255;

/// Why `name` is not a plain single path component, or None if it is one.
pub fn name_problem(name: &str) -> Option<&'static str> {
    let one_normal_component = {
        let mut parts = Path::new(name).components();
        matches!(
            (parts.next(), parts.next()),
            (Some(Component::Normal(c)), None) if c == name
        )
    };
    if name.is_empty() {
        Some("it is empty")
    } else if name == "." || name == ".." {
        Some("it names a directory itself or its parent")
    } else if name.contains(['/', '\\']) {
        Some("it contains a path separator (an absolute path or a path into other directories)")
    } else if name.starts_with('.') {
        Some("it starts with '.' (hidden, and the prefix of bilayer's temporary directories)")
    } else if name.chars().any(char::is_control) {
        Some("it contains a control character")
    } else if name.len() > NAME_MAX {
        Some("it is longer than 255 bytes")
    } else if !one_normal_component {
        Some("it is not a single path component")
    } else {
        None
    }
}

/// `root/name`, or an error naming the path if `name` is not one plain path component or
/// `root/name` is a symbolic link (which could point anywhere).
pub fn join_name(root: &Path, name: &str) -> Result<PathBuf, UnsafeName> {
    let path = root.join(name);
    let refuse = |reason| UnsafeName {
        path: path.clone(),
        name: name.to_string(),
        reason,
    };
    if let Some(reason) = name_problem(name) {
        return Err(refuse(reason));
    }
    let is_link = std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink());
    if is_link {
        return Err(refuse(
            "it is a symbolic link there, which may point outside the directory",
        ));
    }
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::{join_name, name_problem};
    use std::path::Path;

    #[test]
    fn plain_names_pass_and_everything_else_is_refused() {
        for ok in [
            "s46",
            "s46-native",
            "my_scene",
            "s46-pdf-tracer.svg",
            "a..b",
        ] {
            assert_eq!(name_problem(ok), None, "{ok}");
        }
        for bad in [
            "",
            ".",
            "..",
            "../x",
            "../../../x",
            "/abs",
            "a/b",
            "a\\b",
            ".hidden",
            "x\0y",
            "x\ny",
        ] {
            assert!(name_problem(bad).is_some(), "{bad:?} accepted");
        }
        assert!(name_problem(&"x".repeat(256)).is_some());
    }

    #[test]
    fn the_error_names_the_path_and_the_name() {
        let err = join_name(Path::new("out"), "../../../x").unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("out/../../../x") && text.contains("separator"),
            "{text}"
        );
    }
}
