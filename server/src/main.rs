//! `spark-server`: the command-line shell around [`spark_server::app::run`].

use std::io::IsTerminal as _;
use std::process::ExitCode;

use clap::Parser;
use spark_server::config::{Cli, CliCommand};
use spark_server::world::{World, WorldConfig};

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    let cli = Cli::parse();
    if let Some(CliCommand::Bench(args)) = &cli.command {
        return match spark_server::bench::run(args) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                tracing::error!("bench: {e}");
                ExitCode::FAILURE
            }
        };
    }
    let config = match cli.flags.resolve() {
        Ok(c) => c,
        Err(e) => {
            tracing::error!("{e}");
            return ExitCode::from(2);
        }
    };
    match spark_server::app::run(&config, World::new(WorldConfig::default())) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}
