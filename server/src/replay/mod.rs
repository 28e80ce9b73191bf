//! `spark-server replay FILE`: serves a recorded game log on the monitor port, to any number
//! of monitors, each with a playback of its own (one viewer pausing or seeking does not move
//! anyone else's).
//!
//! A monitor that connects gets the first line and then one line per log step divided by
//! `--speed` (or nothing until `(play)` with `--paused`), each line exactly as recorded, so a
//! monitor reading the whole replay receives the recording byte for byte. It steers its
//! playback with the commands of [`spark_protocol::trainer::replay`]: a seek or a step back
//! sends the moment sought as one full state (see [`timeline`]); going forward sends the
//! recorded lines. Lines are addressed by log time, line `k` at `k × step`.

mod session;
pub mod timeline;

use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use clap::Args;
use tokio::net::TcpListener;
use tokio::sync::Notify;
use tracing::{info, warn};

use crate::config::{ConfigError, Flags};
pub use timeline::{Timeline, TimelineError};

/// `spark-server replay` arguments (the monitor port and bind address come from the server
/// flags: `--monitor-port`, `--bind`, `--monitor-bind`).
#[derive(Debug, Clone, Args)]
pub struct ReplayArgs {
    /// The game log (SimSpark's sparkmonitor.log format).
    pub file: PathBuf,
    /// Play X times real speed.
    #[arg(long, default_value_t = 1.0, value_name = "X")]
    pub speed: f64,
    /// Seconds of game time per log line (the step it was recorded at).
    #[arg(long, default_value_t = crate::record::DEFAULT_STEP, value_name = "SECONDS")]
    pub step: f64,
    /// Start every monitor paused on the first line (`(play)` starts it).
    #[arg(long)]
    pub paused: bool,
}

/// Why the replay server could not run.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Bad flags.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// `--speed` or `--step` out of range.
    #[error("invalid {0}: must be a positive finite number")]
    Invalid(&'static str),
    /// The log cannot be used.
    #[error(transparent)]
    Timeline(#[from] TimelineError),
    /// The runtime could not be built.
    #[error("cannot start the network runtime: {0}")]
    Runtime(std::io::Error),
    /// The monitor port could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// Address asked for.
        addr: SocketAddr,
        /// Why.
        source: std::io::Error,
    },
}

/// How every session plays.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Playback {
    /// Speed factor.
    pub speed: f64,
    /// Start paused.
    pub paused: bool,
    /// Largest frame accepted from a monitor.
    pub max_frame_len: usize,
    /// `(killsim)` accepted (`--no-trainer` refuses it).
    pub trainer: bool,
}

/// The startup line (tests and scripts wait for it).
pub fn startup_line(monitor: SocketAddr, timeline: &Timeline, args: &ReplayArgs) -> String {
    format!(
        "spark-server replay listening: monitors {monitor}, {} lines of {}, step {} s, speed {}{}",
        timeline.len(),
        args.file.display(),
        timeline.step(),
        args.speed,
        if args.paused { ", paused" } else { "" }
    )
}

/// Serves the log until a monitor sends `(killsim)`.
pub fn run(args: &ReplayArgs, flags: &Flags) -> Result<(), ReplayError> {
    let config = flags.resolve()?;
    let positive = |v: f64| v.is_finite() && v > 0.0;
    if !positive(args.speed) {
        return Err(ReplayError::Invalid("speed"));
    }
    if !positive(args.step) {
        return Err(ReplayError::Invalid("step"));
    }
    if config.record.is_some() {
        warn!("replay: --record has no effect here (a monitor can record what it is sent)");
    }
    let timeline = Arc::new(Timeline::load(&args.file, args.step)?);
    let runtime =
        crate::app::runtime(config.net_threads, "spark-replay").map_err(ReplayError::Runtime)?;
    let addr = config.monitor_addr();
    let listener = runtime
        .block_on(TcpListener::bind(addr))
        .map_err(|source| ReplayError::Bind { addr, source })?;
    let local = listener
        .local_addr()
        .map_err(|source| ReplayError::Bind { addr, source })?;
    crate::app::announce(&startup_line(local, &timeline, args));
    let playback = Playback {
        speed: args.speed,
        paused: args.paused,
        max_frame_len: config.max_frame_len,
        trainer: config.trainer,
    };
    let stop = Arc::new(Notify::new());
    runtime.spawn(crate::warnings::flush_every_interval());
    runtime.block_on(async {
        tokio::select! {
            () = accept_loop(listener, timeline, playback, Arc::clone(&stop)) => {}
            () = stop.notified() => info!("replay: killsim, shutting down"),
        }
    });
    runtime.shutdown_background();
    crate::warnings::global().flush(true);
    Ok(())
}

async fn accept_loop(
    listener: TcpListener,
    timeline: Arc<Timeline>,
    playback: Playback,
    stop: Arc<Notify>,
) {
    let ids = AtomicU64::new(0);
    loop {
        match listener.accept().await {
            Ok((stream, peer)) => {
                let id = ids.fetch_add(1, Ordering::Relaxed) + 1;
                info!("replay: monitor {id} ({peer}) connected");
                tokio::spawn(session::serve(
                    session::Client { id, peer },
                    stream,
                    Arc::clone(&timeline),
                    playback,
                    Arc::clone(&stop),
                ));
            }
            Err(e) => {
                crate::client_warn!(crate::warnings::kind::ACCEPT, "replay: accept failed: {e}");
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        }
    }
}
