//! The command line's conventions, through the real binary: `--version` names the version and
//! the commit, `completions` writes a script for each shell it names, `man` a man page.

use super::cli::forage;

#[test]
fn version_names_the_version_and_the_commit() {
    let dir = tempfile::tempdir().unwrap();
    let run = forage(dir.path(), &["--version"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let line = run.stdout();
    let prefix = format!("forage {} (commit ", env!("CARGO_PKG_VERSION"));
    let commit = line.trim_end().strip_prefix(&prefix).and_then(|rest| rest.strip_suffix(')'));
    let Some(commit) = commit else { panic!("`forage --version` printed {line:?}") };
    // The build script's stamp: a short commit id, `-dirty` when the sources differed from it,
    // or `unknown` outside git.
    let id = commit.strip_suffix("-dirty").unwrap_or(commit);
    assert!(id == "unknown" || (id.len() == 12 && id.chars().all(|c| c.is_ascii_hexdigit())), "{commit:?}");
}

#[test]
fn completions_are_written_for_bash_zsh_and_fish() {
    let dir = tempfile::tempdir().unwrap();
    // Each shell's script, told by a line only that shell's format has, completes the
    // subcommands and their flags.
    for (shell, marker) in [("bash", "complete -F _forage"), ("zsh", "#compdef forage"), ("fish", "complete -c forage")]
    {
        let run = forage(dir.path(), &["completions", shell]);
        assert_eq!(run.code(), 0, "{shell}: {}", run.stderr());
        let script = run.stdout();
        assert!(script.contains(marker), "{shell}: no `{marker}` in\n{script}");
        for word in ["reproduce", "slurm", "max-output-gb"] {
            assert!(script.contains(word), "{shell}: the script does not complete `{word}`");
        }
    }
    let run = forage(dir.path(), &["completions", "tcsh"]);
    assert_eq!(run.code(), 2, "an unknown shell is bad usage");
    assert!(run.stderr().contains("bash") && run.stderr().contains("fish"), "{}", run.stderr());
}

#[test]
fn man_writes_a_man_page_of_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let run = forage(dir.path(), &["man"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let page = run.stdout();
    assert!(page.starts_with(".ie") || page.contains(".TH forage"), "not roff:\n{page}");
    for part in [".SH NAME", ".SH SYNOPSIS", ".SH SUBCOMMANDS", "reproduce", "completions"] {
        assert!(page.contains(part), "the man page lacks `{part}`");
    }
    assert!(page.contains(env!("CARGO_PKG_VERSION")), "the man page names no version");
}
