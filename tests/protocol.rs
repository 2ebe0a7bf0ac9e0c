//! The radio protocol against the spec: golden vectors and properties.

use proptest::prelude::*;
use tractor_crab::protocol::{
    Ack, Address, Checksum, Frame, Instruction, LineSplitter, Message, Packet, ProtocolError, abi,
    decode, report, text,
};

fn data(line: &str) -> Packet {
    match decode(line.as_bytes()) {
        Ok(Message::Data(p)) => p,
        other => panic!("{line} should be a data packet, got {other:?}"),
    }
}

#[test]
fn spec_checksum_example() {
    // Section 3.1: the checksum of 'dt6bas2' is 'La'.
    assert_eq!(Checksum::of(b"dt6bas2").as_str(), "La");
}

#[test]
fn spec_abi_examples() {
    // Section 3.2.
    use Instruction::*;
    assert_eq!(
        abi::decode(&[0x06, 0x02, 0xff, 0x00]),
        Ok(vec![GrabberOpen, Strait(255)])
    );
    assert_eq!(
        abi::decode(&[0x02, 0xff, 0x00, 0x06]),
        Ok(vec![Strait(255), GrabberOpen])
    );
    assert_eq!(
        abi::decode(&[0x06, 0xff, 0x02, 0x00]),
        Err(ProtocolError::UnknownOpcode {
            opcode: 0xff,
            offset: 1
        })
    );
    // Appendix A: 0x03 29 read as uint16_t is 10499.
    assert_eq!(abi::decode(&[0x01, 0x03, 0x29]), Ok(vec![Brake(10499)]));
}

/// Packets worked out by hand (base64 values: A-Z 0-25, a-z 26-51, 0-9
/// 52-61, + 62, / 63), and checked against an independent implementation.
#[test]
fn hand_worked_packets() {
    // GRABBER_OPEN to the defender: payload 06 = 000001|10.... -> "Bg".
    // Even: '1'(53) ^ 'B'(1) = 52 -> '0'. Odd: 'c'(28) ^ 'g'(32) = 60 -> '8'.
    let p = Packet::new(Address::Defender, Address::Computer, [0x06]);
    assert_eq!(p.encode(), "1cBg08");
    assert_eq!(p.to_line(), b"1cBg08\r\n");
    // Its acknowledgement from the robot: target c, the packet's checksum.
    assert_eq!(p.ack().to_string(), "c$08");

    // STRAIT -200 to the attacker: 02 38 ff -> 000000|100011|100011|111111 -> "Ajj/".
    // Even: '2'(54) ^ 'A'(0) ^ 'j'(35) = 21 -> 'V'. Odd: 'c'(28) ^ 'j'(35) ^ '/'(63) = 0 -> 'A'.
    assert_eq!(
        Packet::new(Address::Attacker, Address::Computer, [0x02, 0x38, 0xff]).encode(),
        "2cAjj/VA"
    );

    // A debug message "hi" from the defender: "aGk".
    // Even: 'd'(29) ^ 'a'(26) ^ 'k'(36) = 35 -> 'j'. Odd: '1'(53) ^ 'G'(6) = 51 -> 'z'.
    let debug = data("d1aGkjz");
    assert_eq!(
        (debug.target, debug.source),
        (Address::Debug, Address::Defender)
    );
    assert_eq!(debug.text(), "hi");
    assert_eq!(
        Packet::message(Address::Error, Address::Attacker, "overflow").encode(),
        "e2b3ZlcmZsb3ceZ"
    );

    // The issue's whole example sequence.
    let seq = text::parse(
        "GRABBER_OPEN; STRAIT -200; SPIN 5400; KICK 100; WAIT 250; BRAKE 100; GRABBER_CLOSE",
    )
    .unwrap();
    assert_eq!(
        report::hex(&abi::encode(&seq)),
        "060238ff03181504640000fa0001640007"
    );
    assert_eq!(
        Packet::new(Address::Defender, Address::Computer, abi::encode(&seq)).encode(),
        "1cBgI4/wMYFQRkAAD6AAFkAAcBG"
    );
    // SPIN -90deg; KICK 100.
    let seq = text::parse("SPIN -90deg; KICK 100").unwrap();
    assert_eq!(
        Packet::new(Address::Defender, Address::Computer, abi::encode(&seq)).encode(),
        "1cA+jqBGQAHO"
    );
}

#[test]
fn acks_decode() {
    assert_eq!(
        decode(b"c$08"),
        Ok(Message::Ack(Ack {
            target: Address::Computer,
            checksum: Checksum(*b"08")
        }))
    );
}

