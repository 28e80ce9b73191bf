//! One monitor's playback: its position in the log, pause and speed, its commands in, the
//! log's lines out. A monitor that reads slowly only slows its own playback (the task waits
//! for its socket); nobody else's.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use bytes::Bytes;
use futures::StreamExt;
use spark_protocol::FrameCodec;
use spark_protocol::trainer::{ReplayCommand, parse_replay_commands};
use tokio::io::AsyncWriteExt;
use tokio::net::TcpStream;
use tokio::net::tcp::{OwnedReadHalf, OwnedWriteHalf};
use tokio::sync::Notify;
use tokio::time::Instant;
use tokio_util::codec::FramedRead;
use tracing::{debug, info};

use super::{Playback, Timeline};
use crate::client_warn;
use crate::warnings::kind;

/// Longest wait between two lines (a tiny speed is a pause, in effect).
const MAX_INTERVAL: Duration = Duration::from_secs(86_400);

/// Who a session serves, for log lines.
#[derive(Debug, Clone, Copy)]
pub(super) struct Client {
    /// Connection number.
    pub id: u64,
    /// Address.
    pub peer: SocketAddr,
}

struct Player {
    client: Client,
    timeline: Arc<Timeline>,
    /// The line the monitor has now.
    at: usize,
    playing: bool,
    speed: f64,
    next: Instant,
    /// `(killsim)` accepted (not with `--no-trainer`).
    trainer: bool,
    out: OwnedWriteHalf,
}

impl Player {
    fn interval(&self) -> Duration {
        let secs = self.timeline.step() / self.speed;
        Duration::try_from_secs_f64(secs).map_or(MAX_INTERVAL, |d| d.min(MAX_INTERVAL))
    }

    /// Logs a problem with this monitor's input, summarised with the others of its `kind`.
    fn warn(&self, kind: &'static str, what: std::fmt::Arguments<'_>) {
        client_warn!(
            kind,
            "replay monitor {} ({}): {what}",
            self.client.id,
            self.client.peer
        );
    }

    async fn send(&mut self, payload: &Bytes) -> std::io::Result<()> {
        let len = u32::try_from(payload.len()).unwrap_or(u32::MAX);
        let mut frame = Vec::with_capacity(4 + payload.len());
        frame.extend_from_slice(&len.to_be_bytes());
        frame.extend_from_slice(payload);
        self.out.write_all(&frame).await
    }

    /// Sends line `k` as recorded and makes it the current one.
    async fn send_line(&mut self, k: usize) -> std::io::Result<()> {
        if let Some(line) = self.timeline.line(k).cloned() {
            self.send(&line).await?;
            self.at = k;
        }
        Ok(())
    }

    /// Sends the moment at line `k` as one full state and makes it the current one.
    async fn jump(&mut self, k: usize) -> std::io::Result<()> {
        match self.timeline.full_at(k) {
            Ok(full) => {
                self.send(&full).await?;
                self.at = k;
            }
            Err(e) => self.warn(kind::COMMAND, format_args!("cannot show line {k}: {e}")),
        }
        Ok(())
    }

