//! The colour table from a raw frame's pixels to their colour classes, and the pitch crop as row spans (after ssl-vision).
//!
//! The 2016 pipeline undistorted and blurred the whole frame, converted it
//! to HSV and thresholded it five times. ssl-vision shows the cheaper way,
//! which this module follows:
//! - [`ColourTable`] compiles the HSV ranges into one table from a BGR
//!   pixel to its colour classes. It is built by running OpenCV's own
//!   BGR-to-HSV conversion on every one of the 2^24 colours, so a class
//!   is exactly what the HSV ranges say, red's hue wrap included;
//! - [`Spans`] is the pitch crop as a list of row spans, so pixels off the
//!   pitch are never read;
//! - the `blobs` module classifies the spans' pixels through the table
//!   and joins them into blobs.
//!
//! Only blob centres are then corrected for the lens (the pipeline's job).

use std::sync::{Arc, Mutex, Weak};

use opencv::core::{self, Mat, Point, Scalar, Vector};
use opencv::imgproc;
use opencv::prelude::*;

use super::VisionError;
use super::render::Marker;
use crate::world::pitch::HsvRange;

/// The colours a blob can have, in the order of their class bits.
pub const COLOURS: [Marker; 5] = [
    Marker::Red,
    Marker::Yellow,
    Marker::Blue,
    Marker::Green,
    Marker::Pink,
];

/// A pitch's five HSV ranges by colour.
pub fn ranges(pitch: &crate::world::Pitch) -> [(Marker, HsvRange); 5] {
    let h = pitch.spec.hsv;
    [
        (Marker::Red, h.red),
        (Marker::Yellow, h.yellow),
        (Marker::Blue, h.blue),
        (Marker::Green, h.green),
        (Marker::Pink, h.pink),
    ]
}

/// The class bit of a colour's strict range.
pub fn bit(colour: Marker) -> u8 {
    match colour {
        Marker::Red => 1,
        Marker::Yellow => 2,
        Marker::Blue => 4,
        Marker::Green => 8,
        Marker::Pink => 16,
    }
}

/// The bit of the corner colours' relaxed range (V minimum scaled by the
/// hysteresis): green 32, pink 64.
fn weak_bit(colour: Marker) -> u8 {
    match colour {
        Marker::Green => 32,
        Marker::Pink => 64,
        other => bit(other),
    }
}

/// Per channel (H, S, V), entry `x` has the bit of every colour whose range
/// admits `x` in that channel (red's hue wraps past 180).
pub fn channel_tables(ranges: &[(Marker, HsvRange)], bit: fn(Marker) -> u8) -> [[u8; 256]; 3] {
    let mut tables = [[0u8; 256]; 3];
    for &(colour, ((h0, s0, v0), (h1, s1, v1))) in ranges {
        for x in 0..256u16 {
            let hue =
                (h0..=h1).contains(&x) || (h1 > 180 && x + 180 <= h1 && x + 180 >= h0.max(180));
            let lows = [hue, (s0..=s1).contains(&x), (v0..=v1).contains(&x)];
            for (t, ok) in tables.iter_mut().zip(lows) {
                if ok {
                    t[usize::from(x)] |= bit(colour);
                }
            }
        }
    }
    tables
}

/// Each pixel of an HSV image through channel tables: the bits of every
/// colour whose range admits it (the three channels' lookups ANDed).
pub fn classes_of_hsv(hsv: &Mat, tables: &[[u8; 256]; 3]) -> Result<Mat, VisionError> {
    let mut channels: Vector<Mat> = Vector::new();
    core::split(hsv, &mut channels)?;
    let mut out = Mat::default();
    for (k, t) in tables.iter().enumerate() {
        let mut looked = Mat::default();
        core::lut(&channels.get(k)?, &Mat::from_slice(t)?, &mut looked)?;
        out = if k == 0 {
            looked
        } else {
            let mut both = Mat::default();
            core::bitwise_and(&out, &looked, &mut both, &core::no_array())?;
            both
        };
    }
    Ok(out)
}

/// An array of zeros on the heap (too big for the stack).
fn zeroed<const N: usize>() -> Box<[u8; N]> {
    match vec![0u8; N].into_boxed_slice().try_into() {
        Ok(array) => array,
        // A boxed slice of N bytes is a boxed [u8; N].
        Err(_) => unreachable!("a slice of {N} bytes"),
    }
}

