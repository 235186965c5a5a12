//! Range checks of a file's numbers: a whole number or a float within its bounds, with the
//! message that names the key and what was expected.

use super::locate::{Path, Problem, problem};

pub(super) fn int_in(
    value: Option<i64>,
    default: i64,
    min: i64,
    max: i64,
    path: Path,
    what: &str,
) -> Result<i64, Problem> {
    let Some(v) = value else { return Ok(default) };
    if v < min || v > max {
        return Err(problem(path, format!("expected {what} from {min} to {max}, found {v}")));
    }
    Ok(v)
}

/// A finite float in [min, max] (`min_open` makes the lower bound exclusive).
pub(super) fn float_in(
    value: Option<f64>,
    default: f64,
    min: f64,
    min_open: bool,
    max: f64,
    path: Path,
    what: &str,
) -> Result<f64, Problem> {
    let Some(v) = value else { return Ok(default) };
    let low_ok = if min_open { v > min } else { v >= min };
    if !v.is_finite() || !low_ok || v > max {
        let low = if min_open { format!("greater than {min}") } else { format!("at least {min}") };
        return Err(problem(path, format!("expected {what} {low} and at most {max}, found {}", number_text(v))));
    }
    Ok(v)
}

/// A number as an error message shows it: exponent notation when very large or small.
pub(super) fn number_text(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) { format!("{v:e}") } else { format!("{v}") }
}
