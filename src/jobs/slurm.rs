//! The Slurm executor: a job array over the runnable chunks of a plan, one chunk per task
//! (`bilayer jobs run PLAN --chunk $SLURM_ARRAY_TASK_ID`), submitted with `sbatch
//! --parsable` and followed with `squeue`; how its tasks ended comes from `sacct` (or, on a
//! cluster without accounting, `scontrol show job`).
//!
//! Nothing reaches a shell unchecked: sbatch's options go as separate arguments (no shell),
//! the script's only command has its two paths single-quoted, and paths with a newline, NUL
//! or `%` (sbatch's file-name patterns) are refused, as are option values outside the
//! characters Slurm uses for them.

use super::{ChunkSpec, Plan};
use std::path::{Path, PathBuf};
use std::process::Command;

/// What passes through to sbatch.
#[derive(Debug, Clone, Default)]
pub struct SlurmOptions {
    /// `--partition`.
    pub partition: Option<String>,
    /// `--time` (Slurm's time format, e.g. `1:00:00`).
    pub time: Option<String>,
    /// `--mem` (e.g. `2G`).
    pub mem: Option<String>,
    /// `--account`.
    pub account: Option<String>,
    /// Most tasks running at once (`%N` of `--array`).
    pub max_parallel: usize,
    /// Added to each task's `bilayer jobs run` command line (e.g. `--time-limit 600`); each
    /// is single-quoted in the script, and one with a line break or NUL is refused.
    pub child_args: Vec<String>,
}

/// Why Slurm could not take or run the plan.
#[derive(Debug, thiserror::Error)]
pub enum SlurmError {
    /// A value that would reach sbatch is refused.
    #[error("{what} `{value}` is refused for Slurm: {why}")]
    Unsafe {
        /// Which option or path.
        what: &'static str,
        /// The value (lossy).
        value: String,
        /// Why.
        why: &'static str,
    },
    /// sbatch or squeue could not be started or failed.
    #[error("{command} {problem}: {hint}")]
    Command {
        /// Which command.
        command: &'static str,
        /// What happened, with its message.
        problem: String,
        /// What to do.
        hint: &'static str,
    },
    /// The script could not be written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        error: std::io::Error,
    },
}

/// The `--array` value for chunk indices (sorted, distinct): ranges joined by commas, and
/// `%max_parallel`.
pub fn array_spec(indices: &[usize], max_parallel: usize) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let mut j = i;
        while j + 1 < indices.len() && indices[j + 1] == indices[j] + 1 {
            j += 1;
        }
        parts.push(if i == j {
            indices[i].to_string()
        } else {
            format!("{}-{}", indices[i], indices[j])
        });
        i = j + 1;
    }
    format!("{}%{}", parts.join(","), max_parallel.max(1))
}

/// `'text'` for sh, with `'` written as `'\''`.
fn quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

fn checked_path<'a>(what: &'static str, path: &'a Path) -> Result<&'a str, SlurmError> {
    let unsafe_ = |why| SlurmError::Unsafe {
        what,
        value: path.to_string_lossy().into_owned(),
        why,
    };
    let text = path.to_str().ok_or_else(|| unsafe_("it is not UTF-8"))?;
    if !path.is_absolute() {
        return Err(unsafe_("it must be absolute"));
    }
    if text.contains(['\n', '\r', '\0']) {
        return Err(unsafe_("it contains a line break or NUL"));
    }
    if text.contains('%') {
        return Err(unsafe_("sbatch reads % in file names as a pattern"));
    }
    Ok(text)
}

/// The characters an sbatch option may hold, and how a message says so.
struct Allowed {
    /// Whether the character is accepted.
    accepts: fn(char) -> bool,
    /// The rule as the refusal states it.
    rule: &'static str,
}

/// Partition and account names.
const NAME_CHARS: Allowed = Allowed {
    accepts: |c| c.is_ascii_alphanumeric() || "_.,-+".contains(c),
    rule: "1 to 128 characters, only letters, digits and `_.,-+` are accepted",
};
/// Slurm's time format (`minutes`, `h:mm:ss`, `days-hh:mm:ss`).
const TIME_CHARS: Allowed = Allowed {
    accepts: |c| c.is_ascii_digit() || ":-".contains(c),
    rule: "1 to 128 characters, only digits and `:-` are accepted (Slurm's time format, e.g. \
           90, 1:00:00 or 2-00:00:00)",
};
/// A memory size such as `2G`.
const MEM_CHARS: Allowed = Allowed {
    accepts: |c| c.is_ascii_alphanumeric(),
    rule: "1 to 128 characters, only letters and digits are accepted (e.g. 2G or 500M)",
};

