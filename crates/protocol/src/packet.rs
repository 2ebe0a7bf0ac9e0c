//! Packets and acknowledgements on the radio link: addresses, base64, checksum.
//!
//! A data packet is `<target><source><data><checksum>` followed by CR LF, where
//! `<data>` is the payload in standard base64 without padding and
//! `<checksum>` is two base64 characters (see [`super::checksum`]). An
//! acknowledgement is
//! `<target>$<checksum of the acknowledged packet>`.
//!
//! Parsing ([`parse`]) borrows the line and never allocates: a [`RawLine`]
//! is a view into the caller's buffer, whose payload is decoded into a
//! slice the caller gives ([`RawLine::payload_into`]). The robot's firmware
//! uses it with fixed buffers; the PC side's owning `Packet` is built on it.

use core::fmt;

use base64::Engine as _;

use crate::ProtocolError;
pub use crate::checksum::{BASE64, Checksum, sextet};

/// The line terminator sent after every packet and acknowledgement.
pub const LINE_END: &[u8; 2] = b"\r\n";

/// The shortest data packet: target, source, one payload byte (two base64
/// characters) and the checksum.
pub const MIN_DATA_PACKET_LEN: usize = 6;

/// The length of an acknowledgement line without its terminator.
pub const ACK_LEN: usize = 4;

/// The robot's receive buffer. A packet line longer than this (without its
/// CR LF) is discarded by the robot, so the PC side never sends one.
pub const ROBOT_RX_BUFFER: usize = 60;

/// The largest payload that still fits the robot's receive buffer (42 bytes
/// are 56 base64 characters, plus four of addressing and checksum).
pub const MAX_ROBOT_PAYLOAD: usize = 42;

/// Who a packet is for or from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Address {
    /// `1`: the defender (Group 11's robot).
    Defender,
    /// `2`: the attacker (Group 12's robot).
    Attacker,
    /// `c`: the computer.
    Computer,
    /// `d`: a debug message from a robot to the computer.
    Debug,
    /// `e`: an error message from a robot to the computer.
    Error,
}

impl Address {
    /// Every address, in the order of the spec.
    pub const ALL: [Address; 5] = [
        Address::Defender,
        Address::Attacker,
        Address::Computer,
        Address::Debug,
        Address::Error,
    ];

    /// The character that stands for this address on the wire.
    pub const fn as_byte(self) -> u8 {
        match self {
            Address::Defender => b'1',
            Address::Attacker => b'2',
            Address::Computer => b'c',
            Address::Debug => b'd',
            Address::Error => b'e',
        }
    }

    /// The address a wire character stands for.
    pub const fn from_byte(byte: u8) -> Option<Address> {
        match byte {
            b'1' => Some(Address::Defender),
            b'2' => Some(Address::Attacker),
            b'c' => Some(Address::Computer),
            b'd' => Some(Address::Debug),
            b'e' => Some(Address::Error),
            _ => None,
        }
    }

    /// A device on the link (a robot or the computer); only devices send
    /// packets and acknowledgements, and only devices are acknowledged.
    pub const fn is_device(self) -> bool {
        matches!(
            self,
            Address::Defender | Address::Attacker | Address::Computer
        )
    }

    /// One of our robots, whose packets carry ABI instructions.
    pub const fn is_robot(self) -> bool {
        matches!(self, Address::Defender | Address::Attacker)
    }

    /// A human name for logs and tools.
    pub const fn name(self) -> &'static str {
        match self {
            Address::Defender => "defender",
            Address::Attacker => "attacker",
            Address::Computer => "computer",
            Address::Debug => "debug message",
            Address::Error => "error message",
        }
    }
}

impl fmt::Display for Address {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.as_byte() as char)
    }
}

/// A line parsed without copying: a data packet whose payload is still
/// base64 text, or an acknowledgement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RawLine<'a> {
    /// A data packet.
    Data {
        /// Who it is for.
        target: Address,
        /// Who sent it.
        source: Address,
        /// The payload as base64 text, already checked to be decodable.
        data: &'a [u8],
        /// Its checksum, already checked.
        checksum: Checksum,
    },
    /// An acknowledgement.
    Ack(Ack),
}

