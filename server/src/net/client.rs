//! One client connection: a reader (frames → parsed commands → simulation) and a writer
//! (bounded queue → frames). Either ending ends the other, so a connection is always closed
//! whole.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::Sender;
use std::time::Duration;

use futures::StreamExt;
use spark_protocol::agent::Command;
use spark_protocol::trainer::TrainerCommand;
use spark_protocol::{Document, FrameCodec, FrameError, ParseError, trainer};
use tokio::net::TcpStream;
use tokio::net::tcp::OwnedReadHalf;
use tokio::sync::oneshot;
use tokio_util::codec::FramedRead;
use tracing::debug;

use super::doorbell::{Doorbell, SyncFlag};
use super::send::{SendQueue, write_loop};
use super::{ClientId, ClientKind, Event, NetConfig, Outbox};
use crate::client_warn;
use crate::warnings::kind;

/// Messages a client may have waiting in the simulation's inbox before its reader pauses.
const INFLIGHT_LIMIT: usize = 64;

struct Conn {
    id: ClientId,
    kind: ClientKind,
    peer: SocketAddr,
}

impl Conn {
    fn label(&self) -> &'static str {
        match self.kind {
            ClientKind::Agent => "agent",
            ClientKind::Monitor => "monitor",
        }
    }

    /// Logs a problem with this client's input, summarised with others of its `kind`
    /// ([`crate::warnings`]).
    fn warn(&self, kind: &'static str, what: std::fmt::Arguments<'_>) {
        client_warn!(kind, "{} {} ({}): {what}", self.label(), self.id, self.peer);
    }
}

/// Serves one connection until either side ends it.
pub async fn run(
    id: ClientId,
    kind: ClientKind,
    stream: TcpStream,
    peer: SocketAddr,
    events: Sender<Event>,
    cfg: NetConfig,
    bell: Arc<Doorbell>,
) {
    // Perceptions are small and latency-bound: never let Nagle hold one back.
    let _ = stream.set_nodelay(true);
    let (rd, wr) = stream.into_split();
    let queue = SendQueue::new(wr, cfg.send_queue);
    let inflight = Arc::new(AtomicUsize::new(0));
    let sync = (kind == ClientKind::Agent).then(|| SyncFlag::new(Arc::clone(&bell)));
    let outbox = Outbox::socket(Arc::clone(&queue), Arc::clone(&inflight), sync.clone());
    if events
        .send(Event::Connected {
            client: id,
            kind,
            peer,
            outbox,
        })
        .is_err()
    {
        return;
    }
    bell.ring();
    let (stop_tx, stop_rx) = oneshot::channel();
    tokio::spawn(write_loop(queue, stop_tx));
    let conn = Conn { id, kind, peer };
    read_loop(
        &conn,
        rd,
        &events,
        &inflight,
        stop_rx,
        cfg,
        (&bell, sync.as_ref()),
    )
    .await;
    let _ = events.send(Event::Closed { client: id });
    bell.ring();
}

async fn read_loop(
    conn: &Conn,
    rd: OwnedReadHalf,
    events: &Sender<Event>,
    inflight: &AtomicUsize,
    mut stop: oneshot::Receiver<()>,
    cfg: NetConfig,
    (bell, sync): (&Doorbell, Option<&SyncFlag>),
) {
    let mut frames = FramedRead::new(rd, FrameCodec::new(cfg.max_frame_len));
    loop {
        // Backpressure: while the simulation has not caught up with this client, stop
        // reading, so TCP slows the client down instead of the server's memory growing.
        while inflight.load(Ordering::Acquire) >= INFLIGHT_LIMIT {
            tokio::select! {
                _ = tokio::time::sleep(Duration::from_millis(1)) => {}
                _ = &mut stop => return,
            }
        }
        let next = tokio::select! {
            f = frames.next() => f,
            _ = &mut stop => return,
        };
        let frame = match next {
            None => {
                debug!(
                    "{} {} ({}): connection closed by peer",
                    conn.label(),
                    conn.id,
                    conn.peer
                );
                return;
            }
            Some(Ok(frame)) => frame,
            Some(Err(FrameError::Io(e))) => {
                debug!(
                    "{} {} ({}): read error: {e}",
                    conn.label(),
                    conn.id,
                    conn.peer
                );
                return;
            }
            Some(Err(e)) => {
                conn.warn(kind::FRAME, format_args!("{e}; closing the connection"));
                return;
            }
        };
        let event = match conn.kind {
            ClientKind::Agent => agent_event(conn, &frame),
            ClientKind::Monitor => monitor_event(conn, &frame, cfg.trainer),
        };
        if let Some(event) = event {
            let syn = matches!(&event, Event::Agent { commands, .. }
                if commands.iter().any(|c| matches!(c, Command::Syn)));
            inflight.fetch_add(1, Ordering::AcqRel);
            if events.send(event).is_err() {
                return;
            }
            // After the send, so the simulation finds the event when the ring wakes it.
            match sync {
                Some(s) => s.passed_on(syn),
                None => bell.ring(),
            }
        }
    }
}

