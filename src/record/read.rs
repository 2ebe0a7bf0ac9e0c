//! Reading a recording back for replay: its metadata, and tick by tick the detections and game-state changes that went into the app, with the decisions it made.
//!
//! A recording's messages come in the order the tick wrote them, each
//! stamped with its tick, so grouping by tick gives back what every
//! `app.update()` took in: the detections written before it, the changes
//! of state and the switches of ends asked for, and the decisions it made.
//! Ticks are kept in nanoseconds, rounded from the seconds the messages
//! carry: a match clock read as `f64` seconds gives back the same
//! `Duration` to the nanosecond for any match shorter than a few days, so
//! a replayed app sees exactly the times the recorded one did.
//!
//! A file cut short (a run killed, a disk that filled) is read up to its
//! last complete chunk, and [`Reading::complete`] says so.

use std::collections::BTreeMap;

use super::channels::{DecisionMsg, DetectionsMsg, GameStateMsg, Topic, WorldMsg};
use crate::world::Detections;

/// What a recording could not give.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// Not an MCAP file at all.
    #[error("not an MCAP file (it does not start with MCAP's magic bytes)")]
    NotMcap,
    /// The MCAP reader refused it before any message.
    #[error("not a readable MCAP file: {0}")]
    Mcap(#[from] mcap::McapError),
    /// Channels or metadata replay needs are not in it (or not in what
    /// can be read of a file cut short).
    #[error("not a crab recording that can be replayed: it has no {}{}", .missing.join(", no "),
            if *.cut { " in what can be read (it is cut short)" } else { "" })]
    Missing {
        /// What it lacks.
        missing: Vec<String>,
        /// Whether the file is cut short.
        cut: bool,
    },
    /// A tick time no match has: not a number, negative, or past
    /// [`MAX_TICK_S`].
    #[error("{topic} message {index}: its tick {tick} s is not a time in a match")]
    Tick {
        /// Its topic.
        topic: &'static str,
        /// Which, from 1.
        index: u64,
        /// The tick it gave.
        tick: f64,
    },
    /// A message that does not read as its channel's type.
    #[error("{topic} message {index}: {source}")]
    Message {
        /// Its topic.
        topic: &'static str,
        /// Which, from 1.
        index: u64,
        /// Why.
        source: serde_json::Error,
    },
}

/// What one recorded tick took in and decided.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tick {
    /// The tick's time on the match clock, ns.
    pub ns: u64,
    /// The detections the world model took in, in order.
    pub detections: Vec<Detections>,
    /// The game-state messages of the tick (start, changes, switches).
    pub states: Vec<GameStateMsg>,
    /// The decisions made.
    pub decisions: Vec<DecisionMsg>,
}

/// A recording, read for replay.
#[derive(Debug, Clone, Default)]
pub struct Reading {
    /// The metadata records by name (`crab`, `plan`, `result`).
    pub meta: Metadata,
    /// Every tick, in order.
    pub ticks: Vec<Tick>,
    /// Whether the file read to its end.
    pub complete: bool,
}

impl Reading {
    /// A `crab` metadata entry.
    pub fn crab(&self, key: &str) -> Option<&str> {
        self.meta.get("crab")?.get(key).map(String::as_str)
    }

    /// The plan's files as the recording holds them (`file0`, `text0`, ...
    /// of its `plan` record, base first), if it holds a plan.
    pub fn plan_texts(&self) -> Option<Vec<(String, String)>> {
        let record = self.meta.get("plan")?;
        let files: Vec<(String, String)> = (0..)
            .map_while(|i| {
                Some((
                    record.get(&format!("file{i}"))?.clone(),
                    record.get(&format!("text{i}"))?.clone(),
                ))
            })
            .collect();
        (!files.is_empty()).then_some(files)
    }

    /// The recorded decisions, in order.
    pub fn decisions(&self) -> impl Iterator<Item = &DecisionMsg> {
        self.ticks.iter().flat_map(|t| &t.decisions)
    }

    /// From the first tick to the last, s.
    pub fn duration_s(&self) -> f64 {
        match (self.ticks.first(), self.ticks.last()) {
            (Some(a), Some(b)) => (b.ns - a.ns) as f64 / 1e9,
            _ => 0.0,
        }
    }
}

/// The latest tick a recording may give, s: 100 days, far past any run,
/// and far inside what the match clock can add up to.
pub const MAX_TICK_S: f64 = 100.0 * 86_400.0;

/// Nanoseconds of `s` seconds on the match clock.
pub fn tick_ns(s: f64) -> u64 {
    (s.max(0.0) * 1e9).round() as u64
}

/// Metadata records by name, of MCAP bytes read up to the first record
/// that does not read (so a file cut short gives what it has).
pub type Metadata = BTreeMap<String, BTreeMap<String, String>>;

/// The metadata records of the MCAP bytes `bytes`.
pub fn metadata(bytes: &[u8]) -> Result<Metadata, ReadError> {
    if !bytes.starts_with(mcap::MAGIC) {
        return Err(ReadError::NotMcap);
    }
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let mut meta = Metadata::new();
    for record in mcap::read::LinearReader::new_with_options(bytes, options)?.map_while(Result::ok)
    {
        if let mcap::records::Record::Metadata(m) = record {
            meta.insert(m.name, m.metadata);
        }
    }
    Ok(meta)
}

