//! Log lines for a recording: a tracing layer that keeps each event for the recorder of the thread it happened on.
//!
//! A match runs its app on one thread (bevy's single-threaded executor;
//! `crab sim` plays each match on a thread of its own), so the recorder
//! of that thread is the one whose match logged the line. The layer is
//! installed once with the binary's global subscriber;
//! a thread without a recorder costs one thread-local check per event.
//! Lines are kept whatever levels the terminal shows, down to `info`.

use std::cell::RefCell;
use std::fmt::Write as _;

use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::fmt::FormattedFields;
use tracing_subscriber::fmt::format::DefaultFields;
use tracing_subscriber::layer::{Context, Layer};
use tracing_subscriber::registry::LookupSpan;

/// One log line.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogLine {
    /// Its level.
    pub level: Level,
    /// The module that logged it.
    pub target: String,
    /// The spans it happened in, outermost first (`team{color=Blue}`).
    pub scope: String,
    /// The message, with its fields (`team=Blue`) after it.
    pub message: String,
}

thread_local! {
    static KEPT: RefCell<Option<Vec<LogLine>>> = const { RefCell::new(None) };
}

/// The most lines kept between two drains; more are counted, not kept.
pub const MOST: usize = 10_000;

/// Start keeping this thread's log lines (for [`drain`]).
pub fn keep() {
    KEPT.with(|k| {
        k.borrow_mut().get_or_insert_with(Vec::new);
    });
}

/// Stop keeping this thread's lines.
pub fn stop() {
    KEPT.with(|k| *k.borrow_mut() = None);
}

/// The lines kept on this thread since the last call.
pub fn drain() -> Vec<LogLine> {
    KEPT.with(|k| {
        k.borrow_mut()
            .as_mut()
            .map(std::mem::take)
            .unwrap_or_default()
    })
}

/// The layer that keeps lines.
#[derive(Debug, Clone, Copy, Default)]
pub struct KeepLayer;

struct Text<'a>(&'a mut String, &'a mut String);

impl Visit for Text<'_> {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        if field.name() == "message" {
            let _ = write!(self.0, "{value:?}");
        } else {
            let _ = write!(self.1, " {}={value:?}", field.name());
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.0.push_str(value);
        } else {
            let _ = write!(self.1, " {}={value}", field.name());
        }
    }
}

impl<S: Subscriber + for<'a> LookupSpan<'a>> Layer<S> for KeepLayer {
    fn on_event(&self, event: &Event<'_>, ctx: Context<'_, S>) {
        if *event.metadata().level() > Level::INFO {
            return;
        }
        KEPT.with(|k| {
            let mut k = k.borrow_mut();
            let Some(lines) = k.as_mut() else {
                return;
            };
            if lines.len() >= MOST {
                return;
            }
            let (mut message, mut fields) = (String::new(), String::new());
            event.record(&mut Text(&mut message, &mut fields));
            message.push_str(&fields);
            let mut scope = String::new();
            for span in ctx
                .event_scope(event)
                .into_iter()
                .flat_map(|s| s.from_root())
            {
                if !scope.is_empty() {
                    scope.push(':');
                }
                scope.push_str(span.name());
                if let Some(f) = span.extensions().get::<FormattedFields<DefaultFields>>() {
                    let _ = write!(scope, "{{{}}}", f.fields);
                }
            }
            lines.push(LogLine {
                level: *event.metadata().level(),
                target: event.metadata().target().to_string(),
                scope,
                message,
            });
        });
    }
}

#[cfg(test)]
mod tests {
    use tracing_subscriber::layer::SubscriberExt;

    use super::*;

    #[test]
    fn lines_are_kept_only_on_a_thread_that_asked_and_only_down_to_info() {
        let subscriber = tracing_subscriber::registry().with(KeepLayer);
        tracing::subscriber::with_default(subscriber, || {
            tracing::info!("not kept yet");
            keep();
            tracing::info!(robot = 1, "kept {}", 2);
            tracing::debug!("too fine");
            tracing::warn!("kept too");
            let lines = drain();
            assert_eq!(lines.len(), 2, "{lines:?}");
            assert_eq!(lines[0].message, "kept 2 robot=1");
            assert_eq!(lines[1].level, Level::WARN);
            assert!(drain().is_empty());
            std::thread::scope(|s| {
                s.spawn(|| {
                    tracing::info!("another thread");
                    assert!(drain().is_empty());
                });
            });
            stop();
            tracing::info!("stopped");
            assert!(drain().is_empty());
        });
    }
}
