//! Recording the game log (`--record FILE`, facts §8): SimSpark's `sparkmonitor.log` format,
//! one monitor message per line, every `--record-step` of simulated time (0.2 s, SimSpark's
//! `$monitorLoggerStep`), so existing log players (rcssmonitor3d, RoboViz) read it.
//!
//! The log is one more consumer of the monitor stream with its own delta state
//! ([`MonitorStream`]): its first line is a full state, a full state follows every change of
//! the scene's structure and, as in SimSpark, at least every 3 s (SimSpark needs that because
//! its logger shares delta state with the monitors; here it keeps seeking in a long log cheap).
//!
//! The simulation thread only formats the line and offers it to a bounded channel
//! ([`QUEUE_LINES`] lines); a thread of its own writes the file. When the channel is full
//! the line is skipped and counted, and the delta state is left as the file has it, so the
//! file stays consistent (the next line is computed against the last one written). The first
//! write error (a full disk, say) ends the recording with an error log line; the game goes
//! on. The file is flushed whenever the writer has caught up, so a killed server leaves whole
//! lines behind.

mod writer;

use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::thread::JoinHandle;

use tracing::{info, warn};

use crate::monitor::stream::{Frame, MonitorStream};
use crate::sim::CYCLE;

/// SimSpark's log step, s.
pub const DEFAULT_STEP: f64 = 0.2;

/// A full-state line at least this often, s of simulated time (SimSpark's rule).
pub const FULL_STATE_EVERY: f64 = 3.0;

/// Lines waiting for the writer thread before lines are skipped.
pub const QUEUE_LINES: usize = 256;

/// Longest accepted record step, s.
const MAX_STEP: f64 = 3600.0;

/// Whether `step` is a usable record step: positive, at most an hour, and a whole number of
/// cycles (lines can only be written at the end of a cycle).
pub fn valid_step(step: f64) -> bool {
    if !(step.is_finite() && step > 0.0 && step <= MAX_STEP) {
        return false;
    }
    let cycles = step / CYCLE;
    cycles.round() >= 1.0 && (cycles - cycles.round()).abs() < 1e-6
}

/// The record step in cycles (at least one).
pub fn interval_cycles(step: f64) -> u64 {
    let cycles = (step / CYCLE).round();
    if cycles.is_finite() && cycles >= 1.0 {
        cycles as u64
    } else {
        1
    }
}

/// Why recording could not start.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The log file could not be created.
    #[error("cannot create the game log {path}: {source}")]
    Create {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The writer thread could not be started.
    #[error("cannot start the log writer thread: {0}")]
    Thread(std::io::Error),
}

/// What the writer thread did.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct WriterStats {
    /// Lines written whole.
    pub lines: u64,
    /// Bytes written.
    pub bytes: u64,
    /// Whether a write error ended the recording.
    pub failed: bool,
}

/// The simulation's end of the recording.
#[derive(Debug)]
pub struct Recorder {
    path: PathBuf,
    tx: Option<SyncSender<Vec<u8>>>,
    writer: Option<JoinHandle<WriterStats>>,
    stream: MonitorStream,
    interval: u64,
    full_every: u64,
    last_full: Option<u64>,
    buffer: String,
    /// Lines skipped because the writer had fallen behind.
    pub skipped: u64,
    skipping: bool,
}

impl Recorder {
    /// Creates (truncates) `path` and starts the writer thread; a line every `step` s.
    pub fn create(path: &Path, step: f64) -> Result<Recorder, RecordError> {
        let file = std::fs::File::create(path).map_err(|source| RecordError::Create {
            path: path.to_owned(),
            source,
        })?;
        let (tx, rx) = std::sync::mpsc::sync_channel(QUEUE_LINES);
        let writer = writer::spawn(file, path.to_owned(), rx).map_err(RecordError::Thread)?;
        let interval = interval_cycles(step);
        let full_every = ((FULL_STATE_EVERY / CYCLE).round() as u64).max(interval);
        info!(
            "recording the game log to {} every {step} s",
            path.display()
        );
        Ok(Recorder {
            path: path.to_owned(),
            tx: Some(tx),
            writer: Some(writer),
            stream: MonitorStream::new(),
            interval,
            full_every,
            last_full: None,
            buffer: String::new(),
            skipped: 0,
            skipping: false,
        })
    }

    /// Whether a line is due after `cycle` (cycles counted from 1).
    pub fn due(&self, cycle: u64) -> bool {
        self.tx.is_some() && cycle % self.interval == 0
    }

