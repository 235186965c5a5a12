//! Range checks of a file's numbers: a whole number or a float within its bounds, with the
//! message that names the key and what was expected; and how messages write numbers and counts.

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

/// A number the file did not write but resolution computed (a sum of shares), as a message
/// shows it: rounded to 12 significant digits, so that 0.5 + 0.3 + 0.3 reads 1.1, not
/// 1.0999999999999999. Twelve digits keep every sum that is refused (off 1 by more than 10⁻⁹)
/// apart from 1.
pub(super) fn computed_text(v: f64) -> String {
    let rounded = format!("{v:.11e}").parse().unwrap_or(v);
    number_text(rounded)
}

/// `n` and the noun for it, singular for one: "1 share", "3 shares".
pub(super) fn count(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn computed_numbers_read_as_the_file_would_write_them() {
        for (sum, text) in [
            (0.5 + 0.3 + 0.3, "1.1"),
            (0.1 + 0.2, "0.3"),
            (0.999_999_998, "0.999999998"),
            (1.000_000_002, "1.000000002"),
            (2.0, "2"),
            (0.0, "0"),
            (1e-7, "1e-7"),
        ] {
            assert_eq!(computed_text(sum), text, "{sum:?}");
        }
    }

    #[test]
    fn one_of_a_thing_is_singular() {
        assert_eq!(count(1, "share", "shares"), "1 share");
        assert_eq!(count(0, "share", "shares"), "0 shares");
        assert_eq!(count(3, "task", "tasks"), "3 tasks");
    }
}
