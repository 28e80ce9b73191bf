//! Server configuration: command-line flags over an optional TOML file over SimSpark's defaults
//! (facts sheet §9).
//!
//! Precedence, lowest first: built-in defaults, the `--config` file, the `--train` preset
//! (from the file's `train = true` or the flag), then every flag given explicitly. So
//! `--train --real-time` means sync mode at real-time speed.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::time::Duration;

mod cli;
mod file;
mod flags;
mod rules;
mod timing;
pub use cli::{LogFlags, subcommand_flags};
pub use flags::{Cli, CliCommand, Flags};
pub use rules::RuleSettings;
pub use timing::Timing;

/// Everything the server needs to start.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    /// Address both listeners bind to (SimSpark: every interface).
    pub bind: IpAddr,
    /// Agent port (SimSpark 3100). 0 picks a free port; the startup line names it.
    pub agent_port: u16,
    /// Monitor/trainer port (SimSpark 3200). 0 picks a free port.
    pub monitor_port: u16,
    /// Agent sync mode: a cycle waits until every agent has sent `(syn)`.
    pub sync: bool,
    /// Keep 50 cycles per second of wall time; off = run as fast as possible.
    pub real_time: bool,
    /// Exact timing or SimSpark's (action lag and accelerometer sampling); by default
    /// SimSpark's without sync mode and exact with it ([`Timing::default_for`]).
    pub timing: Timing,
    /// In sync mode, disconnect an agent silent for this long.
    pub sync_timeout: Duration,
    /// Perceptions queued per client before whole messages are dropped.
    pub send_queue: usize,
    /// Largest frame accepted from a client; a larger one closes the connection.
    pub max_frame_len: usize,
    /// Report ground truth (`mypos`, `myorien`, `myquat`) to every agent from the start.
    pub ground_truth: bool,
    /// Tokio worker threads for the sockets.
    pub net_threads: usize,
    /// SimSpark's vision noise (calibration error and measurement noise); off = exact vision.
    pub vision_noise: bool,
    /// Seed of the vision noise: the same seed and command stream give the same perceptions.
    pub seed: u64,
    /// Address of the monitor listener when it differs from `bind` (e.g. loopback only).
    pub monitor_bind: Option<IpAddr>,
    /// Accept trainer commands on the monitor port (`--no-trainer` turns them off).
    pub trainer: bool,
    /// Write the game log (SimSpark's `sparkmonitor.log` format, §8) to this file.
    pub record: Option<PathBuf>,
    /// Simulated seconds between log lines (SimSpark's `$monitorLoggerStep`, 0.2).
    pub record_step: f64,
    /// Physics steps per 0.02 s cycle ([`crate::world::WorldConfig::substeps`]).
    pub substeps: usize,
    /// Where robots appear and where init and beam put them ([`crate::world::Spawn`]).
    pub spawn: crate::world::Spawn,
    /// ODE's auto-disable of bodies at rest ([`crate::world::WorldConfig::auto_disable`]).
    pub auto_disable: bool,
    /// The referee's parameters (SimSpark's `naosoccersim.rb` values unless the file's
    /// `[rules]` table or a rule flag changes them).
    pub rules: crate::game::Rules,
    /// Ask the kernel to keep idle CPUs from halting while the server runs
    /// ([`crate::cpu_wake`]); on with `--train`.
    pub hold_cpus_awake: bool,
    /// Hidden `--joint-fmax`: every joint's motor force limit replaced by this, N·m
    /// ([`crate::world::WorldConfig::fmax_override`]); a deliberately wrong model, for
    /// checking that the fidelity targets catch one.
    pub joint_fmax: Option<f64>,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            bind: IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            agent_port: 3100,
            monitor_port: 3200,
            sync: false,
            real_time: true,
            timing: Timing::default_for(false),
            sync_timeout: Duration::from_secs(10),
            send_queue: 64,
            max_frame_len: spark_protocol::codec::DEFAULT_MAX_FRAME_LEN,
            ground_truth: false,
            net_threads: 2,
            vision_noise: true,
            seed: 0,
            monitor_bind: None,
            trainer: true,
            record: None,
            record_step: crate::record::DEFAULT_STEP,
            substeps: crate::world::WorldConfig::default().substeps,
            spawn: crate::world::WorldConfig::default().spawn,
            auto_disable: crate::world::WorldConfig::default().auto_disable,
            rules: crate::game::Rules::default(),
            hold_cpus_awake: false,
            joint_fmax: None,
        }
    }
}

impl Config {
    /// The world's physics settings.
    pub fn world_config(&self) -> crate::world::WorldConfig {
        let mut world = crate::world::WorldConfig {
            substeps: self.substeps,
            spawn: self.spawn,
            auto_disable: self.auto_disable,
            fmax_override: self.joint_fmax,
            ..crate::world::WorldConfig::default()
        };
        self.timing.apply_to(&mut world);
        world
    }

    /// The network side's settings.
    pub fn net_config(&self) -> crate::net::NetConfig {
        crate::net::NetConfig {
            send_queue: self.send_queue,
            max_frame_len: self.max_frame_len,
            trainer: self.trainer,
        }
    }

    /// The `--train` preset: sync on, real time off, CPUs held awake.
    fn train_preset(&mut self) {
        self.sync = true;
        self.real_time = false;
        self.hold_cpus_awake = true;
    }

    /// The agent listener's address.
    pub fn agent_addr(&self) -> SocketAddr {
        SocketAddr::new(self.bind, self.agent_port)
    }

    /// The monitor listener's address (`monitor_bind`, else `bind`).
    pub fn monitor_addr(&self) -> SocketAddr {
        SocketAddr::new(self.monitor_bind.unwrap_or(self.bind), self.monitor_port)
    }

    /// Cycles between log lines: the record step in whole cycles (at least one).
    pub fn record_interval(&self) -> u64 {
        crate::record::interval_cycles(self.record_step)
    }

    /// `sync` / `no sync`, `real time` / `no real time`, the timing (`exact timing` /
    /// `simspark timing`), then what else is on: the mode part of the startup line.
    pub fn mode_description(&self) -> String {
        let mut s = String::from(if self.sync { "sync" } else { "no sync" });
        s.push_str(if self.real_time {
            ", real time"
        } else {
            ", no real time"
        });
        s.push_str(", ");
        s.push_str(self.timing.mode_word());
        if let Some(f) = self.joint_fmax {
            s.push_str(&format!(", joint fmax {f} N·m"));
        }
        if !self.trainer {
            s.push_str(", no trainer");
        }
        if let Some(path) = &self.record {
            s.push_str(&format!(", recording to {}", path.display()));
        }
        s
    }
}

/// A configuration problem, reported before anything starts.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The `--config` file could not be read.
    #[error("cannot read config file {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The `--config` file is not valid TOML for this server.
    #[error("config file {path}: {message}")]
    Toml {
        /// The file.
        path: PathBuf,
        /// The TOML parser's message (with line and column).
        message: String,
    },
    /// A value out of range.
    #[error("invalid setting {name}: {why}")]
    Invalid {
        /// The setting.
        name: &'static str,
        /// Why.
        why: &'static str,
    },
}

#[cfg(test)]
mod tests;
