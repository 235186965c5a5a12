//! Where a scenario comes from when a shell is given "a built-in name or a path": the choice
//! between the two, the message for a name that is neither, and the turning of a file's bytes
//! into a validated scenario (invalid UTF-8 included, placed at its line and column). Only
//! the reading of the file is left to the shell, which owns the file system.
//!
//! ```
//! use forage::config::source::{self, Source};
//!
//! // A shell passes its own probe of the file system; this one sees no file at all.
//! let nothing = |_: &str| false;
//! let Ok(Source::Builtin { name, .. }) = source::resolve("fig3", nothing) else { panic!() };
//! assert_eq!(name, "fig3");
//! assert!(matches!(source::resolve("mine.toml", nothing), Ok(Source::File("mine.toml"))));
//! let unknown = source::resolve("fig33", nothing).unwrap_err();
//! assert!(unknown.to_string().contains("did you mean `fig3` or `fig13`?"));
//!
//! let error = source::parse_bytes(b"runs = 2\nname = \"caf\xe9\"\n", "mine.toml").unwrap_err();
//! assert_eq!((error.line, error.column), (Some(2), Some(12)));
//! ```

use super::locate::{ScenarioError, line_column};
use crate::experiment::builtin;
use crate::model::scenario::Scenario;

/// What a name or path given to a shell stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source<'a> {
    /// A built-in scenario (`experiment::builtin`): its name and its TOML text.
    Builtin {
        /// The built-in's name, as `forage scenarios` lists it.
        name: &'static str,
        /// The scenario file compiled into the library.
        text: &'static str,
    },
    /// A scenario file at this path, for the shell to read and give to [`parse_bytes`] with
    /// the path as its origin.
    File(&'a str),
}

impl Source<'_> {
    /// How messages name the scenario: `built-in NAME`, or the path as given.
    pub fn origin(&self) -> String {
        match self {
            Source::Builtin { name, .. } => format!("built-in {name}"),
            Source::File(path) => path.to_string(),
        }
    }
}

/// A name that is neither a built-in scenario nor a path, with what it most likely meant.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("no built-in scenario is named `{name}`; {} built-ins are: {} (or give a path to a .toml file)", self.hint(), builtin::names().collect::<Vec<_>>().join(", "))]
pub struct UnknownScenario {
    /// The name as given.
    pub name: String,
    /// The likeliest meaning, when there is one.
    pub suggestion: Suggestion,
}

/// What an unknown scenario name most likely meant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Suggestion {
    /// The file `NAME.toml`, which exists: the name lacks its extension.
    File(String),
    /// The built-ins nearest the name, as a question ("did you mean `fig3` or `fig13`?").
    Builtin(String),
    /// Nothing close.
    None,
}

impl UnknownScenario {
    /// The words before "built-ins are" in the message, which begin its second sentence.
    fn hint(&self) -> String {
        match &self.suggestion {
            Suggestion::File(file) => format!("did you mean the file `{file}`? The"),
            Suggestion::Builtin(question) => format!("{question} The"),
            Suggestion::None => "the".to_string(),
        }
    }
}

/// Whether `name_or_path` reads as a path whatever the file system holds: it ends in `.toml`
/// or names a folder (`/` or `\`). Anything else is taken for a path only when it exists.
pub fn looks_like_path(name_or_path: &str) -> bool {
    name_or_path.ends_with(".toml") || name_or_path.contains(['/', '\\'])
}

/// What `name_or_path` stands for: a built-in when one has that name (a built-in wins over a
/// file of the same name), else a file when it looks like a path ([`looks_like_path`]) or
/// `exists` says something is there. `exists` is the shell's probe of its file system, asked
/// about `name_or_path` and, for a name that is neither, about `NAME.toml`, to suggest it.
pub fn resolve(name_or_path: &str, exists: impl Fn(&str) -> bool) -> Result<Source<'_>, UnknownScenario> {
    if let Some((name, text)) = builtin::BUILTINS.iter().find(|(name, _)| *name == name_or_path) {
        return Ok(Source::Builtin { name, text });
    }
    if looks_like_path(name_or_path) || exists(name_or_path) {
        return Ok(Source::File(name_or_path));
    }
    let file = format!("{name_or_path}.toml");
    let names: Vec<&str> = builtin::names().collect();
    let suggestion = if exists(&file) {
        Suggestion::File(file)
    } else if let Some(question) = super::question(name_or_path, &names) {
        Suggestion::Builtin(question)
    } else {
        Suggestion::None
    };
    Err(UnknownScenario { name: name_or_path.to_string(), suggestion })
}

