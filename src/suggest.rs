//! "Did you mean ...?": the nearest known name to a misspelt one.

/// The candidate nearest to `word` (ignoring case), if it is near enough to
/// be a plausible typo: at most a third of the word's letters wrong, and at
/// least one letter right.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    let word = word.to_ascii_lowercase();
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .iter()
        .map(|&c| {
            (
                strsim::damerau_levenshtein(&word, &c.to_ascii_lowercase()),
                c,
            )
        })
        .filter(|&(d, c)| d <= limit && d < c.len())
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::nearest;

    const NAMES: [&str; 4] = ["STRAIT", "SPIN", "GRABBER_OPEN", "GRABBER_CLOSE"];

    #[test]
    fn finds_close_misspellings() {
        assert_eq!(nearest("strat", &NAMES), Some("STRAIT"));
        assert_eq!(nearest("SPNI", &NAMES), Some("SPIN"));
        assert_eq!(nearest("grabber_clse", &NAMES), Some("GRABBER_CLOSE"));
    }

    #[test]
    fn refuses_far_words() {
        assert_eq!(nearest("teleport", &NAMES), None);
        assert_eq!(nearest("", &NAMES), None);
    }
}
