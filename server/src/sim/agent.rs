//! One connected agent as the simulation sees it, and how its commands are taken in.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Instant;

use bytes::Bytes;
use spark_protocol::agent::{Command, Side};
use spark_rsg::PhysicsView;
use tracing::debug;

use smol_str::SmolStr;

use super::hear::{Ears, check_message};
use super::vision::Eye;
use crate::client_warn;
use crate::net::{ClientId, Delivery, Outbox};
use crate::warnings::kind;
use crate::world::RobotId;

/// Refusals reported to an agent in one perception ([`Agent::refuse`]).
pub const ERROR_REPORTS_PER_CYCLE: usize = 4;

/// In sync mode an agent that has been sent fewer perceptions than this counts as synced
/// without `(syn)` (SimSpark's perceptor-query counter, facts §1.6), so the usual login
/// `(scene ...)`, then `(init ...)` without `(syn)`, is answered as on SimSpark.
pub const SYNC_FREE_PERCEPTIONS: u64 = 5;

/// How long a sync-mode cycle waits for an answer (any message) to one of those first
/// perceptions before it goes on without one: SimSpark's sync-mode read blocks for a
/// message about this long, so a prompt agent's `(init ...)` lands in the same cycle on both
/// servers. At most the sync timeout.
pub const SYNC_FREE_WAIT: std::time::Duration = std::time::Duration::from_secs(1);

/// A connected agent.
#[derive(Debug)]
pub struct Agent {
    /// Client id.
    pub id: ClientId,
    /// Remote address, for log lines.
    pub peer: SocketAddr,
    /// Send queue; `None` once the simulation closed the connection.
    pub outbox: Option<Outbox>,
    /// The robot, once built.
    pub robot: Option<RobotId>,
    /// The model to build at the next apply phase.
    pub scene: Option<Arc<PhysicsView>>,
    /// The robot type of its model (`AgentState setRobotType`; 0 when the model has none).
    pub robot_type: i64,
    /// A `(pass)` to hand the referee at the next apply phase.
    pub pass: bool,
    /// Spawn slot of the robot (where it stood when built).
    pub spawn_slot: Option<usize>,
    /// Team side and uniform number after a successful `init`.
    pub registration: Option<(Side, i64)>,
    /// GS must carry unum and team in the next perception.
    pub announce: bool,
    /// `(syn)` received since the last perception was sent.
    pub synced: bool,
    /// A perception was sent and not answered with `(syn)` yet.
    pub awaiting: bool,
    /// When that perception was sent.
    pub awaiting_since: Instant,
    /// When the agent last sent anything.
    pub last_heard: Instant,
    /// Perceptions sent (queued or dropped) so far.
    pub perceptions: u64,
    /// The agent sent something since its last perception.
    pub answered: bool,
    /// init, beam and joint commands to apply, in arrival order.
    pub actions: Vec<Command>,
    /// Report ground truth in perceptions.
    pub ground_truth: bool,
    /// `--simspark-lag`: the perception of the last step, sent after the next collect phase.
    pub held: Option<Bytes>,
    /// The send queue is dropping messages (logged once per episode).
    pub dropping: bool,
    /// Messages dropped so far.
    pub dropped: u64,
    /// Refusals to report in the next perception (effector, why), at most
    /// [`ERROR_REPORTS_PER_CYCLE`].
    pub errors: Vec<(&'static str, String)>,
    /// The connection ended; the robot goes at the next apply phase.
    pub closed: bool,
    /// The message of this cycle's `say` (checked), broadcast after the apply phase.
    pub say: Option<SmolStr>,
    /// Messages heard, delivered with the next perception.
    pub ears: Ears,
    /// The camera, from the robot's first perception on.
    pub eye: Option<Eye>,
    /// What monitors show of the robot.
    pub visual: Option<Arc<crate::monitor::scene::RobotTemplate>>,
}

impl Agent {
    /// A new agent without a robot.
    pub fn new(id: ClientId, peer: SocketAddr, outbox: Outbox, ground_truth: bool) -> Self {
        let now = Instant::now();
        Agent {
            id,
            peer,
            outbox: Some(outbox),
            robot: None,
            scene: None,
            robot_type: 0,
            pass: false,
            spawn_slot: None,
            registration: None,
            announce: false,
            synced: false,
            awaiting: false,
            awaiting_since: now,
            last_heard: now,
            perceptions: 0,
            answered: false,
            actions: Vec::new(),
            ground_truth,
            held: None,
            dropping: false,
            dropped: 0,
            errors: Vec::new(),
            closed: false,
            say: None,
            ears: Ears::default(),
            eye: None,
            visual: None,
        }
    }

