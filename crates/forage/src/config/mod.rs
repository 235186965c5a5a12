//! Scenario files: the TOML format (every key optional, unknown keys refused), its conversion
//! into a validated [`Scenario`], and back into a fully resolved file. Errors name the file, the
//! line and column, and the key, and say what was expected.
//!
//! Pure: text (or a file's bytes, [`parse_bytes`]) in, `Scenario` or `ScenarioError` out.
//! Reading the file is the caller's job; [`source`] decides whether a name is a built-in or a
//! path for it.
//!
//! The text is parsed once, into the TOML parser's spanned document. The schema (`file`) is
//! deserialized from that document, with the key path of a failure tracked as it goes; the
//! resolution (`resolve`, with `tasks`, `rule`, `range` and `sweep`) reports a problem by key path, and the document's spans
//! (`locate`) place it in the text.

mod defaults;
mod events;
mod file;
mod locate;
mod range;
mod resolve;
mod rule;
pub mod source;
mod suggest;
mod sweep;
mod tasks;
mod write;

pub use locate::ScenarioError;
pub use source::parse_bytes;
pub use suggest::question;
pub use write::{annotated_toml, to_toml};

use crate::model::scenario::Scenario;

/// The scenario every key's default describes: fig3.
pub fn defaults() -> Scenario {
    parse("", "defaults").expect("the defaults are a valid scenario")
}

/// Parses and validates a scenario file's text. `origin` names it in error messages.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
    let doc = toml::de::DeTable::parse(text).map_err(|e| {
        let offset = e.span().map(|s| s.start);
        ScenarioError::at(origin, text, offset, None, format!("invalid TOML: {}", e.message().trim()))
    })?;
    let file: file::ScenarioFile = serde_path_to_error::deserialize(toml::de::Deserializer::from(doc.clone()))
        .map_err(|e| {
            let key = locate::serde_path_string(e.path());
            let e = e.into_inner();
            let message = file::in_file_terms(e.message().trim(), key.as_deref().map(file::last_key));
            let message = suggest::suggest_in_message(&message);
            ScenarioError::at(origin, text, e.span().map(|s| s.start), key, message)
        })?;
    resolve::resolve(&file, origin).map_err(|p| {
        let offset = locate::span_start(doc.get_ref(), &p.path);
        ScenarioError::at(origin, text, offset, Some(locate::path_string(&p.path)), p.message)
    })
}

#[cfg(test)]
mod task_tests;
#[cfg(test)]
mod tests;
