//! The log writer thread: takes the simulation's entries from the recorder's channel, turns
//! each into a log line with the log's own delta state (a full state first, on every change
//! of structure and at least every [`super::FULL_STATE_EVERY`] s), writes it, and flushes
//! whenever it has caught up. The first write error ends it (with an error log line); the
//! recorder then sees the channel closed and stops handing entries over.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::thread::JoinHandle;

use tracing::error;

use super::{Entry, WriterStats};
use crate::monitor::stream::{Frame, MonitorStream};

/// Starts the writer for `file` (named `path` in log lines); a full state at least every
/// `full_every` cycles.
pub(super) fn spawn(
    file: File,
    path: PathBuf,
    entries: Receiver<Entry>,
    full_every: u64,
) -> std::io::Result<JoinHandle<WriterStats>> {
    std::thread::Builder::new()
        .name("spark-record".into())
        .spawn(move || {
            let mut w = Writer {
                out: BufWriter::with_capacity(1 << 16, file),
                stream: MonitorStream::new(),
                last_full: None,
                full_every,
                line: String::new(),
                stats: WriterStats::default(),
            };
            if let Err(e) = w.run(&entries) {
                error!(
                    "game log {}: write failed ({e}); recording stopped, the game goes on",
                    path.display()
                );
                w.stats.failed = true;
            }
            w.stats
        })
}

struct Writer {
    out: BufWriter<File>,
    stream: MonitorStream,
    last_full: Option<u64>,
    full_every: u64,
    line: String,
    stats: WriterStats,
}

impl Writer {
    fn run(&mut self, entries: &Receiver<Entry>) -> std::io::Result<()> {
        while let Ok(entry) = entries.recv() {
            let mut next = Some(entry);
            while let Some(entry) = next.take() {
                self.write(&entry)?;
                next = entries.try_recv().ok();
            }
            // Caught up: put what is written on disk, so a killed server leaves whole lines.
            self.out.flush()?;
        }
        self.out.flush()
    }

    fn write(&mut self, entry: &Entry) -> std::io::Result<()> {
        if self
            .last_full
            .is_some_and(|last| entry.cycle.saturating_sub(last) >= self.full_every)
        {
            self.stream.request_full();
        }
        let frame = Frame {
            structure: entry.structure,
            game: &entry.game,
            scene: &entry.scene,
        };
        let pending = self.stream.next(&frame);
        self.line.clear();
        spark_protocol::monitor::log::write_line(&mut self.line, &pending.message);
        self.out.write_all(self.line.as_bytes())?;
        if pending.message.is_full() {
            self.last_full = Some(entry.cycle);
        }
        self.stream.delivered(pending);
        self.stats.lines += 1;
        self.stats.bytes += self.line.len() as u64;
        Ok(())
    }
}
