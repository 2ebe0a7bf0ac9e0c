//! Criterion benchmarks of the radio codec: packets encoded and decoded per second.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use tractor_crab::protocol::{Address, Packet, abi, decode, parse, text};

/// A typical planner packet: open, move, turn, kick.
fn typical() -> Packet {
    let instructions = text::parse("GRABBER_OPEN; STRAIT -200; SPIN 5400; KICK 100").unwrap();
    Packet::new(
        Address::Defender,
        Address::Computer,
        abi::encode(&instructions),
    )
}

fn codec(c: &mut Criterion) {
    let packet = typical();
    let line = packet.encode();
    let mut group = c.benchmark_group("packet");
    group.throughput(Throughput::Elements(1));
    group.bench_function("encode", |b| b.iter(|| black_box(&packet).encode()));
    group.bench_function("decode", |b| b.iter(|| decode(black_box(line.as_bytes()))));
    group.bench_function("parse_no_alloc", |b| {
        b.iter(|| {
            let raw = parse(black_box(line.as_bytes())).unwrap();
            let mut buf = [0u8; 64];
            let n = raw.payload_into(&mut buf).unwrap().len();
            abi::iter(&buf[..n]).count()
        })
    });
    group.bench_function("encode_decode_instructions", |b| {
        b.iter(|| {
            let line = black_box(&packet).encode();
            let Ok(tractor_crab::protocol::Message::Data(p)) = decode(line.as_bytes()) else {
                unreachable!("a packet we just encoded decodes")
            };
            abi::decode(&p.payload).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, codec);
criterion_main!(benches);
