//! Records, at build time, the git commit the binary is built from and whether the sources
//! it is built from (src/, Cargo.toml, Cargo.lock, build.rs) differ from that commit, so that
//! provenance names the code that ran, not whatever checkout a run happens to start in.
//! Outside a git checkout (a crates.io or tarball build) both are absent.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    Command::new("git")
        .args(args)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
}

fn main() {
    for path in ["src", "Cargo.toml", "Cargo.lock", "build.rs"] {
        println!("cargo:rerun-if-changed={path}");
    }
    let Some(commit) = git(&["rev-parse", "HEAD"]) else {
        return;
    };
    // The commit moves with HEAD, its branch ref and the index (a commit or checkout).
    for name in ["HEAD", "index"] {
        if let Some(path) = git(&["rev-parse", "--git-path", name]) {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    if let Some(reference) = git(&["symbolic-ref", "-q", "HEAD"]) {
        if let Some(path) = git(&["rev-parse", "--git-path", &reference]) {
            println!("cargo:rerun-if-changed={path}");
        }
    }
    let dirty = git(&[
        "status",
        "--porcelain",
        "--untracked-files=no",
        "--",
        "src",
        "Cargo.toml",
        "Cargo.lock",
        "build.rs",
    ])
    .map(|s| !s.is_empty());
    println!("cargo:rustc-env=BILAYER_GIT_COMMIT={commit}");
    if let Some(dirty) = dirty {
        println!("cargo:rustc-env=BILAYER_GIT_DIRTY={dirty}");
    }
}
