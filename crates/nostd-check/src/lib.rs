//! Proof that the robot-side crates build without std or a heap: a static library for a board.
//!
//! It drives the firmware through a do-nothing [`Hal`] so that the whole
//! receive, compile, queue and execute path is linked, not just declared.

#![no_std]

use crab_firmware::{Firmware, Hal, RobotProfile};
use crab_protocol::Address;

/// A board with no hardware: what a port replaces with its own pins.
struct Board {
    ms: u32,
}

impl Hal for Board {
    fn now_ms(&self) -> u32 {
        self.ms
    }
    fn encoders(&self) -> [i32; 4] {
        [0; 4]
    }
    fn set_wheels(&mut self, _powers: [i16; 4]) {}
    fn set_grabber(&mut self, _power: i16) {}
    fn set_kicker(&mut self, _on: bool) {}
}

/// One main loop over a few received bytes, as a board's `loop()` would
/// run it; returns the bytes to send back.
#[unsafe(no_mangle)]
pub extern "C" fn crab_loop(byte: u8, ms: u32) -> usize {
    let mut board = Board { ms };
    let mut fw = Firmware::new(Address::Defender, RobotProfile::default());
    fw.receive(&[byte], ms);
    fw.step(&mut board);
    let mut sent = 0;
    while let Some(line) = fw.next_output() {
        sent += line.len();
    }
    sent
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    loop {}
}
