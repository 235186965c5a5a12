//! The documentation's examples checked against the build: every TOML block of the README and
//! the guide parses with the library (a block marked `toml,fragment` need only be TOML), and the
//! fig3 table they show is what `forage run fig3` prints, within the rounding it shows. The
//! Python blocks are run by `python/tests/test_docs.py`, the Rust ones as doctests of the library.

use std::path::{Path, PathBuf};

use super::cli::forage;

/// A fenced code block of a Markdown file: its info string, its text, and where it starts.
struct Block {
    info: String,
    text: String,
    origin: String,
}

/// The repository's root, two folders above this crate.
fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The Markdown files whose examples are checked: the README and every page of the guide
/// (its links to docs/model.md and docs/recording.md included).
fn documents() -> Vec<PathBuf> {
    let root = root();
    let mut files = vec![root.join("README.md")];
    let guide = root.join("docs/guide/src");
    let mut pages: Vec<PathBuf> = std::fs::read_dir(&guide)
        .unwrap_or_else(|e| panic!("{}: {e}", guide.display()))
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "md"))
        .collect();
    pages.sort();
    files.extend(pages);
    files
}

/// The fenced blocks of a Markdown text, in order. `name` goes into each block's origin.
fn blocks(name: &str, markdown: &str) -> Vec<Block> {
    let mut found = Vec::new();
    let mut open: Option<(String, usize, Vec<&str>)> = None;
    for (index, line) in markdown.lines().enumerate() {
        let trimmed = line.trim_start();
        match open.take() {
            None => {
                if let Some(info) = trimmed.strip_prefix("```") {
                    open = Some((info.trim().to_string(), index + 1, Vec::new()));
                }
            }
            Some((info, start, mut lines)) => {
                if trimmed.starts_with("```") {
                    let text = lines.join("\n") + "\n";
                    found.push(Block { info, text, origin: format!("{name}:{start}") });
                } else {
                    lines.push(line);
                    open = Some((info, start, lines));
                }
            }
        }
    }
    // Invariant: every fence is closed, or the rest of the file would silently be code.
    assert!(open.is_none(), "{name}: a code block is not closed");
    found
}

fn all_blocks() -> Vec<Block> {
    documents()
        .iter()
        .flat_map(|path| {
            let name = path.strip_prefix(root()).unwrap_or(path).display().to_string();
            let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{name}: {e}"));
            blocks(&name, &text)
        })
        .collect()
}

#[test]
fn every_toml_block_parses_with_the_library() {
    let mut scenarios = 0;
    for block in all_blocks() {
        match block.info.as_str() {
            "toml" => {
                if let Err(e) = forage::config::parse(&block.text, &block.origin) {
                    panic!("the TOML block at {} is not a valid scenario:\n{e}", block.origin);
                }
                scenarios += 1;
            }
            "toml,fragment" => {
                if let Err(e) = block.text.parse::<toml::Table>() {
                    panic!("the TOML fragment at {} is not TOML:\n{e}", block.origin);
                }
            }
            info if info.starts_with("toml") => panic!("{}: unknown TOML block marker `{info}`", block.origin),
            _ => {}
        }
    }
    // The sweep (sweeps.md) and the three- and five-task files (tasks.md) at least: fewer means
    // the blocks were not found.
    assert!(scenarios >= 3, "only {scenarios} TOML scenarios found");
}

/// Compares a printed text shown in the docs with what the build prints: the same words, and
/// every number the same within half a unit of the last digit the docs show. The first line's
/// parenthesised part (the elapsed time and threads) is left out of both.
fn same_within_rounding(shown: &str, printed: &str) -> Result<(), String> {
    fn words(text: &str) -> Vec<String> {
        let mut lines = text.trim().lines();
        let first = lines.next().unwrap_or("");
        let first = first.split(" (").next().unwrap_or(first);
        std::iter::once(first).chain(lines).flat_map(str::split_whitespace).map(str::to_string).collect()
    }
    let (shown, printed) = (words(shown), words(printed));
    if shown.len() != printed.len() {
        return Err(format!("{} words shown, {} printed", shown.len(), printed.len()));
    }
    for (index, (s, p)) in shown.iter().zip(&printed).enumerate() {
        let same = match (s.parse::<f64>(), p.parse::<f64>()) {
            (Ok(a), Ok(b)) => {
                let decimals = s.split_once('.').map_or(0, |(_, d)| d.len());
                let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
                (a - b).abs() <= half_unit * (1.0 + 1e-9)
            }
            _ => s == p,
        };
        if !same {
            return Err(format!("word {index}: shown `{s}`, printed `{p}`"));
        }
    }
    Ok(())
}

#[test]
fn the_comparison_of_printed_outputs_can_fail() {
    let cases: [(&str, &str, bool); 7] = [
        ("fig3: a (1.04 s)\nx 0.30 1.5 ± 2.0", "fig3: a (9.9 s)\nx 0.30 1.5 ± 2.0", true),
        ("x 0.305", "x 0.305", true),
        ("x 0.305", "x 0.3051", true),
        ("x 0.305", "x 0.306", false),
        ("x 183.5", "x 191.2", false),
        ("History1 total", "History2 total", false),
        ("x 1 2", "x 1", false),
    ];
    for (shown, printed, same) in cases {
        assert_eq!(same_within_rounding(shown, printed).is_ok(), same, "{shown:?} against {printed:?}");
    }
}

#[test]
fn the_fig3_table_shown_is_what_the_build_prints() {
    let shown: Vec<Block> = all_blocks().into_iter().filter(|b| b.text.starts_with("fig3: ")).collect();
    assert!(!shown.is_empty(), "no fig3 table found in the README or the guide");
    let dir = tempfile::tempdir().unwrap();
    let run = forage(dir.path(), &["run", "fig3", "--out", "out"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let stdout = run.stdout();
    // The table ends with its footer's last line; the lines after it name the files written.
    let lines: Vec<&str> = stdout.lines().collect();
    let end = lines.iter().position(|line| line.starts_with("switches: ")).expect("the table's footer");
    let printed = lines[..=end].join("\n");
    for block in shown {
        if let Err(e) = same_within_rounding(&block.text, &printed) {
            panic!(
                "the fig3 table at {} is not what `forage run fig3` prints ({e}); it prints:\n{printed}",
                block.origin
            );
        }
    }
}
