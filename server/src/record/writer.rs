//! The log writer thread: takes whole lines from the recorder's channel and writes them to
//! the file, flushing whenever it has caught up. The first write error ends it (with an error
//! log line); the recorder then sees the channel closed and stops formatting lines.

use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::thread::JoinHandle;

use tracing::error;

use super::WriterStats;

/// Starts the writer for `file` (named `path` in log lines).
pub(super) fn spawn(
    file: File,
    path: PathBuf,
    lines: Receiver<Vec<u8>>,
) -> std::io::Result<JoinHandle<WriterStats>> {
    std::thread::Builder::new()
        .name("spark-record".into())
        .spawn(move || run(file, &path, &lines))
}

fn run(file: File, path: &std::path::Path, lines: &Receiver<Vec<u8>>) -> WriterStats {
    let mut out = BufWriter::with_capacity(1 << 16, file);
    let mut stats = WriterStats::default();
    let fail = |stats: &mut WriterStats, e: std::io::Error| {
        error!(
            "game log {}: write failed ({e}); recording stopped, the game goes on",
            path.display()
        );
        stats.failed = true;
    };
    while let Ok(line) = lines.recv() {
        let mut next = Some(line);
        while let Some(line) = next.take() {
            if let Err(e) = out.write_all(&line) {
                fail(&mut stats, e);
                return stats;
            }
            stats.lines += 1;
            stats.bytes += line.len() as u64;
            next = lines.try_recv().ok();
        }
        // Caught up: put what is written on disk, so a killed server leaves whole lines.
        if let Err(e) = out.flush() {
            fail(&mut stats, e);
            return stats;
        }
    }
    if let Err(e) = out.flush() {
        fail(&mut stats, e);
    }
    stats
}
