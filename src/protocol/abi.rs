//! The instruction ABI, with the `Vec` forms the PC side uses.
//!
//! Everything is the `crab-protocol` crate's ([`crab_protocol::abi`]); this
//! adds [`decode`] and [`encode`], which collect into and return a `Vec`.

pub use crab_protocol::abi::*;

use crab_protocol::ProtocolError;

/// Decode a whole payload; a payload of zero instructions is an error, as
/// every packet to a robot carries at least one.
pub fn decode(payload: &[u8]) -> Result<Vec<Instruction>, ProtocolError> {
    validate(payload)?;
    iter(payload).collect()
}

/// Encode a sequence of instructions into a payload.
pub fn encode(instructions: &[Instruction]) -> Vec<u8> {
    let mut out = vec![0; instructions.len() * MAX_INSTRUCTION_LEN];
    let n = encode_into(instructions, &mut out).unwrap_or(0);
    out.truncate(n);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_and_encode_round_trip() {
        let seq = vec![Instruction::GrabberOpen, Instruction::Strait(255)];
        assert_eq!(encode(&seq), [0x06, 0x02, 0xff, 0x00]);
        assert_eq!(decode(&encode(&seq)), Ok(seq));
        assert_eq!(decode(&[]), Err(ProtocolError::EmptyInstructions));
    }
}