/// Parses and validates the bytes of a scenario file (`config::parse` once they are text).
/// Bytes that are not UTF-8 are an error placed at the line and column of the first bad byte
/// (the column counting the characters before it on its line, from 1), as every other problem
/// of the file is placed.
pub fn parse_bytes(bytes: &[u8], origin: &str) -> Result<Scenario, ScenarioError> {
    match std::str::from_utf8(bytes) {
        Ok(text) => super::parse(text, origin),
        Err(e) => {
            let offset = e.valid_up_to();
            // The bytes before the first bad one are valid UTF-8, so they can be counted as text.
            let before = std::str::from_utf8(&bytes[..offset]).expect("the bytes before valid_up_to are UTF-8");
            let (line, column) = line_column(before, offset);
            Err(ScenarioError {
                origin: origin.to_string(),
                line: Some(line),
                column: Some(column),
                key: None,
                message: format!(
                    "{origin} is not UTF-8 text (byte 0x{:02x} at offset {offset}); expected a scenario file saved as UTF-8",
                    bytes[offset]
                ),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names and paths against a file system that holds `ok.toml` and `plain` (a file with no
    /// extension): what each resolves to, or the suggestion of its error.
    #[test]
    fn names_resolve_to_builtins_files_or_a_suggestion() {
        let exists = |path: &str| path == "ok.toml" || path == "plain";
        let builtin = |name: &'static str| Ok(Source::Builtin { name, text: builtin::source(name).unwrap() });
        let unknown = |name: &str, suggestion| Err(UnknownScenario { name: name.to_string(), suggestion });
        let cases: [(&str, Result<Source<'_>, UnknownScenario>); 8] = [
            ("fig3", builtin("fig3")),
            ("tasks3", builtin("tasks3")),
            ("missing.toml", Ok(Source::File("missing.toml"))),
            ("dir/scenario", Ok(Source::File("dir/scenario"))),
            ("dir\\scenario", Ok(Source::File("dir\\scenario"))),
            ("plain", Ok(Source::File("plain"))),
            ("ok", unknown("ok", Suggestion::File("ok.toml".into()))),
            ("fig33", unknown("fig33", Suggestion::Builtin("did you mean `fig3` or `fig13`?".into()))),
        ];
        for (given, want) in cases {
            assert_eq!(resolve(given, exists), want, "{given}");
        }
        assert_eq!(resolve("zzzzzzzz", exists), unknown("zzzzzzzz", Suggestion::None));
    }

    /// The message of each suggestion, as the command line has always printed it.
    #[test]
    fn an_unknown_name_says_what_it_most_likely_meant() {
        let all = builtin::names().collect::<Vec<_>>().join(", ");
        let check = |name: &str, exists: &dyn Fn(&str) -> bool, hint: &str| {
            let message = resolve(name, exists).unwrap_err().to_string();
            let want = format!(
                "no built-in scenario is named `{name}`; {hint} built-ins are: {all} (or give a path to a .toml file)"
            );
            assert_eq!(message, want);
        };
        check("ok", &|p| p == "ok.toml", "did you mean the file `ok.toml`? The");
        check("fig33", &|_| false, "did you mean `fig3` or `fig13`? The");
        check("zzzzzzzz", &|_| false, "the");
    }

    /// Invalid UTF-8 is placed at its first bad byte: the line, and the column counted in
    /// characters (a multi-byte character before it on the line counts once).
    #[test]
    fn bytes_that_are_not_utf8_are_placed_at_the_first_bad_one() {
        let check = |bytes: &[u8], line: usize, column: usize, byte: u8, offset: usize| {
            let error = parse_bytes(bytes, "f.toml").unwrap_err();
            assert_eq!((error.line, error.column, error.key.as_deref()), (Some(line), Some(column), None));
            let message = format!(
                "f.toml:{line}:{column}: f.toml is not UTF-8 text (byte 0x{byte:02x} at offset {offset}); \
                 expected a scenario file saved as UTF-8"
            );
            assert_eq!(error.to_string(), message);
        };
        check(b"\xff", 1, 1, 0xff, 0);
        check(b"name = \"caf\xe9\"\n", 1, 12, 0xe9, 11);
        check(b"runs = 2\n\nname = \"\xc3\xa9\xe9\"\n", 3, 10, 0xe9, 20);
        // A character cut short at the end of the file.
        check(b"runs = 2\n# \xe2\x82", 2, 3, 0xe2, 11);
    }

    #[test]
    fn text_bytes_parse_as_the_text_does() {
        let text = "runs = 3\n[[phase]]\nsteps = 5\nred_fraction = 0.5\n";
        assert_eq!(parse_bytes(text.as_bytes(), "t"), super::super::parse(text, "t"));
        let bad = "runs = 0\n";
        assert_eq!(parse_bytes(bad.as_bytes(), "t"), super::super::parse(bad, "t"));
    }
}
