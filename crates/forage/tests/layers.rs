//! The library's layering, checked on its sources: outside tests, nothing in `model` or `world`
//! uses `sim`, `policy`, `experiment`, `robot` or `record`; `robot` and `policy` use neither
//! `sim`, `experiment` nor `record`; `sim` uses neither `experiment` nor `record`. (The rules
//! between crates are the crate graph's: the library depends on no crate of the command line,
//! which CI checks with `cargo tree`.)

use std::path::{Path, PathBuf};

/// The modules each module may not use.
const RULES: &[(&str, &[&str])] = &[
    ("model", &["sim", "policy", "experiment", "robot", "record"]),
    ("world", &["sim", "policy", "experiment", "robot", "record"]),
    ("robot", &["sim", "experiment", "record"]),
    ("policy", &["sim", "experiment", "record"]),
    ("sim", &["experiment", "record"]),
];

/// Every `.rs` file below `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            out.extend(sources(&path));
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
    out.sort();
    out
}

/// A file's code outside its tests: test files are left out, and a file's `#[cfg(test)]` items
/// at the start of a line end what counts (this crate keeps its test modules last).
fn code_outside_tests(path: &Path) -> Option<String> {
    let name = path.file_name()?.to_str()?;
    if name == "tests.rs" || name.ends_with("_tests.rs") {
        return None;
    }
    let text = std::fs::read_to_string(path).unwrap();
    let end = text.find("\n#[cfg(test)]").unwrap_or(text.len());
    Some(text[..end].to_string())
}

/// The crate's top modules named by `crate::` paths in `code`, grouped imports included
/// (`crate::{model::x, sim}`).
fn used_modules(code: &str) -> Vec<String> {
    let head = |s: &str| -> String { s.trim().chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect() };
    let mut used = Vec::new();
    for (at, _) in code.match_indices("crate::") {
        let rest = &code[at + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let inner = &group[..group.find('}').unwrap_or(group.len())];
            used.extend(inner.split(',').map(head).filter(|m| !m.is_empty()));
        } else {
            used.push(head(rest));
        }
    }
    used
}

#[test]
fn every_module_keeps_to_its_layer() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut broken = Vec::new();
    for &(module, forbidden) in RULES {
        let dir = src.join(module);
        let files = if dir.is_dir() { sources(&dir) } else { vec![src.join(format!("{module}.rs"))] };
        assert!(!files.is_empty(), "no sources for module {module}");
        for file in files {
            let Some(code) = code_outside_tests(&file) else { continue };
            for used in used_modules(&code) {
                if forbidden.contains(&used.as_str()) {
                    broken.push(format!("{} uses crate::{used}", file.strip_prefix(&src).unwrap().display()));
                }
            }
        }
    }
    assert!(broken.is_empty(), "layering broken:\n{}", broken.join("\n"));
}

/// The check sees what it must: a grouped import, a path in code, and nothing else.
#[test]
fn the_check_finds_uses_in_every_form() {
    let found = used_modules("use crate::{model::x, sim::Sim};\nlet a = crate::policy::P;");
    assert_eq!(found, ["model", "sim", "policy"]);
    assert!(used_modules("use super::x;").is_empty());
}
