//! Calibration: chessboard intrinsics on the real pitch-1 frames
//! (`../shared/data/sdp2016/chessboard-pitch1/`, skipped when absent),
//! compared with OpenCV's own calibration through Python's cv2 where that
//! is installed; colour ranges from samples.

use std::path::PathBuf;
use std::process::Command;

fn boards() -> Option<String> {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/sdp2016/chessboard-pitch1");
    if dir.exists() {
        Some(dir.join("*.png").to_string_lossy().into_owned())
    } else {
        eprintln!("skipped: {} is absent", dir.display());
        None
    }
}

fn calibrate_json(glob: &str) -> serde_json::Value {
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args([
            "calibrate",
            "camera",
            "--images",
            glob,
            "--board",
            "8x5",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn all_24_boards_are_found_with_a_small_reprojection_error() {
    let Some(glob) = boards() else { return };
    let v = calibrate_json(&glob);
    assert_eq!(v["used"].as_array().unwrap().len(), 24);
    assert!(v["missed"].as_array().unwrap().is_empty());
    let rms = v["rms"].as_f64().unwrap();
    eprintln!("rms {rms:.3} px, fx {}, fy {}", v["fx"], v["fy"]);
    assert!(rms < 0.5, "{rms}");
}

#[test]
fn the_figures_match_opencvs_own_calibration() {
    let Some(glob) = boards() else { return };
    let script = format!(
        r#"
import cv2, glob, numpy as np, json
obj = np.zeros((40, 3), np.float32); obj[:, :2] = np.mgrid[0:8, 0:5].T.reshape(-1, 2) * 25.0
objs, imgs = [], []
for f in sorted(glob.glob("{glob}")):
    g = cv2.cvtColor(cv2.imread(f), cv2.COLOR_BGR2GRAY)
    ok, c = cv2.findChessboardCorners(g, (8, 5), cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
    if ok:
        c = cv2.cornerSubPix(g, c, (5, 5), (-1, -1), (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 30, 0.001))
        objs.append(obj); imgs.append(c)
rms, k, d, _, _ = cv2.calibrateCamera(objs, imgs, g.shape[::-1], None, None)
print(json.dumps({{"n": len(objs), "rms": rms, "fx": k[0, 0], "fy": k[1, 1], "cx": k[0, 2], "cy": k[1, 2]}}))
"#
    );
    let py = Command::new("python3").args(["-c", &script]).output();
    let Some(py) = py.ok().filter(|o| o.status.success()) else {
        eprintln!(
            "skipped: Python's cv2 is not installed (pip install opencv-python-headless numpy)"
        );
        return;
    };
    let theirs: serde_json::Value = serde_json::from_slice(&py.stdout).unwrap();
    let ours = calibrate_json(&glob);
    eprintln!("ours {ours}\ntheirs {theirs}");
    assert_eq!(theirs["n"], 24);
    for key in ["fx", "fy", "cx", "cy"] {
        let (a, b) = (ours[key].as_f64().unwrap(), theirs[key].as_f64().unwrap());
        assert!((a - b).abs() <= 0.02 * b, "{key}: ours {a}, OpenCV's {b}");
    }
}

#[test]
fn write_updates_a_pitch_file_and_keeps_its_comments() {
    let Some(glob) = boards() else { return };
    let dir = std::env::temp_dir().join(format!("crab-calib-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("pitch1.ron");
    std::fs::copy("assets/pitches/pitch1.ron", &file).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args([
            "calibrate",
            "camera",
            "--images",
            &glob,
            "--pitch",
            &file.to_string_lossy(),
            "--write",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&file).unwrap();
    assert!(text.contains("// Pitch 1, room 3.D04"), "comments stay");
    let p = tractor_crab::world::Pitch::parse(&text, "x").unwrap();
    assert!(
        (p.spec.camera.fx - 430.49).abs() > 1.0,
        "fx changed: {}",
        p.spec.camera.fx
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn colour_ranges_come_from_samples() {
    use glam::DVec2;
    use tractor_crab::vision::render::{Drawing, DrawnRobot, Renderer};
    use tractor_crab::world::{Pitch, PlateColor, TeamColor};
    let pitch = Pitch::built_in(0).unwrap();
    let r = Renderer::new(&pitch, None).unwrap();
    let at = DVec2::new(0.0, 0.0);
    let frame = r
        .render(
            &Drawing {
                ball: Some((DVec2::new(500.0, 0.0), 1.3)),
                robots: vec![DrawnRobot {
                    team: TeamColor::Blue,
                    plate: PlateColor::Green,
                    at,
                    heading: 0.0,
                    scale: 1.3,
                }],
            },
            2,
        )
        .unwrap();
    let dir = std::env::temp_dir().join(format!("crab-colours-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let img = dir.join("frame.png");
    opencv::imgcodecs::imwrite(&img, &frame, &opencv::core::Vector::new()).unwrap();
    let file = dir.join("pitch0.ron");
    std::fs::copy("assets/pitches/pitch0.ron", &file).unwrap();
    let (b, c) = (r.pixel(DVec2::new(500.0, 0.0)), r.pixel(at));
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args([
            "calibrate",
            "colours",
            "--pitch",
            &file.to_string_lossy(),
            "--frame",
            &img.to_string_lossy(),
            "--sample",
            &format!("red:{},{}", b.x.round(), b.y.round()),
            "--sample",
            &format!("blue:{},{}", c.x.round(), c.y.round()),
            "--write",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("red: ((") && out.contains("blue: (("), "{out}");
    let p = Pitch::parse(&std::fs::read_to_string(&file).unwrap(), "x").unwrap();
    let ((h0, _, _), (h1, s1, v1)) = p.spec.hsv.blue;
    assert!(
        h0 <= 104 && h1 >= 104 && s1 == 255 && v1 == 255,
        "{:?}",
        p.spec.hsv.blue
    );
    let ((r0, ..), (r1, ..)) = p.spec.hsv.red;
    assert!(
        r0 <= 180 && r1 >= 180,
        "red wraps past 180: {:?}",
        p.spec.hsv.red
    );
    assert_eq!(
        p.spec.hsv.pink, pitch.spec.hsv.pink,
        "unsampled colours stay"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args([
            "calibrate",
            "colours",
            "--pitch",
            "0",
            "--frame",
            &img.to_string_lossy(),
            "--sample",
            "purple:1,1",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&dir);
}
