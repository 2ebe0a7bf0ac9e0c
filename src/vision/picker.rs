//! The interactive colour picker: which colour is being sampled, its
//! samples, what each click and key does, and the preview it shows.
//!
//! The operator goes through red, yellow, blue, green and pink in turn,
//! clicking 3x3 samples of each on a still frame, as the original did.
//! Keys: Enter, Space or `n` takes the clicked samples and goes on; `s`
//! skips the colour (its range stays as it is); `u` or Backspace undoes the
//! last click; `b` goes back a colour; `q` finishes early, keeping what was
//! taken; Esc cancels everything. Closing the window cancels too.

use opencv::core::{self, Mat, Point, Scalar};
use opencv::imgproc;
use opencv::prelude::*;

use super::VisionError;
use super::calibrate::colour_range;
use super::pipeline::colour_mask;
use crate::world::pitch::HsvRanges;

/// The colours in the order they are sampled.
pub const COLOURS: [&str; 5] = ["red", "yellow", "blue", "green", "pink"];

/// Height of the help band under the frame, px.
pub const BAND: i32 = 44;

/// One thing the operator did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Input {
    /// A left click at a frame pixel.
    Click(i32, i32),
    /// A key, as `wait_key` gives it (the low byte).
    Key(i32),
}

/// Where the picking stands.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// Sampling the colour with this index into [`COLOURS`].
    Picking(usize),
    /// Finished: the taken samples count.
    Done,
    /// Cancelled: nothing is to be written.
    Cancelled,
}

/// The picker's state.
#[derive(Debug, Clone)]
pub struct Picker {
    state: State,
    samples: [Vec<(i32, i32)>; 5],
    taken: [bool; 5],
    size: (i32, i32),
}

impl Picker {
    /// A picker for a frame of `width` x `height`.
    pub fn new(width: i32, height: i32) -> Picker {
        Picker {
            state: State::Picking(0),
            samples: Default::default(),
            taken: [false; 5],
            size: (width, height),
        }
    }

    /// Where the picking stands.
    pub fn state(&self) -> State {
        self.state
    }

