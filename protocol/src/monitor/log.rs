//! SimSpark's monitor log (`sparkmonitor.log`, §8): one monitor message per line,
//! newline-terminated, no length prefix.

use std::io::{self, BufRead, Write};

use crate::error::ParseError;

use super::MonitorMessage;

/// Why a log line could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LogError {
    /// Reading the file failed.
    #[error("reading the log failed: {0}")]
    Io(#[from] io::Error),
    /// A line is not a monitor message. `line` counts from 1; the error's offset is within
    /// the line.
    #[error("log line {line}: {error}")]
    Parse {
        /// The line number, from 1.
        line: usize,
        /// What was wrong.
        error: ParseError,
    },
}

/// Parses one log line; a trailing `\n` or `\r\n` is ignored.
pub fn parse_line(line: &str) -> Result<MonitorMessage, ParseError> {
    let line = line.strip_suffix('\n').unwrap_or(line);
    let line = line.strip_suffix('\r').unwrap_or(line);
    MonitorMessage::parse(line)
}

/// Appends a message as a log line (with its newline).
pub fn write_line(out: &mut String, message: &MonitorMessage) {
    message.write(out);
    out.push('\n');
}

/// Reads a log line by line. Blank lines are skipped; a bad line is reported and reading
/// can go on with the next one.
#[derive(Debug)]
pub struct LogReader<R> {
    input: R,
    buf: String,
    line: usize,
}

impl<R: BufRead> LogReader<R> {
    /// Reads from `input`.
    pub fn new(input: R) -> LogReader<R> {
        LogReader {
            input,
            buf: String::new(),
            line: 0,
        }
    }

    /// The number of the line read last (from 1).
    pub fn line_number(&self) -> usize {
        self.line
    }

    /// The text of the line read last, without its newline (useful to keep a raw copy).
    pub fn last_line(&self) -> &str {
        self.buf.trim_end_matches(['\n', '\r'])
    }
}

impl<R: BufRead> Iterator for LogReader<R> {
    type Item = Result<MonitorMessage, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            self.buf.clear();
            match self.input.read_line(&mut self.buf) {
                Ok(0) => return None,
                Ok(_) => {}
                Err(e) => return Some(Err(LogError::Io(e))),
            }
            self.line += 1;
            if self.buf.trim().is_empty() {
                continue;
            }
            let line = self.line;
            return Some(parse_line(&self.buf).map_err(|error| LogError::Parse { line, error }));
        }
    }
}

/// Writes messages as log lines, formatting each into one reused buffer.
#[derive(Debug)]
pub struct LogWriter<W> {
    output: W,
    buf: String,
}

impl<W: Write> LogWriter<W> {
    /// Writes to `output`.
    pub fn new(output: W) -> LogWriter<W> {
        LogWriter {
            output,
            buf: String::new(),
        }
    }

    /// Writes one message and its newline.
    pub fn write(&mut self, message: &MonitorMessage) -> io::Result<()> {
        self.buf.clear();
        write_line(&mut self.buf, message);
        self.output.write_all(self.buf.as_bytes())
    }

    /// Flushes the output.
    pub fn flush(&mut self) -> io::Result<()> {
        self.output.flush()
    }

    /// Gives the output back.
    pub fn into_inner(self) -> W {
        self.output
    }
}
