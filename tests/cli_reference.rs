//! docs/cli.md agrees with the binary's `--help`: every command `bilayer help` lists, nested
//! ones included (`jobs plan`), has a section `### \`bilayer <command>\`` holding its usage line
//! as `--help` prints it and a table row for each of its long options, and no section or row
//! names a command or option the binary no longer has. The docs are written for readers (the
//! help text is not pasted in verbatim, which would make every rewording of a help line a docs
//! change): the test checks what a reader relies on, the commands, usage lines and options.

use std::collections::BTreeSet;
use std::path::Path;

/// What `bilayer <path> --help` says about one command.
#[derive(Debug, Default)]
struct Help {
    /// The usage line after `Usage: `.
    usage: String,
    /// Long options (`--out`), `--help` and `--version` left out.
    options: BTreeSet<String>,
    /// Subcommands (`help` left out).
    commands: Vec<String>,
}

fn long_help(path: &[String]) -> String {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bilayer"))
        .args(path)
        .arg("--help")
        .output()
        .expect("bilayer binary");
    assert!(out.status.success(), "bilayer {path:?} --help: {out:?}");
    String::from_utf8(out.stdout).unwrap()
}

/// The long option an option line of `--help` starts with (`  -h, --help`, `      --out <OUT>`);
/// None for other lines (descriptions are indented further).
fn option_of(line: &str) -> Option<String> {
    let indent = line.len() - line.trim_start().len();
    let rest = line.trim_start();
    let rest = match rest.strip_prefix('-') {
        Some(short) if !short.starts_with('-') => short.get(3..)?,
        _ => rest,
    };
    let name: String = rest
        .strip_prefix("--")?
        .chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
        .collect();
    (indent <= 6 && !name.is_empty()).then(|| format!("--{name}"))
}

/// Parses the text `--help` prints (clap's layout).
fn parse_help(text: &str) -> Help {
    let mut help = Help::default();
    let mut section = "";
    for line in text.lines() {
        if let Some(usage) = line.strip_prefix("Usage: ") {
            help.usage = usage.trim().to_string();
        } else if line.ends_with(':') && !line.starts_with(' ') {
            section = line;
        } else if section == "Commands:" && line.starts_with("  ") && !line.starts_with("   ") {
            let name = line.split_whitespace().next().unwrap_or("");
            if name != "help" {
                help.commands.push(name.to_string());
            }
        } else if section == "Options:" {
            if let Some(option) = option_of(line) {
                if option != "--help" && option != "--version" {
                    help.options.insert(option);
                }
            }
        }
    }
    help
}

/// Every command of the binary, depth first (`["jobs", "plan"]`), with its help.
fn every_command() -> Vec<(Vec<String>, Help)> {
    let mut found = Vec::new();
    let mut todo = vec![Vec::new()];
    while let Some(path) = todo.pop() {
        let help = parse_help(&long_help(&path));
        for sub in help.commands.iter().rev() {
            todo.push([path.clone(), vec![sub.clone()]].concat());
        }
        if !path.is_empty() {
            found.push((path, help));
        }
    }
    found
}

/// The sections of a document headed `### \`bilayer ...\``: (command, body up to the next
/// heading).
fn command_sections(doc: &str) -> Vec<(String, String)> {
    let mut sections: Vec<(String, String)> = Vec::new();
    let mut current: Option<(String, String)> = None;
    for line in doc.lines() {
        if line.starts_with('#') {
            sections.extend(current.take());
            current = line
                .strip_prefix("### `bilayer ")
                .and_then(|rest| rest.strip_suffix('`'))
                .map(|command| (command.to_string(), String::new()));
        } else if let Some((_, body)) = current.as_mut() {
            body.push_str(line);
            body.push('\n');
        }
    }
    sections.extend(current);
    sections
}

/// The options a section's table documents: the `--name` a row starts with (`| \`--out <OUT>\` |`).
fn documented_options(body: &str) -> BTreeSet<String> {
    body.lines()
        .filter_map(|line| line.strip_prefix("| `"))
        .filter_map(option_of)
        .collect()
}

/// Every disagreement between `doc` and the commands' help, one line each.
fn disagreements(doc: &str, commands: &[(Vec<String>, Help)]) -> Vec<String> {
    let sections = command_sections(doc);
    let mut problems = Vec::new();
    for (path, help) in commands {
        let name = path.join(" ");
        let Some((_, body)) = sections.iter().find(|(c, _)| *c == name) else {
            problems.push(format!("no section \"### `bilayer {name}`\""));
            continue;
        };
        if !body.contains(&help.usage) {
            problems.push(format!(
                "`bilayer {name}`: usage line `{}` missing",
                help.usage
            ));
        }
        let documented = documented_options(body);
        for missing in help.options.difference(&documented) {
            problems.push(format!("`bilayer {name}`: option {missing} not documented"));
        }
        for stale in documented.difference(&help.options) {
            problems.push(format!(
                "`bilayer {name}`: documents {stale}, which it does not take"
            ));
        }
    }
    for (command, _) in &sections {
        if !commands.iter().any(|(path, _)| path.join(" ") == *command) {
            problems.push(format!("section `bilayer {command}`: no such command"));
        }
    }
    problems
}

#[test]
fn docs_cli_md_documents_every_command_usage_line_and_option_of_the_binary() {
    let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/cli.md");
    let doc = std::fs::read_to_string(&file).unwrap();
    let commands = every_command();
    assert!(
        commands.iter().any(|(path, _)| path == &["jobs", "plan"]),
        "nested commands not found: {:?}",
        commands.iter().map(|(p, _)| p).collect::<Vec<_>>()
    );
    let problems = disagreements(&doc, &commands);
    assert!(
        problems.is_empty(),
        "{} disagrees with `bilayer ... --help` (write the section or row; the usage line is the \
         one after `Usage:`):\n{}",
        file.display(),
        problems.join("\n")
    );
}

#[test]
fn a_missing_command_option_or_usage_and_a_stale_option_are_each_found() {
    let help = parse_help(
        "About\n\nUsage: bilayer jobs plan [OPTIONS] --out <OUT>\n\nOptions:\n      \
         --out <OUT>\n          The plan directory\n      --chunks <N>\n  -h, --help\n",
    );
    assert_eq!(help.usage, "bilayer jobs plan [OPTIONS] --out <OUT>");
    let commands = vec![
        (vec!["jobs".to_string(), "plan".to_string()], help),
        (vec!["converge".to_string()], Help::default()),
    ];
    let doc = "### `bilayer jobs plan`\n\n    bilayer jobs plan --out <OUT>\n\n\
               | `--out <OUT>` | x |\n| `--gone` | y |\n\n### `bilayer old`\n";
    assert_eq!(
        disagreements(doc, &commands),
        vec![
            "`bilayer jobs plan`: usage line `bilayer jobs plan [OPTIONS] --out <OUT>` missing",
            "`bilayer jobs plan`: option --chunks not documented",
            "`bilayer jobs plan`: documents --gone, which it does not take",
            "no section \"### `bilayer converge`\"",
            "section `bilayer old`: no such command",
        ]
    );
}
