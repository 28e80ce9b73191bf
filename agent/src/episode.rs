//! Recorded episodes: every message an agent sent and every perception it got, from the
//! connection on, so an episode can be sent again over the wire and checked byte for byte.
//!
//! File format (JSON):
//!
//! ```json
//! {"format": "spark-rs-episode", "version": 1, "clip": "wave",
//!  "handshake": {"robot_type": 0, "team": "Learner", "unum": 1},
//!  "events": [
//!    {"kind": "connected", "first": "(time (now 0.02))..."},
//!    {"kind": "trainer", "message": "(groundTruth (team Left) (unum 1) (enable 1))"},
//!    {"kind": "step", "message": "(he1 0)...(syn)", "perception": "(time (now 0.04))..."},
//!    ...
//!  ]}
//! ```
//!
//! A recording starts with the connection, so it replays against a server in the state the
//! recorded one was in when the agent connected: a fresh server (simulated time starts with
//! the first robot), started with the same flags.

use std::net::SocketAddr;
use std::path::Path;
use std::time::Duration;

use serde::{Deserialize, Serialize};
use spark_protocol::trainer::{TrainerCommand, write_commands};

use crate::client::{AgentSession, ClientError, Handshake, TrainerLink};

/// The `format` tag.
pub const FORMAT: &str = "spark-rs-episode";

/// The handshake as recorded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecordedHandshake {
    /// Robot type.
    pub robot_type: u8,
    /// Team name.
    pub team: String,
    /// Uniform number.
    pub unum: u8,
}

/// One recorded event.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Event {
    /// The agent connected and inited; the first perception.
    Connected {
        /// The perception after `init`.
        first: String,
    },
    /// A message sent on the trainer connection.
    Trainer {
        /// The message.
        message: String,
    },
    /// One cycle: the agent's message and the perception it got.
    Step {
        /// What the agent sent (ending in `(syn)`).
        message: String,
        /// The perception.
        perception: String,
    },
}

/// A recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Episode {
    /// Always [`FORMAT`].
    pub format: String,
    /// 1.
    pub version: u32,
    /// The clip imitated.
    pub clip: String,
    /// How the agent connected.
    pub handshake: Option<RecordedHandshake>,
    /// The events in order.
    pub events: Vec<Event>,
    /// Return of the episode (sum of rewards), when the recorder knew it.
    pub episode_return: Option<f64>,
}

/// Why an episode file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum EpisodeError {
    /// Unreadable or unwritable file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Not an episode file.
    #[error("{path}: not a spark-rs episode: {reason}")]
    Format {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// The connection failed during a replay.
    #[error("replay: {0}")]
    Client(#[from] ClientError),
}

/// Collects the events of an episode as the environment runs.
#[derive(Debug, Clone)]
pub struct Recorder {
    episode: Episode,
}

impl Recorder {
    /// A recorder for episodes of `clip`.
    pub fn new(clip: &str) -> Recorder {
        Recorder {
            episode: Episode {
                format: FORMAT.into(),
                version: 1,
                clip: clip.into(),
                handshake: None,
                events: Vec::new(),
                episode_return: None,
            },
        }
    }

    /// The connection and the first perception.
    pub fn connected(&mut self, h: &Handshake, first: &[u8]) {
        self.episode.handshake = Some(RecordedHandshake {
            robot_type: h.robot_type,
            team: h.team.clone(),
            unum: h.unum,
        });
        self.episode.events.push(Event::Connected {
            first: String::from_utf8_lossy(first).into_owned(),
        });
    }

    /// Trainer commands sent.
    pub fn trainer(&mut self, commands: &[TrainerCommand]) {
        let mut message = String::new();
        write_commands(&mut message, commands);
        self.episode.events.push(Event::Trainer { message });
    }

    /// One cycle.
    pub fn step(&mut self, message: &str, perception: &[u8]) {
        self.episode.events.push(Event::Step {
            message: message.into(),
            perception: String::from_utf8_lossy(perception).into_owned(),
        });
    }

    /// The episode so far.
    pub fn finish(self, episode_return: Option<f64>) -> Episode {
        let mut e = self.episode;
        e.episode_return = episode_return;
        e
    }
}

impl Episode {
    /// Writes the episode as JSON.
    pub fn save(&self, path: &Path) -> Result<(), EpisodeError> {
        let text = serde_json::to_string(self).map_err(|e| EpisodeError::Format {
            path: path.display().to_string(),
            reason: e.to_string(),
        })?;
        std::fs::write(path, text).map_err(|source| EpisodeError::Io {
            path: path.display().to_string(),
            source,
        })
    }

    /// Reads an episode file.
    pub fn load(path: &Path) -> Result<Episode, EpisodeError> {
        let p = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| EpisodeError::Io {
            path: p.clone(),
            source,
        })?;
        let e: Episode = serde_json::from_str(&text).map_err(|e| EpisodeError::Format {
            path: p.clone(),
            reason: e.to_string(),
        })?;
        if e.format != FORMAT || e.version != 1 {
            return Err(EpisodeError::Format {
                path: p,
                reason: format!("format {} version {}", e.format, e.version),
            });
        }
        if e.handshake.is_none() || !matches!(e.events.first(), Some(Event::Connected { .. })) {
            return Err(EpisodeError::Format {
                path: p,
                reason: "it does not start with a connection".into(),
            });
        }
        Ok(e)
    }

    /// Number of recorded cycles.
    pub fn steps(&self) -> usize {
        self.events
            .iter()
            .filter(|e| matches!(e, Event::Step { .. }))
            .count()
    }
}