    async fn command(&mut self, c: ReplayCommand, stop: &Notify) -> std::io::Result<()> {
        let last = self.timeline.len().saturating_sub(1);
        match c {
            ReplayCommand::Pause => self.playing = false,
            ReplayCommand::Play => {
                if !self.playing {
                    self.playing = true;
                    self.next = Instant::now() + self.interval();
                }
            }
            ReplayCommand::Speed(x) => {
                self.speed = x;
                self.next = Instant::now() + self.interval();
            }
            ReplayCommand::Step(n) => {
                self.playing = false;
                let target = self
                    .at
                    .saturating_add_signed(isize::try_from(n).unwrap_or(0))
                    .min(last);
                if target > self.at {
                    for k in self.at + 1..=target {
                        self.send_line(k).await?;
                    }
                } else {
                    self.jump(target).await?;
                }
            }
            ReplayCommand::Seek(t) => {
                let k = self.timeline.index_at(t);
                debug!("replay monitor {}: seek to {t} s, line {k}", self.client.id);
                self.jump(k).await?;
                self.next = Instant::now() + self.interval();
            }
            ReplayCommand::SeekGameTime(t) => {
                let k = self.timeline.index_at_game_time(t);
                debug!(
                    "replay monitor {}: seek to game time {t} s, line {k}",
                    self.client.id
                );
                self.jump(k).await?;
                self.next = Instant::now() + self.interval();
            }
            ReplayCommand::RequestFullState => self.jump(self.at).await?,
            ReplayCommand::KillSim if !self.trainer => {
                self.warn(
                    kind::COMMAND,
                    format_args!("trainer commands are off (--no-trainer): (killsim) refused"),
                );
            }
            ReplayCommand::KillSim => {
                info!("replay monitor {}: killsim", self.client.id);
                stop.notify_one();
            }
            ReplayCommand::Ignored => {}
            other => self.warn(
                kind::COMMAND,
                format_args!("{other} is not a replay command, ignored"),
            ),
        }
        Ok(())
    }

    async fn message(&mut self, frame: &[u8], stop: &Notify) -> std::io::Result<()> {
        let Ok(text) = std::str::from_utf8(frame) else {
            self.warn(
                kind::MALFORMED,
                format_args!("message is not UTF-8, ignored"),
            );
            return Ok(());
        };
        let commands = match parse_replay_commands(text) {
            Ok(c) => c,
            Err(e) => {
                self.warn(
                    kind::MALFORMED,
                    format_args!("malformed message ignored ({e})"),
                );
                return Ok(());
            }
        };
        for c in commands {
            match c {
                Ok(c) => self.command(c, stop).await?,
                Err(e) => self.warn(kind::COMMAND, format_args!("replay command ignored ({e})")),
            }
        }
        Ok(())
    }

    /// Plays the next line if it is due; pauses at the end of the log.
    async fn tick(&mut self) -> std::io::Result<()> {
        if self.at + 1 >= self.timeline.len() {
            self.playing = false;
            return Ok(());
        }
        self.send_line(self.at + 1).await?;
        let now = Instant::now();
        self.next += self.interval();
        // After a stall (a slow reader) go on from now instead of bursting to catch up.
        if self.next < now {
            self.next = now;
        }
        if self.at + 1 >= self.timeline.len() {
            debug!("replay monitor {}: end of the log", self.client.id);
            self.playing = false;
        }
        Ok(())
    }
}

type Frames = FramedRead<OwnedReadHalf, FrameCodec>;

async fn play(p: &mut Player, frames: &mut Frames, stop: &Notify) -> std::io::Result<()> {
    p.jump(0).await?;
    loop {
        let due = p.playing;
        let next = p.next;
        tokio::select! {
            () = tokio::time::sleep_until(next), if due => p.tick().await?,
            frame = frames.next() => match frame {
                Some(Ok(f)) => p.message(&f, stop).await?,
                Some(Err(e)) => {
                    p.warn(kind::FRAME, format_args!("{e}; closing the connection"));
                    return Ok(());
                }
                None => return Ok(()),
            },
        }
    }
}

/// Serves one monitor until it disconnects.
pub(super) async fn serve(
    client: Client,
    stream: TcpStream,
    timeline: Arc<Timeline>,
    playback: Playback,
    stop: Arc<Notify>,
) {
    let _ = stream.set_nodelay(true);
    let (rd, wr) = stream.into_split();
    let mut frames = FramedRead::new(rd, FrameCodec::new(playback.max_frame_len));
    let mut p = Player {
        client,
        timeline,
        at: 0,
        playing: !playback.paused,
        speed: playback.speed,
        next: Instant::now(),
        trainer: playback.trainer,
        out: wr,
    };
    p.next = Instant::now() + p.interval();
    let result = play(&mut p, &mut frames, &stop).await;
    if let Err(e) = result {
        debug!("replay monitor {} ({}): {e}", client.id, client.peer);
    }
    info!("replay: monitor {} ({}) left", client.id, client.peer);
}
