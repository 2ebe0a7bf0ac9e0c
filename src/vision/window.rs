//! The picker in an OpenCV window: clicks and keys in, previews out.

use std::sync::{Arc, Mutex};

use opencv::core::Mat;
use opencv::highgui;
use opencv::prelude::*;

use super::VisionError;
use super::picker::{Input, Picker, State};
use crate::world::pitch::HsvRanges;

/// The window's name (and title).
pub const TITLE: &str = "crab calibrate colours";

/// Whether a display is there to open a window on: `WAYLAND_DISPLAY`, or an
/// X `DISPLAY` whose local socket exists (GTK ends the process when it
/// cannot open a display, so this is checked first).
pub fn display_present() -> bool {
    if std::env::var_os("WAYLAND_DISPLAY").is_some_and(|d| !d.is_empty()) {
        return true;
    }
    let Some(display) = std::env::var("DISPLAY").ok().filter(|d| !d.is_empty()) else {
        return false;
    };
    match display.strip_prefix(':') {
        Some(local) => {
            let number = local.split('.').next().unwrap_or("");
            std::path::Path::new(&format!("/tmp/.X11-unix/X{number}")).exists()
        }
        None => true,
    }
}

/// Run the picker on `frame` until the operator finishes or cancels;
/// `said` hears what each input did. Returns the finished picker.
pub fn pick(
    frame: &Mat,
    ranges: &HsvRanges,
    mut said: impl FnMut(&str),
) -> Result<Picker, VisionError> {
    let mut picker = Picker::new(frame.cols(), frame.rows());
    highgui::named_window(TITLE, highgui::WINDOW_AUTOSIZE | highgui::WINDOW_GUI_NORMAL)?;
    let clicks = Arc::new(Mutex::new(Vec::new()));
    let sink = clicks.clone();
    highgui::set_mouse_callback(
        TITLE,
        Some(Box::new(move |event, x, y, _| {
            if event == highgui::EVENT_LBUTTONDOWN
                && let Ok(mut c) = sink.lock()
            {
                c.push((x, y));
            }
        })),
    )?;
    highgui::imshow(TITLE, &picker.preview(frame, ranges)?)?;
    highgui::wait_key(1)?;
    said(&format!(
        "click samples of each colour in the window `{TITLE}`; Enter takes them, \
         s skips, u undoes, b goes back, q finishes, Esc cancels; now red"
    ));
    let mut dirty = false;
    while let State::Picking(_) = picker.state() {
        if dirty {
            highgui::imshow(TITLE, &picker.preview(frame, ranges)?)?;
            dirty = false;
        }
        let key = highgui::wait_key(20)?;
        let taken: Vec<(i32, i32)> = clicks
            .lock()
            .map(|mut c| c.drain(..).collect())
            .unwrap_or_default();
        let mut inputs: Vec<Input> = taken.into_iter().map(|(x, y)| Input::Click(x, y)).collect();
        if key >= 0 {
            inputs.push(Input::Key(key));
        }
        for input in inputs {
            if let Some(text) = picker.handle(input) {
                said(&text);
                dirty = true;
            }
        }
        if matches!(picker.state(), State::Picking(_))
            && highgui::get_window_property(TITLE, highgui::WND_PROP_VISIBLE)? < 1.0
        {
            picker.handle(Input::Key(27));
            said("window closed: cancelled");
        }
    }
    highgui::destroy_window(TITLE)?;
    // Let the toolkit take the window down.
    highgui::wait_key(1)?;
    Ok(picker)
}
