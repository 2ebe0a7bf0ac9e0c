//! Criterion benchmarks of vision on one 640x480 frame with four plates and a ball: the pipeline (`vision/pipeline_640x480`) beside the 2016 steps through the same OpenCV (`vision/seed_steps`), and the colour table's build.
//!
//! `vision/seed_steps` does what the 2016 system did to every frame
//! (docs/reference-2016.md): undistort the whole frame (`cv::undistort`,
//! which computes its maps each call, as the Python did), Gaussian blur
//! 7x7, crop to the pitch polygon, HSV, `inRange` for each of the five
//! colours (two for red's wrapped hue), and contours of each mask, the
//! five largest each as a rotated rectangle. Both run on one OpenCV
//! thread, on the same frame, in the same run.
//!
//! The frame is also written to `target/vision-bench-frame.png`, so that
//! another implementation of the 2016 steps can be timed on it.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use opencv::core::{self, Mat, Point, Scalar, Size, Vector};
use opencv::{calib3d, imgproc};
use tractor_crab::vision::classify::{ColourTable, crop_mask, ranges};
use tractor_crab::vision::lens::Lens;
use tractor_crab::vision::pipeline::Pipeline;
use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
use tractor_crab::world::{Pitch, PlateColor, TeamColor};

fn frame(pitch: &Pitch) -> Mat {
    let renderer = Renderer::new(pitch, None).unwrap();
    let robots = [
        (TeamColor::Blue, PlateColor::Green, -900.0, 200.0),
        (TeamColor::Blue, PlateColor::Pink, -300.0, -400.0),
        (TeamColor::Yellow, PlateColor::Green, 400.0, 300.0),
        (TeamColor::Yellow, PlateColor::Pink, 900.0, -200.0),
    ]
    .map(|(team, plate, x, y)| DrawnRobot {
        team,
        plate,
        at: DVec2::new(x, y),
        heading: x / 1000.0,
        scale: 1.0,
    });
    renderer
        .render(
            &Drawing {
                ball: Some((DVec2::new(100.0, 50.0), 1.0)),
                robots: robots.to_vec(),
            },
            1,
        )
        .unwrap()
}

/// The 2016 steps on one frame; the number of rectangles kept.
struct SeedSteps {
    camera: Mat,
    distortion: Mat,
    mask: Mat,
    ranges: Vec<(Scalar, Scalar)>,
}

impl SeedSteps {
    fn new(pitch: &Pitch) -> SeedSteps {
        let lens = Lens::of(pitch);
        let size = tractor_crab::vision::lens::frame_size(pitch);
        let mask = crop_mask(&pitch.spec.crop, size.width, size.height).unwrap();
        let mut list = Vec::new();
        for (_, ((h0, s0, v0), (h1, s1, v1))) in ranges(pitch) {
            let s = |h: u16, s: u16, v: u16| Scalar::new(h.into(), s.into(), v.into(), 0.0);
            if h1 > 180 {
                list.push((s(h0, s0, v0), s(180, s1, v1)));
                list.push((s(0, s0, v0), s(h1 - 180, s1, v1)));
            } else {
                list.push((s(h0, s0, v0), s(h1, s1, v1)));
            }
        }
        SeedSteps {
            camera: lens.matrix().unwrap(),
            distortion: lens.coefficients().unwrap(),
            mask,
            ranges: list,
        }
    }

    fn run(&self, frame: &Mat) -> usize {
        let mut undistorted = Mat::default();
        calib3d::undistort(
            frame,
            &mut undistorted,
            &self.camera,
            &self.distortion,
            &self.camera,
        )
        .unwrap();
        let mut blurred = Mat::default();
        imgproc::gaussian_blur(
            &undistorted,
            &mut blurred,
            Size::new(7, 7),
            0.0,
            0.0,
            core::BORDER_DEFAULT,
        )
        .unwrap();
        let mut cropped = Mat::default();
        core::bitwise_and(&blurred, &blurred, &mut cropped, &self.mask).unwrap();
        let mut hsv = Mat::default();
        imgproc::cvt_color(&cropped, &mut hsv, imgproc::COLOR_BGR2HSV, 0).unwrap();
        let mut kept = 0;
        for (lo, hi) in &self.ranges {
            let mut m = Mat::default();
            core::in_range(&hsv, lo, hi, &mut m).unwrap();
            let mut contours: Vector<Vector<Point>> = Vector::new();
            imgproc::find_contours(
                &m,
                &mut contours,
                imgproc::RETR_TREE,
                imgproc::CHAIN_APPROX_SIMPLE,
                Point::new(0, 0),
            )
            .unwrap();
            let mut by_area: Vec<(f64, Vector<Point>)> = contours
                .iter()
                .map(|c| (imgproc::contour_area(&c, false).unwrap(), c))
                .collect();
            by_area.sort_by(|a, b| b.0.total_cmp(&a.0));
            for (area, c) in by_area.iter().take(5) {
                if *area >= 2.0 {
                    black_box(imgproc::min_area_rect(c).unwrap());
                    kept += 1;
                }
            }
        }
        kept
    }
}

fn vision(c: &mut Criterion) {
    // One OpenCV thread, as the target says: "on one core".
    opencv::core::set_num_threads(1).unwrap();
    let pitch = Pitch::built_in(0).unwrap();
    let frame = frame(&pitch);
    let out =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/vision-bench-frame.png");
    let _ = opencv::imgcodecs::imwrite(&out, &frame, &Vector::<i32>::new());
    let mut p = Pipeline::new(&pitch).unwrap();
    assert_eq!(p.process(&frame).unwrap().robots.len(), 4);
    c.bench_function("vision/pipeline_640x480", |b| {
        b.iter(|| p.process(black_box(&frame)).unwrap())
    });
    let seed = SeedSteps::new(&pitch);
    assert!(seed.run(&frame) >= 5);
    c.bench_function("vision/seed_steps", |b| {
        b.iter(|| seed.run(black_box(&frame)))
    });
    let mut group = c.benchmark_group("vision");
    group.sample_size(10);
    group.bench_function("colour_table_build", |b| {
        b.iter(|| ColourTable::new(&ranges(&pitch), pitch.spec.vision.hysteresis).unwrap())
    });
    group.finish();
}

criterion_group!(benches, vision);
criterion_main!(benches);
