//! The link's base64 and the spec's two-character even/odd XOR checksum.
//!
//! The checksum of a packet is two base64 characters: the XOR of the base64
//! values (0-63) of every character at an even index (counting from 0,
//! target and source included), then the same for the odd indices.

use core::fmt;

use base64::alphabet;
use base64::engine::{DecodePaddingMode, GeneralPurpose, GeneralPurposeConfig};

/// The base64 engine of the link: standard alphabet, no padding when
/// encoding, padding refused when decoding, excess bits of the last
/// character dropped.
pub const BASE64: GeneralPurpose = GeneralPurpose::new(
    &alphabet::STANDARD,
    GeneralPurposeConfig::new()
        .with_encode_padding(false)
        .with_decode_padding_mode(DecodePaddingMode::RequireNone)
        .with_decode_allow_trailing_bits(true),
);

/// The standard base64 alphabet, in order of value.
const SYMBOLS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

const INVALID: u8 = 0xff;

/// Base64 value of every byte, or `INVALID`.
const SEXTET: [u8; 256] = {
    let mut table = [INVALID; 256];
    let mut i = 0;
    while i < 64 {
        table[SYMBOLS[i] as usize] = i as u8;
        i += 1;
    }
    table
};

/// The base64 value (0-63) of a character, if it is in the alphabet.
pub fn sextet(byte: u8) -> Option<u8> {
    match SEXTET[byte as usize] {
        INVALID => None,
        value => Some(value),
    }
}

/// The two checksum characters of a packet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Checksum(pub [u8; 2]);

impl Checksum {
    /// The checksum of the characters of a packet before its checksum.
    ///
    /// Characters outside the base64 alphabet have no value; they count as
    /// zero here, and [`parse`] refuses lines that contain them anyway.
    pub fn of(text: &[u8]) -> Checksum {
        let mut even = 0u8;
        let mut odd = 0u8;
        for pair in text.chunks(2) {
            even ^= sextet(pair[0]).unwrap_or(0);
            if let Some(&b) = pair.get(1) {
                odd ^= sextet(b).unwrap_or(0);
            }
        }
        Checksum([SYMBOLS[even as usize], SYMBOLS[odd as usize]])
    }

    /// The checksum as a two-character string.
    pub fn as_str(&self) -> &str {
        // Both bytes come from the base64 alphabet or were checked to be in it.
        core::str::from_utf8(&self.0).unwrap_or("??")
    }
}

impl fmt::Display for Checksum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spec_checksum_example() {
        assert_eq!(Checksum::of(b"dt6bas2").as_str(), "La");
    }

    #[test]
    fn sextet_covers_the_standard_alphabet() {
        assert_eq!(sextet(b'A'), Some(0));
        assert_eq!(sextet(b'a'), Some(26));
        assert_eq!(sextet(b'0'), Some(52));
        assert_eq!(sextet(b'+'), Some(62));
        assert_eq!(sextet(b'/'), Some(63));
        assert_eq!(sextet(b'$'), None);
        assert_eq!(sextet(b'='), None);
        assert_eq!(sextet(b'-'), None);
    }
}
