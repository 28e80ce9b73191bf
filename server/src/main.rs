//! `spark-server`: the command-line shell around [`spark_server::app::run`].

use std::io::IsTerminal as _;
use std::process::ExitCode;

use spark_server::config::{Cli, CliCommand};
use spark_server::world::World;

/// Exit status of a subcommand, its error logged.
fn report<E: std::fmt::Display>(what: &str, result: Result<(), E>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{what}: {e}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse_command_line();
    let filter = match cli.log.filter() {
        Ok(f) => f,
        Err(e) => {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
    };
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    match &cli.command {
        Some(CliCommand::Bench(args)) => {
            return report(
                "bench",
                spark_server::bench::run(args, &cli.flags, &cli.log),
            );
        }
        Some(CliCommand::Fidelity(args)) => {
            let done = spark_server::fidelity::run(args).and_then(|report| {
                // The report is the one output on stdout.
                let text = if args.json {
                    report.json()?
                } else {
                    report.table()
                };
                println!("{text}");
                Ok(())
            });
            return report("fidelity", done);
        }
        Some(CliCommand::Replay(args)) => {
            return report("replay", spark_server::replay::run(args, &cli.flags));
        }
        Some(CliCommand::Snapshot(args)) => {
            let done = spark_server::snapshot::run(args).map(|d| {
                // The one line on stdout: what was drawn and where world points are in it.
                println!(
                    "snapshot: line {} of {} written to {} ({}x{} px); caption: {}; {}",
                    d.line,
                    args.file.display(),
                    args.out.display(),
                    d.layout.size.0,
                    d.layout.size.1,
                    d.caption,
                    d.layout.describe()
                );
            });
            return report("snapshot", done);
        }
        None => {}
    }
    let config = match cli.flags.resolve() {
        Ok(c) => c,
        Err(e) => {
            tracing::error!("{e}");
            return ExitCode::from(2);
        }
    };
    match spark_server::app::run(&config, World::new(config.world_config())) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            tracing::error!("{e}");
            ExitCode::FAILURE
        }
    }
}
