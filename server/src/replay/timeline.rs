//! A game log in memory, addressed by line and by log time: line `k` is at `k × step`
//! seconds, the way log players play one line per log step. It gives back each recorded line
//! byte for byte, and the scene at any line as one full state (the last full line before it
//! with every partial update up to it applied), which is what a seek sends.

use std::path::{Path, PathBuf};

use bytes::Bytes;
use spark_protocol::monitor::{ApplyError, MonitorMessage, SceneState};
use tracing::warn;

/// Why a log cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum TimelineError {
    /// The file could not be read.
    #[error("cannot read the game log {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// No line of the file is a full state.
    #[error("the game log {0} has no full-state line")]
    NoFullState(PathBuf),
    /// The timeline has no lines.
    #[error("the game log has no lines")]
    Empty,
    /// A line does not read as a monitor message, or does not fit the scene before it.
    #[error("game log line {line}: {reason}")]
    BadLine {
        /// Line number in the file, from 1.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

#[derive(Debug, Clone)]
struct Line {
    text: Bytes,
    full: bool,
    number: usize,
    /// The `(time T)` of its game state, if it has one.
    game_time: Option<f64>,
}

/// A loaded log.
#[derive(Debug, Clone)]
pub struct Timeline {
    lines: Vec<Line>,
    step: f64,
}

/// Whether a line is a full state: its header is `(RSG 0 1)`. The game-state list before
/// the header holds no scene header, so the first one found is the line's.
fn is_full(line: &[u8]) -> Option<bool> {
    let rsg = find(line, b"(RSG 0 1)");
    let rds = find(line, b"(RDS 0 1)");
    match (rsg, rds) {
        (Some(a), Some(b)) => Some(a < b),
        (Some(_), None) => Some(true),
        (None, Some(_)) => Some(false),
        (None, None) => None,
    }
}

/// The game time of a line: the `(time T)` predicate of its game-state list (the first list
/// of the line; scene nodes never hold a `(time` list).
fn game_time(line: &[u8]) -> Option<f64> {
    let at = find(line, b"(time ")? + b"(time ".len();
    let end = at + line[at..].iter().position(|&b| b == b')')?;
    std::str::from_utf8(&line[at..end])
        .ok()?
        .trim()
        .parse::<f64>()
        .ok()
        .filter(|t| t.is_finite())
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

impl Timeline {
    /// Reads `path`, one line per log step of `step` s. Blank lines are skipped; lines that
    /// are not monitor messages, and partial updates before the first full state, are
    /// skipped with a log line.
    pub fn load(path: &Path, step: f64) -> Result<Timeline, TimelineError> {
        let data = std::fs::read(path).map_err(|source| TimelineError::Read {
            path: path.to_owned(),
            source,
        })?;
        let t = Timeline::from_bytes(Bytes::from(data), step);
        if t.lines.is_empty() {
            return Err(TimelineError::NoFullState(path.to_owned()));
        }
        Ok(t)
    }

    /// The lines of `data` (see [`Timeline::load`]); empty if none is a full state.
    pub fn from_bytes(data: Bytes, step: f64) -> Timeline {
        let mut lines = Vec::new();
        let mut start = 0;
        let mut number = 0;
        let mut skipped = 0usize;
        while start < data.len() {
            let end = data[start..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(data.len(), |i| start + i);
            number += 1;
            let mut text = data.slice(start..end);
            if text.last() == Some(&b'\r') {
                text = text.slice(..text.len() - 1);
            }
            start = end + 1;
            if text.iter().all(u8::is_ascii_whitespace) {
                continue;
            }
            match is_full(&text) {
                Some(full) if full || !lines.is_empty() => {
                    let game_time = game_time(&text);
                    lines.push(Line {
                        text,
                        full,
                        number,
                        game_time,
                    });
                }
                Some(_) => skipped += 1,
                None => {
                    warn!("game log line {number}: not a monitor message, skipped");
                }
            }
        }
        if skipped > 0 {
            warn!("game log: {skipped} partial updates before the first full state skipped");
        }
        Timeline { lines, step }
    }

    /// Number of lines.
    pub fn len(&self) -> usize {
        self.lines.len()
    }

    /// Whether there are no lines.
    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Seconds of log time per line.
    pub fn step(&self) -> f64 {
        self.step
    }

    /// Log time of line `k`, s.
    pub fn time_of(&self, k: usize) -> f64 {
        k as f64 * self.step
    }

    /// The line shown at log time `t`: the last one at or before it (clamped to the log).
    pub fn index_at(&self, t: f64) -> usize {
        let k = (t / self.step + 1e-9).floor();
        let last = self.lines.len().saturating_sub(1);
        if k.is_finite() && k > 0.0 {
            (k as usize).min(last)
        } else {
            0
        }
    }

    /// The first line whose game time (`(time T)`) has reached `t`, or the last line if
    /// none has. Game time stands still in BeforeKickOff and some pauses, so several lines
    /// share a time; this is the first of them.
    pub fn index_at_game_time(&self, t: f64) -> usize {
        self.lines
            .iter()
            .position(|l| l.game_time.is_some_and(|g| g + 1e-9 >= t))
            .unwrap_or(self.lines.len().saturating_sub(1))
    }

    /// Game time of line `k`, if the line has one.
    pub fn game_time_of(&self, k: usize) -> Option<f64> {
        self.lines.get(k).and_then(|l| l.game_time)
    }

    /// Line `k` as recorded, without its newline.
    pub fn line(&self, k: usize) -> Option<&Bytes> {
        self.lines.get(k).map(|l| &l.text)
    }

    /// Whether line `k` is a full state.
    pub fn is_full(&self, k: usize) -> bool {
        self.lines.get(k).is_some_and(|l| l.full)
    }

    /// What a monitor knows after lines up to `k`: the last full state at or before `k`
    /// with every later partial update up to `k` applied.
    pub fn state_at(&self, k: usize) -> Result<SceneState, TimelineError> {
        if self.lines.is_empty() {
            return Err(TimelineError::Empty);
        }
        let k = k.min(self.lines.len() - 1);
        let first = (0..=k).rev().find(|&i| self.lines[i].full).unwrap_or(0);
        let mut state = SceneState::new();
        for line in &self.lines[first..=k] {
            let bad = |reason: String| TimelineError::BadLine {
                line: line.number,
                reason,
            };
            let message =
                MonitorMessage::parse_bytes(&line.text).map_err(|e| bad(e.to_string()))?;
            state
                .update(message)
                .map_err(|e: ApplyError| bad(e.to_string()))?;
        }
        Ok(state)
    }

    /// The moment at line `k` as one message: the line itself if it is a full state, else
    /// the full state of [`Timeline::state_at`].
    pub fn full_at(&self, k: usize) -> Result<Bytes, TimelineError> {
        if let Some(l) = self.lines.get(k).filter(|l| l.full) {
            return Ok(l.text.clone());
        }
        let state = self.state_at(k)?;
        let text = state
            .full_message()
            .map(|m| m.to_text())
            .unwrap_or_default();
        Ok(Bytes::from(text))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FULL: &str =
        "((time 0)(play_mode 0))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)))";

    fn partial(x: f64) -> String {
        format!("((time 0))(RDS 0 1)((nd (SLT 1 0 0 0 0 1 0 0 0 0 1 0 {x} 0 0 1)))")
    }

    #[test]
    fn lines_times_and_seeking() {
        let text = format!(
            "{}\nnot a message\n{FULL}\n\n{}\r\n{}\n",
            partial(9.0),
            partial(1.0),
            partial(2.0)
        );
        let t = Timeline::from_bytes(Bytes::from(text), 0.2);
        assert_eq!(t.len(), 3);
        assert!(t.is_full(0) && !t.is_full(1));
        assert_eq!(t.line(0).unwrap().as_ref(), FULL.as_bytes());
        assert_eq!(t.line(1).unwrap().as_ref(), partial(1.0).as_bytes());
        assert_eq!(t.index_at(0.0), 0);
        assert_eq!(t.index_at(0.2), 1);
        assert_eq!(t.index_at(0.39), 1);
        assert_eq!(t.index_at(100.0), 2);
        assert_eq!(t.game_time_of(1), Some(0.0));
        assert_eq!(t.full_at(0).unwrap().as_ref(), FULL.as_bytes());
        let seek = t.full_at(2).unwrap();
        let m = MonitorMessage::parse_bytes(&seek).unwrap();
        assert!(m.is_full());
        let mut s = SceneState::new();
        s.update(m).unwrap();
        assert_eq!(s.scene.unwrap()[0].transform().unwrap().0[12], 2.0);
    }

    #[test]
    fn seeking_by_game_time() {
        let lines: Vec<String> = [0.0, 0.0, 1.5, 1.7, 1.9]
            .iter()
            .enumerate()
            .map(|(i, t)| {
                if i == 0 {
                    FULL.to_owned()
                } else {
                    format!("((time {t}))(RDS 0 1)((nd))")
                }
            })
            .collect();
        let t = Timeline::from_bytes(Bytes::from(lines.join("\n")), 0.2);
        assert_eq!(t.index_at_game_time(0.0), 0);
        assert_eq!(t.index_at_game_time(1.0), 2);
        assert_eq!(t.index_at_game_time(1.7), 3);
        assert_eq!(t.index_at_game_time(99.0), 4);
        assert_eq!(game_time(b"((time 12.5)(half 1))(RDS 0 1)()"), Some(12.5));
        assert_eq!(game_time(b"((time nan))(RDS 0 1)()"), None);
        assert_eq!(game_time(b"((time 1"), None);
    }

    #[test]
    fn garbage_never_panics() {
        let junk = [
            "",
            "\n\n",
            "(RSG 0 1)",
            "(RDS 0 1)(RSG 0 1)\n(RSG 0 1)((nd",
            "((time 1e400))(RSG 0 1)()\n((time x)(RDS 0 1)\n\u{fffd}(RDS 0 1)",
            "((time 0))(RSG 0 1)((nd TRF (SLT 1 2 3)))\n((time 0))(RDS 0 1)((nd (SLT)))",
        ];
        for text in junk {
            let t = Timeline::from_bytes(Bytes::from(text), 0.2);
            for k in 0..t.len() + 2 {
                let _ = t.state_at(k);
                let _ = t.full_at(k);
                let _ = t.line(k);
            }
            for x in [f64::NAN, -1.0, 0.0, 1e300, f64::INFINITY] {
                let _ = t.index_at(x);
                let _ = t.index_at_game_time(x);
            }
        }
        assert!(matches!(
            Timeline::from_bytes(Bytes::new(), 0.2).state_at(0),
            Err(TimelineError::Empty)
        ));
    }

    #[test]
    fn a_bad_partial_is_an_error_not_a_panic() {
        let text = format!("{FULL}\n((time 0))(RDS 0 1)((nd)(nd))\n");
        let t = Timeline::from_bytes(Bytes::from(text), 0.2);
        assert!(matches!(
            t.state_at(1),
            Err(TimelineError::BadLine { line: 2, .. })
        ));
        assert!(t.full_at(1).is_err());
    }
}
