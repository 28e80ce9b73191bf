//! `spark-server bench`: the real server in `--train` mode against raw TCP agents.

use clap::Args;

/// Bench options.
#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Agent counts to measure.
    #[arg(long, value_delimiter = ',', default_values_t = vec![1usize, 22])]
    pub agents: Vec<usize>,
    /// Cycles to measure per run.
    #[arg(long, default_value_t = 2000)]
    pub cycles: u64,
}

/// Why the bench failed.
#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    /// I/O with the server.
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// Runs the bench.
pub fn run(_args: &BenchArgs) -> Result<(), BenchError> {
    Ok(())
}
