//! Recording the game log (`--record FILE`, facts §8): SimSpark's `sparkmonitor.log` format,
//! one monitor message per line, every `--record-step` of simulated time (0.2 s, SimSpark's
//! `$monitorLoggerStep`), so existing log players (rcssmonitor3d, RoboViz) read it.
//!
//! The log is one more consumer of the monitor stream with its own delta state
//! ([`crate::monitor::stream::MonitorStream`]): its first line is a full state, a full state
//! follows every change of the scene's structure and, as in SimSpark, at least every 3 s
//! (SimSpark needs that because its logger shares delta state with the monitors; here it keeps
//! seeking in a long log cheap).
//!
//! The simulation thread only hands the scene it built for the update (moved, not copied)
//! and the game state to a bounded channel ([`QUEUE_LINES`] entries); a thread of its own
//! computes the deltas, formats the line and writes the file. When the channel is full the
//! line is skipped and counted; the writer's delta state is what the file has, so the file
//! stays consistent (the next line is computed against the last one written). The first write
//! error (a full disk, say) ends the recording with an error log line; the game goes on. The
//! file is flushed whenever the writer has caught up, so a killed server leaves whole lines
//! behind.

mod writer;

use std::path::{Path, PathBuf};
use std::sync::mpsc::{SyncSender, TrySendError};
use std::thread::JoinHandle;

use tracing::{info, warn};

use spark_protocol::monitor::Node;

use crate::monitor::game::GameView;
use crate::sim::CYCLE;

/// SimSpark's log step, s.
pub const DEFAULT_STEP: f64 = 0.2;

/// A full-state line at least this often, s of simulated time (SimSpark's rule).
pub const FULL_STATE_EVERY: f64 = 3.0;

/// Lines waiting for the writer thread before lines are skipped (3.2 s of log at the
/// default step; each holds a whole scene, about 1 MB with 22 robots).
pub const QUEUE_LINES: usize = 16;

/// One line's worth of the game, as the simulation hands it over.
#[derive(Debug)]
pub(crate) struct Entry {
    /// The cycle after which it was taken.
    pub cycle: u64,
    /// The scene's structure version (see [`crate::monitor::stream::Frame`]).
    pub structure: u64,
    /// The game state.
    pub game: GameView,
    /// The whole scene.
    pub scene: Vec<Node>,
}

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
    tx: Option<SyncSender<Entry>>,
    writer: Option<JoinHandle<WriterStats>>,
    interval: u64,
    /// Lines skipped because the writer had fallen behind.
    pub skipped: u64,
    skipping: bool,
}

impl Recorder {
    /// Creates (truncates) `path` and starts the writer thread; a line every `step` s.
    pub fn create(path: &Path, step: f64) -> Result<Recorder, RecordError> {
        Recorder::with_queue(path, step, QUEUE_LINES)
    }

    /// [`Recorder::create`] with `queue` lines of room for the writer.
    pub fn with_queue(path: &Path, step: f64, queue: usize) -> Result<Recorder, RecordError> {
        let file = std::fs::File::create(path).map_err(|source| RecordError::Create {
            path: path.to_owned(),
            source,
        })?;
        let (tx, rx) = std::sync::mpsc::sync_channel(queue.max(1));
        let interval = interval_cycles(step);
        let full_every = ((FULL_STATE_EVERY / CYCLE).round() as u64).max(interval);
        let writer =
            writer::spawn(file, path.to_owned(), rx, full_every).map_err(RecordError::Thread)?;
        info!(
            "recording the game log to {} every {step} s",
            path.display()
        );
        Ok(Recorder {
            path: path.to_owned(),
            tx: Some(tx),
            writer: Some(writer),
            interval,
            skipped: 0,
            skipping: false,
        })
    }

    /// Whether a line is due after `cycle` (cycles counted from 1).
    pub fn due(&self, cycle: u64) -> bool {
        self.tx.is_some() && cycle % self.interval == 0
    }

