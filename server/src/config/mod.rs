//! Server configuration: command-line flags over an optional TOML file over SimSpark's defaults
//! (facts sheet §9).
//!
//! Precedence, lowest first: built-in defaults, the `--config` file, the `--train` preset
//! (from the file's `train = true` or the flag), then every flag given explicitly. So
//! `--train --real-time` means sync mode at real-time speed.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::{Args, Parser, Subcommand};
use serde::Deserialize;

mod rules;
pub use rules::RuleSettings;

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
    /// Reproduce SimSpark's one-cycle action lag (§1.5) instead of exact sync.
    pub simspark_lag: bool,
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
    /// rapier solver iterations per physics step
    /// ([`crate::world::WorldConfig::solver_iterations`]).
    pub solver_iterations: usize,
    /// PGS iterations inside each solver iteration
    /// ([`crate::world::WorldConfig::pgs_iterations`]).
    pub pgs_iterations: usize,
    /// How robots are split into multibodies ([`crate::world::Articulation`]).
    pub articulation: crate::world::Articulation,
    /// The referee's parameters (SimSpark's `naosoccersim.rb` values unless the file's
    /// `[rules]` table or a rule flag changes them).
    pub rules: crate::game::Rules,
}

impl Default for Config {
    fn default() -> Self {
        Config {
            bind: IpAddr::V4(Ipv4Addr::UNSPECIFIED),
            agent_port: 3100,
            monitor_port: 3200,
            sync: false,
            real_time: true,
            simspark_lag: false,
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
            solver_iterations: crate::world::WorldConfig::default().solver_iterations,
            pgs_iterations: crate::world::WorldConfig::default().pgs_iterations,
            articulation: crate::world::WorldConfig::default().articulation,
            rules: crate::game::Rules::default(),
        }
    }
}

impl Config {
    /// The world's physics settings.
    pub fn world_config(&self) -> crate::world::WorldConfig {
        crate::world::WorldConfig {
            substeps: self.substeps,
            solver_iterations: self.solver_iterations,
            pgs_iterations: self.pgs_iterations,
            articulation: self.articulation,
            ..crate::world::WorldConfig::default()
        }
    }