fn checked_option(what: &'static str, value: &str, allowed: &Allowed) -> Result<(), SlurmError> {
    if value.is_empty() || value.len() > 128 || !value.chars().all(allowed.accepts) {
        return Err(SlurmError::Unsafe {
            what,
            value: value.to_string(),
            why: allowed.rule,
        });
    }
    Ok(())
}

/// The sbatch arguments (before the script) for `chunks` of `plan`.
fn sbatch_args(
    plan_dir: &str,
    chunks: &[ChunkSpec],
    o: &SlurmOptions,
) -> Result<Vec<String>, SlurmError> {
    let mut indices: Vec<usize> = chunks.iter().map(|c| c.index).collect();
    indices.sort_unstable();
    indices.dedup();
    let mut args = vec![
        "--parsable".to_string(),
        "--job-name=bilayer-jobs".to_string(),
        format!("--array={}", array_spec(&indices, o.max_parallel)),
        format!("--output={plan_dir}/logs/slurm-%A_%a.log"),
        format!("--chdir={plan_dir}"),
        "--ntasks=1".to_string(),
        "--cpus-per-task=1".to_string(),
    ];
    for (what, value, allowed) in [
        ("--partition", &o.partition, &NAME_CHARS),
        ("--time", &o.time, &TIME_CHARS),
        ("--mem", &o.mem, &MEM_CHARS),
        ("--account", &o.account, &NAME_CHARS),
    ] {
        if let Some(v) = value {
            checked_option(what, v, allowed)?;
            args.push(format!("{what}={v}"));
        }
    }
    Ok(args)
}

/// The job script: one chunk per array task, with `child_args` (checked) added.
fn script(exe: &str, plan_dir: &str, child_args: &[String]) -> String {
    let extra: String = child_args
        .iter()
        .map(|a| format!(" {}", quote(a)))
        .collect();
    format!(
        "#!/bin/sh\n\
         # bilayer jobs: one chunk of the plan per Slurm array task (written by bilayer {}).\n\
         exec {} jobs run {} --chunk \"$SLURM_ARRAY_TASK_ID\" \\\n  \
         --log {}\"${{SLURM_ARRAY_JOB_ID}}_${{SLURM_ARRAY_TASK_ID}}.log\"{extra}\n",
        env!("CARGO_PKG_VERSION"),
        quote(exe),
        quote(plan_dir),
        quote(&format!("{plan_dir}/logs/slurm-"))
    )
}

/// A submitted array.
#[derive(Debug, Clone)]
pub struct Submitted {
    /// Slurm's job id.
    pub job_id: String,
    /// The script.
    pub script: PathBuf,
    /// The array tasks (chunk indices).
    pub chunks: Vec<usize>,
}

/// Writes `slurm/array-<n>.sh` for `chunks` and submits it with `sbatch --parsable`.
pub fn submit(
    plan: &Plan,
    exe: &Path,
    chunks: &[ChunkSpec],
    options: &SlurmOptions,
) -> Result<Submitted, SlurmError> {
    let plan_dir = std::path::absolute(plan.dir()).map_err(|error| SlurmError::Io {
        path: plan.dir().to_path_buf(),
        error,
    })?;
    let plan_text = checked_path("the plan directory", &plan_dir)?;
    let exe_text = checked_path("the bilayer binary", exe)?;
    let args = sbatch_args(plan_text, chunks, options)?;
    if let Some(bad) = options
        .child_args
        .iter()
        .find(|a| a.contains(['\n', '\r', '\0']))
    {
        return Err(SlurmError::Unsafe {
            what: "an argument of the tasks",
            value: bad.clone(),
            why: "it contains a line break or NUL",
        });
    }
    let dir = plan_dir.join("slurm");
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |error| SlurmError::Io { path, error }
    };
    crate::files::ensure_dir(&dir).map_err(io(&dir))?;
    let logs = plan_dir.join("logs");
    crate::files::ensure_dir(&logs).map_err(io(&logs))?;
    let n = std::fs::read_dir(&dir).map_err(io(&dir))?.count();
    let path = dir.join(format!("array-{n}.sh"));
    crate::output::write_atomic(
        &path,
        script(exe_text, plan_text, &options.child_args).as_bytes(),
    )
    .map_err(io(&path))?;
    let output = Command::new("sbatch")
        .args(&args)
        .arg(&path)
        .output()
        .map_err(|e| SlurmError::Command {
            command: "sbatch",
            problem: format!("could not be started ({e})"),
            hint: "install Slurm's client (Debian: slurm-client) and make sure sbatch is on \
                   PATH and SLURM_CONF points at the cluster's slurm.conf, or use \
                   --executor local",
        })?;
    if !output.status.success() {
        return Err(SlurmError::Command {
            command: "sbatch",
            problem: format!(
                "failed ({}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            ),
            hint: "check the partition, time, memory and account options against `sinfo` \
                   and your cluster's limits; the script is in the plan's slurm/ folder",
        });
    }
    let stdout = String::from_utf8_lossy(&output.stdout);
    let job_id = stdout
        .trim()
        .split(';')
        .next()
        .unwrap_or_default()
        .to_string();
    if job_id.is_empty() || !job_id.bytes().all(|b| b.is_ascii_digit()) {
        return Err(SlurmError::Command {
            command: "sbatch",
            problem: format!("printed `{}`, not a job id", stdout.trim()),
            hint: "is this sbatch Slurm's?",
        });
    }
    Ok(Submitted {
        job_id,
        script: path,
        chunks: chunks.iter().map(|c| c.index).collect(),
    })
}

