//! A description of one line off the radio, for people and scripts.
//!
//! [`describe`] decodes a line fully (the packet, and for a packet to a
//! robot its instructions) into a [`LineReport`], which serialises to the
//! JSON object of `crab packet decode --json` and displays as the text form.

use std::fmt;

use serde::Serialize;

use super::packet::{self, Message};
use super::{TextError, abi};
use crab_protocol::ProtocolError;

/// What a valid line is, field by field.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LineReport {
    /// `"data"` or `"ack"`.
    pub kind: &'static str,
    /// The target character.
    pub target: String,
    /// The source character (data packets only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The payload in lower-case hex, no separators (empty for an ack).
    pub payload_hex: String,
    /// The checksum characters (of this packet, or the acknowledged one).
    pub checksum: String,
    /// The instructions in the text syntax (packets to a robot only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instructions: Option<Vec<String>>,
    /// The text of a debug or error message (`d`/`e` packets only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    /// The acknowledgement line the target sends back (data packets to a
    /// device only; shown in the text form, not part of the JSON).
    #[serde(skip)]
    pub ack: Option<String>,
}

/// Decode a line (without its terminator) completely.
pub fn describe(line: &[u8]) -> Result<LineReport, ProtocolError> {
    Ok(match packet::decode(line)? {
        Message::Ack(ack) => LineReport {
            kind: "ack",
            target: ack.target.to_string(),
            source: None,
            payload_hex: String::new(),
            checksum: ack.checksum.to_string(),
            instructions: None,
            message: None,
            ack: None,
        },
        Message::Data(p) => {
            let instructions = if p.target.is_robot() {
                Some(
                    abi::decode(&p.payload)?
                        .iter()
                        .map(ToString::to_string)
                        .collect(),
                )
            } else {
                None
            };
            let message = (!p.target.is_device()).then(|| p.text());
            LineReport {
                kind: "data",
                target: p.target.to_string(),
                source: Some(p.source.to_string()),
                payload_hex: hex(&p.payload),
                checksum: p.checksum().to_string(),
                instructions,
                message,
                ack: p.target.is_device().then(|| p.ack().to_string()),
            }
        }
    })
}

/// Lower-case hex without separators.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Parse hex digits, ignoring spaces, `:` and `_`, and a leading `0x`.
pub fn parse_hex(text: &str) -> Result<Vec<u8>, TextError> {
    let text = text.trim();
    let text = text
        .strip_prefix("0x")
        .or_else(|| text.strip_prefix("0X"))
        .unwrap_or(text);
    let mut digits = Vec::with_capacity(text.len());
    for (column, c) in text.chars().enumerate() {
        match c {
            ' ' | ':' | '_' => {}
            _ => match c.to_digit(16) {
                Some(d) => digits.push(d as u8),
                None => {
                    return Err(TextError::BadHex {
                        reason: format!("`{c}` at column {} is not a hex digit", column + 1),
                    });
                }
            },
        }
    }
    if digits.len() % 2 == 1 {
        return Err(TextError::BadHex {
            reason: format!("odd number of hex digits ({})", digits.len()),
        });
    }
    Ok(digits.chunks(2).map(|p| p[0] << 4 | p[1]).collect())
}

fn name_of(c: &str) -> &'static str {
    c.bytes()
        .next()
        .and_then(packet::Address::from_byte)
        .map_or("?", packet::Address::name)
}

impl fmt::Display for LineReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.kind == "ack" {
            return writeln!(
                f,
                "ack to {} ({}) for the packet with checksum {}",
                self.target,
                name_of(&self.target),
                self.checksum
            );
        }
        let source = self.source.as_deref().unwrap_or("?");
        writeln!(
            f,
            "data packet to {} ({}) from {} ({})",
            self.target,
            name_of(&self.target),
            source,
            name_of(source)
        )?;
        writeln!(
            f,
            "payload:      {} ({} bytes)",
            self.payload_hex,
            self.payload_hex.len() / 2
        )?;
        writeln!(f, "checksum:     {} (ok)", self.checksum)?;
        if let Some(list) = &self.instructions {
            writeln!(f, "instructions: {}", list.join("; "))?;
        }
        if let Some(text) = &self.message {
            writeln!(f, "message:      {text:?}")?;
        }
        if let Some(ack) = &self.ack {
            writeln!(f, "acknowledged: {ack}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn describes_a_robot_packet() {
        let r = describe(b"2cAjj/VA").unwrap();
        assert_eq!(r.kind, "data");
        assert_eq!(r.target, "2");
        assert_eq!(r.source.as_deref(), Some("c"));
        assert_eq!(r.payload_hex, "0238ff");
        assert_eq!(r.checksum, "VA");
        assert_eq!(r.instructions, Some(vec!["STRAIT -200".to_string()]));
        assert_eq!(r.message, None);
        assert_eq!(r.ack.as_deref(), Some("c$VA"));
        assert!(r.to_string().contains("acknowledged: c$VA"));
    }

    #[test]
    fn describes_messages_and_acks() {
        let r = describe(b"d1aGkjz").unwrap();
        assert_eq!(r.message.as_deref(), Some("hi"));
        assert_eq!(r.instructions, None);
        let a = describe(b"c$08").unwrap();
        assert_eq!(
            (a.kind, a.target.as_str(), a.checksum.as_str()),
            ("ack", "c", "08")
        );
        assert_eq!(a.source, None);
    }

    #[test]
    fn json_has_the_documented_fields() {
        let json = serde_json::to_value(describe(b"1cBg08").unwrap()).unwrap();
        assert_eq!(
            json,
            serde_json::json!({
                "kind": "data", "target": "1", "source": "c", "payload_hex": "06",
                "checksum": "08", "instructions": ["GRABBER_OPEN"]
            })
        );
    }

    #[test]
    fn robot_packets_with_bad_instructions_are_invalid() {
        // 0xff is no opcode: payload "/w" → body "1c/w".
        let body = b"1c/w";
        let line = [
            body.as_slice(),
            packet::Checksum::of(body).as_str().as_bytes(),
        ]
        .concat();
        assert!(packet::decode(&line).is_ok());
        assert_eq!(
            describe(&line),
            Err(ProtocolError::UnknownOpcode {
                opcode: 0xff,
                offset: 0
            })
        );
    }

    #[test]
    fn hex_parsing() {
        assert_eq!(parse_hex("06 02 38 FF").unwrap(), vec![6, 2, 0x38, 0xff]);
        assert_eq!(parse_hex("0x0602").unwrap(), vec![6, 2]);
        assert_eq!(parse_hex("").unwrap(), Vec::<u8>::new());
        assert!(parse_hex("060").is_err());
        assert!(parse_hex("0g").is_err());
    }
}
