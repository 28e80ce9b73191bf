//! The whole server: the tokio runtime with the listeners, the simulation thread, and the
//! startup line.

use std::io::Write as _;
use std::net::SocketAddr;
use std::sync::Arc;

use spark_protocol::startup::StartupLine;

use crate::config::Config;
use crate::cpu_wake::CpuWake;
use crate::net::{Doorbell, Listeners};
use crate::record::Recorder;
use crate::sim::{Sim, SimConfig, SimStats};
use crate::world::World;

/// Why the server could not start.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    /// The runtime could not be built.
    #[error("cannot start the network runtime: {0}")]
    Runtime(std::io::Error),
    /// A port could not be bound.
    #[error("cannot listen on {agent} / {monitor}: {source}")]
    Bind {
        /// Agent address asked for.
        agent: SocketAddr,
        /// Monitor address asked for.
        monitor: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// The simulation thread could not be started.
    #[error("cannot start the simulation thread: {0}")]
    Thread(std::io::Error),
    /// `--record` cannot write its file.
    #[error("{0}")]
    Record(#[from] crate::record::RecordError),
    /// The simulation thread panicked (a bug: nothing in it should).
    #[error("the simulation thread panicked")]
    Panicked,
}

/// The startup line ([`spark_protocol::startup`]): what the server listens on and in which
/// mode, and whether the CPUs are held awake (tests and launchers wait for it).
pub fn startup_line(
    agent: SocketAddr,
    monitor: SocketAddr,
    config: &Config,
    cpus_awake: bool,
) -> String {
    let mut mode = config.mode_description();
    if cpus_awake {
        mode.push_str(", ");
        mode.push_str(spark_protocol::startup::CPUS_HELD_AWAKE);
    }
    StartupLine {
        agents: agent,
        monitors: monitor,
        mode,
    }
    .to_string()
}

/// The CPU latency request if the configuration asks for one; a refusal is logged and the
/// server runs without it.
fn hold_cpus_awake(config: &Config) -> Option<CpuWake> {
    if !config.hold_cpus_awake {
        return None;
    }
    match CpuWake::request() {
        Ok(held) => Some(held),
        Err(e) => {
            tracing::info!(
                "CPUs not held awake ({e}): sync cycles wait longer for idle CPUs to wake; \
                 run as root or make {} writable, or pass --no-hold-cpus-awake",
                crate::cpu_wake::DEVICE
            );
            None
        }
    }
}

/// The network runtime: `threads` tokio workers named `name`.
pub fn runtime(threads: usize, name: &str) -> std::io::Result<tokio::runtime::Runtime> {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(threads)
        .thread_name(name)
        .enable_all()
        .build()
}

/// Prints the startup line on stdout (the one line there: tests and scripts wait for it) and
/// logs it.
pub fn announce(line: &str) {
    tracing::info!("{line}");
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(stdout, "{line}");
    let _ = stdout.flush();
}

/// Runs the server on `world` until `(killsim)`. Prints the startup line on stdout once
/// both ports are bound.
pub fn run(config: &Config, world: World) -> Result<SimStats, StartError> {
    let runtime = runtime(config.net_threads, "spark-net").map_err(StartError::Runtime)?;
    let (agent, monitor) = (config.agent_addr(), config.monitor_addr());
    let bind_error = |source| StartError::Bind {
        agent,
        monitor,
        source,
    };
    let listeners = runtime
        .block_on(Listeners::bind(agent, monitor))
        .map_err(bind_error)?;
    let (agent, monitor) = listeners.local_addrs().map_err(bind_error)?;
    let (events_tx, events_rx) = std::sync::mpsc::channel();
    let bell = Doorbell::new();
    let net = config.net_config();
    let recorder = match &config.record {
        Some(path) => Some(Recorder::create(path, config.record_step)?),
        None => None,
    };
    {
        let _guard = runtime.enter();
        listeners.serve(events_tx, net, Arc::clone(&bell));
        tokio::spawn(crate::warnings::flush_every_interval());
    }
    let sim_config = SimConfig::from(config);
    let sim = std::thread::Builder::new()
        .name("spark-sim".into())
        .spawn(move || {
            let sim = Sim::new(sim_config, world, events_rx).with_doorbell(bell);
            match recorder {
                Some(r) => sim.with_recorder(r).run(),
                None => sim.run(),
            }
        })
        .map_err(StartError::Thread)?;
    let awake = hold_cpus_awake(config);
    announce(&startup_line(agent, monitor, config, awake.is_some()));
    let stats = sim.join().map_err(|_| StartError::Panicked);
    drop(awake);
    runtime.shutdown_background();
    // The counts of warnings not shown yet, so none is lost when the server stops.
    crate::warnings::global().flush(true);
    stats
}
