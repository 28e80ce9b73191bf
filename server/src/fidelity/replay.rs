//! Replaying a recording against a real Spark-RS server over its sockets: the agent's
//! commands each after as many perceptions as preceded it in the file, the monitor connected
//! where the recording connected it, and each trainer message right before the agent command
//! of the cycle SimSpark applied it in ([`super::schedule`]), confirmed by the server's
//! acknowledgement before that command goes out.

use std::io::Write as _;
use std::net::TcpStream;
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::Duration;

use spark_protocol::agent::Perception;
use tracing::{info, warn};

use super::FidelityError;
use super::recording::{Preamble, Recording, Start};
use super::schedule::Schedule;
use super::track::{MonitorReader, MonitorSample, Taken};
use crate::child::{ChildServer, frame, recv};

/// The flags that make the server under test run as the recordings' SimSpark did (sync mode
/// without real time, SimSpark's timing, robots built in the air and dropped at init as
/// SimSpark builds them) and report the ground-truth torso; the user's flags come after them,
/// so they can change any of these.
pub const SERVER_FLAGS: [&str; 7] = [
    "--sync",
    "--no-real-time",
    "--timing",
    "simspark",
    "--spawn",
    "simspark",
    "--ground-truth",
];

/// How long a replay waits for one message before it gives up.
const PATIENCE: Duration = Duration::from_secs(30);

/// Perceptions between progress lines.
const PROGRESS_EVERY: usize = 200;

/// What the server under test answered.
#[derive(Debug, Clone, Default)]
pub struct Replayed {
    /// Its perceptions, one for each of the file's, in order.
    pub perceptions: Vec<Perception>,
    /// Its monitor messages, in order (empty when the recording had no monitor).
    pub monitor: Vec<MonitorSample>,
}

/// The server under test on loopback and free ports, logging warnings only, started with
/// [`SERVER_FLAGS`] and then `server_args`.
pub fn start(server_args: &[String]) -> Result<ChildServer, FidelityError> {
    let mut args: Vec<String> = spark_protocol::startup::LOOPBACK_FREE_PORTS
        .iter()
        .chain(&["--log-level", "warn"])
        .chain(&SERVER_FLAGS)
        .map(|s| s.to_string())
        .collect();
    args.extend_from_slice(server_args);
    Ok(ChildServer::start(&args, &[])?)
}

/// One framed connection.
struct Conn {
    stream: TcpStream,
    buf: Vec<u8>,
    what: &'static str,
}

impl Conn {
    fn new(stream: TcpStream, what: &'static str) -> Result<Conn, FidelityError> {
        stream
            .set_read_timeout(Some(PATIENCE))
            .map_err(|e| FidelityError::io(what, e))?;
        Ok(Conn {
            stream,
            buf: Vec::new(),
            what,
        })
    }

    fn send(&mut self, text: &str) -> Result<(), FidelityError> {
        self.stream
            .write_all(&frame(text))
            .map_err(|e| FidelityError::io(self.what, e))
    }

    fn perception(&mut self) -> Result<Perception, FidelityError> {
        recv(&mut self.stream, &mut self.buf).map_err(|e| FidelityError::io(self.what, e))?;
        Perception::parse(&self.buf).map_err(|e| {
            FidelityError::Protocol(format!("the server's perception does not parse: {e}"))
        })
    }
}

/// The trainer's connection: messages out, the monitor stream read by a thread.
struct Trainer {
    conn: Conn,
    from_server: Receiver<Result<Taken, String>>,
    samples: Vec<MonitorSample>,
    next_ack: u64,
}

impl Trainer {
    fn connect(server: &ChildServer) -> Result<Trainer, FidelityError> {
        let stream = server
            .monitor()
            .map_err(|e| FidelityError::io("monitor", e))?;
        let mut reader = stream
            .try_clone()
            .map_err(|e| FidelityError::io("monitor", e))?;
        let (tx, from_server) = mpsc::channel();
        std::thread::spawn(move || {
            let (mut monitor, mut buf) = (MonitorReader::new(), Vec::new());
            // Ends when the server closes the connection or the replay stops listening.
            while recv(&mut reader, &mut buf).is_ok() {
                if tx.send(monitor.take(&buf)).is_err() {
                    break;
                }
            }
        });
        Ok(Trainer {
            conn: Conn::new(stream, "monitor")?,
            from_server,
            samples: Vec::new(),
            next_ack: 0,
        })
    }

