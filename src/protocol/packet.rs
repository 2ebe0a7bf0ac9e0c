//! The PC side's owning packet: a [`Packet`] is a typed value with its payload
//! decoded into a `Vec`, built on the borrowed [`RawLine`] view of the
//! `crab-protocol` crate (re-exported here), which never allocates.
//!
//! [`decode`] parses a line and copies its payload out; [`Packet::encode`]
//! writes the line through the crate's [`encode_into`].

pub use crab_protocol::packet::*;

use crab_protocol::ProtocolError;

/// A data packet with its payload decoded.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Packet {
    /// Who it is for.
    pub target: Address,
    /// Who sends it.
    pub source: Address,
    /// The binary payload: ABI instructions for a robot, text for `d`/`e`.
    pub payload: Vec<u8>,
}

impl Packet {
    /// A packet of raw payload bytes.
    pub fn new(target: Address, source: Address, payload: impl Into<Vec<u8>>) -> Packet {
        Packet {
            target,
            source,
            payload: payload.into(),
        }
    }

    /// A debug (`d`) or error (`e`) message from a robot carrying text.
    pub fn message(kind: Address, robot: Address, text: &str) -> Packet {
        Packet::new(kind, robot, text.as_bytes())
    }

    /// The packet line without CR LF.
    pub fn encode(&self) -> String {
        let mut line = vec![0; encoded_len(self.payload.len())];
        let n = encode_into(self.target, self.source, &self.payload, &mut line).unwrap_or(0);
        line.truncate(n);
        // Addresses, base64 and checksum characters are all ASCII.
        String::from_utf8(line).unwrap_or_default()
    }

    /// The packet line with its CR LF, ready to write to the serial port.
    pub fn to_line(&self) -> Vec<u8> {
        let mut bytes = self.encode().into_bytes();
        bytes.extend_from_slice(LINE_END);
        bytes
    }

    /// The checksum of this packet, which its acknowledgement carries.
    pub fn checksum(&self) -> Checksum {
        checksum_of_line(self.encode().as_bytes())
    }

    /// The acknowledgement the target sends back for this packet.
    pub fn ack(&self) -> Ack {
        Ack::of_line(self.source, self.encode().as_bytes())
    }

    /// The payload as text, for debug and error messages (invalid UTF-8 is
    /// shown with replacement characters).
    pub fn text(&self) -> String {
        String::from_utf8_lossy(&self.payload).into_owned()
    }

    /// Whether the robot's receive buffer can hold this packet.
    pub fn fits_robot_buffer(&self) -> bool {
        self.payload.len() <= MAX_ROBOT_PAYLOAD
    }
}

/// A decoded line: a data packet or an acknowledgement.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Message {
    /// A data packet.
    Data(Packet),
    /// An acknowledgement.
    Ack(Ack),
}

/// Parse and decode one line (without its line terminator).
pub fn decode(line: &[u8]) -> Result<Message, ProtocolError> {
    match parse(line)? {
        RawLine::Ack(ack) => Ok(Message::Ack(ack)),
        raw @ RawLine::Data { target, source, .. } => {
            let mut payload = vec![0; raw.payload_len()];
            let n = raw.payload_into(&mut payload)?.len();
            payload.truncate(n);
            Ok(Message::Data(Packet {
                target,
                source,
                payload,
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_then_parse() {
        let packet = Packet::new(Address::Defender, Address::Computer, [6]);
        let line = packet.encode();
        assert_eq!(line, "1cBg08");
        assert_eq!(decode(line.as_bytes()), Ok(Message::Data(packet)));
    }

    #[test]
    fn excess_bits_of_the_last_character_are_dropped() {
        // "Bg" and "Bh" both carry 0x06 in their first eight bits.
        let line = format!("1cBh{}", Checksum::of(b"1cBh"));
        let Ok(Message::Data(p)) = decode(line.as_bytes()) else {
            panic!("{line} should decode");
        };
        assert_eq!(p.payload, vec![6]);
    }

    #[test]
    fn ack_round_trip() {
        let packet = Packet::new(Address::Defender, Address::Computer, [6]);
        let ack = packet.ack();
        assert_eq!(ack.to_string(), "c$08");
        assert_eq!(decode(b"c$08"), Ok(Message::Ack(ack)));
    }

    #[test]
    fn robot_buffer_limit() {
        let fits = Packet::new(Address::Defender, Address::Computer, [0; MAX_ROBOT_PAYLOAD]);
        assert!(fits.fits_robot_buffer());
        assert!(fits.encode().len() <= ROBOT_RX_BUFFER);
        let too_long = Packet::new(
            Address::Defender,
            Address::Computer,
            [0; MAX_ROBOT_PAYLOAD + 1],
        );
        assert!(!too_long.fits_robot_buffer());
        assert!(too_long.encode().len() > ROBOT_RX_BUFFER);
    }
}