impl RawLine<'_> {
    /// The number of payload bytes the base64 text decodes to.
    pub fn payload_len(&self) -> usize {
        match self {
            RawLine::Data { data, .. } => data.len() * 6 / 8,
            RawLine::Ack(_) => 0,
        }
    }

    /// Decode the payload into `buf`, returning the filled part. Fails only
    /// when `buf` is shorter than [`RawLine::payload_len`].
    pub fn payload_into<'b>(&self, buf: &'b mut [u8]) -> Result<&'b [u8], ProtocolError> {
        let RawLine::Data { data, .. } = self else {
            return Ok(&buf[..0]);
        };
        let needed = self.payload_len();
        if buf.len() < needed {
            return Err(ProtocolError::PayloadTooLong {
                len: needed,
                max: buf.len(),
            });
        }
        let n = BASE64
            .decode_slice(data, buf)
            .map_err(|_| ProtocolError::BadBase64Length { len: data.len() })?;
        Ok(&buf[..n])
    }
}

/// Parse one line (without its line terminator) into a data packet or an
/// acknowledgement, checking characters, length, addresses and checksum.
pub fn parse(line: &[u8]) -> Result<RawLine<'_>, ProtocolError> {
    if line.len() >= 2 && line[1] == b'$' {
        return parse_ack(line);
    }
    if let Some(offset) = line.iter().position(|&b| sextet(b).is_none()) {
        return Err(ProtocolError::BadCharacter {
            byte: line[offset],
            offset,
        });
    }
    if line.len() < MIN_DATA_PACKET_LEN {
        return Err(ProtocolError::TooShort { len: line.len() });
    }
    let (body, sum) = line.split_at(line.len() - 2);
    let data = &body[2..];
    if data.len() % 4 == 1 {
        return Err(ProtocolError::BadBase64Length { len: data.len() });
    }
    let target = address(line[0], 0)?;
    let source = address(line[1], 1)?;
    if !source.is_device() {
        return Err(ProtocolError::BadSource { address: source });
    }
    let expected = Checksum::of(body);
    if expected.0 != [sum[0], sum[1]] {
        return Err(ProtocolError::BadChecksum {
            expected,
            found: Checksum([sum[0], sum[1]]),
        });
    }
    Ok(RawLine::Data {
        target,
        source,
        data,
        checksum: expected,
    })
}

fn parse_ack(line: &[u8]) -> Result<RawLine<'_>, ProtocolError> {
    if let Some(offset) = line
        .iter()
        .enumerate()
        .position(|(i, &b)| i != 1 && sextet(b).is_none())
    {
        return Err(ProtocolError::BadCharacter {
            byte: line[offset],
            offset,
        });
    }
    if line.len() != ACK_LEN {
        return Err(ProtocolError::BadAckLength { len: line.len() });
    }
    let target = address(line[0], 0)?;
    if !target.is_device() {
        return Err(ProtocolError::BadAckTarget { target });
    }
    Ok(RawLine::Ack(Ack {
        target,
        checksum: Checksum([line[2], line[3]]),
    }))
}

fn address(byte: u8, offset: usize) -> Result<Address, ProtocolError> {
    Address::from_byte(byte).ok_or(ProtocolError::UnknownAddress { byte, offset })
}

/// The length of a packet line (without CR LF) carrying `payload_len` bytes.
pub const fn encoded_len(payload_len: usize) -> usize {
    4 + (payload_len * 4).div_ceil(3)
}

/// Write the packet line (without CR LF) into `out` without allocating,
/// returning its length, or `None` when `out` is too short.
pub fn encode_into(
    target: Address,
    source: Address,
    payload: &[u8],
    out: &mut [u8],
) -> Option<usize> {
    let len = encoded_len(payload.len());
    let line = out.get_mut(..len)?;
    line[0] = target.as_byte();
    line[1] = source.as_byte();
    let n = BASE64.encode_slice(payload, &mut line[2..]).ok()?;
    let sum = Checksum::of(&line[..2 + n]);
    line[2 + n..2 + n + 2].copy_from_slice(&sum.0);
    Some(len)
}

/// The checksum carried by an encoded packet line (its last two
/// characters before any CR LF).
pub fn checksum_of_line(line: &[u8]) -> Checksum {
    let body = line.strip_suffix(LINE_END).unwrap_or(line);
    match body {
        [.., a, b] => Checksum([*a, *b]),
        _ => Checksum([b'?'; 2]),
    }
}