    /// Sends `messages`, then `(ack N)`, and waits for the acknowledgement, keeping the
    /// monitor messages that come before it.
    fn send_acknowledged<'a>(
        &mut self,
        messages: impl Iterator<Item = &'a str>,
    ) -> Result<(), FidelityError> {
        for m in messages {
            self.conn.send(m)?;
        }
        self.next_ack += 1;
        let id = self.next_ack.to_string();
        self.conn.send(&format!("(ack {id})"))?;
        loop {
            match self.from_server.recv_timeout(PATIENCE) {
                Ok(Ok(Taken::Ack(got))) if got == id => return Ok(()),
                Ok(Ok(Taken::Ack(got))) => {
                    return Err(FidelityError::Protocol(format!(
                        "acknowledgement {got} while waiting for {id}"
                    )));
                }
                Ok(Ok(Taken::Sample(s))) => self.samples.push(s),
                Ok(Err(e)) => {
                    return Err(FidelityError::Protocol(format!(
                        "the server's monitor message does not parse: {e}"
                    )));
                }
                Err(RecvTimeoutError::Timeout) => {
                    return Err(FidelityError::Protocol(format!(
                        "no acknowledgement {id} within {} s",
                        PATIENCE.as_secs()
                    )));
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(FidelityError::Protocol(
                        "the server closed the monitor connection".into(),
                    ));
                }
            }
        }
    }
}

/// Replays `rec` against `server`.
pub fn replay(
    server: &ChildServer,
    rec: &Recording,
    schedule: &Schedule,
) -> Result<Replayed, FidelityError> {
    let mut agent = Conn::new(
        server.agent().map_err(|e| FidelityError::io("agent", e))?,
        "agent",
    )?;
    let mut out = Replayed::default();
    if let Start::Settled(p) = &rec.start {
        out.perceptions.push(settle(&mut agent, p)?);
    }
    let mut trainer: Option<Trainer> = None;
    let total = rec.perceptions.len();
    for c in &rec.commands {
        while out.perceptions.len() < c.after {
            receive(&mut agent, &mut out, rec, total)?;
        }
        if trainer.is_none() && rec.monitor_after.is_some_and(|m| m <= c.after) {
            trainer = Some(Trainer::connect(server)?);
        }
        let mut due = schedule.before_command(c.after).peekable();
        if due.peek().is_some() {
            let Some(t) = trainer.as_mut() else {
                return Err(FidelityError::Protocol(format!(
                    "trainer messages due after perception {} but no monitor connection",
                    c.after
                )));
            };
            t.send_acknowledged(due)?;
        }
        agent.send(&c.text)?;
    }
    while out.perceptions.len() < total {
        receive(&mut agent, &mut out, rec, total)?;
    }
    let last = rec.commands.last().map_or(0, |c| c.after);
    for g in schedule.groups.iter().filter(|g| g.cycle > last + 2) {
        warn!(
            "{}: the trainer messages after perception {} ran in cycle {}, after the last agent command: not replayed",
            rec.name, g.after, g.cycle
        );
    }
    if let Some(mut t) = trainer {
        // Everything the server sent before answering this is in: the final state.
        t.send_acknowledged(std::iter::empty())?;
        out.monitor = t.samples;
    }
    Ok(out)
}

fn receive(
    agent: &mut Conn,
    out: &mut Replayed,
    rec: &Recording,
    total: usize,
) -> Result<(), FidelityError> {
    out.perceptions.push(agent.perception()?);
    let n = out.perceptions.len();
    if n % PROGRESS_EVERY == 0 {
        info!("{}: {n}/{total} perceptions replayed", rec.name);
    }
    Ok(())
}

/// A scripted recording's preamble: the robot built, inited, beamed and left to settle;
/// returns the perception after it (the file's first).
fn settle(agent: &mut Conn, p: &Preamble) -> Result<Perception, FidelityError> {
    agent.send(&p.scene())?;
    agent.perception()?;
    agent.send(&format!(
        "(init (unum {})(teamname {}))(syn)",
        p.unum, p.team
    ))?;
    agent.perception()?;
    let [x, y, rot] = p.beam;
    agent.send(&format!("(beam {x} {y} {rot})(syn)"))?;
    for _ in 0..p.settle {
        agent.perception()?;
        agent.send("(syn)")?;
    }
    agent.perception()
}

/// A robot of `robot_type` after the standard preamble on its own server: its first
/// perception standing still ([`Preamble::standard`]).
pub fn spawned(server: &ChildServer, robot_type: u8) -> Result<Perception, FidelityError> {
    let mut agent = Conn::new(
        server.agent().map_err(|e| FidelityError::io("agent", e))?,
        "agent",
    )?;
    settle(&mut agent, &Preamble::standard(robot_type))
}
