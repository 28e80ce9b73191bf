//! `spark-agent`: the Spark-RS agent binary, a thin shell over the `spark_agent` library.

mod cli;

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = cli::Cli::parse();
    match cli.log.filter() {
        Ok(filter) => tracing_subscriber::fmt()
            .with_env_filter(filter)
            .with_writer(std::io::stderr)
            .init(),
        Err(e) => {
            eprintln!("error: {e:#}");
            return std::process::ExitCode::from(2);
        }
    }
    // A panic of the main thread ends the process without unwinding the workers, whose
    // servers would outlive it: stop them all. (A worker that panics unwinds and stops its
    // own server.)
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if std::thread::current().name() == Some("main") {
            spark_agent::servers::stop_all();
        }
        previous(info);
    }));
    match cli.run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::from(2)
        }
    }
}
