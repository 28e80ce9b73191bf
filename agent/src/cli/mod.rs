//! Command-line interface of `spark-agent`.
//!
//! The flags that say where servers come from (`--server`, `--server-bin`) and the log level
//! may stand before or after the subcommand; a server flag with a subcommand that starts no
//! server (or more than one `--server` where one is used) is an error, not ignored.

mod bench;
mod check;
mod demo;
pub mod learn;
pub mod motions;

use anyhow::bail;
use clap::{Args, Parser, Subcommand};
use tracing_subscriber::EnvFilter;

/// The Spark-RS agent.
#[derive(Debug, Parser)]
#[command(
    name = "spark-agent",
    version,
    about = "Spark-RS agent: motion clip tools, imitation learning with A3C over the wire"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Where servers come from.
    #[command(flatten)]
    world: learn::WorldArgs,
    /// The log level.
    #[command(flatten)]
    pub log: LogArgs,
}

/// The log level, on every subcommand.
#[derive(Debug, Clone, Default, Args)]
pub struct LogArgs {
    /// What to log on stderr: error, warn, info, debug, trace, or a filter such as
    /// `info,spark_agent::env=debug` [default: $RUST_LOG, else info].
    #[arg(long, global = true, value_name = "FILTER")]
    log_level: Option<String>,
}

impl LogArgs {
    /// The filter: `--log-level`, else `RUST_LOG`, else `info`.
    pub fn filter(&self) -> anyhow::Result<EnvFilter> {
        Ok(match &self.log_level {
            Some(level) => EnvFilter::try_new(level)
                .map_err(|e| anyhow::anyhow!("invalid --log-level {level:?}: {e}"))?,
            None => EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")),
        })
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Retarget a BVH motion capture file onto the Nao.
    Retarget(motions::RetargetArgs),
    /// Inspect, render, export, make and check clips.
    #[command(subcommand)]
    Clip(motions::ClipCommand),
    /// Train a policy to imitate a clip (A3C, one server per worker).
    Train(learn::TrainArgs),
    /// Evaluate a trained policy (and the open-loop baseline), recording every episode.
    Eval(learn::EvalArgs),
    /// Play a clip open loop with the baseline controller.
    Play(learn::PlayArgs),
    /// Send a recorded episode's messages again and compare every perception.
    Replay(learn::ReplayArgs),
    /// Environment steps per second with 1 and 2 workers, and where the time goes; or, with
    /// `--determinism N`, whether a seeded run gives the same weights N times under load.
    Bench(bench::BenchArgs),
    /// The main job: retarget a mocap wave, check it, learn it, evaluate, draw (or a given clip).
    Demo(demo::DemoArgs),
    /// Draw a run's learning curve again from its progress.csv.
    Plot(learn::PlotArgs),
}

/// Which server flags a subcommand uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Servers {
    /// None: it starts no server.
    None,
    /// `--server-bin` only (it always starts its own).
    Binary,
    /// `--server-bin`, or one running `--server`.
    One,
    /// `--server-bin`, or any number of running servers (one worker each).
    Many,
}

impl Command {
    fn name(&self) -> &'static str {
        match self {
            Command::Retarget(_) => "retarget",
            Command::Clip(_) => "clip",
            Command::Train(_) => "train",
            Command::Eval(_) => "eval",
            Command::Play(_) => "play",
            Command::Replay(_) => "replay",
            Command::Bench(_) => "bench",
            Command::Demo(_) => "demo",
            Command::Plot(_) => "plot",
        }
    }

    fn servers(&self) -> Servers {
        match self {
            Command::Clip(motions::ClipCommand::Check(_)) => Servers::One,
            Command::Retarget(_) | Command::Clip(_) | Command::Plot(_) => Servers::None,
            Command::Bench(_) => Servers::Binary,
            Command::Eval(_) | Command::Play(_) | Command::Replay(_) => Servers::One,
            Command::Train(_) | Command::Demo(_) => Servers::Many,
        }
    }
}

impl Cli {
    /// Whether the server flags fit the subcommand; the message names what it takes.
    fn check(&self) -> anyhow::Result<()> {
        let name = self.command.name();
        let w = &self.world;
        match self.command.servers() {
            Servers::None if w.given() => {
                bail!(
                    "`spark-agent {name}` starts no server: --server and --server-bin have no effect on it"
                )
            }
            Servers::Binary if !w.servers.is_empty() => {
                bail!(
                    "`spark-agent {name}` starts its own servers: --server has no effect on it (--server-bin does)"
                )
            }
            Servers::One if w.servers.len() > 1 => {
                bail!(
                    "`spark-agent {name}` uses one server, {} given with --server",
                    w.servers.len()
                )
            }
            _ => Ok(()),
        }
    }

    /// Runs the chosen subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        self.check()?;
        let world = &self.world;
        match self.command {
            Command::Retarget(a) => motions::retarget(a),
            Command::Clip(motions::ClipCommand::Check(a)) => check::check(a, world),
            Command::Clip(c) => motions::clip(c),
            Command::Train(a) => learn::train(a, world),
            Command::Eval(a) => learn::eval(a, world),
            Command::Play(a) => learn::play(a, world),
            Command::Replay(a) => learn::replay(a, world),
            Command::Bench(a) => bench::bench(a, world),
            Command::Demo(a) => demo::demo(a, world),
            Command::Plot(a) => learn::plot(a),
        }
    }
}
