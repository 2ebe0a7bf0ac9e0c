//! Blobs of a raw frame's colour classes: run-length encoding and a union-find over the runs (ssl-vision's CMVision).
//!
//! Each class is run-length encoded row by row as the pixels go through
//! the colour table; runs of a class that touch (8-connected) across two
//! rows are joined with a union-find whose roots are the smallest run
//! index, so one pass over the runs gives each blob its area, centroid,
//! extent and whether it holds a pixel of its strict range (the corner
//! dots' hysteresis).

use super::classify::{COLOURS, ColourTable, Spans, bit};
use super::render::Marker;

/// A blob of one colour class in the raw frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RawBlob {
    /// Its colour.
    pub colour: Marker,
    /// Pixels.
    pub area: u32,
    /// Centroid, raw pixels (the mean of its pixels' coordinates).
    pub at: glam::DVec2,
    /// The farthest pixel from the centroid, pixels, plus half a pixel:
    /// the radius of a circle round it.
    pub radius: f64,
    /// Whether it holds a pixel of its colour's strict range.
    pub strong: bool,
}

/// A run of one class in one row, `to` exclusive.
#[derive(Debug, Clone, Copy)]
struct Run {
    y: u32,
    from: u32,
    to: u32,
    strong: bool,
    parent: u32,
}

/// Runs and the union-find over them, reused between frames.
#[derive(Default)]
pub struct Blobs {
    runs: [Vec<Run>; 5],
    open: [Option<(u32, bool)>; 5],
}

/// The bit a colour's blob is made of: the relaxed range for the corner
/// colours, the strict one for the rest.
const COMPONENT: [u8; 5] = [1, 2, 4, 32, 64];

fn root(runs: &mut [Run], mut i: u32) -> u32 {
    while runs[i as usize].parent != i {
        let p = runs[i as usize].parent;
        runs[i as usize].parent = runs[p as usize].parent;
        i = p;
    }
    i
}

impl Blobs {
    /// Classify a BGR frame's pixels inside `spans` and return every blob.
    /// `frame` holds `width` pixels a row, 3 bytes each.
    pub fn find(
        &mut self,
        frame: &[u8],
        width: usize,
        spans: &Spans,
        table: &ColourTable,
    ) -> Vec<RawBlob> {
        for r in &mut self.runs {
            r.clear();
        }
        // Each colour's runs of the row before, as an index range.
        let mut previous = [(0usize, 0usize); 5];
        let mut current_row = u32::MAX;
        let mut row_start = [0usize; 5];
        for &(y, from, to) in &spans.0 {
            if y != current_row {
                if current_row != u32::MAX {
                    self.join_rows(&mut previous, &mut row_start, current_row);
                }
                current_row = y;
            }
            let row = &frame
                [(y as usize * width + from as usize) * 3..(y as usize * width + to as usize) * 3];
            self.scan(row, y, from, table);
        }
        if current_row != u32::MAX {
            self.join_rows(&mut previous, &mut row_start, current_row);
        }
        self.collect()
    }

    /// Runs of one span.
    fn scan(&mut self, row: &[u8], y: u32, from: u32, table: &ColourTable) {
        let mut last = 0u8;
        let (pixels, _) = row.as_chunks::<3>();
        for (i, &[b, g, r]) in pixels.iter().enumerate() {
            let c = table.of(b, g, r);
            if c == last {
                if c & (8 | 16) != 0 {
                    self.mark_strong(c);
                }
                continue;
            }
            let x = from + i as u32;
            self.change(last, c, x, y);
            last = c;
        }
        self.change(last, 0, from + (row.len() / 3) as u32, y);
    }

    #[inline]
    fn mark_strong(&mut self, c: u8) {
        // Green and pink: their strict bits mark the open relaxed run.
        for (open, colour) in self.open.iter_mut().zip(COLOURS).skip(3) {
            if c & bit(colour) != 0
                && let Some((_, strong)) = open
            {
                *strong = true;
            }
        }
    }

    /// The classes change from `was` to `now` at pixel `x` of row `y`.
    fn change(&mut self, was: u8, now: u8, x: u32, y: u32) {
        for (k, component) in COMPONENT.into_iter().enumerate() {
            let (a, b) = (was & component != 0, now & component != 0);
            if a && !b {
                if let Some((from, strong)) = self.open[k].take() {
                    let i = self.runs[k].len() as u32;
                    self.runs[k].push(Run {
                        y,
                        from,
                        to: x,
                        strong,
                        parent: i,
                    });
                }
            } else if b && !a {
                self.open[k] = Some((x, false));
            }
        }
        self.mark_strong(now);
    }

    /// Join the runs of row `y` with those of the row before (8-connected),
    /// then make row `y` the row before.
    fn join_rows(
        &mut self,
        previous: &mut [(usize, usize); 5],
        row_start: &mut [usize; 5],
        y: u32,
    ) {
        for k in 0..5 {
            let runs = &mut self.runs[k];
            let here = (row_start[k], runs.len());
            let (p0, p1) = previous[k];
            let touching_rows = p1 > p0 && runs[p0].y + 1 == y;
            if touching_rows {
                let (mut i, mut j) = (p0, here.0);
                while i < p1 && j < here.1 {
                    let (a, b) = (runs[i], runs[j]);
                    if a.from <= b.to && b.from <= a.to {
                        let (ra, rb) = (root(runs, i as u32), root(runs, j as u32));
                        if ra != rb {
                            let (lo, hi) = (ra.min(rb), ra.max(rb));
                            runs[hi as usize].parent = lo;
                        }
                    }
                    if a.to < b.to {
                        i += 1;
                    } else {
                        j += 1;
                    }
                }
            }
            previous[k] = here;
            row_start[k] = runs.len();
        }
    }

