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
pub const COUNT: (u64, u64) = (1, 100_000);

/// Matches played at once.
pub const JOBS: (u64, u64) = (1, 256);

/// A seed: any 64-bit number.
pub const SEED: (u64, u64) = (0, u64::MAX);

/// `crab vision --frames`.
pub const FRAMES: (u64, u64) = (1, 10_000_000);

/// `crab send --timeout`, seconds.
pub const SEND_TIMEOUT: (f64, f64) = (0.1, 3600.0);

/// `crab setup --timeout`, seconds.
pub const SETUP_TIMEOUT: (f64, f64) = (0.1, 60.0);

/// `crab setup --guard-ms`, milliseconds.
pub const GUARD_MS: (u64, u64) = (0, 10_000);

/// `crab calibrate camera --square-mm`.
pub const SQUARE_MM: (f64, f64) = (1.0, 1000.0);

/// A parser for a whole number from `lo` to `hi`, inclusive, as `T`.
pub fn whole<T: TryFrom<u64>>(
    lo: u64,
    hi: u64,
) -> Clipped<impl Fn(&str) -> Result<T, String> + Clone + Send + Sync> {
    Clipped(move |text: &str| {
        let shown = clip(text);
        let t = text.trim();
        let out_of_range =
            || format!("{shown} is out of range: give a whole number from {lo} to {hi}");
        if !t.is_empty()
            && t.strip_prefix('-')
                .unwrap_or(t)
                .bytes()
                .all(|b| b.is_ascii_digit())
        {
            let n: u64 = t.parse().map_err(|_| out_of_range())?;
            if !(lo..=hi).contains(&n) {
                return Err(out_of_range());
            }
            return T::try_from(n).map_err(|_| out_of_range());
        }
        Err(format!(
            "`{shown}` is not a whole number; give one from {lo} to {hi}"
        ))
    })
}

/// A clap value parser from a function of the text, whose error is the
/// whole message: clap's own prefix would echo the value whole ("invalid
/// value '999…' for"), so the function's message, which shows the value
/// [`clip`]ped, is reported as it is, after the flag's name.
#[derive(Clone)]
pub struct Clipped<F>(pub F);

impl<T, F> clap::builder::TypedValueParser for Clipped<F>
where
    T: Clone + Send + Sync + 'static,
    F: Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static,
{
    type Value = T;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<T, clap::Error> {
        let name = arg.map_or_else(|| "a value".to_string(), ToString::to_string);
        let fail = |why: String| {
            clap::Error::raw(
                clap::error::ErrorKind::ValueValidation,
                format!("{name}: {}\n", crate::suggest::clip_quoted(&why)),
            )
            .with_cmd(cmd)
        };
        let text = value
            .to_str()
            .ok_or_else(|| fail("is not UTF-8 text".to_string()))?;
        (self.0)(text).map_err(fail)
    }
}

/// A parser for a number from `lo` to `hi`, inclusive.
pub fn number(
    lo: f64,
    hi: f64,
) -> Clipped<impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync> {
    Clipped(move |text: &str| {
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
    })
}

pub use crate::suggest::clip;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_outside_the_range_are_refused_with_the_range() {
        let speed = number(SPEED.0, SPEED.1).0;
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

    #[test]
    fn whole_numbers_outside_the_range_are_refused_with_the_range() {
        let count = whole::<u32>(COUNT.0, COUNT.1).0;
        assert_eq!(count("40"), Ok(40));
        assert!(count("0").unwrap_err().contains("from 1 to 100000"));
        assert!(count("-3").unwrap_err().contains("out of range"));
        assert!(count("4294967295").unwrap_err().contains("out of range"));
        assert!(count("2.5").unwrap_err().contains("not a whole number"));
        let e = count(&"9".repeat(5000)).unwrap_err();
        assert!(e.len() < 120 && e.contains("(5,000 bytes)"), "{e}");
        let seed = whole::<u64>(SEED.0, SEED.1).0;
        assert_eq!(seed("18446744073709551615"), Ok(u64::MAX));
    }
}
