//! How names a person typed appear in messages: "did you mean ...?" for a
//! misspelt one, and long ones cut short.
//!
//! A message echoes what it refers to, but a 1 MB goal name or a
//! 5,000-digit number echoed whole buries the message: [`clip`] shows the
//! start and the length, and [`clip_quoted`] does so for every
//! `` `quoted` `` input in a finished message, so the edges that print
//! messages (the binary, the console, the shell) apply it once.

use std::borrow::Cow;

/// How much of an input a message shows, characters.
pub const SHOWN: usize = 40;

/// Words longer than this get no suggestion (the distance is quadratic).
const LONGEST_WORD: usize = 64;

/// `text` as a message shows it: whole when short, else its start and its
/// length (`1234567890… (5,000 bytes)`).
pub fn clip(text: &str) -> Cow<'_, str> {
    if text.chars().count() <= SHOWN {
        return text.into();
    }
    let start: String = text.chars().take(SHOWN).collect();
    format!("{start}… ({} bytes)", grouped(text.len())).into()
}

/// `n` with its thousands separated, as people read them: `5,000`.
fn grouped(n: usize) -> String {
    let n = n.to_string();
    let mut out = String::new();
    for (i, c) in n.chars().enumerate() {
        if i > 0 && (n.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The longest message, characters, once its inputs are cut.
pub const LONGEST_MESSAGE: usize = 300;

/// `message` with every `` `quoted` `` span, and every unbroken run of
/// over 200 characters, cut by [`clip`]; what is still longer than
/// [`LONGEST_MESSAGE`] (many quotes, many words) is cut there.
pub fn clip_quoted(message: &str) -> Cow<'_, str> {
    let cut = clip_inputs(message);
    if cut.chars().count() <= LONGEST_MESSAGE {
        return cut;
    }
    let start: String = cut.chars().take(LONGEST_MESSAGE).collect();
    format!("{start}… (a message of {} bytes)", grouped(message.len())).into()
}

fn clip_inputs(message: &str) -> Cow<'_, str> {
    let long_run = message
        .split(char::is_whitespace)
        .any(|w| w.chars().count() > 200);
    let long_quote = message
        .split('`')
        .skip(1)
        .step_by(2)
        .any(|q| q.chars().count() > SHOWN);
    if !long_run && !long_quote {
        return message.into();
    }
    let mut out = String::new();
    for (i, part) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 {
            out.push_str(&clip(part));
        } else {
            let words: Vec<Cow<'_, str>> = part
                .split(' ')
                .map(|w| {
                    if w.chars().count() > 200 {
                        clip(w)
                    } else {
                        w.into()
                    }
                })
                .collect();
            out.push_str(&words.join(" "));
        }
    }
    out.into()
}

/// The candidate nearest to `word` (ignoring case), if it is near enough to
/// be a plausible typo: at most a third of the word's letters wrong, and at
/// least one letter right.
pub fn nearest<'a>(word: &str, candidates: &[&'a str]) -> Option<&'a str> {
    if word.chars().count() > LONGEST_WORD {
        return None;
    }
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
    use super::*;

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

    #[test]
    fn long_inputs_are_cut_in_messages() {
        let name = "G".repeat(500_000);
        let m = format!("plan.ron:20:34: rule 7: unknown goal `{name}`; use one of `Attack`");
        let cut = clip_quoted(&m);
        assert!(cut.len() < 150, "{cut}");
        assert!(cut.contains("GGGG… (500,000 bytes)`"), "{cut}");
        assert!(
            cut.starts_with("plan.ron:20:34: rule 7: unknown goal `"),
            "{cut}"
        );
        assert!(cut.ends_with("; use one of `Attack`"), "{cut}");
        let digits = format!("param is 0.{} here", "5".repeat(5000));
        let cut = clip_quoted(&digits);
        assert!(cut.contains("(5,002 bytes) here"), "{cut}");
        assert_eq!(clip_quoted("short `name` stays"), "short `name` stays");
        assert_eq!(
            nearest(&name, &NAMES),
            None,
            "no suggestion for a huge word"
        );
    }
}