    /// Each root's blob.
    fn collect(&mut self) -> Vec<RawBlob> {
        let mut out = Vec::new();
        for (k, runs) in self.runs.iter_mut().enumerate() {
            let n = runs.len();
            let roots: Vec<usize> = (0..n).map(|i| root(runs, i as u32) as usize).collect();
            // Per root: area, sum of x, sum of y, strong.
            let mut sums = vec![(0u64, 0f64, 0f64, false); n];
            for (run, &r) in runs.iter().zip(&roots) {
                let len = u64::from(run.to - run.from);
                let s = &mut sums[r];
                s.0 += len;
                s.1 += (f64::from(run.from) + f64::from(run.to - 1)) * len as f64 / 2.0;
                s.2 += f64::from(run.y) * len as f64;
                s.3 |= run.strong;
            }
            let centre = |r: usize| {
                let (area, sx, sy, _) = sums[r];
                glam::DVec2::new(sx / area as f64, sy / area as f64)
            };
            // The farthest pixel of each blob is an end of one of its runs.
            let mut far = vec![0f64; n];
            for (run, &r) in runs.iter().zip(&roots) {
                let c = centre(r);
                for x in [run.from, run.to - 1] {
                    let d = glam::DVec2::new(f64::from(x), f64::from(run.y)).distance_squared(c);
                    far[r] = far[r].max(d);
                }
            }
            for (i, &r) in roots.iter().enumerate() {
                if r != i {
                    continue;
                }
                out.push(RawBlob {
                    colour: COLOURS[k],
                    area: sums[i].0 as u32,
                    at: centre(i),
                    radius: far[i].sqrt() + 0.5,
                    strong: sums[i].3 || k < 3,
                });
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vision::classify::testing::{convert, ranges_of, table};
    use glam::DVec2;
    use opencv::imgproc;

    /// A frame `w` pixels wide with the given pixels painted.
    fn frame(w: usize, h: usize, paint: &[((usize, usize), [u8; 3])]) -> Vec<u8> {
        let mut f = vec![0u8; w * h * 3];
        for &((x, y), bgr) in paint {
            f[(y * w + x) * 3..][..3].copy_from_slice(&bgr);
        }
        f
    }

    const RED: [u8; 3] = [30, 30, 230];

    #[test]
    fn touching_pixels_diagonally_too_make_one_blob_and_others_their_own() {
        let (w, h) = (12, 8);
        let mut paint = vec![];
        // A 3x3 square at (1..4, 1..4), a pixel touching its corner at
        // (4, 4), and a separate 2x1 blob at (9..11, 6).
        for y in 1..4 {
            for x in 1..4 {
                paint.push(((x, y), RED));
            }
        }
        paint.push(((4, 4), RED));
        paint.push(((9, 6), RED));
        paint.push(((10, 6), RED));
        let f = frame(w, h, &paint);
        let spans = Spans(vec![]).with_all(w as u32, h as u32);
        let mut blobs = Blobs::default();
        let mut found = blobs.find(&f, w, &spans, table(0));
        found.sort_by_key(|b| std::cmp::Reverse(b.area));
        assert_eq!(found.len(), 2, "{found:?}");
        assert_eq!(found[0].area, 10);
        let c = (DVec2::new(2.0, 2.0) * 9.0 + DVec2::new(4.0, 4.0)) / 10.0;
        assert!(found[0].at.distance(c) < 1e-9, "{:?}", found[0].at);
        assert_eq!(found[1].area, 2);
        assert!(found[1].at.distance(DVec2::new(9.5, 6.0)) < 1e-9);
        assert!(
            (found[1].radius - 1.0).abs() < 1e-9,
            "half a pixel out and half a pixel"
        );
        // The crop: with only the left half, the right blob is not seen.
        let left = Spans((0..h as u32).map(|y| (y, 0, 6)).collect());
        assert_eq!(blobs.find(&f, w, &left, table(0)).len(), 1);
    }

    #[test]
    fn a_corner_dot_needs_a_pixel_of_its_strict_range() {
        let ranges = ranges_of(0);
        let green = ranges
            .iter()
            .find(|(c, _)| *c == Marker::Green)
            .expect("green")
            .1;
        let ((h0, s0, v0), _) = green;
        // Green of the relaxed range only, and of the strict one.
        let bgr_of = |v: u16| {
            convert(
                [(h0 + 5) as u8, (s0 + 40).min(255) as u8, v as u8],
                imgproc::COLOR_HSV2BGR,
            )
        };
        let weak = bgr_of(v0 - 5);
        let strong = bgr_of(v0 + 60);
        assert_eq!(
            table(0).of(weak[0], weak[1], weak[2]) & 40,
            32,
            "relaxed only"
        );
        assert_eq!(
            table(0).of(strong[0], strong[1], strong[2]) & 40,
            40,
            "both"
        );
        let (w, h) = (10, 3);
        let spans = Spans(vec![]).with_all(w as u32, h as u32);
        let mut blobs = Blobs::default();
        let greens = |f: &[u8], blobs: &mut Blobs| -> Vec<RawBlob> {
            blobs
                .find(f, w, &spans, table(0))
                .into_iter()
                .filter(|b| b.colour == Marker::Green)
                .collect()
        };
        let faint = frame(w, h, &[((1, 1), weak), ((2, 1), weak)]);
        let found = greens(&faint, &mut blobs);
        assert_eq!(found.len(), 1);
        assert!(!found[0].strong);
        let lit = frame(w, h, &[((1, 1), weak), ((2, 1), strong), ((3, 1), weak)]);
        let found = greens(&lit, &mut blobs);
        assert_eq!((found.len(), found[0].area, found[0].strong), (1, 3, true));
    }
}
