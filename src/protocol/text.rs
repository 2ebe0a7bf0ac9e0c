//! The text syntax for instruction sequences, for every tool a person types into.
//!
//! `GRABBER_OPEN; STRAIT -200; SPIN 5400; KICK 100; WAIT 250; BRAKE 100;
//! GRABBER_CLOSE`: instructions separated by `;` or new lines, names in any
//! case, arguments as whole numbers in ABI units (ms, mm, arc-minutes). A
//! unit may follow the number: `ms`, `mm`, `arcmin`, or for SPIN `deg` (so
//! `SPIN 90deg` is `SPIN 5400`). [`format`] writes the canonical form back,
//! which [`parse`] reads again to the same instructions.

use super::TextError;
use super::abi::Instruction;

/// The names [`parse`] knows, in ABI order.
pub const NAMES: [&str; 7] = [
    "WAIT",
    "BRAKE",
    "STRAIT",
    "SPIN",
    "KICK",
    "GRABBER_OPEN",
    "GRABBER_CLOSE",
];

/// What an argument measures, which decides the units it accepts.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Millis,
    Millimetres,
    ArcMinutes,
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Millis => "milliseconds (ms)",
            Kind::Millimetres => "millimetres (mm)",
            Kind::ArcMinutes => "arc-minutes (arcmin), or degrees with `deg`",
        }
    }
}

/// Parse a sequence of instructions in the text syntax. The error's column
/// counts characters from 1.
pub fn parse(text: &str) -> Result<Vec<Instruction>, TextError> {
    let mut out = Vec::new();
    let mut start = 0;
    for piece in text.split_inclusive([';', '\n']) {
        let item = piece.trim_end_matches([';', '\n']);
        if !item.trim().is_empty() {
            out.push(parse_item(text, start, item)?);
        }
        start += piece.len();
    }
    if out.is_empty() {
        return Err(TextError::Syntax {
            column: 1,
            reason: "no instructions given".into(),
        });
    }
    Ok(out)
}

/// The canonical text of a sequence: names and ABI-unit arguments joined by `; `.
pub fn format(instructions: &[Instruction]) -> String {
    instructions
        .iter()
        .map(Instruction::to_string)
        .collect::<Vec<_>>()
        .join("; ")
}

/// One whitespace-separated word of an item, with its byte offset in the
/// whole text.
struct Word<'a> {
    at: usize,
    text: &'a str,
}

fn words(item: &str, base: usize) -> Vec<Word<'_>> {
    let mut out = Vec::new();
    let mut begin = None;
    for (i, c) in item.char_indices().chain([(item.len(), ' ')]) {
        match (c.is_whitespace(), begin) {
            (true, Some(b)) => {
                out.push(Word {
                    at: base + b,
                    text: &item[b..i],
                });
                begin = None;
            }
            (false, None) => begin = Some(i),
            _ => {}
        }
    }
    out
}

fn syntax(text: &str, at: usize, reason: String) -> TextError {
    TextError::Syntax {
        column: text[..at].chars().count() + 1,
        reason,
    }
}

fn parse_item(text: &str, base: usize, item: &str) -> Result<Instruction, TextError> {
    let words = words(item, base);
    let name_word = &words[0];
    let name = name_word.text.to_ascii_uppercase();
    let name = if name == "STRAIGHT" {
        "STRAIT".into()
    } else {
        name
    };
    let kind = match name.as_str() {
        "WAIT" | "BRAKE" | "KICK" => Some(Kind::Millis),
        "STRAIT" => Some(Kind::Millimetres),
        "SPIN" => Some(Kind::ArcMinutes),
        "GRABBER_OPEN" | "GRABBER_CLOSE" => None,
        _ => {
            let hint = crate::suggest::nearest(&name, &NAMES)
                .map(|n| format!("; did you mean {n}?"))
                .unwrap_or_default();
            return Err(syntax(
                text,
                name_word.at,
                format!(
                    "unknown instruction `{}`{hint} (known: {})",
                    name_word.text,
                    NAMES.join(", ")
                ),
            ));
        }
    };
    let rest = &words[1..];
    let Some(kind) = kind else {
        if let Some(extra) = rest.first() {
            return Err(syntax(
                text,
                extra.at,
                format!("{name} takes no argument, found `{}`", extra.text),
            ));
        }
        return Ok(if name == "GRABBER_OPEN" {
            Instruction::GrabberOpen
        } else {
            Instruction::GrabberClose
        });
    };
    let value = argument(text, name_word, &name, kind, rest)?;
    let (lo, hi) = match kind {
        Kind::Millis => (0, i64::from(u16::MAX)),
        _ => (i64::from(i16::MIN), i64::from(i16::MAX)),
    };
    if !(lo..=hi).contains(&value) {
        return Err(syntax(
            text,
            rest[0].at,
            format!(
                "{name} {value} is out of range: {lo} to {hi} {}",
                kind.describe()
            ),
        ));
    }
    // The range check above makes these conversions exact.
    Ok(match name.as_str() {
        "WAIT" => Instruction::Wait(value as u16),
        "BRAKE" => Instruction::Brake(value as u16),
        "KICK" => Instruction::Kick(value as u16),
        "STRAIT" => Instruction::Strait(value as i16),
        _ => Instruction::Spin(value as i16),
    })
}