/// Where a replay first differed from the recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Mismatch {
    /// Cycle index (0 = the perception after `init`).
    pub step: usize,
    /// The recorded perception's predicate that differs first (or the whole message).
    pub expected: String,
    /// What the server sent there.
    pub got: String,
}

/// The outcome of a replay.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReplayReport {
    /// Perceptions compared (including the first).
    pub compared: usize,
    /// The first mismatch, if any.
    pub mismatch: Option<Mismatch>,
}

/// Sends a recorded episode's messages to a server (its agent and monitor ports) and
/// compares every perception with the recording.
pub fn replay(
    episode: &Episode,
    agent: SocketAddr,
    monitor: SocketAddr,
    timeout: Duration,
) -> Result<ReplayReport, EpisodeError> {
    let h = episode
        .handshake
        .as_ref()
        .ok_or_else(|| EpisodeError::Format {
            path: "episode".into(),
            reason: "no handshake".into(),
        })?;
    let handshake = Handshake {
        robot_type: h.robot_type,
        team: h.team.clone(),
        unum: h.unum,
    };
    let (mut session, _, first) = AgentSession::connect(agent, &handshake, timeout)?;
    let mut trainer = TrainerLink::connect(monitor, timeout)?;
    let mut compared = 0;
    let mut check = |step: usize, expected: &str, got: &[u8]| -> Option<Mismatch> {
        compared += 1;
        let got = String::from_utf8_lossy(got);
        (got != expected).then(|| first_difference(step, expected, &got))
    };
    let mut step = 0;
    for event in &episode.events {
        let mismatch = match event {
            Event::Connected { first: expected } => check(0, expected, &first),
            Event::Trainer { message } => {
                trainer.send_raw(message)?;
                None
            }
            Event::Step {
                message,
                perception,
            } => {
                step += 1;
                let (_, raw) = session.step_raw(message.as_bytes())?;
                check(step, perception, &raw)
            }
        };
        if mismatch.is_some() {
            return Ok(ReplayReport { compared, mismatch });
        }
    }
    Ok(ReplayReport {
        compared,
        mismatch: None,
    })
}

/// Names the first predicate where two perceptions differ.
fn first_difference(step: usize, expected: &str, got: &str) -> Mismatch {
    let split = |s: &str| -> Vec<String> {
        spark_protocol::Sexp::parse_message(s)
            .map(|v| v.iter().map(|e| e.to_string()).collect())
            .unwrap_or_else(|_| vec![s.to_string()])
    };
    let (e, g) = (split(expected), split(got));
    for (a, b) in e.iter().zip(&g) {
        if a != b {
            return Mismatch {
                step,
                expected: a.clone(),
                got: b.clone(),
            };
        }
    }
    Mismatch {
        step,
        expected: expected.into(),
        got: got.into(),
    }
}