    /// Hands the writer the line after `cycle`: the scene built for this update and the
    /// game state; skips the line if the writer is behind. Never waits.
    pub fn record(&mut self, cycle: u64, structure: u64, game: &GameView, scene: Vec<Node>) {
        let Some(tx) = &self.tx else { return };
        let entry = Entry {
            cycle,
            structure,
            game: game.clone(),
            scene,
        };
        match tx.try_send(entry) {
            Ok(()) => {
                if self.skipping {
                    info!("game log: writer caught up, recording again");
                }
                self.skipping = false;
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
            ..GameView::default()
        }
    }

    /// The simulation thread's cost of one log line with SimSpark's 22-robot scene (the
    /// reference transcript's full state, every transform moved each line): formatting and
    /// the channel hand-off. `cargo test -p spark-server --lib record_cost -- --ignored
    /// --nocapture`.
    #[test]
    #[ignore = "timing figure, run by hand"]
    fn record_cost_per_line() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../shared/reference/transcripts/monitor_first3_22ag_rt.txt");
        let text = std::fs::read_to_string(&path).expect("reference transcript");
        let full = text
            .lines()
            .find_map(|l| l.strip_prefix("M\t"))
            .expect("a monitor message");
        let message = spark_protocol::monitor::MonitorMessage::parse(full).unwrap();
        let spark_protocol::monitor::Scene::Full(mut scene) = message.scene else {
            panic!("the first message is a full state")
        };
        fn shift(nodes: &mut [Node], dx: f64) {
            for n in nodes {
                if let NodeKind::Transform(m) = &mut n.kind {
                    m.0[12] += dx;
                }
                shift(&mut n.children, dx);
            }
        }
        let out =
            std::env::temp_dir().join(format!("spark-record-cost-{}.log", std::process::id()));
        let mut r = Recorder::create(&out, 0.02).unwrap();
        let g = game(0.0);
        let lines = 500u64;
        let start = std::time::Instant::now();
        let mut handed = std::time::Duration::ZERO;
        for cycle in 1..=lines {
            shift(&mut scene, 0.01);
            // The simulation moves the scene it built; the copy stands for that build.
            let copy = scene.clone();
            let t = std::time::Instant::now();
            r.record(cycle, 1, &g, copy);
            handed += t.elapsed();
            // One line per 10 cycles of a fast server: leave the writer its share of time.
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        let sim = handed.as_secs_f64() * 1e6 / lines as f64;
        let writer_start = std::time::Instant::now();
        let stats = r.finish();
        let total = start.elapsed().as_secs_f64();
        eprintln!(
            "22 robots, every transform moving: {sim:.1} us per line on the simulation thread; writer kept up with {} of {lines} lines ({} skipped), {} B per line, {:.0} ms to drain at the end of {total:.1} s",
            stats.lines,
            r.skipped,
            stats.bytes / stats.lines.max(1),
            writer_start.elapsed().as_secs_f64() * 1e3
        );
        let _ = std::fs::remove_file(&out);
    }

    /// A writer stuck on its output (a pipe nobody reads yet): lines are skipped and
    /// counted, `record` never waits, and once the pipe is read the log is consistent: every
    /// partial line applies to the lines written before it.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_stuck_writer_skips_lines_and_the_log_stays_consistent() {
        use std::io::Read as _;
        use std::os::unix::fs::OpenOptionsExt as _;

        let dir = std::env::temp_dir().join(format!("spark-record-fifo-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fifo = dir.join("log.fifo");
        let _ = std::fs::remove_file(&fifo);
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if !made.is_ok_and(|s| s.success()) {
            eprintln!("no mkfifo here; skipped");
            return;
        }
        // Open the reading end first (O_NONBLOCK, Linux's value) so the writer's open
        // does not wait; nothing is read until the end.
        let mut reader = std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(0o4000)
            .open(&fifo)
            .unwrap();
        let mut r = Recorder::with_queue(&fifo, 0.02, 2).unwrap();
        // 300 transforms: a partial line with all of them moving is about 25 kB, so the
        // pipe (64 kB) and the writer's buffer fill within a few lines.
        let mut scene: Vec<Node> = (0..300)
            .map(|i| {
                Node::new(NodeKind::Transform(Matrix4::translation(
                    f64::from(i),
                    0.0,
                    0.0,
                )))
            })
            .collect();
        let g = game(0.0);
        let mut cycle = 0;
        while r.skipped < 20 {
            cycle += 1;
            assert!(cycle < 100_000, "never skipped");
            for n in &mut scene {
                if let NodeKind::Transform(m) = &mut n.kind {
                    m.0[13] += 0.01;
                }
            }
            r.record(cycle, 1, &g, scene.clone());
        }
        let skipped = r.skipped;
        // Drain the pipe while the writer finishes.
        let drain = std::thread::spawn(move || {
            let mut all = Vec::new();
            loop {
                let mut buf = [0u8; 1 << 16];
                match reader.read(&mut buf) {
                    Ok(0) => break,
                    Ok(n) => all.extend_from_slice(&buf[..n]),
                    Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                        std::thread::sleep(std::time::Duration::from_millis(1));
                    }
                    Err(e) => panic!("{e}"),
                }
            }
            all
        });
        let stats = r.finish();
        let text = String::from_utf8(drain.join().unwrap()).unwrap();
        assert_eq!(stats.lines as usize, text.lines().count());
        assert_eq!(
            stats.lines + skipped,
            cycle,
            "every line written or skipped"
        );
        let mut state = SceneState::new();
        for m in LogReader::new(text.as_bytes()) {
            state
                .update(m.unwrap())
                .expect("each line fits the ones before it");
        }
        // The last line written shows the scene as it was handed over.
        let y = state.scene.unwrap()[0].transform().unwrap().0[13];
        assert!(y > 0.0 && y <= cycle as f64 * 0.01 + 1e-9);
        let _ = std::fs::remove_dir_all(&dir);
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
        // Room for every line: nothing is skipped however slowly the writer starts.
        let mut r = Recorder::with_queue(&path, 0.2, 64).unwrap();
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
            r.record(cycle, 1, &g, scene);
        }
        let stats = r.finish();
        assert_eq!((due, r.skipped), (40, 0));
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
