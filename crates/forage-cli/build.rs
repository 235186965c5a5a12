//! Stamps the binary with the commit it was built from, so that `forage reproduce` can record
//! in REPRODUCTION.md which sources made it. `FORAGE_COMMIT` is the short commit id, with
//! `-dirty` when the sources that decide the results (both crates' sources, the scenarios, the
//! manifests and Cargo.lock) differ from it, and `unknown` when there is no git or no repository (a source tarball).
//! A packager may set `FORAGE_COMMIT` in the environment to stamp a build made outside git.

use std::path::Path;
use std::process::Command;

/// The sources whose changes make a build differ from its commit (the library's and the command
/// line's, and the workspace's manifest and lock file), from this crate's folder.
const SOURCES: [&str; 7] = [
    "../forage/src",
    "../forage/scenarios",
    "../forage/Cargo.toml",
    "src",
    "Cargo.toml",
    "../../Cargo.toml",
    "../../Cargo.lock",
];

fn main() {
    println!("cargo:rerun-if-env-changed=FORAGE_COMMIT");
    if let Ok(given) = std::env::var("FORAGE_COMMIT")
        && !given.trim().is_empty()
    {
        println!("cargo:rustc-env=FORAGE_COMMIT={}", given.trim());
        return;
    }
    let commit = git(&["rev-parse", "--short=12", "HEAD"]).filter(|c| !c.is_empty());
    let commit = match commit {
        Some(id) => {
            let mut status = vec!["status", "--porcelain", "--"];
            status.extend(SOURCES);
            // A failed status is not evidence of a clean tree, so it marks the build dirty.
            let dirty = git(&status).is_none_or(|s| !s.is_empty());
            if dirty { format!("{id}-dirty") } else { id }
        }
        None => "unknown".to_string(),
    };
    println!("cargo:rustc-env=FORAGE_COMMIT={commit}");
    watch_git();
    // With any rerun-if-changed line cargo stops watching the package as a whole, so the
    // sources that decide `-dirty` are named too (a directory is watched with its contents).
    for source in SOURCES {
        println!("cargo:rerun-if-changed={source}");
    }
}

/// Asks cargo to rerun this script when HEAD moves: HEAD itself (in a worktree it is the
/// worktree's own, which `--git-path` finds), the ref it points to, and packed-refs, where git
/// may keep that ref instead. Only existing files are named: cargo treats a missing one as
/// always changed and would rebuild the crate every time.
fn watch_git() {
    let mut paths = Vec::new();
    paths.extend(git(&["rev-parse", "--git-path", "HEAD"]));
    if let Some(target) = git(&["symbolic-ref", "-q", "HEAD"]) {
        paths.extend(git(&["rev-parse", "--git-path", &target]));
    }
    paths.extend(git(&["rev-parse", "--git-path", "packed-refs"]));
    for path in paths {
        if Path::new(&path).exists() {
            println!("cargo:rerun-if-changed={path}");
        }
    }
}

/// The trimmed standard output of `git args`, or `None` when git is missing or fails.
fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    Some(String::from_utf8_lossy(&out.stdout).trim().to_string())
}