/// Every BGR colour's classes: bits 1-16 the strict ranges of red, yellow,
/// blue, green and pink, bits 32 and 64 the relaxed ranges of green and
/// pink. 16 MiB, indexed by `b << 16 | g << 8 | r`, behind a coarse table
/// of 8 x 8 x 8 colour cells (32 KiB, so it stays in the first-level
/// cache): a cell whose colours all have the same classes holds them, the
/// rest `MIXED`, which sends the lookup on to the full table. Most of a
/// frame is the pitch, in cells of no class, and never reaches the big one.
pub struct ColourTable {
    // Boxed arrays, so that an index made of the pixel's bits needs no
    // bounds check.
    coarse: Box<[u8; 1 << 18]>,
    classes: Box<[u8; 1 << 24]>,
}

/// A coarse cell whose colours differ in their classes.
const MIXED: u8 = 0x80;

/// A colour's coarse cell.
#[inline]
fn cell(b: u8, g: u8, r: u8) -> usize {
    usize::from(b >> 2) << 12 | usize::from(g >> 2) << 6 | usize::from(r >> 2)
}

impl ColourTable {
    /// Compile the five HSV ranges, with the corner colours' V minimum
    /// scaled by `hysteresis` for their relaxed range.
    pub fn new(ranges: &[(Marker, HsvRange)], hysteresis: f64) -> Result<ColourTable, VisionError> {
        let strict = channel_tables(ranges, bit);
        let f = hysteresis.clamp(0.0, 1.0);
        let relax = |x: u16| (f64::from(x) * f).floor() as u16;
        let weak: Vec<(Marker, HsvRange)> = ranges
            .iter()
            .filter(|(c, _)| matches!(c, Marker::Green | Marker::Pink))
            .map(|&(c, ((h0, s0, v0), hi))| (c, ((h0, s0, relax(v0)), hi)))
            .collect();
        let weak = channel_tables(&weak, weak_bit);
        // Every colour once, as a 4096 x 4096 image (pixel i is b = i >> 16,
        // g = i >> 8, r = i, each a byte), through OpenCV's HSV and the
        // channel tables: OpenCV's own loops, quick in a debug build too.
        let ramp = |n: i32, of: &dyn Fn(i32) -> u8| -> Result<Vec<u8>, VisionError> {
            Ok((0..n).map(of).collect())
        };
        let b = Mat::from_slice(&ramp(4096, &|row| (row >> 4) as u8)?)?
            .reshape(1, 4096)?
            .try_clone()?;
        let g = Mat::from_slice(&ramp(16 * 4096, &|k| {
            (((k / 4096) & 15) << 4 | (k % 4096) >> 8) as u8
        })?)?
        .reshape(1, 16)?
        .try_clone()?;
        let r = Mat::from_slice(&ramp(4096, &|col| col as u8)?)?.try_clone()?;
        let mut planes: Vector<Mat> = Vector::new();
        for (m, rows, cols) in [(&b, 1, 4096), (&g, 256, 1), (&r, 4096, 1)] {
            planes.push(core::repeat(m, rows, cols)?);
        }
        let mut bgr = Mat::default();
        core::merge(&planes, &mut bgr)?;
        let mut hsv = Mat::default();
        imgproc::cvt_color(&bgr, &mut hsv, imgproc::COLOR_BGR2HSV, 0)?;
        let mut all = Mat::default();
        core::bitwise_or(
            &classes_of_hsv(&hsv, &strict)?,
            &classes_of_hsv(&hsv, &weak)?,
            &mut all,
            &core::no_array(),
        )?;
        let mut classes = zeroed::<{ 1 << 24 }>();
        classes.copy_from_slice(all.data_bytes()?);
        // A coarse cell is the 64 colours of the same top six bits each.
        let mut coarse = zeroed::<{ 1 << 18 }>();
        let mut mixed = vec![false; 1 << 18];
        let mut first = vec![true; 1 << 18];
        for (i, &c) in classes.iter().enumerate() {
            let k = cell((i >> 16) as u8, (i >> 8) as u8, i as u8);
            if first[k] {
                first[k] = false;
                coarse[k] = c;
            } else if coarse[k] != c {
                mixed[k] = true;
            }
        }
        for (c, m) in coarse.iter_mut().zip(mixed) {
            if m {
                *c = MIXED;
            }
        }
        Ok(ColourTable { coarse, classes })
    }