/// Shows at most this many bytes of a bad message in a log line.
const SNIPPET: usize = 80;

fn snippet(frame: &[u8]) -> String {
    let cut = &frame[..frame.len().min(SNIPPET)];
    let mut s = String::from_utf8_lossy(cut).into_owned();
    if frame.len() > SNIPPET {
        s.push_str("...");
    }
    s
}

/// An agent's message as SimSpark reads it ([`Command::read_message`]): the commands it acts
/// on, each liberty taken logged; a broken message keeps the commands before the break.
fn agent_event(conn: &Conn, frame: &[u8]) -> Option<Event> {
    let message = Command::read_message(frame);
    let reads = readable(conn, frame, message.commands, message.broken, "command");
    let commands: Vec<Command> = reads
        .into_iter()
        .map(|read| {
            if !read.forgiven.is_empty() {
                conn.warn(
                    kind::LENIENT,
                    format_args!(
                        "{}: {}, as SimSpark reads it",
                        read.command.name(),
                        read.notes()
                    ),
                );
            }
            read.command
        })
        .collect();
    (!commands.is_empty()).then_some(Event::Agent {
        client: conn.id,
        commands,
    })
}

/// A monitor's message: the trainer commands before any break in it (as SimSpark's parser
/// stops there), without the unknown ones and, with `--no-trainer`, the refused ones.
fn monitor_event(conn: &Conn, frame: &[u8], trainer_on: bool) -> Option<Event> {
    let (doc, broken) = Document::parse_leading(frame);
    let mut commands = readable(
        conn,
        frame,
        trainer::commands_of(&doc),
        broken,
        "trainer command",
    );
    // Unknown commands are ignored (as SimSpark does) here, so they never reach the
    // simulation; with --no-trainer only a monitor's own requests pass.
    commands.retain(|c| {
        if matches!(c, TrainerCommand::Unknown(_)) {
            conn.warn(
                kind::COMMAND,
                format_args!("unknown trainer command {c} ignored"),
            );
            false
        } else if !trainer_on && !monitor_request(c) {
            conn.warn(
                kind::COMMAND,
                format_args!("trainer commands are off (--no-trainer): {c} refused"),
            );
            false
        } else {
            true
        }
    });
    (!commands.is_empty()).then_some(Event::Trainer {
        client: conn.id,
        commands,
    })
}

/// The commands of one message that read, with a log line for a break in the message (the
/// commands after it are lost) and one for each command that does not read.
fn readable<T>(
    conn: &Conn,
    frame: &[u8],
    results: Vec<Result<T, ParseError>>,
    broken: Option<ParseError>,
    what: &str,
) -> Vec<T> {
    if let Some(e) = broken {
        conn.warn(
            kind::MALFORMED,
            format_args!(
                "malformed message ({e}): the {what}s before the break kept, the rest ignored, in {:?}",
                snippet(frame)
            ),
        );
    }
    results
        .into_iter()
        .filter_map(|r| {
            r.map_err(|e| {
                conn.warn(
                    kind::COMMAND,
                    format_args!("{what} ignored ({e}) in {:?}", snippet(frame)),
                );
            })
            .ok()
        })
        .collect()
}

/// Whether a command is a monitor's own request, which `--no-trainer` lets through: it asks
/// for the stream and changes nothing in the game.
fn monitor_request(c: &TrainerCommand) -> bool {
    matches!(
        c,
        TrainerCommand::Init
            | TrainerCommand::RequestFullState
            | TrainerCommand::GetAck
            | TrainerCommand::Ack(_)
    )
}
