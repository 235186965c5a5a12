//! Finding a scenario by name or path and reading it: the library decides what the name
//! stands for and parses the bytes (`config::source`); this reads the file.

use std::path::Path;

use anyhow::Result;
use forage::config::source::{self, Source};
use forage::{Scenario, config};

use crate::cli::UsageError;

/// Loads built-in `name_or_path`, or the TOML file at that path.
pub fn load(name_or_path: &str) -> Result<Scenario> {
    let found = source::resolve(name_or_path, |path| Path::new(path).exists())
        .map_err(|unknown| UsageError(unknown.to_string()))?;
    match found {
        Source::Builtin { text, .. } => Ok(config::parse(text, &found.origin())?),
        Source::File(path) => {
            if Path::new(path).is_dir() {
                return Err(UsageError(format!("{path} is a directory; expected a scenario .toml file")).into());
            }
            let bytes =
                std::fs::read(path).map_err(|e| UsageError(format!("cannot read scenario file {path}: {e}")))?;
            Ok(config::parse_bytes(&bytes, path)?)
        }
    }
}