/// Whether MCAP bytes end as a finished file does: the magic bytes again,
/// after the summary.
pub fn ends_whole(bytes: &[u8]) -> bool {
    bytes.len() > 2 * mcap::MAGIC.len() && bytes.ends_with(mcap::MAGIC)
}

/// What replay needs of a recording, by name.
const NEEDED: [Topic; 3] = [Topic::Detections, Topic::GameState, Topic::World];

/// Read the MCAP bytes `bytes` for replay.
pub fn read(bytes: &[u8]) -> Result<Reading, ReadError> {
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let mut reading = Reading {
        meta: metadata(bytes)?,
        complete: ends_whole(bytes),
        ..Reading::default()
    };
    let mut ticks: BTreeMap<u64, Tick> = BTreeMap::new();
    let mut seen: BTreeMap<Topic, u64> = BTreeMap::new();
    for m in mcap::MessageStream::new_with_options(bytes, options)? {
        let Ok(m) = m else {
            reading.complete = false;
            break;
        };
        let Some(topic) = Topic::named(&m.channel.topic) else {
            continue;
        };
        let count = seen.entry(topic).or_insert(0);
        *count += 1;
        let index = *count;
        let bad = |source| ReadError::Message {
            topic: topic.name(),
            index,
            source,
        };
        let when = |tick: f64| {
            if (0.0..=MAX_TICK_S).contains(&tick) {
                Ok(tick)
            } else {
                Err(ReadError::Tick {
                    topic: topic.name(),
                    index,
                    tick,
                })
            }
        };
        match topic {
            Topic::Detections => {
                let d: DetectionsMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                at(&mut ticks, when(d.tick)?)
                    .detections
                    .push(d.detections());
            }
            Topic::GameState => {
                let g: GameStateMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                at(&mut ticks, when(g.tick)?).states.push(g);
            }
            Topic::Decisions => {
                let d: DecisionMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                at(&mut ticks, when(d.tick)?).decisions.push(d);
            }
            Topic::World => {
                let w: WorldMsg = serde_json::from_slice(&m.data).map_err(bad)?;
                at(&mut ticks, when(w.tick)?);
            }
            _ => {}
        }
    }
    let mut missing: Vec<String> = NEEDED
        .iter()
        .filter(|t| !seen.contains_key(t))
        .map(|t| format!("{} channel", t.name()))
        .collect();
    for key in ["ours", "our_goal", "pitch", "world"] {
        if reading.crab(key).is_none() {
            missing.push(format!("`{key}` in its crab metadata"));
        }
    }
    if !missing.is_empty() {
        return Err(ReadError::Missing {
            missing,
            cut: !reading.complete,
        });
    }
    reading.ticks = ticks.into_values().collect();
    Ok(reading)
}

fn at(ticks: &mut BTreeMap<u64, Tick>, s: f64) -> &mut Tick {
    let ns = tick_ns(s);
    ticks.entry(ns).or_insert_with(|| Tick {
        ns,
        ..Tick::default()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_match_clock_in_seconds_gives_back_its_nanoseconds() {
        for k in (0..2_000_000u64).step_by(7) {
            // 50 ms ticks, and odd live ones, for days of a match.
            for ns in [k * 50_000_000, k * 33_333_337 + 11] {
                let d = std::time::Duration::from_nanos(ns);
                assert_eq!(tick_ns(d.as_secs_f64()), ns, "{d:?}");
            }
        }
    }

    #[test]
    fn a_tick_no_match_has_is_refused_naming_its_message() {
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        let schema = w.add_schema("crab.World", "jsonschema", b"{}").unwrap();
        let channel = w
            .add_channel(schema, "/world", "json", &Default::default())
            .unwrap();
        for (seq, tick) in ["0.05", "1e300"].iter().enumerate() {
            let data = format!("{{\"tick\":{tick},\"tracks\":[]}}");
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: seq as u32,
                log_time: 0,
                publish_time: 0,
            };
            w.write_to_known_channel(&header, data.as_bytes()).unwrap();
        }
        w.finish().unwrap();
        drop(w);
        let e = read(buf.get_ref()).unwrap_err().to_string();
        assert!(e.contains("/world message 2"), "{e}");
        assert!(e.contains("is not a time in a match"), "{e}");
    }

    #[test]
    fn junk_is_not_mcap_and_an_empty_mcap_names_what_it_lacks() {
        assert!(matches!(read(b"hello"), Err(ReadError::NotMcap)));
        let mut buf = std::io::Cursor::new(Vec::new());
        let mut w = mcap::Writer::new(&mut buf).unwrap();
        w.finish().unwrap();
        drop(w);
        let e = read(buf.get_ref()).unwrap_err().to_string();
        assert!(e.contains("no /detections channel"), "{e}");
        assert!(e.contains("`ours` in its crab metadata"), "{e}");
    }
}
