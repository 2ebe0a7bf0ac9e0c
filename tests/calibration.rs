//! Calibration: chessboard intrinsics on the real pitch-1 frames
//! (`tests/data/chessboard-pitch1/`, which the tests fail without),
//! compared with OpenCV's own calibration through Python's cv2 (which
//! `make test` installs; the test fails without it); colour ranges from
//! samples.

use std::path::PathBuf;
use std::process::Command;

/// The glob of the 24 chessboard frames in the repository's test data; the
/// test fails when they are missing.
fn boards() -> String {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/chessboard-pitch1");
    let n = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "png"))
                .count()
        })
        .unwrap_or(0);
    assert_eq!(
        n,
        24,
        "test data {} should hold the 24 chessboard frames (see tests/data/README.md)",
        dir.display()
    );
    dir.join("*.png").to_string_lossy().into_owned()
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
    let glob = boards();
    let v = calibrate_json(&glob);
    assert_eq!(v["used"].as_array().unwrap().len(), 24);
    assert!(v["missed"].as_array().unwrap().is_empty());
    let rms = v["rms"].as_f64().unwrap();
    eprintln!("rms {rms:.3} px, fx {}, fy {}", v["fx"], v["fy"]);
    assert!(rms < 0.5, "{rms}");
}

#[test]
fn the_figures_match_opencvs_own_calibration() {
    let glob = boards();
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
    let py = py.expect("python3 runs");
    assert!(
        py.status.success(),
        "Python's cv2 did not run (make pydeps installs opencv-python-headless 4.6): {}",
        String::from_utf8_lossy(&py.stderr)
    );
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
    let glob = boards();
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

/// A synthetic pitch-0 frame with a ball and a blue-green plate, written
/// into a fresh folder with a copy of pitch 0's file; returns the folder,
/// the frame, the pitch file and the ball's and plate centre's pixels.
fn marker_frame(name: &str) -> (PathBuf, PathBuf, PathBuf, (i32, i32), (i32, i32)) {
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
    let dir = std::env::temp_dir().join(format!("crab-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let img = dir.join("frame.png");
    opencv::imgcodecs::imwrite(&img, &frame, &opencv::core::Vector::new()).unwrap();
    let file = dir.join("pitch0.ron");
    std::fs::copy("assets/pitches/pitch0.ron", &file).unwrap();
    let px = |p: DVec2| (p.x.round() as i32, p.y.round() as i32);
    let (b, c) = (px(r.pixel(DVec2::new(500.0, 0.0))), px(r.pixel(at)));
    (dir, img, file, b, c)
}

#[test]
fn colour_ranges_come_from_samples() {
    use tractor_crab::world::Pitch;
    let pitch = Pitch::built_in(0).unwrap();
    let (dir, img, file, b, c) = marker_frame("colours");
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args([
            "calibrate",
            "colours",
            "--pitch",
            &file.to_string_lossy(),
            "--frame",
            &img.to_string_lossy(),
            "--sample",
            &format!("red:{},{}", b.0, b.1),
            // More of the ball, as a user clicks it: red's hue straddles 0
            // only where the noise makes a pixel a little blue, and nine
            // pixels of one 3x3 sample can all miss that.
            "--sample",
            &format!("red:{},{}", b.0 - 2, b.1),
            "--sample",
            &format!("red:{},{}", b.0 + 2, b.1),
            "--sample",
            &format!("red:{},{}", b.0, b.1 - 2),
            "--sample",
            &format!("red:{},{}", b.0, b.1 + 2),
            "--sample",
            &format!("blue:{},{}", c.0, c.1),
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

/// An X server of our own: Xvfb picks a free display and says which.
struct Xvfb {
    child: std::process::Child,
    display: String,
}

impl Xvfb {
    /// Start one; the test fails where Xvfb or xdotool is not installed
    /// (`make testdeps` installs both).
    fn start() -> Xvfb {
        use std::io::BufRead;
        let have = |tool: &str, arg: &str| Command::new(tool).arg(arg).output().is_ok();
        assert!(
            have("Xvfb", "-help") && have("xdotool", "version"),
            "this test needs Xvfb and xdotool (make testdeps installs them)"
        );
        let mut child = Command::new("Xvfb")
            .args(["-displayfd", "1", "-screen", "0", "1024x768x24"])
            .args(["-nolisten", "tcp"])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        let mut line = String::new();
        std::io::BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        Xvfb {
            child,
            display: format!(":{}", line.trim()),
        }
    }

    fn xdotool(&self, args: &[&str]) -> String {
        let o = Command::new("xdotool")
            .args(args)
            .env("DISPLAY", &self.display)
            .output()
            .unwrap();
        assert!(o.status.success(), "xdotool {args:?}: {o:?}");
        String::from_utf8_lossy(&o.stdout).into_owned()
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// `crab calibrate colours` without samples, in its window on `x`; lines it
/// prints arrive on the receiver.
fn picker_on(
    x: &Xvfb,
    file: &std::path::Path,
    img: &std::path::Path,
) -> (std::process::Child, std::sync::mpsc::Receiver<String>) {
    use std::io::BufRead;
    let mut child = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["calibrate", "colours", "--write", "--pitch"])
        .arg(file)
        .arg("--frame")
        .arg(img)
        .env("DISPLAY", &x.display)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let out = child.stdout.take().unwrap();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(out).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    (child, rx)
}

/// Wait for a line containing `needle`; a deadline, not a timing.
fn expect(rx: &std::sync::mpsc::Receiver<String>, needle: &str) {
    let mut seen = Vec::new();
    loop {
        match rx.recv_timeout(std::time::Duration::from_secs(60)) {
            Ok(line) if line.contains(needle) => return,
            Ok(line) => seen.push(line),
            Err(e) => panic!("no line with `{needle}` ({e}); saw {seen:#?}"),
        }
    }
}

#[test]
fn colours_are_clicked_in_a_window() {
    let x = Xvfb::start();
    let (dir, img, file, b, c) = marker_frame("window");
    let (mut crab, rx) = picker_on(&x, &file, &img);
    expect(&rx, "click samples of each colour");
    let window = x.xdotool(&["search", "--sync", "--name", "crab calibrate colours"]);
    let window = window.lines().next().unwrap().to_string();
    x.xdotool(&["windowfocus", "--sync", &window]);
    let click = |(px, py): (i32, i32)| {
        x.xdotool(&[
            "mousemove",
            "--window",
            &window,
            &px.to_string(),
            &py.to_string(),
            "click",
            "1",
        ]);
    };
    click(b);
    expect(&rx, &format!("red: sample 1 at {},{}", b.0, b.1));
    click((100, 100));
    expect(&rx, "red: sample 2 at 100,100");
    x.xdotool(&["key", "u"]);
    expect(&rx, "red: undid 100,100, 1 left");
    x.xdotool(&["key", "Return"]);
    expect(&rx, "red: took 1 sample; now yellow");
    x.xdotool(&["key", "s"]);
    expect(&rx, "yellow: skipped; now blue");
    click(c);
    expect(&rx, &format!("blue: sample 1 at {},{}", c.0, c.1));
    x.xdotool(&["key", "q"]);
    expect(&rx, "finished");
    expect(&rx, "wrote");
    assert!(crab.wait().unwrap().success());
    // The same samples given on the command line write the same file.
    let by_hand = dir.join("by-hand.ron");
    std::fs::copy("assets/pitches/pitch0.ron", &by_hand).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["calibrate", "colours", "--write", "--pitch"])
        .arg(&by_hand)
        .arg("--frame")
        .arg(&img)
        .args(["--sample", &format!("red:{},{}", b.0, b.1)])
        .args(["--sample", &format!("blue:{},{}", c.0, c.1)])
        .output()
        .unwrap();
    assert!(o.status.success(), "{o:?}");
    let clicked = std::fs::read_to_string(&file).unwrap();
    assert_eq!(clicked, std::fs::read_to_string(&by_hand).unwrap());
    assert_ne!(
        clicked,
        std::fs::read_to_string("assets/pitches/pitch0.ron").unwrap()
    );
    // Esc cancels and changes nothing.
    let (mut crab, rx) = picker_on(&x, &file, &img);
    expect(&rx, "click samples of each colour");
    let window = x.xdotool(&["search", "--sync", "--name", "crab calibrate colours"]);
    let window = window.lines().next().unwrap().to_string();
    x.xdotool(&["windowfocus", "--sync", &window]);
    x.xdotool(&["mousemove", "--window", &window, "50", "60", "click", "1"]);
    expect(&rx, "red: sample 1 at 50,60");
    x.xdotool(&["key", "Escape"]);
    expect(&rx, "cancelled: nothing changed");
    assert_eq!(crab.wait().unwrap().code(), Some(1));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), clicked);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn without_samples_or_a_display_it_says_what_to_do() {
    let (dir, img, file, ..) = marker_frame("nodisplay");
    let o = Command::new(env!("CARGO_BIN_EXE_crab"))
        .args(["calibrate", "colours", "--pitch"])
        .arg(&file)
        .arg("--frame")
        .arg(&img)
        .env("DISPLAY", ":987")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--sample red:X,Y"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