    /// The colour being sampled, if any.
    pub fn colour(&self) -> Option<&'static str> {
        match self.state {
            State::Picking(i) => Some(COLOURS[i]),
            _ => None,
        }
    }

    /// The samples of the colour being sampled.
    pub fn current(&self) -> &[(i32, i32)] {
        match self.state {
            State::Picking(i) => &self.samples[i],
            _ => &[],
        }
    }

    /// Apply one input; returns what to tell the operator, if anything.
    pub fn handle(&mut self, input: Input) -> Option<String> {
        let State::Picking(i) = self.state else {
            return None;
        };
        let colour = COLOURS[i];
        match input {
            Input::Click(x, y) => {
                if x < 1 || y < 1 || x >= self.size.0 - 1 || y >= self.size.1 - 1 {
                    return None;
                }
                self.samples[i].push((x, y));
                let n = self.samples[i].len();
                Some(format!("{colour}: sample {n} at {x},{y}"))
            }
            Input::Key(k) => match u8::try_from(k & 0xff).unwrap_or(0) {
                b'\r' | b'\n' | b' ' | b'n' => {
                    self.taken[i] = !self.samples[i].is_empty();
                    let said = if self.taken[i] {
                        let n = self.samples[i].len();
                        format!("{colour}: took {n} sample{}", if n == 1 { "" } else { "s" })
                    } else {
                        format!("{colour}: no samples, skipped")
                    };
                    Some(said + &self.advance(i + 1))
                }
                b's' => {
                    self.samples[i].clear();
                    self.taken[i] = false;
                    Some(format!("{colour}: skipped") + &self.advance(i + 1))
                }
                b'u' | 8 => self.samples[i].pop().map(|(x, y)| {
                    format!("{colour}: undid {x},{y}, {} left", self.samples[i].len())
                }),
                b'b' if i > 0 => {
                    self.state = State::Picking(i - 1);
                    Some(format!("back to {}", COLOURS[i - 1]))
                }
                b'q' => {
                    self.taken[i] = !self.samples[i].is_empty();
                    self.state = State::Done;
                    Some("finished".into())
                }
                27 => {
                    self.state = State::Cancelled;
                    Some("cancelled".into())
                }
                _ => None,
            },
        }
    }

    /// Go on to colour `next`, or finish; says which.
    fn advance(&mut self, next: usize) -> String {
        if next < COLOURS.len() {
            self.state = State::Picking(next);
            format!("; now {}", COLOURS[next])
        } else {
            self.state = State::Done;
            "; done".into()
        }
    }

    /// The taken samples, as `--sample COLOUR:X,Y` would give them; empty
    /// when cancelled.
    pub fn samples(&self) -> Vec<(String, (i32, i32))> {
        if self.state == State::Cancelled {
            return Vec::new();
        }
        COLOURS
            .iter()
            .zip(&self.samples)
            .zip(self.taken)
            .filter(|(_, taken)| *taken)
            .flat_map(|((c, s), _)| s.iter().map(|p| (c.to_string(), *p)))
            .collect()
    }

    /// The frame with the current colour's mask painted white (from the
    /// clicked samples, or the pitch file's range before any click), the
    /// clicks marked, and a help band under it.
    pub fn preview(&self, frame: &Mat, ranges: &HsvRanges) -> Result<Mat, VisionError> {
        let size = frame.size()?;
        let mut out = Mat::new_rows_cols_with_default(
            size.height + BAND,
            size.width,
            frame.typ(),
            Scalar::all(32.0),
        )?;
        let mut top = Mat::roi_mut(&mut out, core::Rect::new(0, 0, size.width, size.height))?;
        frame.copy_to(&mut top)?;
        let Some(colour) = self.colour() else {
            return Ok(out);
        };
        let range = if self.current().is_empty() {
            ranges.get(colour).unwrap_or_default()
        } else {
            colour_range(frame, self.current())?
        };
        let mask = colour_mask(frame, range)?;
        top.set_to(&Scalar::all(255.0), &mask)?;
        for &(x, y) in self.current() {
            let at = Point::new(x, y);
            imgproc::circle(
                &mut top,
                at,
                5,
                Scalar::new(255.0, 0.0, 255.0, 0.0),
                1,
                imgproc::LINE_AA,
                0,
            )?;
        }
        let lines = [
            format!(
                "{}: click samples ({} so far)  range {range:?}",
                colour.to_uppercase(),
                self.current().len()
            ),
            "Enter: take, go on   s: skip   u: undo   b: back   q: finish   Esc: cancel".into(),
        ];
        for (i, text) in lines.iter().enumerate() {
            imgproc::put_text(
                &mut out,
                text,
                Point::new(6, size.height + 17 + 19 * i as i32),
                imgproc::FONT_HERSHEY_SIMPLEX,
                0.42,
                Scalar::all(230.0),
                1,
                imgproc::LINE_AA,
                false,
            )?;
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(c: u8) -> Input {
        Input::Key(i32::from(c))
    }

    #[test]
    fn goes_through_the_colours_taking_skipping_and_undoing() {
        let mut p = Picker::new(640, 480);
        assert_eq!(p.colour(), Some("red"));
        p.handle(Input::Click(10, 20));
        p.handle(Input::Click(11, 21));
        assert_eq!(
            p.handle(key(b'u')).as_deref(),
            Some("red: undid 11,21, 1 left")
        );
        p.handle(key(b'\r'));
        assert_eq!(p.colour(), Some("yellow"));
        p.handle(Input::Click(30, 40));
        assert_eq!(
            p.handle(key(b's')).as_deref(),
            Some("yellow: skipped; now blue")
        );
        p.handle(key(b'n')); // blue: no samples
        assert_eq!(p.colour(), Some("green"));
        p.handle(Input::Click(50, 60));
        p.handle(key(b'b'));
        assert_eq!(p.colour(), Some("blue"));
        p.handle(key(b'b'));
        assert_eq!(p.colour(), Some("yellow"));
        p.handle(key(b' '));
        p.handle(key(b' '));
        assert_eq!(p.colour(), Some("green"), "blue still had no samples");
        assert_eq!(p.current(), &[(50, 60)], "going back keeps samples");
        p.handle(Input::Click(70, 80));
        p.handle(key(b'\n'));
        p.handle(Input::Click(90, 100));
        p.handle(key(b'n'));
        assert_eq!(p.state(), State::Done);
        assert_eq!(
            p.samples(),
            vec![
                ("red".to_string(), (10, 20)),
                ("green".to_string(), (50, 60)),
                ("green".to_string(), (70, 80)),
                ("pink".to_string(), (90, 100)),
            ]
        );
        assert_eq!(p.handle(Input::Click(5, 5)), None, "done ignores input");
    }

    #[test]
    fn clicks_off_the_frame_are_ignored_and_esc_cancels() {
        let mut p = Picker::new(640, 480);
        assert_eq!(p.handle(Input::Click(100, 480 + 10)), None, "the help band");
        assert_eq!(p.handle(Input::Click(0, 5)), None, "no 3x3 patch there");
        assert_eq!(p.handle(key(b'u')), None, "nothing to undo");
        assert_eq!(p.handle(key(b'x')), None);
        p.handle(Input::Click(100, 100));
        p.handle(key(b'q'));
        assert_eq!(p.samples(), vec![("red".to_string(), (100, 100))]);
        let mut p = Picker::new(640, 480);
        p.handle(Input::Click(100, 100));
        p.handle(key(b'\r'));
        p.handle(Input::Key(27));
        assert_eq!(p.state(), State::Cancelled);
        assert!(p.samples().is_empty());
    }

    #[test]
    fn the_preview_paints_the_range_white_under_a_help_band() {
        // Left half pure green, right half grey.
        let mut frame =
            Mat::new_rows_cols_with_default(40, 40, core::CV_8UC3, Scalar::all(128.0)).unwrap();
        let mut left = Mat::roi_mut(&mut frame, core::Rect::new(0, 0, 20, 40)).unwrap();
        left.set_to(&Scalar::new(0.0, 200.0, 0.0, 0.0), &core::no_array())
            .unwrap();
        let ranges = crate::world::Pitch::built_in(0).unwrap().spec.hsv;
        let mut p = Picker::new(40, 40);
        for _ in 0..3 {
            p.handle(key(b's'));
        }
        assert_eq!(p.colour(), Some("green"));
        p.handle(Input::Click(10, 30));
        let out = p.preview(&frame, &ranges).unwrap();
        assert_eq!((out.cols(), out.rows()), (40, 40 + BAND));
        let px = |x, y| *out.at_2d::<core::Vec3b>(y, x).unwrap();
        assert_eq!(
            px(3, 3),
            core::Vec3b::from([255, 255, 255]),
            "green painted"
        );
        assert_eq!(px(30, 3), core::Vec3b::from([128, 128, 128]), "grey kept");
    }
}
