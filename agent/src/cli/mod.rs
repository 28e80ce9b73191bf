//! Command-line interface of `spark-agent`.

pub mod motions;

use clap::{Parser, Subcommand};

/// The Spark-RS agent.
#[derive(Debug, Parser)]
#[command(
    name = "spark-agent",
    version,
    about = "Spark-RS agent: motion clip tools"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Retarget a BVH motion capture file onto the Nao.
    Retarget(motions::RetargetArgs),
    /// Inspect, render, export and make clips.
    #[command(subcommand)]
    Clip(motions::ClipCommand),
}

impl Cli {
    /// Runs the chosen subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Retarget(a) => motions::retarget(a),
            Command::Clip(c) => motions::clip(c),
        }
    }
}
