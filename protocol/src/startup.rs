//! The one line `spark-server` prints on stdout once both ports are bound: what it listens on
//! and in which mode. Scripts, the agent's server launcher and the end-to-end tests wait for
//! it and read the ports from it (the ports may have been chosen by the system, `--agent-port
//! 0`), so its layout is a contract kept here beside the protocol.
//!
//! ```text
//! spark-server listening: agents 127.0.0.1:40001, monitors 127.0.0.1:40002, sync, no real time, exact timing
//! ```

use std::fmt;
use std::net::SocketAddr;

/// The mode word of a server that holds the CPUs out of idle states (`--hold-cpus-awake`).
pub const CPUS_HELD_AWAKE: &str = "CPUs held awake";

/// The mode word of a server whose perception after an action shows its effect.
pub const TIMING_EXACT: &str = "exact timing";

/// The mode word of a server keeping SimSpark's timing: the one-cycle action lag and the
/// accelerometer sampled before the step.
pub const TIMING_SIMSPARK: &str = "simspark timing";

/// The flags that bind `spark-server` to loopback on ports the system picks, which its
/// startup line then names: what launchers and tests start a private server with.
pub const LOOPBACK_FREE_PORTS: [&str; 6] = [
    "--bind",
    "127.0.0.1",
    "--agent-port",
    "0",
    "--monitor-port",
    "0",
];

const PREFIX: &str = "spark-server listening: agents ";
const MONITORS: &str = ", monitors ";

/// The startup line's parts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StartupLine {
    /// Where agents connect.
    pub agents: SocketAddr,
    /// Where monitors and trainers connect.
    pub monitors: SocketAddr,
    /// The mode, comma-separated words such as `sync, no real time, CPUs held awake`.
    pub mode: String,
}

impl StartupLine {
    /// Reads a startup line (surrounding whitespace allowed); `None` if `line` is not one.
    pub fn parse(line: &str) -> Option<StartupLine> {
        let rest = line.trim().strip_prefix(PREFIX)?;
        let (agents, rest) = rest.split_once(MONITORS)?;
        let (monitors, mode) = rest.split_once(", ").unwrap_or((rest, ""));
        Some(StartupLine {
            agents: agents.parse().ok()?,
            monitors: monitors.parse().ok()?,
            mode: mode.to_owned(),
        })
    }

    /// Whether the mode lists `word` (one whole comma-separated item, e.g. `sync`).
    pub fn has_mode(&self, word: &str) -> bool {
        self.mode.split(", ").any(|w| w == word)
    }
}

impl fmt::Display for StartupLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{PREFIX}{}{MONITORS}{}", self.agents, self.monitors)?;
        if !self.mode.is_empty() {
            write!(f, ", {}", self.mode)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_mode_words() {
        let text = "spark-server listening: agents 127.0.0.1:40001, monitors [::1]:40002, sync, no real time, CPUs held awake\n";
        let line = StartupLine::parse(text).expect("a startup line");
        assert_eq!(line.agents, "127.0.0.1:40001".parse().unwrap());
        assert_eq!(line.monitors, "[::1]:40002".parse().unwrap());
        assert!(line.has_mode("sync") && line.has_mode(CPUS_HELD_AWAKE));
        assert!(!line.has_mode("real time") && !line.has_mode("no sync"));
        assert_eq!(line.to_string(), text.trim_end());
        assert_eq!(StartupLine::parse(&line.to_string()), Some(line));
    }

    #[test]
    fn other_lines_are_not_startup_lines() {
        for text in [
            "",
            "hello",
            "spark-server listening: agents nowhere, monitors 127.0.0.1:1, sync",
            "spark-server listening: agents 127.0.0.1:1",
            "spark-server replay listening: monitors 127.0.0.1:3200, 10 lines of game.log",
        ] {
            assert_eq!(StartupLine::parse(text), None, "{text:?}");
        }
        let bare =
            StartupLine::parse("spark-server listening: agents 1.2.3.4:5, monitors 1.2.3.4:6")
                .expect("no mode is still a line");
        assert_eq!(bare.mode, "");
    }
}
