//! The ranges the command line's numbers must lie in, as clap value parsers that state the range in their error.
//!
//! A number outside what the program can do (a speed of `1e-300`, four
//! billion matches) is refused before anything runs, with the range in the
//! message, rather than panicking or exhausting memory later.

/// `--speed`: times faster than real time.
pub const SPEED: (f64, f64) = (0.01, 100_000.0);

/// `--minutes`: a match's length (ten hours at most).
pub const MINUTES: (f64, f64) = (0.01, 600.0);

/// Matches, shots and grab-drill balls in one run.
pub const COUNT: std::ops::RangeInclusive<i64> = 1..=100_000;

/// Matches played at once.
pub const JOBS: std::ops::RangeInclusive<u64> = 1..=256;

/// A parser for a number from `lo` to `hi`, inclusive.
pub fn number(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync {
    move |text: &str| {
        let shown = clip(text);
        let x: f64 = text
            .trim()
            .parse()
            .map_err(|_| format!("`{shown}` is not a number; give one from {lo} to {hi}"))?;
        if x.is_finite() && (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(format!(
                "{shown} is out of range: give a number from {lo} to {hi}"
            ))
        }
    }
}

/// How much of an input an error message shows, characters.
pub const SHOWN: usize = 40;

/// `text` as an error shows it: whole when short, else its start and its
/// length (`1234567890… (5,000 bytes)`).
pub fn clip(text: &str) -> std::borrow::Cow<'_, str> {
    if text.chars().count() <= SHOWN {
        return text.into();
    }
    let start: String = text.chars().take(SHOWN).collect();
    let n = text.len().to_string();
    // Thousands separated, as people read them.
    let mut grouped = String::new();
    for (i, c) in n.chars().enumerate() {
        if i > 0 && (n.len() - i).is_multiple_of(3) {
            grouped.push(',');
        }
        grouped.push(c);
    }
    format!("{start}… ({grouped} bytes)").into()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_outside_the_range_are_refused_with_the_range() {
        let speed = number(SPEED.0, SPEED.1);
        assert_eq!(speed("2"), Ok(2.0));
        let e = speed("1e-300").unwrap_err();
        assert!(e.contains("from 0.01 to 100000"), "{e}");
        assert!(speed("-1").unwrap_err().contains("out of range"));
        assert!(speed("NaN").is_err());
        assert!(speed("inf").is_err());
        assert!(speed("fast").unwrap_err().contains("not a number"));
        let e = speed(&"9".repeat(5000)).unwrap_err();
        assert!(e.len() < 120 && e.contains("(5,000 bytes)"), "{e}");
    }
}
