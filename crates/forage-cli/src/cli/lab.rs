//! `forage lab [SCENARIO]`: the live lab, one self-contained page (`lab.html`) that runs the
//! simulator in the browser. The page's template, script and styles are in `assets/lab/`; the
//! library compiled to WebAssembly is the committed `assets/lab/forage_lab.wasm` (rebuilt and
//! compared by `.ci/run`), so every build of the command line can write the page without the
//! wasm target. This inlines the module (base64) and the scenario's resolved TOML into it.

use std::fs;
use std::path::PathBuf;

use anyhow::{Context, Result};

use crate::cli::UsageError;
use crate::cli::args::LabArgs;
use crate::cli::output;
use crate::cli::replay::base64::base64_encode;
use crate::cli::source;

const TEMPLATE: &str = include_str!("../../assets/lab/lab.html");
const SCRIPT: &str = include_str!("../../assets/lab/lab.js");
const STYLE: &str = include_str!("../../assets/lab/lab.css");
const MODULE: &[u8] = include_bytes!("../../assets/lab/forage_lab.wasm");

/// The page's file name.
pub const LAB_FILE: &str = "lab.html";

/// The scenario the page opens with when none is named.
const DEFAULT_SCENARIO: &str = "fig3";

pub fn execute_lab(args: &LabArgs) -> Result<()> {
    let name = args.scenario.as_deref().unwrap_or(DEFAULT_SCENARIO);
    let scenario = source::load(name)?;
    let text = forage::config::annotated_toml(&scenario);
    let html = page(&text)?;
    let path = args.out.clone().unwrap_or_else(|| PathBuf::from("forage-out").join(&scenario.name).join(LAB_FILE));
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir).map_err(|e| UsageError(format!("cannot create folder {}: {e}", dir.display())))?;
    let file_name = path.file_name().context("--out names no file")?.to_string_lossy().into_owned();
    let written = output::write_atomic(&dir, &file_name, |w| {
        use std::io::Write;
        Ok(w.write_all(html.as_bytes())?)
    })?;
    // Like `forage view`'s page, the lab joins an output folder's files: the next job there
    // removes it with the rest.
    output::claim(&dir, std::slice::from_ref(&written))?;
    println!("lab: {} ({:.2} MB)", written.display(), html.len() as f64 / 1e6);
    Ok(())
}

/// The page: the template with its styles, script, module and scenario inlined.
fn page(scenario_toml: &str) -> Result<String> {
    // Inside a script element only `</` could end it early; `<\/` means the same in JSON.
    let scenario = serde_json::to_string(scenario_toml)?.replace("</", "<\\/");
    let mut html = TEMPLATE.to_owned();
    for (mark, value) in [
        ("/*__FORAGE_LAB_STYLE__*/", STYLE.to_owned()),
        ("/*__FORAGE_LAB_SCRIPT__*/", SCRIPT.replace("</", "<\\/")),
        ("__FORAGE_LAB_MODULE__", base64_encode(MODULE)),
        ("__FORAGE_LAB_SCENARIO__", scenario),
    ] {
        let at = html.find(mark).with_context(|| format!("the lab template lacks its mark {mark}"))?;
        html.replace_range(at..at + mark.len(), &value);
    }
    Ok(html)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_inlines_everything_and_asks_for_nothing() {
        let html = page("name = \"x</script>\"\n").unwrap();
        assert!(!html.contains("__FORAGE_LAB_"));
        assert!(html.contains(&base64_encode(MODULE)));
        assert!(html.contains(r#""name = \"x<\/script>\"\n""#));
        for remote in ["http://", "https://", "src=\"", "href=\""] {
            assert!(!html.contains(remote), "the page refers to {remote}");
        }
    }
}