/// An acknowledgement: `<target>$<checksum>`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Ack {
    /// The device the acknowledgement goes to (the sender of the packet).
    pub target: Address,
    /// The checksum of the acknowledged packet.
    pub checksum: Checksum,
}

impl Ack {
    /// The acknowledgement of the packet line `line` (with or without its
    /// CR LF), sent back to `to`, the packet's source.
    pub fn of_line(to: Address, line: &[u8]) -> Ack {
        Ack {
            target: to,
            checksum: checksum_of_line(line),
        }
    }

    /// The acknowledgement line with CR LF, without allocating.
    pub fn line_bytes(&self) -> [u8; ACK_LEN + 2] {
        let [a, b] = self.checksum.0;
        [self.target.as_byte(), b'$', a, b, b'\r', b'\n']
    }
}

impl fmt::Display for Ack {
    /// The acknowledgement line without CR LF.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}${}", self.target, self.checksum)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::{string::ToString, vec::Vec};

    fn line(body: &[u8]) -> Vec<u8> {
        [body, Checksum::of(body).as_str().as_bytes()].concat()
    }

    #[test]
    fn padding_is_refused() {
        assert!(matches!(
            parse(&line(b"1cBg==")),
            Err(ProtocolError::BadCharacter { byte: b'=', .. })
        ));
    }

    #[test]
    fn payload_into_refuses_a_short_buffer() {
        let mut out = [0u8; 16];
        let n = encode_into(
            Address::Defender,
            Address::Computer,
            &[1, 2, 3, 4],
            &mut out,
        )
        .unwrap();
        let raw = parse(&out[..n]).unwrap();
        let mut small = [0u8; 3];
        assert!(raw.payload_into(&mut small).is_err());
        let mut big = [0u8; 8];
        assert_eq!(raw.payload_into(&mut big).unwrap(), &[1, 2, 3, 4]);
    }

    #[test]
    fn ack_errors() {
        assert_eq!(parse(b"c$0"), Err(ProtocolError::BadAckLength { len: 3 }));
        assert_eq!(
            parse(b"d$08"),
            Err(ProtocolError::BadAckTarget {
                target: Address::Debug
            })
        );
        assert!(matches!(
            parse(b"c$0!"),
            Err(ProtocolError::BadCharacter { offset: 3, .. })
        ));
    }

    #[test]
    fn data_errors() {
        assert_eq!(parse(b""), Err(ProtocolError::TooShort { len: 0 }));
        assert_eq!(parse(b"1cAA"), Err(ProtocolError::TooShort { len: 4 }));
        assert_eq!(parse(b"1cAAA"), Err(ProtocolError::TooShort { len: 5 }));
        assert_eq!(
            parse(b"1cAAAAAxx"),
            Err(ProtocolError::BadBase64Length { len: 5 })
        );
        assert_eq!(
            parse(b"xcBgAA"),
            Err(ProtocolError::UnknownAddress {
                byte: b'x',
                offset: 0
            })
        );
        assert_eq!(
            parse(&line(b"1dBg")),
            Err(ProtocolError::BadSource {
                address: Address::Debug
            })
        );
        assert!(matches!(
            parse(b"1cBg09"),
            Err(ProtocolError::BadChecksum { .. })
        ));
        assert!(matches!(
            parse(b"1cBg08\r"),
            Err(ProtocolError::BadCharacter {
                byte: b'\r',
                offset: 6
            })
        ));
    }

    #[test]
    fn encoded_len_matches_base64_and_acks_carry_the_checksum() {
        let mut out = [0u8; 160];
        for n in 0..100 {
            let payload = [0xA5; 100];
            let len = encode_into(
                Address::Defender,
                Address::Computer,
                &payload[..n],
                &mut out,
            );
            assert_eq!(len, Some(encoded_len(n)), "{n}");
        }
        let mut short = [0u8; 5];
        assert_eq!(
            encode_into(Address::Debug, Address::Defender, b"hi", &mut short),
            None
        );
        let n = encode_into(Address::Defender, Address::Computer, &[6], &mut out).unwrap();
        assert_eq!(&out[..n], b"1cBg08");
        let ack = Ack::of_line(Address::Computer, &out[..n]);
        assert_eq!(&ack.line_bytes(), b"c$08\r\n");
        assert_eq!(ack.to_string(), "c$08");
        assert_eq!(parse(b"c$08"), Ok(RawLine::Ack(ack)));
    }
}