/// Whether any task of job `job_id` is still pending or running (`squeue`).
pub fn job_active(job_id: &str) -> Result<bool, SlurmError> {
    let output = Command::new("squeue")
        .args(["-h", "-o", "%i", "-j", job_id])
        .output()
        .map_err(|e| SlurmError::Command {
            command: "squeue",
            problem: format!("could not be started ({e})"),
            hint: "install slurm-client, or use --no-wait and `bilayer jobs status`",
        })?;
    if output.status.success() {
        return Ok(!String::from_utf8_lossy(&output.stdout).trim().is_empty());
    }
    let message = String::from_utf8_lossy(&output.stderr);
    if message.contains("Invalid job id") {
        // Finished and already purged from the controller's memory.
        return Ok(false);
    }
    Err(SlurmError::Command {
        command: "squeue",
        problem: format!("failed ({}): {}", output.status, message.trim()),
        hint: "is slurmctld reachable? `bilayer jobs status` shows the chunks",
    })
}

/// How Slurm says one array task ended (sacct, or the controller's memory of finished jobs).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TaskEnd {
    /// The array task id (= chunk index).
    pub task: usize,
    /// Slurm's job state, e.g. `COMPLETED`, `FAILED`, `TIMEOUT`, `OUT_OF_MEMORY`,
    /// `CANCELLED`, `NODE_FAIL`.
    pub state: String,
}

impl TaskEnd {
    /// What to do about a task that ended in this state, if anything.
    pub fn advice(&self) -> &'static str {
        match self.state.split_whitespace().next().unwrap_or_default() {
            "COMPLETED" => "",
            "TIMEOUT" => "the task hit its time limit: raise --time",
            "OUT_OF_MEMORY" => "the task ran out of memory: raise --mem",
            "NODE_FAIL" | "BOOT_FAIL" => "its node failed: re-run to resubmit it",
            "PREEMPTED" => "it was preempted: re-run to resubmit it",
            "CANCELLED" => "it was cancelled (scancel or the cluster)",
            _ => "see the task's log in the plan's logs/",
        }
    }
}

