//! Rolling statistics of a run and its CSV log (`progress.csv`).

use std::collections::VecDeque;
use std::io::Write as _;
use std::path::Path;

/// Episodes the rolling means cover.
pub const WINDOW: usize = 20;

/// One row of `progress.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Row {
    /// Optimiser steps.
    pub updates: u64,
    /// Environment steps.
    pub steps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Wall seconds of training (over every session of the run).
    pub seconds: f64,
    /// Environment steps per second since the previous row.
    pub steps_per_second: f64,
    /// Mean return of the last [`WINDOW`] episodes.
    pub mean_return: f64,
    /// Mean tracking error of the last episodes, degrees.
    pub tracking_deg: f64,
    /// Share of the last episodes that ended by a fall.
    pub fall_rate: f64,
    /// Failures the workers healed.
    pub reconnects: u64,
}

/// The CSV header.
pub const HEADER: &str =
    "updates,steps,episodes,seconds,steps_per_second,mean_return,tracking_deg,fall_rate,reconnects";

impl Row {
    /// The row as a CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{:.2},{:.1},{:.4},{:.3},{:.3},{}",
            self.updates,
            self.steps,
            self.episodes,
            self.seconds,
            self.steps_per_second,
            self.mean_return,
            self.tracking_deg,
            self.fall_rate,
            self.reconnects
        )
    }

    /// Parses a CSV line written by [`Row::csv`].
    pub fn parse(line: &str) -> Option<Row> {
        let f: Vec<&str> = line.trim().split(',').collect();
        if f.len() != 9 {
            return None;
        }
        Some(Row {
            updates: f[0].parse().ok()?,
            steps: f[1].parse().ok()?,
            episodes: f[2].parse().ok()?,
            seconds: f[3].parse().ok()?,
            steps_per_second: f[4].parse().ok()?,
            mean_return: f[5].parse().ok()?,
            tracking_deg: f[6].parse().ok()?,
            fall_rate: f[7].parse().ok()?,
            reconnects: f[8].parse().ok()?,
        })
    }
}

/// Reads every row of a CSV log (missing file: none).
pub fn read_log(path: &Path) -> Vec<Row> {
    std::fs::read_to_string(path)
        .map(|t| t.lines().skip(1).filter_map(Row::parse).collect())
        .unwrap_or_default()
}

/// Appends a row, writing the header first into a new file.
pub fn append(path: &Path, row: &Row) -> std::io::Result<()> {
    let new = !path.exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)?;
    if new {
        writeln!(f, "{HEADER}")?;
    }
    writeln!(f, "{}", row.csv())
}

/// The last episodes' results.
#[derive(Debug, Default)]
pub struct Recent {
    episodes: VecDeque<(f64, f64, bool)>,
}

impl Recent {
    /// Adds an episode.
    pub fn push(&mut self, ret: f64, tracking_deg: f64, fallen: bool) {
        if self.episodes.len() == WINDOW {
            self.episodes.pop_front();
        }
        self.episodes.push_back((ret, tracking_deg, fallen));
    }

    /// Mean return, mean tracking error and fall rate (zeros before the first episode).
    pub fn means(&self) -> (f64, f64, f64) {
        let n = self.episodes.len().max(1) as f64;
        let (r, t, f) = self
            .episodes
            .iter()
            .fold((0.0, 0.0, 0.0), |(r, t, f), (er, et, ef)| {
                (r + er, t + et, f + f64::from(u8::from(*ef)))
            });
        (r / n, t / n, f / n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip() {
        let r = Row {
            updates: 3,
            steps: 60,
            episodes: 1,
            seconds: 1.5,
            steps_per_second: 40.0,
            mean_return: 2.25,
            tracking_deg: 4.5,
            fall_rate: 0.0,
            reconnects: 1,
        };
        assert_eq!(Row::parse(&r.csv()), Some(r));
        assert_eq!(Row::parse(HEADER), None);
    }
}

/// Where the workers' time went, summed over updates.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TimingSums {
    /// Seconds waiting for servers (simulation and network).
    pub wire: f64,
    /// Seconds of policy inference.
    pub inference: f64,
    /// Seconds of gradients and optimiser steps.
    pub learn: f64,
    /// Environment steps.
    pub steps: u64,
}

impl TimingSums {
    /// Adds one update.
    pub fn add(&mut self, t: &crate::a3c::Timing, steps: usize) {
        self.wire += t.wire;
        self.inference += t.inference;
        self.learn += t.learn;
        self.steps += steps as u64;
    }

    /// Microseconds per environment step: server and network, inference, learning.
    pub fn per_step_us(&self) -> (f64, f64, f64) {
        let n = self.steps.max(1) as f64 / 1e6;
        (self.wire / n, self.inference / n, self.learn / n)
    }

    /// `server+net 410 µs | inference 60 µs | learning 120 µs` per step.
    pub fn describe(&self) -> String {
        let (w, i, l) = self.per_step_us();
        format!("per step: server+net {w:.0} µs, inference {i:.0} µs, learning {l:.0} µs")
    }
}