    /// The table of these ranges, shared with every pipeline that uses
    /// the same ones while any of them lives (a simulated team per match,
    /// the live pipeline and its preview need one 16 MiB table, not one
    /// each).
    pub fn shared(
        ranges: &[(Marker, HsvRange)],
        hysteresis: f64,
    ) -> Result<Arc<ColourTable>, VisionError> {
        type Key = (Vec<(Marker, HsvRange)>, u64);
        static TABLES: Mutex<Vec<(Key, Weak<ColourTable>)>> = Mutex::new(Vec::new());
        let key = (ranges.to_vec(), hysteresis.to_bits());
        // A poisoned lock only means another build panicked: the list is whole.
        let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
        tables.retain(|(_, t)| t.strong_count() > 0);
        if let Some(t) = tables
            .iter()
            .find(|(k, _)| *k == key)
            .and_then(|(_, t)| t.upgrade())
        {
            return Ok(t);
        }
        let table = Arc::new(ColourTable::new(ranges, hysteresis)?);
        tables.push((key, Arc::downgrade(&table)));
        Ok(table)
    }

    /// The classes of one BGR pixel.
    #[inline]
    pub fn of(&self, b: u8, g: u8, r: u8) -> u8 {
        let c = self.coarse[cell(b, g, r)];
        if c != MIXED {
            return c;
        }
        self.classes[usize::from(b) << 16 | usize::from(g) << 8 | usize::from(r)]
    }
}

/// A polygon filled (255) on a black `width` x `height` mask.
pub fn crop_mask(polygon: &[(f64, f64)], width: i32, height: i32) -> Result<Mat, VisionError> {
    let mut mask = Mat::new_rows_cols_with_default(height, width, core::CV_8UC1, Scalar::all(0.0))?;
    let points: Vector<Point> = polygon
        .iter()
        .map(|&(x, y)| Point::new(x.round() as i32, y.round() as i32))
        .collect();
    imgproc::fill_poly(
        &mut mask,
        &Vector::<Vector<Point>>::from_iter([points]),
        Scalar::all(255.0),
        imgproc::LINE_8,
        0,
        Point::new(0, 0),
    )?;
    Ok(mask)
}

/// The pitch crop as spans of pixels, row by row: `(row, from, to)`, `to`
/// exclusive.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Spans(pub Vec<(u32, u32, u32)>);

impl Spans {
    /// The spans of a polygon filled on an image of `width` x `height`.
    pub fn of_polygon(
        polygon: &[(f64, f64)],
        width: i32,
        height: i32,
    ) -> Result<Spans, VisionError> {
        let mask = crop_mask(polygon, width, height)?;
        Ok(Spans::of_mask(mask.data_bytes()?, width as usize))
    }

    /// Every pixel of a `width` x `height` frame.
    pub fn with_all(mut self, width: u32, height: u32) -> Spans {
        self.0 = (0..height).map(|y| (y, 0, width)).collect();
        self
    }

    /// The runs of non-zero pixels of a mask, `width` pixels a row.
    pub fn of_mask(mask: &[u8], width: usize) -> Spans {
        let mut spans = Vec::new();
        for (y, row) in mask.chunks_exact(width.max(1)).enumerate() {
            let mut x = 0;
            while x < row.len() {
                if row[x] == 0 {
                    x += 1;
                    continue;
                }
                let from = x;
                while x < row.len() && row[x] != 0 {
                    x += 1;
                }
                spans.push((y as u32, from as u32, x as u32));
            }
        }
        Spans(spans)
    }
}

/// What the tests of the table and of the blobs share.
#[cfg(test)]
pub(crate) mod testing {
    use super::*;
    use crate::world::Pitch;
    use std::sync::OnceLock;

    pub(crate) fn ranges_of(pitch: usize) -> Vec<(Marker, HsvRange)> {
        ranges(&Pitch::built_in(pitch as u8).expect("pitch")).to_vec()
    }

