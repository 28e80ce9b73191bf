//! What the network side tells the simulation thread, and how the simulation answers.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};

use bytes::Bytes;
use spark_protocol::agent::Command;
use spark_protocol::trainer::TrainerCommand;
use tokio::sync::mpsc;

use super::doorbell::SyncFlag;
use super::send::SendQueue;

/// A client's id: 1, 2, 3, ... over both ports, never reused (as in SimSpark, §1.4).
pub type ClientId = u64;

/// Which port a client came in on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClientKind {
    /// Port 3100.
    Agent,
    /// Port 3200.
    Monitor,
}

/// One message from the network tasks to the simulation thread.
#[derive(Debug)]
pub enum Event {
    /// A client connected.
    Connected {
        /// Its id.
        client: ClientId,
        /// Its port.
        kind: ClientKind,
        /// Its address, for log lines.
        peer: SocketAddr,
        /// Where its outgoing messages go; dropping it closes the connection.
        outbox: Outbox,
    },
    /// An agent's message, already parsed; predicates that did not parse were logged and left out.
    Agent {
        /// Who sent it.
        client: ClientId,
        /// The commands in order.
        commands: Vec<Command>,
    },
    /// A monitor's trainer commands, already parsed.
    Trainer {
        /// Who sent them.
        client: ClientId,
        /// The commands in order.
        commands: Vec<TrainerCommand>,
    },
    /// The connection ended (the network side logged why).
    Closed {
        /// Who.
        client: ClientId,
    },
}

/// What happened to a message offered to a client's send queue.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// Queued.
    Queued,
    /// The queue was full: the whole message was dropped.
    Dropped,
    /// The connection is gone.
    Closed,
}

/// A client's bounded send queue plus the count of its messages the simulation has not
/// handled yet (the reader pauses while that is high, so a flooding client is slowed by TCP
/// instead of growing the server's memory). Dropping it closes the connection once what is
/// queued has been written.
#[derive(Debug)]
pub struct Outbox {
    sink: Sink,
    inflight: Arc<AtomicUsize>,
    /// Agents: the unanswered-perception flag behind the simulation's doorbell.
    sync: Option<SyncFlag>,
}

#[derive(Debug)]
enum Sink {
    /// Unframed messages into a channel (tests, and any writer that owns its socket).
    Channel(mpsc::Sender<Bytes>),
    /// A socket's queue with the write-through fast path (see `send.rs`).
    Socket(Arc<SendQueue>),
}

impl Outbox {
    /// Wraps a channel of unframed messages and an in-flight counter.
    pub fn new(tx: mpsc::Sender<Bytes>, inflight: Arc<AtomicUsize>) -> Self {
        Outbox {
            sink: Sink::Channel(tx),
            inflight,
            sync: None,
        }
    }

    /// Wraps a socket's send queue, an in-flight counter and, for an agent, its sync flag.
    pub fn socket(
        queue: Arc<SendQueue>,
        inflight: Arc<AtomicUsize>,
        sync: Option<SyncFlag>,
    ) -> Self {
        Outbox {
            sink: Sink::Socket(queue),
            inflight,
            sync,
        }
    }

    /// Offers a whole message without waiting.
    pub fn offer(&self, message: Bytes) -> Delivery {
        // Set before the write: the reply can come back before `offer` returns, and its
        // `(syn)` must find the flag set or it would leave a stale count behind (and the
        // last reply of a later cycle would not ring).
        if let Some(s) = &self.sync {
            s.sent();
        }
        let delivery = match &self.sink {
            Sink::Channel(tx) => match tx.try_send(message) {
                Ok(()) => Delivery::Queued,
                Err(mpsc::error::TrySendError::Full(_)) => Delivery::Dropped,
                Err(mpsc::error::TrySendError::Closed(_)) => Delivery::Closed,
            },
            Sink::Socket(q) => q.offer(&message),
        };
        // A dropped perception is still owed an answer (the agent blocks the cycle as before);
        // a closed connection owes nothing.
        if let Some(s) = &self.sync
            && delivery == Delivery::Closed
        {
            s.clear();
        }
        delivery
    }

    /// Whether an offer now would be dropped (the queue is at its bound), so a message need
    /// not be built.
    pub fn is_full(&self) -> bool {
        match &self.sink {
            Sink::Channel(tx) => tx.capacity() == 0,
            Sink::Socket(q) => q.is_full(),
        }
    }

    /// Marks one received message as handled.
    pub fn handled(&self) {
        // Saturating: a counter that never goes below zero even if events race a reconnect.
        let _ = self
            .inflight
            .fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| n.checked_sub(1));
    }
}

impl Drop for Outbox {
    fn drop(&mut self) {
        if let Sink::Socket(q) = &self.sink {
            q.release();
        }
        if let Some(s) = &self.sync {
            s.clear();
        }
    }
}
