//! The command queue and its replacement rule (the spec's section 4.2).
//!
//! New commands replace the queue, with one exception: while the running
//! command is uninterruptible, it and the rest of its uninterruptible run are
//! kept, and the new commands replace from the first interruptible command
//! on. The interruptible NOP after every uninterruptible sequence is what
//! keeps two such sequences apart.

use super::command::Command;

/// The size of the original firmware's command buffer in bytes.
pub const BUFFER_BYTES: usize = 256;

/// The most commands the buffer can hold (a 3-byte command and a 1-byte
/// NOP in turn).
pub const CAPACITY: usize = 128;

/// The new commands would not fit the buffer; the queue is unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Overflow {
    /// Bytes the kept and new commands would take.
    pub needed: usize,
}

/// The running command and the ones waiting after it.
#[derive(Debug, Clone, Default)]
pub struct Queue {
    /// The front is the running command once [`Queue::start_next`] was called.
    items: heapless::Deque<Command, CAPACITY>,
    running: bool,
}

impl Queue {
    /// The running command, if any.
    pub fn running(&self) -> Option<Command> {
        self.running.then(|| self.items.front().copied()).flatten()
    }

    /// Start the next command, returning it; `None` when the queue is empty.
    pub fn start_next(&mut self) -> Option<Command> {
        if self.running {
            self.items.pop_front();
        }
        self.running = !self.items.is_empty();
        self.items.front().copied()
    }

    /// Finish the running command without starting another.
    pub fn finish(&mut self) {
        if self.running {
            self.items.pop_front();
            self.running = false;
        }
    }

    /// All commands, the running one first.
    pub fn iter(&self) -> impl Iterator<Item = &Command> {
        self.items.iter()
    }

    /// The number of commands held, the running one included.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether nothing is running or waiting.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Bytes the commands take in the robot's buffer.
    pub fn bytes(&self) -> usize {
        self.items.iter().map(|c| c.size()).sum()
    }

    /// How many commands survive a replacement: the running command and its
    /// uninterruptible run when it is uninterruptible, else none.
    pub fn kept(&self) -> usize {
        match self.running() {
            Some(c) if c.uninterruptible => {
                self.items.iter().take_while(|c| c.uninterruptible).count()
            }
            _ => 0,
        }
    }

    /// Replace the queue with `new` under the section 4.2 rule. Returns
    /// whether the running command was stopped (so the caller starts the
    /// next one).
    pub fn replace(&mut self, new: &[Command]) -> Result<bool, Overflow> {
        let kept = self.kept();
        let needed = self
            .items
            .iter()
            .take(kept)
            .map(|c| c.size())
            .sum::<usize>()
            + new.iter().map(|c| c.size()).sum::<usize>();
        if needed > BUFFER_BYTES || kept + new.len() > CAPACITY {
            return Err(Overflow { needed });
        }
        while self.items.len() > kept {
            self.items.pop_back();
        }
        for &c in new {
            // Capacity was checked above.
            let _ = self.items.push_back(c);
        }
        let stopped = self.running && kept == 0;
        if stopped {
            self.running = false;
        }
        Ok(stopped)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::command::{Op, compile};
    use crate::profile::RobotProfile;
    use crab_protocol::Instruction;
    use std::string::{String, ToString};
    use std::vec::Vec;

    fn commands(instructions: &[Instruction]) -> Vec<Command> {
        let p = RobotProfile::default();
        instructions.iter().flat_map(|&i| compile(i, &p)).collect()
    }

    fn names(q: &Queue) -> Vec<String> {
        q.iter().map(ToString::to_string).collect()
    }

    #[test]
    fn a_packet_during_a_kick_runs_after_the_sequence() {
        let mut q = Queue::default();
        q.replace(&commands(&[Instruction::Kick(100)])).unwrap();
        q.start_next();
        q.start_next(); // now in the part-way GRABBER_OPEN
        let stopped = q.replace(&commands(&[Instruction::Strait(50)])).unwrap();
        assert!(!stopped);
        assert_eq!(
            names(&q),
            [
                "GRABBER_OPEN 300",
                "KICK 100",
                "GRABBER_OPEN 600",
                "STRAIT 50",
                "BRAKE 200"
            ]
        );
        assert_eq!(q.running().unwrap().op, Op::GrabberOpen(300));
    }

    #[test]
    fn a_packet_during_a_strait_replaces_it() {
        let mut q = Queue::default();
        q.replace(&commands(&[
            Instruction::Strait(500),
            Instruction::Wait(10),
        ]))
        .unwrap();
        q.start_next();
        let stopped = q.replace(&commands(&[Instruction::Spin(5400)])).unwrap();
        assert!(stopped);
        assert_eq!(q.running(), None);
        assert_eq!(names(&q), ["SPIN 5400", "BRAKE 200"]);
    }

    #[test]
    fn two_uninterruptible_sequences_stay_separate() {
        let mut q = Queue::default();
        q.replace(&commands(&[
            Instruction::Kick(100),
            Instruction::GrabberClose,
        ]))
        .unwrap();
        q.start_next();
        q.replace(&commands(&[Instruction::Wait(5)])).unwrap();
        // The kick finishes; the close that had not started is replaced.
        assert_eq!(
            names(&q),
            [
                "GRABBER_FORCE 100",
                "GRABBER_OPEN 300",
                "KICK 100",
                "GRABBER_OPEN 600",
                "WAIT 5"
            ]
        );
    }

    #[test]
    fn a_queued_but_unstarted_sequence_is_replaced() {
        let mut q = Queue::default();
        q.replace(&commands(&[Instruction::Kick(100)])).unwrap();
        q.replace(&commands(&[Instruction::Wait(5)])).unwrap();
        assert_eq!(names(&q), ["WAIT 5"]);
    }

    #[test]
    fn overflow_leaves_the_queue_alone() {
        let mut q = Queue::default();
        q.replace(&commands(&[Instruction::Wait(1)])).unwrap();
        let too_many = commands(&[Instruction::GrabberClose; 20]);
        let err = q.replace(&too_many).unwrap_err();
        assert_eq!(err.needed, 20 * 13);
        assert_eq!(names(&q), ["WAIT 1"]);
        // 19 kicks (247 bytes) fit.
        let fits = commands(&[Instruction::Kick(1); 19]);
        assert_eq!(fits.iter().map(|c| c.size()).sum::<usize>(), 247);
        assert!(q.replace(&fits).is_ok());
        assert_eq!(q.bytes(), 247);
    }

    #[test]
    fn start_next_walks_the_queue() {
        let mut q = Queue::default();
        assert_eq!(q.start_next(), None);
        q.replace(&commands(&[Instruction::GrabberOpen])).unwrap();
        assert_eq!(q.start_next().unwrap().op, Op::GrabberOpen(600));
        assert_eq!(q.start_next().unwrap().op, Op::Nop);
        assert_eq!(q.start_next(), None);
        assert!(q.is_empty());
    }
}
