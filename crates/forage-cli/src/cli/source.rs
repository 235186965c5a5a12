//! Finding a scenario by name or path and reading it.

use std::path::Path;

use anyhow::Result;
use forage::experiment::builtin;
use forage::{Scenario, config};

use crate::cli::UsageError;

/// Loads built-in `name_or_path`, or the TOML file at that path.
pub fn load(name_or_path: &str) -> Result<Scenario> {
    if let Some(parsed) = builtin::load(name_or_path) {
        return Ok(parsed?);
    }
    let path = Path::new(name_or_path);
    let looks_like_path = name_or_path.ends_with(".toml") || name_or_path.contains(['/', '\\']) || path.exists();
    if !looks_like_path {
        return Err(UsageError(unknown_builtin(name_or_path)).into());
    }
    if path.is_dir() {
        return Err(UsageError(format!("{name_or_path} is a directory; expected a scenario .toml file")).into());
    }
    let bytes =
        std::fs::read(path).map_err(|e| UsageError(format!("cannot read scenario file {name_or_path}: {e}")))?;
    let text = String::from_utf8(bytes).map_err(|e| {
        let offset = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        let before = &bytes[..offset];
        let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
        let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        // Invariant: the bytes before `valid_up_to` are valid UTF-8.
        let column = std::str::from_utf8(&before[line_start..]).map_or(1, |s| s.chars().count() + 1);
        UsageError(format!(
            "{name_or_path}:{line}:{column}: {name_or_path} is not UTF-8 text (byte 0x{:02x} at offset {offset}); \
             expected a scenario file saved as UTF-8",
            bytes[offset]
        ))
    })?;
    Ok(config::parse(&text, name_or_path)?)
}

/// Why `name` names no scenario, with what it most likely meant: the file `NAME.toml` in the
/// current folder when there is one, else the nearest built-in.
fn unknown_builtin(name: &str) -> String {
    let names: Vec<&str> = builtin::names().collect();
    let file = format!("{name}.toml");
    let hint = if Path::new(&file).is_file() {
        format!("did you mean the file `{file}`? The")
    } else if let Some(question) = config::question(name, &names) {
        format!("{question} The")
    } else {
        "the".to_string()
    };
    format!(
        "no built-in scenario is named `{name}`; {hint} built-ins are: {} (or give a path to a .toml file)",
        names.join(", ")
    )
}

/// The resolved TOML of a scenario under a comment that says what it is.
pub fn annotated_toml(scenario: &Scenario) -> String {
    format!(
        "# forage scenario `{}`, fully resolved: every key is spelled out with the value in force.\n\
         # Run it with `forage run FILE.toml`; delete a key to get its default.\n\n{}",
        scenario.name,
        config::to_toml(scenario)
    )
}
