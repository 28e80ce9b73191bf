//! The command line: flags and subcommands, and how they resolve with the file and the
//! preset into one [`Config`].

use std::net::IpAddr;
use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, Parser, Subcommand};

use super::file::{FileConfig, read_file};
use super::{Config, ConfigError, RuleSettings, Timing, rules};

/// `spark-server`: the command line.
#[derive(Debug, Parser)]
#[command(
    name = "spark-server",
    version,
    about = "Spark-RS: a RoboCup 3D simulation server speaking SimSpark's protocol"
)]
pub struct Cli {
    /// Server flags (those of the server a subcommand runs also after it, see
    /// [`Cli::try_parse_args`]).
    #[command(flatten)]
    pub flags: Flags,
    /// The log level.
    #[command(flatten)]
    pub log: super::LogFlags,
    /// A subcommand (without one, the server runs).
    #[command(subcommand)]
    pub command: Option<CliCommand>,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub enum CliCommand {
    /// Benchmark: start this binary in --train mode against raw TCP agents and report
    /// cycles/s and server CPU time per cycle, next to the bare physics step rate; with
    /// --real-time, the cycle start lateness of the real-time loop instead. Its servers
    /// listen on free loopback ports unless the network flags say otherwise.
    Bench(crate::bench::BenchArgs),
    /// Replay recordings from the real SimSpark (shared/reference/trajectories/*.txt)
    /// against this binary started as a server with SimSpark's timing, and report how far its
    /// answers are: joints, sensors, foot loads and strikes, torso and ball, the targets.
    Fidelity(crate::fidelity::FidelityArgs),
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
    /// Preset for learning: sync on, real time off, CPUs held awake (explicit flags still
    /// win).
    #[arg(long)]
    pub train: bool,
    /// Keep idle CPUs from halting while the server runs (Linux CPU latency QoS, needs write
    /// access to /dev/cpu_dma_latency): a sync cycle waits for several wake-ups, and a
    /// halted CPU is slow to wake, on virtual machines most.
    #[arg(long, overrides_with = "no_hold_cpus_awake")]
    pub hold_cpus_awake: bool,
    /// Let idle CPUs halt (after --train or a config file held them awake).
    #[arg(long)]
    pub no_hold_cpus_awake: bool,
    /// `exact`: the perception after an action shows its effect; `simspark`: SimSpark's
    /// one-cycle action lag (a command shows two perceptions later) and ACC sampled before
    /// the step [default: simspark, exact with --sync or --train].
    #[arg(long, value_name = "exact|simspark")]
    pub timing: Option<Timing>,
    /// Exact timing (the same as --timing exact).
    #[arg(long, conflicts_with_all = ["timing", "simspark_lag"])]
    pub exact: bool,
    /// SimSpark's timing (the same as --timing simspark).
    #[arg(long, conflicts_with = "timing")]
    pub simspark_lag: bool,
    /// Replace every joint's motor force limit (FMax) by N N·m: a deliberately wrong model,
    /// for checking that the fidelity targets catch one.
    #[arg(long, value_name = "N", hide = true)]
    pub joint_fmax: Option<f64>,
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
    /// Physics steps per 0.02 s cycle, each of 0.02 s / N [default: 1, as SimSpark].
    #[arg(long, value_name = "N")]
    pub substeps: Option<usize>,
    /// `standing`: robots appear standing and init/beam put the soles on the ground;
    /// `simspark`: built in the air at (0, -1, 1.5), init/beam put the torso at 0.4 m
    /// [default: standing].
    #[arg(long, value_name = "standing|simspark")]
    pub spawn: Option<crate::world::Spawn>,
    /// ODE's auto-disable of bodies at rest, `on` (SimSpark's setting) or `off` [default: on].
    #[arg(long, value_name = "on|off", value_parser = parse_on_off)]
    pub auto_disable: Option<bool>,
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
        // Settings that are a plain value in the file and an optional value on the command
        // line: the file's, then the flag's.
        macro_rules! layer {
            ($src:expr; $($field:ident),* $(,)?) => {
                $(if let Some(v) = $src.$field {
                    c.$field = v;
                })*
            };
        }
        // The file, key by key.
        if file.train == Some(true) {
            c.train_preset();
        }
        layer!(file; bind, agent_port, monitor_port, sync, real_time, send_queue,
            max_frame_len, ground_truth, net_threads, vision_noise, seed, trainer, record_step,
            hold_cpus_awake, substeps, spawn, auto_disable);
        // The timing: the file's `timing` or `simspark-lag`, then the flags; without either,
        // the default for the resolved sync mode (below).
        let file_lag = file
            .simspark_lag
            .map(|on| if on { Timing::SimSpark } else { Timing::Exact });
        if file.timing.is_some() && file_lag.is_some() && file.timing != file_lag {
            return Err(ConfigError::Invalid {
                name: "timing",
                why: "the file's timing and simspark-lag keys disagree",
            });
        }
        let mut timing = file.timing.or(file_lag);
        if let Some(v) = file.sync_timeout {
            c.sync_timeout = timeout(v)?;
        }
        if let Some(v) = file.monitor_bind {
            c.monitor_bind = Some(v);
        }
        if let Some(v) = file.record {
            c.record = Some(v);
        }
        // Then the command line: the preset, the valued flags, the switches.
        if self.train {
            c.train_preset();
        }
        layer!(self; bind, agent_port, monitor_port, send_queue, max_frame_len, net_threads,
            vision_noise, seed, record_step, substeps, spawn, auto_disable);
        if let Some(t) = self
            .timing
            .or(self.exact.then_some(Timing::Exact))
            .or(self.simspark_lag.then_some(Timing::SimSpark))
        {
            timing = Some(t);
        }
        c.joint_fmax = self.joint_fmax;
        if let Some(v) = self.sync_timeout {
            c.sync_timeout = timeout(v)?;
        }
        if let Some(v) = self.monitor_bind {
            c.monitor_bind = Some(v);
        }
        if let Some(v) = &self.record {
            c.record = Some(v.clone());
        }
        for (on, off, setting) in [
            (self.sync, self.no_sync, &mut c.sync),
            (self.real_time, self.no_real_time, &mut c.real_time),
            (
                self.hold_cpus_awake,
                self.no_hold_cpus_awake,
                &mut c.hold_cpus_awake,
            ),
            (self.ground_truth, false, &mut c.ground_truth),
            (false, self.no_trainer, &mut c.trainer),
        ] {
            if on {
                *setting = true;
            }
            if off {
                *setting = false;
            }
        }
        c.timing = timing.unwrap_or(Timing::default_for(c.sync));
        if c.joint_fmax.is_some_and(|f| !(f.is_finite() && f > 0.0)) {
            return Err(ConfigError::Invalid {
                name: "joint-fmax",
                why: "must be a positive number of N·m",
            });
        }
        if !(1..=64).contains(&c.substeps) {
            return Err(ConfigError::Invalid {
                name: "substeps",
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
