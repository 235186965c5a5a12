//! Where a problem is in the file: key paths, the spans the TOML parser recorded for them, byte
//! offsets as line and column, and the error type that carries all of it.

use std::fmt;

use toml::de::{DeTable, DeValue};

/// A scenario that cannot be used, and where the problem is. It displays as
/// `ORIGIN:LINE:COLUMN: `KEY`: MESSAGE`, leaving out the parts the problem has none of.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ScenarioError {
    /// The file's path, or `built-in NAME`.
    pub origin: String,
    /// The 1-based line of the problem, where it has a place in the file (`None` for a
    /// default's problem, which no line of the file holds).
    pub line: Option<usize>,
    /// The 1-based column on that line, counted in characters.
    pub column: Option<usize>,
    /// The dotted key, indices counting from 0, e.g. `variant[0].history_length` for the
    /// first `[[variant]]`.
    pub key: Option<String>,
    /// What is wrong and what was expected, in the file's terms.
    pub message: String,
}

impl ScenarioError {
    /// An error at byte `offset` of `text`, when the problem has a place.
    pub(super) fn at(origin: &str, text: &str, offset: Option<usize>, key: Option<String>, message: String) -> Self {
        let (line, column) = offset.map(|o| line_column(text, o)).unzip();
        ScenarioError { origin: origin.to_string(), line, column, key, message }
    }
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.origin)?;
        if let (Some(line), Some(column)) = (self.line, self.column) {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if let Some(key) = &self.key {
            write!(f, "`{key}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for ScenarioError {}

/// One step of a key path inside the document.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Seg {
    Key(&'static str),
    /// A key known only from the file's own text (a sweep's key, which names a variant key).
    Named(String),
    Index(usize),
}

pub(super) type Path = Vec<Seg>;

/// `prefix` and then `key`.
pub(super) fn with(prefix: &[Seg], key: &'static str) -> Path {
    let mut path = prefix.to_vec();
    path.push(Seg::Key(key));
    path
}

/// The dotted form users read: `variant[1].world.robots` for the second `[[variant]]`'s.
/// Indices count from 0 in every message, as runs and robots do in the outputs.
pub(super) fn path_string(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) => push_key(&mut out, k),
            Seg::Named(k) => push_key(&mut out, k),
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

/// The dotted form of the path at which deserialization failed, as `path_string` writes it.
/// `None` for the document itself.
pub(super) fn serde_path_string(path: &serde_path_to_error::Path) -> Option<String> {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for seg in path {
        match seg {
            Segment::Map { key } => push_key(&mut out, key),
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            // The file's enums are bare strings, and a key that is not a string cannot occur in
            // TOML: neither adds a step the user would recognise.
            Segment::Enum { .. } | Segment::Unknown => {}
        }
    }
    if out.is_empty() { None } else { Some(out) }
}

fn push_key(out: &mut String, key: &str) {
    if !out.is_empty() {
        out.push('.');
    }
    out.push_str(key);
}

/// A problem found while resolving, before it is placed in the file.
pub(super) struct Problem {
    pub(super) path: Path,
    pub(super) message: String,
}

pub(super) fn problem(path: Path, message: impl Into<String>) -> Problem {
    Problem { path, message: message.into() }
}

/// Where the parser saw `path`: the start of its key, of its array item, or, for a key the
/// file left out (the problem is its absence), of the nearest enclosing key the file has.
/// `None` when the file has none of it (the problem is a default's).
pub(super) fn span_start(doc: &DeTable<'_>, path: &[Seg]) -> Option<usize> {
    let mut found = None;
    let mut table = doc;
    let mut segs = path.iter();
    while let Some(seg) = segs.next() {
        let name = match seg {
            Seg::Key(name) => *name,
            Seg::Named(name) => name.as_str(),
            Seg::Index(_) => return found,
        };
        let Some((key, value)) = table.iter().find(|(k, _)| k.get_ref() == name) else { return found };
        found = Some(key.span().start);
        match value.get_ref() {
            DeValue::Table(t) => table = t,
            DeValue::Array(items) => {
                let Some(Seg::Index(i)) = segs.next() else { return found };
                let item = items.get(*i)?;
                found = Some(item.span().start);
                match item.get_ref() {
                    DeValue::Table(t) => table = t,
                    _ => return found,
                }
            }
            _ => return found,
        }
    }
    found
}

/// 1-based line and column of a byte offset.
pub(super) fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}