/// How the tasks of array job `job_id` ended: from `sacct` where accounting is on, else from
/// `scontrol show job` (the controller keeps finished jobs for MinJobAge, 300 s by default).
/// Tasks Slurm no longer knows of are absent; an empty list means nothing could be learnt.
pub fn task_ends(job_id: &str) -> Vec<TaskEnd> {
    let run = |program: &str, args: &[&str]| {
        Command::new(program)
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    if let Some(text) = run(
        "sacct",
        &["-n", "-P", "-X", "-j", job_id, "-o", "JobID,State"],
    ) {
        let ends = parse_sacct(job_id, &text);
        if !ends.is_empty() {
            return ends;
        }
    }
    run("scontrol", &["-o", "show", "job", job_id])
        .map(|text| parse_scontrol(job_id, &text))
        .unwrap_or_default()
}

/// `sacct -n -P -X -o JobID,State` lines `<job>_<task>|<STATE>`.
fn parse_sacct(job_id: &str, text: &str) -> Vec<TaskEnd> {
    let prefix = format!("{job_id}_");
    text.lines()
        .filter_map(|line| {
            let (id, state) = line.split_once('|')?;
            let task = id.strip_prefix(&prefix)?.parse().ok()?;
            Some(TaskEnd {
                task,
                state: state.trim().to_string(),
            })
        })
        .collect()
}

/// `scontrol -o show job` lines, one per task, with `ArrayJobId=`, `ArrayTaskId=` and
/// `JobState=` fields (a pending remainder has a range as its task id and is skipped).
fn parse_scontrol(job_id: &str, text: &str) -> Vec<TaskEnd> {
    text.lines()
        .filter_map(|line| {
            let field = |name: &str| {
                line.split_whitespace()
                    .find_map(|kv| kv.strip_prefix(name)?.strip_prefix('='))
            };
            if field("ArrayJobId")? != job_id {
                return None;
            }
            Some(TaskEnd {
                task: field("ArrayTaskId")?.parse().ok()?,
                state: field("JobState")?.to_string(),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn task_ends_are_read_from_sacct_and_from_scontrol() {
        let sacct = "41_0|COMPLETED\n41_1|TIMEOUT\n41_2|CANCELLED by 0\n42_0|FAILED\n41|x\n";
        assert_eq!(
            parse_sacct("41", sacct),
            [(0, "COMPLETED"), (1, "TIMEOUT"), (2, "CANCELLED by 0")].map(|(task, state)| {
                TaskEnd {
                    task,
                    state: state.to_string(),
                }
            })
        );
        let scontrol = "JobId=44 ArrayJobId=43 ArrayTaskId=1 JobName=x JobState=OUT_OF_MEMORY \
                        Reason=OutOfMemory\nJobId=43 ArrayJobId=43 ArrayTaskId=2-3%1 \
                        JobState=PENDING\nJobId=50 ArrayJobId=49 ArrayTaskId=0 JobState=FAILED\n";
        let ends = parse_scontrol("43", scontrol);
        assert_eq!(
            ends,
            [TaskEnd {
                task: 1,
                state: "OUT_OF_MEMORY".into()
            }]
        );
        assert!(ends[0].advice().contains("--mem"));
        assert!(parse_sacct("41", sacct)[1].advice().contains("--time"));
    }

    #[test]
    fn array_spec_compresses_runs_of_indices() {
        assert_eq!(array_spec(&[0, 1, 2], 2), "0-2%2");
        assert_eq!(array_spec(&[0, 2, 3, 4, 7], 8), "0,2-4,7%8");
        assert_eq!(array_spec(&[5], 0), "5%1");
    }

    #[test]
    fn the_script_quotes_its_paths_and_bad_values_are_refused() {
        let s = script(
            "/opt/it's/bilayer",
            "/data/plan $x",
            &["--time-limit".into(), "6$0".into()],
        );
        assert!(
            s.contains(r"exec '/opt/it'\''s/bilayer' jobs run '/data/plan $x' --chunk"),
            "{s}"
        );
        assert!(s.contains(r#".log" '--time-limit' '6$0'"#), "{s}");
        assert!(checked_path("p", Path::new("/a\nb")).is_err());
        assert!(checked_path("p", Path::new("/a%j")).is_err());
        assert!(checked_path("p", Path::new("relative")).is_err());
        let o = SlurmOptions {
            partition: Some("debug;rm -rf /".into()),
            ..SlurmOptions::default()
        };
        assert!(sbatch_args("/p", &[], &o).is_err());
        let o = SlurmOptions {
            time: Some("1:00:00".into()),
            mem: Some("2G".into()),
            ..SlurmOptions::default()
        };
        let args = sbatch_args("/p", &[], &o).unwrap();
        assert!(
            args.contains(&"--time=1:00:00".to_string()) && args.contains(&"--mem=2G".to_string())
        );
    }

    #[test]
    fn each_refused_option_states_the_characters_its_own_check_accepts() {
        let refusal = |o: SlurmOptions| sbatch_args("/p", &[], &o).unwrap_err().to_string();
        let time = refusal(SlurmOptions {
            time: Some("1h".into()),
            ..SlurmOptions::default()
        });
        assert!(
            time.contains("only digits and `:-` are accepted") && !time.contains("letters"),
            "{time}"
        );
        let mem = refusal(SlurmOptions {
            mem: Some("2G;x".into()),
            ..SlurmOptions::default()
        });
        assert!(
            mem.contains("only letters and digits are accepted"),
            "{mem}"
        );
        let partition = refusal(SlurmOptions {
            partition: Some("a:b".into()),
            ..SlurmOptions::default()
        });
        assert!(partition.contains("digits and `_.,-+` are"), "{partition}");
    }
}
