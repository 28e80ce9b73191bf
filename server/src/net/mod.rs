//! The network side: tokio listeners on the agent and monitor ports and one reader and one
//! writer task per client, framing with [`spark_protocol::FrameCodec`].
//!
//! Readers parse what arrives (so the simulation thread only gets typed commands) and log
//! every problem with the client's id and address, summarised by kind
//! ([`crate::warnings`]). What is wrong decides the response:
//!
//! | input | response |
//! |---|---|
//! | frame longer than `--max-frame-len` (1 MiB), truncated frame at close, read error | connection closed |
//! | a message that stops being s-expressions (unclosed list or string, stray `)`, invalid UTF-8) | the commands before the break kept, the rest ignored |
//! | an agent command SimSpark reads in its own way (extra arguments, `atof` numbers, quoted words) | read as SimSpark reads it, one warning |
//! | a command SimSpark drops (a list where a value belongs, a missing value) | that command ignored, the rest of the message kept |
//! | a trainer command with `--no-trainer` (all but `init`, `reqfullstate`, `getAck`, `ack`) | that command refused |
//!
//! Writers send whole frames from a bounded queue; the simulation drops a whole message when a
//! client's queue is full and never waits for a socket. When nothing is queued the simulation
//! writes a perception with one non-blocking `writev` itself, saving a network-thread wake-up
//! per agent per cycle (`send.rs`).

mod client;
mod doorbell;
mod event;
mod send;

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::Sender;
use std::time::Duration;

use tokio::net::TcpListener;

pub use doorbell::Doorbell;
pub use event::{ClientId, ClientKind, Delivery, Event, Outbox};

/// Settings of the network side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NetConfig {
    /// Messages queued per client.
    pub send_queue: usize,
    /// Largest frame accepted.
    pub max_frame_len: usize,
    /// Trainer commands accepted on the monitor port; when false (`--no-trainer`) only the
    /// monitor's own requests (`init`, `reqfullstate`, `getAck`, `ack`) pass, everything else is
    /// refused with a log line.
    pub trainer: bool,
}

/// The two bound listeners.
#[derive(Debug)]
pub struct Listeners {
    /// Port 3100.
    pub agent: TcpListener,
    /// Port 3200.
    pub monitor: TcpListener,
}

impl Listeners {
    /// Binds both ports (0 = any free port).
    pub async fn bind(agent: SocketAddr, monitor: SocketAddr) -> std::io::Result<Listeners> {
        Ok(Listeners {
            agent: TcpListener::bind(agent).await?,
            monitor: TcpListener::bind(monitor).await?,
        })
    }

    /// The addresses actually bound.
    pub fn local_addrs(&self) -> std::io::Result<(SocketAddr, SocketAddr)> {
        Ok((self.agent.local_addr()?, self.monitor.local_addr()?))
    }

    /// Accepts clients on both ports for ever (call from inside the runtime); every event
    /// sent to the simulation is followed by a ring of `bell` unless it need not wake it.
    pub fn serve(self, events: Sender<Event>, cfg: NetConfig, bell: Arc<Doorbell>) {
        let ids = Arc::new(AtomicU64::new(0));
        tokio::spawn(accept_loop(
            self.agent,
            ClientKind::Agent,
            events.clone(),
            cfg,
            (Arc::clone(&ids), Arc::clone(&bell)),
        ));
        tokio::spawn(accept_loop(
            self.monitor,
            ClientKind::Monitor,
            events,
            cfg,
            (ids, bell),
        ));
    }
}

async fn accept_loop(
    listener: TcpListener,
    kind: ClientKind,
    events: Sender<Event>,
    cfg: NetConfig,
    (ids, bell): (Arc<AtomicU64>, Arc<Doorbell>),
) {
    loop {
        match listener.accept().await {
            Ok((stream, peer)) => {
                let id = ids.fetch_add(1, Ordering::Relaxed) + 1;
                tokio::spawn(client::run(
                    id,
                    kind,
                    stream,
                    peer,
                    events.clone(),
                    cfg,
                    Arc::clone(&bell),
                ));
            }
            Err(e) => {
                // Out of descriptors and the like: wait a little instead of spinning.
                crate::client_warn!(
                    crate::warnings::kind::ACCEPT,
                    "{kind:?} port: accept failed: {e}"
                );
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
        }
    }
}
