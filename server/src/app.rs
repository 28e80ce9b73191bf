//! The whole server: the tokio runtime with the listeners, the simulation thread, and the
//! startup line.

use std::io::Write as _;
use std::net::SocketAddr;
use std::sync::Arc;

use crate::config::Config;
use crate::net::{Doorbell, Listeners, NetConfig};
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
    /// The simulation thread panicked (a bug: nothing in it should).
    #[error("the simulation thread panicked")]
    Panicked,
}

/// The startup line: what the server listens on and in which mode (tests wait for it).
pub fn startup_line(agent: SocketAddr, monitor: SocketAddr, config: &Config) -> String {
    format!(
        "spark-server listening: agents {agent}, monitors {monitor}, {}",
        config.mode_description()
    )
}

/// Runs the server on `world` until `(killsim)`. Prints the startup line on stdout once
/// both ports are bound.
pub fn run(config: &Config, world: World) -> Result<SimStats, StartError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(config.net_threads)
        .thread_name("spark-net")
        .enable_all()
        .build()
        .map_err(StartError::Runtime)?;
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
    let net = NetConfig {
        send_queue: config.send_queue,
        max_frame_len: config.max_frame_len,
    };
    {
        let _guard = runtime.enter();
        listeners.serve(events_tx, net, Arc::clone(&bell));
    }
    let sim_config = SimConfig::from(config);
    let sim = std::thread::Builder::new()
        .name("spark-sim".into())
        .spawn(move || {
            Sim::new(sim_config, world, events_rx)
                .with_doorbell(bell)
                .run()
        })
        .map_err(StartError::Thread)?;
    let line = startup_line(agent, monitor, config);
    tracing::info!("{line}");
    let mut stdout = std::io::stdout().lock();
    // The one line on stdout: tests and scripts wait for it.
    let _ = writeln!(stdout, "{line}");
    let _ = stdout.flush();
    drop(stdout);
    let stats = sim.join().map_err(|_| StartError::Panicked)?;
    runtime.shutdown_background();
    Ok(stats)
}