/// Read the argument words `[number]`, `[number+unit]` or `[number, unit]`
/// and return the value in ABI units.
fn argument(
    text: &str,
    name_word: &Word<'_>,
    name: &str,
    kind: Kind,
    rest: &[Word<'_>],
) -> Result<i64, TextError> {
    let Some(first) = rest.first() else {
        return Err(syntax(
            text,
            name_word.at,
            format!("{name} needs an argument in {}", kind.describe()),
        ));
    };
    let split = first
        .text
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '+' | '-' | '.')))
        .unwrap_or(first.text.len());
    let (number, mut unit) = first.text.split_at(split);
    let mut unit_at = first.at + split;
    let mut used = 1;
    if unit.is_empty()
        && let Some(second) = rest.get(1)
    {
        unit = second.text;
        unit_at = second.at;
        used = 2;
    }
    if let Some(extra) = rest.get(used) {
        return Err(syntax(
            text,
            extra.at,
            format!("unexpected `{}` after the argument of {name}", extra.text),
        ));
    }
    if number.is_empty() {
        return Err(syntax(
            text,
            first.at,
            format!("{name} needs a number, found `{}`", first.text),
        ));
    }
    let degrees = match (kind, unit.to_ascii_lowercase().as_str()) {
        (_, "") => false,
        (Kind::Millis, "ms") | (Kind::Millimetres, "mm") | (Kind::ArcMinutes, "arcmin") => false,
        (Kind::ArcMinutes, "deg" | "°") => true,
        _ => {
            return Err(syntax(
                text,
                unit_at,
                format!("{name} takes {}, not `{unit}`", kind.describe()),
            ));
        }
    };
    if degrees {
        let deg: f64 = number.parse().map_err(|_| {
            syntax(
                text,
                first.at,
                format!("`{number}` is not a number of degrees"),
            )
        })?;
        let minutes = deg * 60.0;
        if (minutes - minutes.round()).abs() > 1e-6 || !minutes.is_finite() {
            return Err(syntax(
                text,
                first.at,
                format!("{number} degrees is not a whole number of arc-minutes"),
            ));
        }
        // Clamped into i64 range; the caller's range check reports overflow.
        return Ok(minutes.round().clamp(-1e12, 1e12) as i64);
    }
    number.parse::<i64>().map_err(|_| {
        syntax(
            text,
            first.at,
            format!("`{number}` is not a whole number for {name}"),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_issue_example_parses_and_prints_back() {
        let text =
            "GRABBER_OPEN; STRAIT -200; SPIN 5400; KICK 100; WAIT 250; BRAKE 100; GRABBER_CLOSE";
        let parsed = parse(text).unwrap();
        assert_eq!(
            parsed,
            vec![
                Instruction::GrabberOpen,
                Instruction::Strait(-200),
                Instruction::Spin(5400),
                Instruction::Kick(100),
                Instruction::Wait(250),
                Instruction::Brake(100),
                Instruction::GrabberClose,
            ]
        );
        assert_eq!(format(&parsed), text);
    }

    #[test]
    fn case_units_and_separators() {
        let parsed =
            parse("spin 90deg\n  Spin -1.5 DEG;wait 10ms; strait +5 mm;spin 60 arcmin;").unwrap();
        assert_eq!(
            parsed,
            vec![
                Instruction::Spin(5400),
                Instruction::Spin(-90),
                Instruction::Wait(10),
                Instruction::Strait(5),
                Instruction::Spin(60),
            ]
        );
        assert_eq!(parse("STRAIGHT 10").unwrap(), vec![Instruction::Strait(10)]);
    }

    fn column_of(text: &str) -> (usize, String) {
        match parse(text) {
            Err(TextError::Syntax { column, reason }) => (column, reason),
            other => panic!("{text:?} should be a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn errors_point_at_the_column() {
        let (col, why) = column_of("WAIT 1; STRAT 5");
        assert_eq!(col, 9);
        assert!(why.contains("did you mean STRAIT"), "{why}");
        assert_eq!(column_of("KICK 70000").0, 6);
        assert!(column_of("KICK 70000").1.contains("out of range"));
        assert_eq!(column_of("WAIT -1").0, 6);
        assert_eq!(column_of("STRAIT 40000").0, 8);
        assert_eq!(column_of("SPIN 547deg").0, 6);
        assert!(column_of("SPIN 0.01deg").1.contains("whole number"));
        assert_eq!(column_of("GRABBER_OPEN 5").0, 14);
        assert_eq!(column_of("WAIT").0, 1);
        assert_eq!(column_of("WAIT 5 6").0, 8);
        assert!(column_of("WAIT 5deg").1.contains("milliseconds"));
        assert!(column_of("WAIT x").1.contains("needs a number"));
        assert!(column_of("WAIT 1.5").1.contains("whole number"));
        assert_eq!(column_of(" ; ").0, 1);
        assert_eq!(column_of("").0, 1);
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        assert_eq!(column_of("SPIN 9°; Ü").0, 10);
    }

    #[test]
    fn extremes_are_accepted() {
        assert_eq!(
            parse("WAIT 65535; STRAIT -32768; SPIN 32767; SPIN 546deg").unwrap(),
            vec![
                Instruction::Wait(65535),
                Instruction::Strait(-32768),
                Instruction::Spin(32767),
                Instruction::Spin(32760),
            ]
        );
    }
}