    /// Logs a refused command like [`Agent::warn`] and reports it to the agent in its next
    /// perception (a few per cycle: a flood of bad commands cannot grow the message).
    pub fn refuse(
        &mut self,
        kind: &'static str,
        effector: &'static str,
        why: std::fmt::Arguments<'_>,
    ) {
        let text = why.to_string();
        self.warn(kind, format_args!("{effector} refused: {text}"));
        if self.errors.len() < ERROR_REPORTS_PER_CYCLE {
            self.errors.push((effector, text));
        }
    }

    /// Logs a problem with this client's input, summarised with the others of its `kind`
    /// ([`kind`], [`crate::warnings`]).
    pub fn warn(&self, kind: &'static str, what: std::fmt::Arguments<'_>) {
        client_warn!(kind, "agent {} ({}): {what}", self.id, self.peer);
    }

    /// Whether the agent holds up a sync-mode cycle: it has a robot, was sent a perception
    /// and has not answered it with `(syn)`, or, for one of its first
    /// [`SYNC_FREE_PERCEPTIONS`] perceptions, with anything.
    pub fn blocks(&self) -> bool {
        !self.closed
            && self.robot.is_some()
            && self.awaiting
            && !self.synced
            && !(self.sync_free() && self.answered)
    }

    /// Counts as synced without `(syn)`: fewer than [`SYNC_FREE_PERCEPTIONS`] perceptions
    /// sent so far.
    pub fn sync_free(&self) -> bool {
        self.perceptions < SYNC_FREE_PERCEPTIONS
    }

    /// Closes the connection from the server's side.
    pub fn close(&mut self) {
        self.closed = true;
        self.outbox = None;
    }

    /// Queues a perception; a full queue drops the whole message with one log line per
    /// episode of drops.
    pub fn deliver(&mut self, message: Bytes, now: Instant) {
        let Some(outbox) = &self.outbox else {
            return;
        };
        match outbox.offer(message) {
            Delivery::Queued => {
                if self.dropping {
                    debug!(
                        "agent {} ({}): send queue drains again ({} perceptions dropped so far)",
                        self.id, self.peer, self.dropped
                    );
                }
                self.dropping = false;
            }
            Delivery::Dropped => {
                if !self.dropping {
                    self.warn(
                        kind::SEND_QUEUE,
                        format_args!("send queue full, dropping whole perceptions until it drains"),
                    );
                }
                self.dropping = true;
                self.dropped += 1;
            }
            Delivery::Closed => self.closed = true,
        }
        self.synced = false;
        self.answered = false;
        self.perceptions += 1;
        self.awaiting = true;
        self.awaiting_since = now;
    }

    /// Takes in one parsed command. `load` builds the model a `scene` names.
    pub fn take(
        &mut self,
        command: Command,
        load: impl FnOnce(&str, &[smol_str::SmolStr]) -> Result<Arc<PhysicsView>, String>,
    ) {
        match command {
            Command::Syn => self.synced = true,
            Command::Scene { path, params } => {
                if self.robot.is_some() || self.scene.is_some() {
                    self.warn(
                        kind::SCENE,
                        format_args!("second scene {path} ignored (one robot per agent)"),
                    );
                    return;
                }
                match load(&path, &params) {
                    Ok(model) => {
                        self.robot_type = model.robot_type().unwrap_or(0);
                        self.scene = Some(model);
                    }
                    Err(e) => self.warn(
                        kind::SCENE,
                        format_args!("scene {path} {params:?} refused: {e}"),
                    ),
                }
            }
            c @ (Command::Init { .. }
            | Command::Beam { .. }
            | Command::Hinge { .. }
            | Command::Universal { .. }
            | Command::Joint { .. }) => {
                if self.robot.is_none() && self.scene.is_none() {
                    self.warn(
                        kind::NO_EFFECTOR,
                        format_args!("{c} before scene ignored (no robot yet)"),
                    );
                } else {
                    self.actions.push(c);
                }
            }
            Command::Say(message) => {
                if self.robot.is_none() && self.scene.is_none() {
                    self.warn(
                        kind::NO_EFFECTOR,
                        format_args!("say before scene ignored (no robot yet)"),
                    );
                } else if let Err(e) = check_message(&message) {
                    self.warn(kind::SAY, format_args!("say {message} dropped: {e}"));
                } else {
                    // One message per cycle, the last one said (SimSpark keeps the last).
                    self.say = Some(message);
                }
            }
            Command::Pass => {
                if self.robot.is_none() && self.scene.is_none() {
                    self.warn(
                        kind::NO_EFFECTOR,
                        format_args!("pass before scene ignored (no robot yet)"),
                    );
                } else {
                    self.pass = true;
                }
            }
            other => self.warn(
                kind::NO_EFFECTOR,
                format_args!("unknown effector {other} ignored"),
            ),
        }
    }
}