    /// Formats the line for `frame` (after `cycle`) and hands it to the writer, or skips it
    /// if the writer is behind. Never waits.
    pub fn record(&mut self, frame: &Frame<'_>, cycle: u64) {
        let Some(tx) = &self.tx else { return };
        if self
            .last_full
            .is_some_and(|last| cycle.saturating_sub(last) >= self.full_every)
        {
            self.stream.request_full();
        }
        let pending = self.stream.next(frame);
        self.buffer.clear();
        spark_protocol::monitor::log::write_line(&mut self.buffer, &pending.message);
        let full = pending.message.is_full();
        match tx.try_send(self.buffer.as_bytes().to_vec()) {
            Ok(()) => {
                if self.skipping {
                    info!("game log: writer caught up, recording again");
                }
                self.skipping = false;
                if full {
                    self.last_full = Some(cycle);
                }
                self.stream.delivered(pending);
            }
            Err(TrySendError::Full(_)) => {
                if !self.skipping {
                    warn!("game log: the writer is behind, skipping lines until it catches up");
                }
                self.skipping = true;
                self.skipped += 1;
            }
            // The writer stopped on an error and said why.
            Err(TrySendError::Disconnected(_)) => self.tx = None,
        }
    }

    /// Closes the log: waits for the writer to write what is queued.
    pub fn finish(&mut self) -> WriterStats {
        self.tx = None;
        let stats = self
            .writer
            .take()
            .and_then(|w| w.join().ok())
            .unwrap_or_default();
        if self.skipped > 0 {
            warn!(
                "game log {}: {} lines skipped because the writer was behind",
                self.path.display(),
                self.skipped
            );
        }
        stats
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.writer.is_some() {
            let stats = self.finish();
            info!(
                "game log {}: {} lines, {} bytes{}",
                self.path.display(),
                stats.lines,
                stats.bytes,
                if stats.failed {
                    " (stopped by a write error)"
                } else {
                    ""
                }
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use spark_protocol::PlayMode;
    use spark_protocol::monitor::log::LogReader;
    use spark_protocol::monitor::{Matrix4, Node, NodeKind, SceneState};

    use super::*;
    use crate::monitor::game::GameView;

    fn game(time: f64) -> GameView {
        GameView {
            time,
            team_left: None,
            team_right: None,
            half: 1,
            score_left: 0,
            score_right: 0,
            play_mode: PlayMode::BeforeKickOff,
        }
    }

    #[test]
    fn steps_are_whole_cycles() {
        assert!(valid_step(0.2) && valid_step(0.02) && valid_step(3.0));
        for bad in [0.0, -0.2, 0.03, 0.01, f64::NAN, f64::INFINITY, 1e9] {
            assert!(!valid_step(bad), "{bad}");
        }
        assert_eq!(interval_cycles(0.2), 10);
        assert_eq!(interval_cycles(0.02), 1);
    }

    #[test]
    fn lines_follow_the_step_with_a_full_state_every_three_seconds() {
        let dir = std::env::temp_dir().join(format!("spark-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("unit.log");
        let mut r = Recorder::create(&path, 0.2).unwrap();
        let mut due = 0;
        for cycle in 1..=400u64 {
            if !r.due(cycle) {
                continue;
            }
            due += 1;
            let x = cycle as f64 * 0.01;
            let scene = vec![Node::new(NodeKind::Transform(Matrix4::translation(
                x, 0.0, 0.0,
            )))];
            let g = game(cycle as f64 * CYCLE);
            r.record(
                &Frame {
                    structure: 1,
                    game: &g,
                    scene: &scene,
                },
                cycle,
            );
        }
        let stats = r.finish();
        assert_eq!(due, 40);
        assert_eq!(stats.lines, 40);
        let text = std::fs::read_to_string(&path).unwrap();
        let mut state = SceneState::new();
        let mut fulls = Vec::new();
        for (i, m) in LogReader::new(text.as_bytes()).enumerate() {
            let m = m.unwrap();
            if m.is_full() {
                fulls.push(i);
            }
            state.update(m).unwrap();
        }
        // Lines at cycles 10, 20, ...: full at line 0, then every 150 cycles (15 lines).
        assert_eq!(fulls, vec![0, 15, 30]);
        let x = state.scene.unwrap()[0].transform().unwrap().0[12];
        assert!((x - 4.0).abs() < 1e-9, "{x}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