#[test]
fn corrupted_lines_are_rejected_with_reasons() {
    let cases: [(&[u8], &str); 9] = [
        (b"1cBg09", "bad checksum"),
        (b"1cBg0", "too short"),
        (b"1c", "too short"),
        (b"1c!g08", "bad character '!' at offset 2"),
        (b"1cBg08\r", "bad character 0x0d at offset 6"),
        (b"xcBg08", "unknown address 'x' at offset 0"),
        (b"c$0", "bad acknowledgement"),
        (b"1cB=08", "bad character '='"),
        (b"1cAAAAA08", "bad base64 length"),
    ];
    for (line, reason) in cases {
        let err = decode(line).unwrap_err().to_string();
        assert!(
            err.contains(reason),
            "{:?}: {err}",
            String::from_utf8_lossy(line)
        );
    }
    // A valid packet whose payload is not instructions: unknown opcode, truncated argument.
    assert!(report::describe(b"2cBgL/AA8D").is_ok());
    let bad_op = Packet::new(Address::Defender, Address::Computer, [0x06, 0x0b]).encode();
    assert!(
        report::describe(bad_op.as_bytes())
            .unwrap_err()
            .to_string()
            .contains("unknown opcode 0x0b at offset 1")
    );
    let short = Packet::new(Address::Defender, Address::Computer, [0x02, 0x01]).encode();
    assert!(
        report::describe(short.as_bytes())
            .unwrap_err()
            .to_string()
            .contains("truncated argument")
    );
}

fn any_address() -> impl Strategy<Value = Address> {
    prop::sample::select(Address::ALL.to_vec())
}

fn any_device() -> impl Strategy<Value = Address> {
    prop::sample::select(vec![
        Address::Defender,
        Address::Attacker,
        Address::Computer,
    ])
}

fn any_instruction() -> impl Strategy<Value = Instruction> {
    prop_oneof![
        any::<u16>().prop_map(Instruction::Wait),
        any::<u16>().prop_map(Instruction::Brake),
        any::<i16>().prop_map(Instruction::Strait),
        any::<i16>().prop_map(Instruction::Spin),
        any::<u16>().prop_map(Instruction::Kick),
        Just(Instruction::GrabberOpen),
        Just(Instruction::GrabberClose),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn encode_then_decode_is_identity(
        target in any_address(),
        source in any_device(),
        payload in prop::collection::vec(any::<u8>(), 1..=60),
    ) {
        let packet = Packet::new(target, source, payload);
        let line = packet.encode();
        prop_assert_eq!(decode(line.as_bytes()), Ok(Message::Data(packet.clone())));
        // Through the line splitter too, as bytes arrive from a serial port.
        let frames: Vec<_> = LineSplitter::<256>::default().push_all(&packet.to_line()).collect();
        prop_assert_eq!(frames, vec![Frame::Line(heapless::Vec::from_slice(line.as_bytes()).unwrap())]);
    }

    #[test]
    fn every_single_character_substitution_is_rejected(
        target in any_address(),
        source in any_device(),
        payload in prop::collection::vec(any::<u8>(), 1..=60),
    ) {
        let line = Packet::new(target, source, payload).encode().into_bytes();
        for i in 0..line.len() {
            for byte in 0..=255u8 {
                if byte == line[i] {
                    continue;
                }
                let mut bad = line.clone();
                bad[i] = byte;
                prop_assert!(decode(&bad).is_err(), "{:?} accepted", String::from_utf8_lossy(&bad));
            }
        }
    }

    #[test]
    fn decoding_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let _ = decode(&bytes);
        let _ = report::describe(&bytes);
        let _ = abi::decode(&bytes);
        if let Ok(s) = std::str::from_utf8(&bytes) {
            let _ = text::parse(s);
            let _ = report::parse_hex(s);
        }
    }

    #[test]
    fn text_parse_never_panics(s in "\\PC{0,80}") {
        let _ = text::parse(&s);
    }

    #[test]
    fn line_splitter_never_panics_and_stays_bounded(
        chunks in prop::collection::vec(prop::collection::vec(any::<u8>(), 0..300), 0..20),
        max in 1usize..100,
    ) {
        let mut splitter = LineSplitter::<100>::with_max(max);
        for chunk in &chunks {
            for frame in splitter.push_all(chunk) {
                if let Frame::Line(line) = frame {
                    prop_assert!(!line.is_empty() && line.len() <= max);
                    prop_assert!(!line.contains(&b'\n'));
                }
            }
            prop_assert!(splitter.pending() <= chunks.iter().map(Vec::len).sum::<usize>());
        }
    }

    #[test]
    fn lines_survive_garbage_between_them(
        garbage in prop::collection::vec(any::<u8>().prop_filter("no newline", |b| *b != b'\n'), 0..400),
        payload in prop::collection::vec(any::<u8>(), 1..=42),
    ) {
        let packet = Packet::new(Address::Defender, Address::Computer, payload);
        let mut stream = garbage.clone();
        stream.push(b'\n');
        stream.extend(packet.to_line());
        let frames: Vec<_> = LineSplitter::<60>::default().push_all(&stream).collect();
        let last = frames.last().cloned();
        let expected = heapless::Vec::from_slice(packet.encode().as_bytes()).unwrap();
        prop_assert_eq!(last, Some(Frame::Line(expected)));
    }

    #[test]
    fn instructions_round_trip_through_bytes_and_text(
        seq in prop::collection::vec(any_instruction(), 1..20),
    ) {
        prop_assert_eq!(abi::decode(&abi::encode(&seq)), Ok(seq.clone()));
        prop_assert_eq!(text::parse(&text::format(&seq)), Ok(seq));
    }
}