    /// Pitch 0's table (red's hue wraps: 177 to 192) and pitch 1's.
    pub(crate) fn table(pitch: usize) -> &'static ColourTable {
        static TABLES: OnceLock<[ColourTable; 2]> = OnceLock::new();
        &TABLES
            .get_or_init(|| [0, 1].map(|p| ColourTable::new(&ranges_of(p), 0.85).expect("table")))
            [pitch]
    }

    /// One pixel through OpenCV's colour conversion `code`.
    pub(crate) fn convert(px: [u8; 3], code: i32) -> [u8; 3] {
        let m = Mat::from_slice(&px).expect("mat");
        let m = m.reshape(3, 1).expect("reshape");
        let mut out = Mat::default();
        imgproc::cvt_color(&m, &mut out, code, 0).expect("convert");
        let d = out.data_bytes().expect("bytes");
        [d[0], d[1], d[2]]
    }
}

#[cfg(test)]
mod tests {
    use super::testing::{convert, ranges_of, table};
    use super::*;
    use proptest::prelude::*;

    /// OpenCV's HSV of one BGR pixel.
    fn hsv(b: u8, g: u8, r: u8) -> (u16, u16, u16) {
        let [h, s, v] = convert([b, g, r], imgproc::COLOR_BGR2HSV);
        (u16::from(h), u16::from(s), u16::from(v))
    }

    /// The pitch file's rule, written out: H, S and V within the range,
    /// a hue range past 180 going on from 0.
    fn admits(((h0, s0, v0), (h1, s1, v1)): HsvRange, (h, s, v): (u16, u16, u16)) -> bool {
        let hue = (h0..=h1).contains(&h) || (h1 > 180 && (h0..=h1).contains(&(h + 180)));
        hue && (s0..=s1).contains(&s) && (v0..=v1).contains(&v)
    }

    fn expected(ranges: &[(Marker, HsvRange)], px: (u16, u16, u16)) -> u8 {
        let mut bits = 0;
        for &(colour, range) in ranges {
            if admits(range, px) {
                bits |= bit(colour);
            }
            let ((h0, s0, v0), hi) = range;
            let relaxed = ((h0, s0, (f64::from(v0) * 0.85).floor() as u16), hi);
            if matches!(colour, Marker::Green | Marker::Pink) && admits(relaxed, px) {
                bits |= weak_bit(colour);
            }
        }
        bits
    }

    proptest! {
        #[test]
        fn the_table_agrees_with_the_hsv_ranges_on_any_pixel(b: u8, g: u8, r: u8, pitch in 0usize..2) {
            let px = hsv(b, g, r);
            prop_assert_eq!(table(pitch).of(b, g, r), expected(&ranges_of(pitch), px), "{:?}", px);
        }

        #[test]
        fn the_table_agrees_near_every_range(k in 0usize..5, dh in -3i32..4, ds in -3i32..4, dv in -3i32..4, low: bool, pitch in 0usize..2) {
            // A colour on the edge of a range: its corner, give or take.
            let ranges = ranges_of(pitch);
            let ((h0, s0, v0), (h1, s1, v1)) = ranges[k].1;
            let (h, s, v) = if low { (h0, s0, v0) } else { (h1, s1, v1) };
            let clamp = |x: i32, hi: i32| x.clamp(0, hi) as u8;
            let hsv_px = [clamp(i32::from(h % 180) + dh, 179), clamp(i32::from(s) + ds, 255), clamp(i32::from(v) + dv, 255)];
            let [b, g, r] = convert(hsv_px, imgproc::COLOR_HSV2BGR);
            prop_assert_eq!(table(pitch).of(b, g, r), expected(&ranges, hsv(b, g, r)));
        }
    }

    #[test]
    fn red_wraps_past_the_hue_of_180() {
        // Pure red is hue 0, inside 177 to 192 once it wraps.
        assert_eq!(
            table(0).of(30, 30, 230) & bit(Marker::Red),
            bit(Marker::Red)
        );
        assert_eq!(
            table(0).of(230, 30, 30) & bit(Marker::Red),
            0,
            "blue is not red"
        );
    }

    #[test]
    fn the_crop_is_a_span_per_row_run() {
        let mask = [0, 255, 255, 0, 255, 0, 0, 0, 255, 255, 255, 255];
        let spans = Spans::of_mask(&mask, 4);
        assert_eq!(spans.0, [(0, 1, 3), (1, 0, 1), (2, 0, 4)]);
        let quad = Spans::of_polygon(&[(2.0, 1.0), (2.0, 3.0), (5.0, 3.0), (5.0, 1.0)], 8, 5)
            .expect("spans");
        assert_eq!(quad.0, [(1, 2, 6), (2, 2, 6), (3, 2, 6)]);
    }
}
