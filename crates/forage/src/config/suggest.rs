//! "Did you mean": the valid name nearest a misspelt one, for unknown keys, unknown names
//! (policies, threshold schemes, weights) and unknown built-in scenarios.

/// The edit distance (insertions, deletions, substitutions) between two words, by character.
pub fn levenshtein(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitute = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitute.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

/// The candidates `word` was most likely meant to be: those nearest it within an edit
/// distance of 2 (and less than the word's own length, so that a short word is not "near"
/// everything); failing that, those that begin with the word or that the word begins with,
/// when the shorter is at least 3 characters long (`move` for `move_cost`). In the order of
/// `candidates`; empty when nothing is close.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Vec<&'a str> {
    let len = word.chars().count();
    let distances: Vec<usize> = candidates.iter().map(|c| levenshtein(word, c)).collect();
    if let Some(best) = distances.iter().copied().filter(|&d| d <= 2 && d < len).min() {
        return candidates.iter().zip(&distances).filter(|(_, d)| **d == best).map(|(c, _)| *c).collect();
    }
    candidates
        .iter()
        .copied()
        .filter(|c| {
            let (short, long) = if c.len() < word.len() { (*c, word) } else { (word, *c) };
            short.chars().count() >= 3 && long.starts_with(short) && *c != word
        })
        .collect()
}

/// "did you mean `a`?" (or "`a` or `b`?") for `word` among `candidates`, or `None` when none
/// is close.
pub fn question(word: &str, candidates: &[&str]) -> Option<String> {
    let near = nearest(word, candidates);
    if near.is_empty() {
        return None;
    }
    let quoted: Vec<String> = near.iter().map(|n| format!("`{n}`")).collect();
    Some(format!("did you mean {}?", quoted.join(" or ")))
}

/// "; did you mean `a`?" to append to a message, or "" when no candidate is close.
pub fn did_you_mean(word: &str, candidates: &[&str]) -> String {
    question(word, candidates).map_or_else(String::new, |q| format!("; {q}"))
}

/// Serde's message for an unknown key or name (`unknown field `x`, expected one of `a`, `b``,
/// or `unknown policy …` as `file::in_file_terms` words an unknown name) with the nearest
/// valid one added; any other message unchanged. Serde words these messages the same way for
/// every format, which is what makes them safe to read.
pub fn suggest_in_message(message: &str) -> String {
    let Some(rest) = message.strip_prefix("unknown ") else { return message.to_string() };
    let Some((_, rest)) = rest.split_once('`') else { return message.to_string() };
    let Some((word, expected)) = rest.split_once('`') else { return message.to_string() };
    if !expected.starts_with(", expected ") {
        return message.to_string();
    }
    let candidates: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    format!("{message}{}", did_you_mean(word, &candidates))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance() {
        assert_eq!(levenshtein("", ""), 0);
        assert_eq!(levenshtein("pukcs", "pucks"), 2);
        assert_eq!(levenshtein("runz", "runs"), 1);
        assert_eq!(levenshtein("kitten", "sitting"), 3);
        assert_eq!(levenshtein("", "abc"), 3);
        assert_eq!(levenshtein("héllo", "hello"), 1);
    }

    #[test]
    fn the_nearest_name_or_a_shared_prefix() {
        let world = ["arena_area_m2", "robots", "pucks", "regenerate", "pucks_are_obstacles"];
        assert_eq!(nearest("pukcs", &world), ["pucks"]);
        assert_eq!(nearest("bots", &world), ["robots"]);
        assert_eq!(nearest("zzzzzz", &world), Vec::<&str>::new());
        assert_eq!(nearest("a", &["b"]), Vec::<&str>::new());
        assert_eq!(nearest("fig33", &["fig3", "fig13", "fig8"]), ["fig3", "fig13"]);
        assert_eq!(nearest("move", &["move_cost", "grip_cost"]), ["move_cost"]);
        assert_eq!(nearest("speed", &["speed_m_per_step", "speed_noise_sd"]), ["speed_m_per_step", "speed_noise_sd"]);
    }

    #[test]
    fn serde_messages_gain_a_suggestion() {
        let m = "unknown field `pukcs`, expected one of `robots`, `pucks`, `regenerate`";
        assert_eq!(suggest_in_message(m), format!("{m}; did you mean `pucks`?"));
        let m = "unknown threshold scheme `evn`, expected `even` or `random`";
        assert_eq!(suggest_in_message(m), format!("{m}; did you mean `even`?"));
        let m = "unknown policy `histroy1`, expected one of `history1`, `history2`";
        assert_eq!(suggest_in_message(m), format!("{m}; did you mean `history1`?"));
        let m = "invalid type: string \"x\", expected a number";
        assert_eq!(suggest_in_message(m), m);
        let m = "unknown field `zzzzzz`, expected `a` or `b`";
        assert_eq!(suggest_in_message(m), m);
    }
}
