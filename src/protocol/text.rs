//! The text syntax for instruction sequences, for every tool a person types into.
//!
//! `GRABBER_OPEN; STRAIT -200; SPIN 5400; KICK 100; WAIT 250; BRAKE 100;
//! GRABBER_CLOSE`: instructions separated by `;` or new lines, names in any
//! case, arguments as whole numbers in ABI units (ms, mm, arc-minutes). A
//! unit may follow the number: `ms`, `mm`, `arcmin`, or for SPIN `deg` (so
//! `SPIN 90deg` is `SPIN 5400`). [`format()`] writes the canonical form back,
//! which [`parse`] reads again to the same instructions.

use super::TextError;
use super::abi::{AbiPose, Instruction};

/// The names [`parse`] knows: the spec's seven in ABI order, then the
/// four extension instructions.
pub const NAMES: [&str; 11] = [
    "WAIT",
    "BRAKE",
    "STRAIT",
    "SPIN",
    "KICK",
    "GRABBER_OPEN",
    "GRABBER_CLOSE",
    "MV",
    "HOLD_SPIN",
    "SPD_SET",
    "ARC",
];

/// What an argument measures, which decides the units it accepts.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kind {
    Millis,
    Millimetres,
    ArcMinutes,
    Speed,
}

impl Kind {
    fn describe(self) -> &'static str {
        match self {
            Kind::Millis => "milliseconds (ms)",
            Kind::Millimetres => "millimetres (mm)",
            Kind::ArcMinutes => "arc-minutes (arcmin), or degrees with `deg`",
            Kind::Speed => "a speed out of 255, no unit",
        }
    }

    fn range(self) -> (i64, i64) {
        match self {
            Kind::Millis => (0, i64::from(u16::MAX)),
            Kind::Speed => (0, i64::from(u8::MAX)),
            _ => (i64::from(i16::MIN), i64::from(i16::MAX)),
        }
    }
}

/// The arguments an instruction takes, by its upper-case name.
fn signature(name: &str) -> Option<&'static [Kind]> {
    use Kind::*;
    Some(match name {
        "WAIT" | "BRAKE" | "KICK" => &[Millis],
        "STRAIT" => &[Millimetres],
        "SPIN" | "HOLD_SPIN" => &[ArcMinutes],
        "SPD_SET" => &[Speed],
        "ARC" => &[Millimetres, Millimetres],
        "MV" => &[
            Millimetres,
            Millimetres,
            ArcMinutes,
            Millimetres,
            Millimetres,
            ArcMinutes,
        ],
        "GRABBER_OPEN" | "GRABBER_CLOSE" => &[],
        _ => return None,
    })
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
    let Some(kinds) = signature(&name) else {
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
    };
    let mut rest = &words[1..];
    let mut values = [0i64; 6];
    for (i, &kind) in kinds.iter().enumerate() {
        let Some(first) = rest.first() else {
            let which = if kinds.len() > 1 {
                format!("{} arguments ({} given)", kinds.len(), i)
            } else {
                "an argument".into()
            };
            return Err(syntax(
                text,
                name_word.at,
                format!("{name} needs {which} in {}", kind.describe()),
            ));
        };
        let (value, used) = argument(text, &name, kind, rest)?;
        let (lo, hi) = kind.range();
        if !(lo..=hi).contains(&value) {
            return Err(syntax(
                text,
                first.at,
                format!(
                    "{name} {value} is out of range: {lo} to {hi} {}",
                    kind.describe()
                ),
            ));
        }
        values[i] = value;
        rest = &rest[used..];
    }
    if let Some(extra) = rest.first() {
        let reason = if kinds.is_empty() {
            format!("{name} takes no argument, found `{}`", extra.text)
        } else {
            format!("unexpected `{}` after the arguments of {name}", extra.text)
        };
        return Err(syntax(text, extra.at, reason));
    }
    // The range checks above make these conversions exact.
    let v = values;
    let pose = |i: usize| AbiPose {
        x: v[i] as i16,
        y: v[i + 1] as i16,
        angle: v[i + 2] as i16,
    };
    Ok(match name.as_str() {
        "WAIT" => Instruction::Wait(v[0] as u16),
        "BRAKE" => Instruction::Brake(v[0] as u16),
        "KICK" => Instruction::Kick(v[0] as u16),
        "STRAIT" => Instruction::Strait(v[0] as i16),
        "SPIN" => Instruction::Spin(v[0] as i16),
        "GRABBER_OPEN" => Instruction::GrabberOpen,
        "GRABBER_CLOSE" => Instruction::GrabberClose,
        "HOLD_SPIN" => Instruction::HoldSpin(v[0] as i16),
        "SPD_SET" => Instruction::SpdSet(v[0] as u8),
        "ARC" => Instruction::Arc {
            distance: v[0] as i16,
            radius: v[1] as i16,
        },
        _ => Instruction::Mv {
            from: pose(0),
            to: pose(3),
        },
    })
}

/// Read one argument, `[number]`, `[number+unit]` or `[number, unit]`,
/// from the start of `rest`: its value in ABI units and how many words it
/// took. A separate unit word is one that does not start like a number.
fn argument(
    text: &str,
    name: &str,
    kind: Kind,
    rest: &[Word<'_>],
) -> Result<(i64, usize), TextError> {
    let first = &rest[0];
    let numeric = |c: char| c.is_ascii_digit() || matches!(c, '+' | '-' | '.');
    let split = first
        .text
        .find(|c: char| !numeric(c))
        .unwrap_or(first.text.len());
    let (number, mut unit) = first.text.split_at(split);
    let mut unit_at = first.at + split;
    let mut used = 1;
    if unit.is_empty()
        && let Some(second) = rest.get(1)
        && !second.text.starts_with(numeric)
    {
        unit = second.text;
        unit_at = second.at;
        used = 2;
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
        return Ok((minutes.round().clamp(-1e12, 1e12) as i64, used));
    }
    let value = number.parse::<i64>().map_err(|_| {
        syntax(
            text,
            first.at,
            format!("`{number}` is not a whole number for {name}"),
        )
    })?;
    Ok((value, used))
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
    fn the_extension_instructions_parse_and_print_back() {
        let text = "MV 0 0 0 300 -200 90deg; HOLD_SPIN -45deg; SPD_SET 128; ARC 300mm -500 mm";
        let parsed = parse(text).unwrap();
        assert_eq!(
            parsed,
            vec![
                Instruction::Mv {
                    from: AbiPose::default(),
                    to: AbiPose {
                        x: 300,
                        y: -200,
                        angle: 5400
                    }
                },
                Instruction::HoldSpin(-2700),
                Instruction::SpdSet(128),
                Instruction::Arc {
                    distance: 300,
                    radius: -500
                },
            ]
        );
        assert_eq!(
            format(&parsed),
            "MV 0 0 0 300 -200 5400; HOLD_SPIN -2700; SPD_SET 128; ARC 300 -500"
        );
        assert_eq!(parse(&format(&parsed)).unwrap(), parsed);
        let (col, why) = column_of("MV 1 2 3");
        assert_eq!(col, 1);
        assert!(why.contains("6 arguments (3 given)"), "{why}");
        assert!(column_of("SPD_SET 256").1.contains("0 to 255"));
        assert!(column_of("SPD_SET 5mm").1.contains("no unit"));
        assert_eq!(column_of("ARC 1 2 3").0, 9);
        assert!(column_of("HLD_SPIN 5").1.contains("did you mean HOLD_SPIN"));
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