    /// The network side's settings.
    pub fn net_config(&self) -> crate::net::NetConfig {
        crate::net::NetConfig {
            send_queue: self.send_queue,
            max_frame_len: self.max_frame_len,
            trainer: self.trainer,
        }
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

    /// `sync` / `no sync`, `real time` / `no real time`, plus `simspark lag` when on: the
    /// mode part of the startup line.
    pub fn mode_description(&self) -> String {
        let mut s = String::from(if self.sync { "sync" } else { "no sync" });
        s.push_str(if self.real_time {
            ", real time"
        } else {
            ", no real time"
        });
        if self.simspark_lag {
            s.push_str(", simspark lag");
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

/// The TOML file: every key optional, unknown keys refused so a typo is not silently ignored.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
struct FileConfig {
    bind: Option<IpAddr>,
    agent_port: Option<u16>,
    monitor_port: Option<u16>,
    sync: Option<bool>,
    real_time: Option<bool>,
    train: Option<bool>,
    simspark_lag: Option<bool>,
    sync_timeout: Option<f64>,
    send_queue: Option<usize>,
    max_frame_len: Option<usize>,
    ground_truth: Option<bool>,
    net_threads: Option<usize>,
    vision_noise: Option<bool>,
    seed: Option<u64>,
    monitor_bind: Option<IpAddr>,
    trainer: Option<bool>,
    record: Option<PathBuf>,
    record_step: Option<f64>,
    substeps: Option<usize>,
    solver_iterations: Option<usize>,
    pgs_iterations: Option<usize>,
    articulation: Option<crate::world::Articulation>,
    rules: Option<RuleSettings>,
}

/// `spark-server`: the command line.
#[derive(Debug, Parser)]
#[command(
    name = "spark-server",
    version,
    about = "Spark-RS: a RoboCup 3D simulation server speaking SimSpark's protocol"
)]
pub struct Cli {
    /// Server flags.
    #[command(flatten)]
    pub flags: Flags,
    /// A subcommand (without one, the server runs).
    #[command(subcommand)]
    pub command: Option<CliCommand>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum CliCommand {
    /// Benchmark: start this binary in --train mode against raw TCP agents and report
    /// cycles/s and server CPU time per cycle, next to the bare physics step rate; with
    /// --real-time, the cycle start lateness of the real-time loop instead.
    Bench(crate::bench::BenchArgs),
    /// Serve a recorded game log on the monitor port (pause, step and seek by commands).
    Replay(crate::replay::ReplayArgs),
    /// Draw the scene at one moment of a game log into a PNG.
    Snapshot(crate::snapshot::SnapshotArgs),
}

/// The server's flags (also usable with a subcommand).
#[derive(Debug, Clone, Default, Args)]
pub struct Flags {
    /// TOML file with the same settings (kebab-case keys: agent-port, real-time, ...).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
    /// Address to listen on [default: 0.0.0.0].
    #[arg(long, value_name = "ADDR")]
    pub bind: Option<IpAddr>,
    /// Agent port [default: 3100]; 0 picks a free one.
    #[arg(long, value_name = "PORT")]
    pub agent_port: Option<u16>,
    /// Monitor/trainer port [default: 3200]; 0 picks a free one.
    #[arg(long, value_name = "PORT")]
    pub monitor_port: Option<u16>,
    /// Agent sync mode: every cycle waits for `(syn)` from every agent.
    #[arg(long, overrides_with = "no_sync")]
    pub sync: bool,
    /// Turn sync mode off (after a config file or --train turned it on).
    #[arg(long)]
    pub no_sync: bool,
    /// Keep 50 cycles/s of wall time (the default).
    #[arg(long, overrides_with = "no_real_time")]
    pub real_time: bool,
    /// Run as fast as possible.
    #[arg(long)]
    pub no_real_time: bool,
    /// Preset for learning: sync on, real time off (explicit flags still win).
    #[arg(long)]
    pub train: bool,
    /// Reproduce SimSpark's one-cycle action lag: a command shows two perceptions later.
    #[arg(long)]
    pub simspark_lag: bool,
    /// Sync mode: disconnect an agent silent for this many seconds [default: 10].
    #[arg(long, value_name = "SECONDS")]
    pub sync_timeout: Option<f64>,
    /// Perceptions queued per client before whole messages are dropped [default: 64].
    #[arg(long, value_name = "MESSAGES")]
    pub send_queue: Option<usize>,
    /// Largest accepted frame in bytes [default: 1048576].
    #[arg(long, value_name = "BYTES")]
    pub max_frame_len: Option<usize>,
    /// Report ground-truth torso pose to every agent (mypos, myorien, myquat).
    #[arg(long)]
    pub ground_truth: bool,
    /// Network threads [default: 2].
    #[arg(long, value_name = "N")]
    pub net_threads: Option<usize>,
    /// SimSpark's vision noise, `on` or `off` (exact vision) [default: on].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    pub vision_noise: Option<bool>,
    /// Seed of the vision noise [default: 0].
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Address of the monitor port when it differs from --bind (e.g. 127.0.0.1).
    #[arg(long, value_name = "ADDR")]
    pub monitor_bind: Option<IpAddr>,
    /// Refuse trainer commands on the monitor port (the scene stream still flows).
    #[arg(long)]
    pub no_trainer: bool,
    /// Write the game log to FILE (SimSpark's sparkmonitor.log format).
    #[arg(long, value_name = "FILE")]
    pub record: Option<PathBuf>,
    /// Simulated seconds between log lines [default: 0.2].
    #[arg(long, value_name = "SECONDS")]
    pub record_step: Option<f64>,
    /// Physics steps per 0.02 s cycle [default: 1].
    #[arg(long, value_name = "N")]
    pub substeps: Option<usize>,
    /// rapier solver iterations per physics step [default: 1].
    #[arg(long, value_name = "N")]
    pub solver_iterations: Option<usize>,
    /// PGS iterations inside each solver iteration [default: 12].
    #[arg(long, value_name = "N")]
    pub pgs_iterations: Option<usize>,
    /// `limbs`: torso, legs and arms as five multibodies, the limbs welded to the torso;
    /// `whole`: one multibody per robot (1.6 times the cost) [default: limbs].
    #[arg(long, value_name = "limbs|whole")]
    pub articulation: Option<crate::world::Articulation>,
    /// Length of a half in simulated seconds [default: 300]; more rules in the config file's
    /// `[rules]` table.
    #[arg(long, value_name = "SECONDS")]
    pub half_time: Option<f64>,
    /// Play one half only.
    #[arg(long)]
    pub single_half: bool,
    /// Kick off by itself after --wait-before-kick-off seconds (no trainer or monitor needed).
    #[arg(long)]
    pub automatic_kick_off: bool,
    /// Seconds before the automatic kick-off [default: 30].
    #[arg(long, value_name = "SECONDS")]
    pub wait_before_kick_off: Option<f64>,
}

fn parse_on_off(s: &str) -> Result<bool, String> {
    match s {
        "on" => Ok(true),
        "off" => Ok(false),
        _ => Err(format!("expected on or off, got {s:?}")),
    }
}

impl Flags {
    /// Resolves defaults, the config file, the preset and the flags into one [`Config`].
    pub fn resolve(&self) -> Result<Config, ConfigError> {
        let file = match &self.config {
            Some(path) => read_file(path)?,
            None => FileConfig::default(),
        };
        let mut c = Config::default();
        let timeout = |s: f64| {
            if s.is_finite() && s > 0.0 && s < 1e9 {
                Ok(Duration::from_secs_f64(s))
            } else {
                Err(ConfigError::Invalid {
                    name: "sync-timeout",
                    why: "must be a positive number of seconds",
                })
            }
        };
        // The file, key by key.
        if let Some(v) = file.bind {
            c.bind = v;
        }
        if let Some(v) = file.agent_port {
            c.agent_port = v;
        }
        if let Some(v) = file.monitor_port {
            c.monitor_port = v;
        }
        if file.train == Some(true) {
            c.sync = true;
            c.real_time = false;
        }
        if let Some(v) = file.sync {
            c.sync = v;
        }
        if let Some(v) = file.real_time {
            c.real_time = v;
        }
        if let Some(v) = file.simspark_lag {
            c.simspark_lag = v;
        }
        if let Some(v) = file.sync_timeout {
            c.sync_timeout = timeout(v)?;
        }
        if let Some(v) = file.send_queue {
            c.send_queue = v;
        }
        if let Some(v) = file.max_frame_len {
            c.max_frame_len = v;
        }
        if let Some(v) = file.ground_truth {
            c.ground_truth = v;
        }
        if let Some(v) = file.net_threads {
            c.net_threads = v;
        }
        if let Some(v) = file.vision_noise {
            c.vision_noise = v;
        }
        if let Some(v) = file.seed {
            c.seed = v;
        }
        if let Some(v) = file.monitor_bind {
            c.monitor_bind = Some(v);
        }
        if let Some(v) = file.trainer {
            c.trainer = v;
        }
        if let Some(v) = file.record {
            c.record = Some(v);
        }
        if let Some(v) = file.record_step {
            c.record_step = v;
        }
        // Then the command line.
        if self.train {
            c.sync = true;
            c.real_time = false;
        }
        if let Some(v) = self.bind {
            c.bind = v;
        }
        if let Some(v) = self.agent_port {
            c.agent_port = v;
        }
        if let Some(v) = self.monitor_port {
            c.monitor_port = v;
        }
        if self.sync {
            c.sync = true;
        }
        if self.no_sync {
            c.sync = false;
        }
        if self.real_time {
            c.real_time = true;
        }
        if self.no_real_time {
            c.real_time = false;
        }
        if self.simspark_lag {
            c.simspark_lag = true;
        }
        if let Some(v) = self.sync_timeout {
            c.sync_timeout = timeout(v)?;
        }
        if let Some(v) = self.send_queue {
            c.send_queue = v;
        }
        if let Some(v) = self.max_frame_len {
            c.max_frame_len = v;
        }
        if self.ground_truth {
            c.ground_truth = true;
        }
        if let Some(v) = self.net_threads {
            c.net_threads = v;
        }
        if let Some(v) = self.vision_noise {
            c.vision_noise = v;
        }
        if let Some(v) = self.seed {
            c.seed = v;
        }
        if let Some(v) = self.monitor_bind {
            c.monitor_bind = Some(v);
        }
        if self.no_trainer {
            c.trainer = false;
        }
        if let Some(v) = &self.record {
            c.record = Some(v.clone());
        }
        if let Some(v) = self.record_step {
            c.record_step = v;
        }
        if let Some(v) = file.substeps {
            c.substeps = v;
        }
        if let Some(v) = file.solver_iterations {
            c.solver_iterations = v;
        }
        if let Some(v) = self.substeps {
            c.substeps = v;
        }
        if let Some(v) = self.solver_iterations {
            c.solver_iterations = v;
        }
        if let Some(v) = file.pgs_iterations {
            c.pgs_iterations = v;
        }
        if let Some(v) = self.pgs_iterations {
            c.pgs_iterations = v;
        }
        if let Some(v) = file.articulation {
            c.articulation = v;
        }
        if let Some(v) = self.articulation {
            c.articulation = v;
        }
        if !(1..=64).contains(&c.pgs_iterations) {
            return Err(ConfigError::Invalid {
                name: "pgs-iterations",
                why: "must be 1 to 64",
            });
        }
        if !(1..=64).contains(&c.substeps) {
            return Err(ConfigError::Invalid {
                name: "substeps",
                why: "must be 1 to 64",
            });
        }
        if !(1..=64).contains(&c.solver_iterations) {
            return Err(ConfigError::Invalid {
                name: "solver-iterations",
                why: "must be 1 to 64",
            });
        }
        if !crate::record::valid_step(c.record_step) {
            return Err(ConfigError::Invalid {
                name: "record-step",
                why: "must be a whole number of 0.02 s cycles, at most 3600 s",
            });
        }
        if c.send_queue == 0 {
            return Err(ConfigError::Invalid {
                name: "send-queue",
                why: "must be at least 1",
            });
        }
        if c.max_frame_len == 0 {
            return Err(ConfigError::Invalid {
                name: "max-frame-len",
                why: "must be at least 1",
            });
        }
        if let Some(r) = &file.rules {
            r.apply(&mut c.rules);
        }
        RuleSettings {
            half_time: self.half_time,
            single_half_time: self.single_half.then_some(true),
            automatic_kick_off: self.automatic_kick_off.then_some(true),
            wait_before_kick_off: self.wait_before_kick_off,
            ..RuleSettings::default()
        }
        .apply(&mut c.rules);
        rules::validate(&c.rules)?;
        c.net_threads = c.net_threads.clamp(1, 64);
        Ok(c)
    }
}

fn read_file(path: &Path) -> Result<FileConfig, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| ConfigError::Toml {
        path: path.to_owned(),
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests;
