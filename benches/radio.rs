//! Criterion benchmark of delivery latency over a pseudo-terminal pair: the
//! PC radio (reader and writer threads) sends a packet, a firmware model on
//! the far end acknowledges it, the time until the ack is read is measured.

use std::io::{Read, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use serialport::SerialPort;
use tractor_crab::comms::{Link, LinkConfig, Radio, RadioEvent, SerialLine};
use tractor_crab::firmware::{Firmware, RobotProfile};
use tractor_crab::protocol::{Address, Instruction};

fn delivery(c: &mut Criterion) {
    let (mut master, slave) = serialport::TTYPort::pair().expect("a pty pair");
    master.set_timeout(Duration::from_millis(1)).unwrap();
    let path = slave.name().unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let robot = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            let mut fw = Firmware::new(Address::Defender, RobotProfile::default());
            let start = Instant::now();
            let mut buf = [0u8; 256];
            while !stop.load(Ordering::Relaxed) {
                if let Ok(n) = master.read(&mut buf) {
                    fw.receive(&buf[..n], start.elapsed().as_millis() as u32);
                }
                while let Some(out) = fw.next_output() {
                    let _ = master.write_all(&out);
                }
                while fw.next_event().is_some() {}
            }
        })
    };
    let line = SerialLine::open(std::path::Path::new(&path)).unwrap();
    let mut radio = Radio::new(
        Link::new(Address::Defender, LinkConfig::default(), 1),
        Box::new(line),
    );
    let start = Instant::now();
    let mut n = 0u16;
    c.bench_function("radio/deliver_over_pty", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                n = n.wrapping_add(1);
                let t0 = Instant::now();
                radio
                    .send(&[Instruction::Wait(n)], start.elapsed())
                    .unwrap();
                'wait: loop {
                    radio.transmit(start.elapsed());
                    for e in radio.ingest(start.elapsed()) {
                        if let RadioEvent::Delivered(_) = e {
                            break 'wait;
                        }
                    }
                    std::hint::spin_loop();
                }
                total += t0.elapsed();
            }
            total
        })
    });
    stop.store(true, Ordering::Relaxed);
    let _ = robot.join();
    drop(slave);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(5));
    targets = delivery
}
criterion_main!(benches);
