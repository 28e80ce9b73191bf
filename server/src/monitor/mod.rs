//! The monitor stream (port 3200, §6.1): a full state on connect and whenever the scene's
//! structure changes or a monitor asks, partial updates every second cycle in between.
//!
//! [`scene`] turns the field and robot `.rsg` scenes into monitor nodes, [`stream`] keeps what
//! each monitor was last sent, [`game`] writes the game-state predicates. [`Feed`] ties them
//! together for the simulation: it builds the scene once per update and offers each monitor
//! its message without waiting; a monitor whose queue is full misses that update, and its next
//! partial update is computed against what it really has.

pub mod game;
pub mod scene;
pub mod stream;

use std::sync::Arc;
use std::time::Instant;

use bytes::Bytes;
use smol_str::SmolStr;
use spark_protocol::agent::Side;
use spark_protocol::monitor::{Node, NodeKind};
use tracing::{debug, warn};

use crate::net::{Delivery, Outbox};
use crate::world::{RobotId, World};
use game::GameView;
use scene::RobotTemplate;
use stream::{Frame, MonitorStream};

/// One robot as the monitor shows it.
#[derive(Debug, Clone)]
pub struct RobotEntry {
    /// The robot in the world.
    pub robot: RobotId,
    /// Its visual subtree.
    pub template: Arc<RobotTemplate>,
    /// Team and number after init.
    pub registration: Option<(Side, i64)>,
}

/// A connected monitor: where its messages go and what it has been sent.
#[derive(Debug)]
pub struct MonitorClient {
    /// Its send queue.
    pub outbox: Outbox,
    /// Its delta state.
    pub stream: MonitorStream,
    /// Updates missed because its queue was full (logged once per episode).
    pub dropped: u64,
    dropping: bool,
    /// Acknowledgements its full queue had no room for yet, oldest first.
    owed_acks: Vec<SmolStr>,
}

impl MonitorClient {
    /// A monitor that has been sent nothing yet.
    pub fn new(outbox: Outbox) -> MonitorClient {
        MonitorClient {
            outbox,
            stream: MonitorStream::new(),
            dropped: 0,
            dropping: false,
            owed_acks: Vec::new(),
        }
    }

    /// Answers a trainer's `(ack ID)` with [`MonitorMessage::ack`] now. An acknowledgement
    /// is never dropped: if the queue is full it is owed and goes out first once there is
    /// room, before any later update, so the order on the socket stays that of events.
    ///
    /// [`MonitorMessage::ack`]: spark_protocol::monitor::MonitorMessage::ack
    pub fn acknowledge(&mut self, id: &str) {
        self.owed_acks.push(SmolStr::new(id));
        self.send_owed_acks();
    }

    /// Offers the owed acknowledgements in order; true when none is left.
    fn send_owed_acks(&mut self) -> bool {
        while let Some(id) = self.owed_acks.first() {
            let text = spark_protocol::monitor::MonitorMessage::ack(id).to_text();
            match self.outbox.offer(Bytes::from(text)) {
                Delivery::Queued | Delivery::Closed => {
                    self.owed_acks.remove(0);
                }
                Delivery::Dropped => return false,
            }
        }
        true
    }
}

impl MonitorClient {
    /// This update is not sent: its queue is full.
    fn skip(&mut self, id: u64) {
        if !self.dropping {
            crate::client_warn!(
                crate::warnings::kind::MONITOR_QUEUE,
                "monitor {id}: send queue full, skipping updates until it drains"
            );
        }
        self.dropping = true;
        self.dropped += 1;
    }
}

/// Sizes and cost of the last update, for the log and the benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateStats {
    /// Bytes of the last full state written.
    pub full_bytes: usize,
    /// Bytes of the last partial update written.
    pub partial_bytes: usize,
    /// Wall time of the last update (scene and every monitor's message), µs.
    pub micros: f64,
}

/// What decides the scene's structure: each robot, its model and its registration.
type StructureKey = Vec<(RobotId, usize, Option<(Side, i64)>)>;

/// The scene side of the monitor port.
#[derive(Debug)]
pub struct Feed {
    field: Vec<Node>,
    /// Index of the ball among the field's nodes.
    ball: Option<usize>,
    structure: u64,
    key: StructureKey,
    buffer: String,
    /// The game log, with `--record`.
    recorder: Option<crate::record::Recorder>,
    /// Figures of the last update.
    pub stats: UpdateStats,
}

impl Default for Feed {
    fn default() -> Self {
        Feed::new()
    }
}

impl Feed {
    /// Loads the built-in soccer field (its static part is built once).
    pub fn new() -> Feed {
        let field = match spark_rsg::load_scene(
            &spark_rsg::SearchPath::new(),
            spark_rsg::SOCCER_FIELD,
            &[],
        ) {
            Ok(s) => scene::field(&s),
            Err(e) => {
                warn!("cannot load the soccer field for monitors: {e}");
                Vec::new()
            }
        };
        Feed {
            ball: scene::ball_index(&field),
            field,
            structure: 0,
            key: Vec::new(),
            buffer: String::new(),
            recorder: None,
            stats: UpdateStats::default(),
        }
    }

    /// Writes the game log with `recorder` from now on.
    pub fn set_recorder(&mut self, recorder: crate::record::Recorder) {
        self.recorder = Some(recorder);
    }

    /// Whether the game log wants a line after `cycle`.
    pub fn record_due(&self, cycle: u64) -> bool {
        self.recorder.as_ref().is_some_and(|r| r.due(cycle))
    }

    /// The whole scene now: the field, then each robot as a top-level node.
    pub fn scene(&self, world: &World, robots: &[RobotEntry]) -> Vec<Node> {
        let mut nodes = self.field.clone();
        if let Some(ball) = self.ball.and_then(|i| nodes.get_mut(i)) {
            ball.kind = NodeKind::Transform(scene::matrix(&world.ball_pose()));
        }
        for r in robots {
            let locals = r.template.locals(world, r.robot);
            nodes.push(r.template.node(&locals, r.registration));
        }
        nodes
    }

    /// Sends this update to `monitors`: each gets a full state or a partial update; with
    /// `record` (the cycle just run) the game log gets its line too.
    pub fn update<'a>(
        &mut self,
        world: &World,
        robots: &[RobotEntry],
        game: &GameView,
        monitors: impl Iterator<Item = (&'a u64, &'a mut MonitorClient)>,
        record: Option<u64>,
    ) {
        let start = Instant::now();
        let key: StructureKey = robots
            .iter()
            .map(|r| (r.robot, Arc::as_ptr(&r.template) as usize, r.registration))
            .collect();
        if key != self.key {
            self.key = key;
            self.structure += 1;
        }
        let scene = self.scene(world, robots);
        let frame = Frame {
            structure: self.structure,
            game,
            scene: &scene,
        };
        // Every monitor that needs a full state gets the same bytes, formatted once.
        let mut full: Option<Bytes> = None;
        for (id, m) in monitors {
            // Owed acknowledgements first; a full queue would drop the message: do not build it.
            if !m.send_owed_acks() || m.outbox.is_full() {
                m.skip(*id);
                continue;
            }
            let (bytes, pending) = if m.stream.wants_full(&frame) {
                let bytes = full.get_or_insert_with(|| {
                    self.buffer.clear();
                    MonitorStream::full_message(&frame).write(&mut self.buffer);
                    self.stats.full_bytes = self.buffer.len();
                    Bytes::copy_from_slice(self.buffer.as_bytes())
                });
                (bytes.clone(), None)
            } else {
                let pending = m.stream.next(&frame);
                self.buffer.clear();
                pending.message.write(&mut self.buffer);
                self.stats.partial_bytes = self.buffer.len();
                (
                    Bytes::copy_from_slice(self.buffer.as_bytes()),
                    Some(pending),
                )
            };
            match m.outbox.offer(bytes) {
                Delivery::Queued => {
                    if m.dropping {
                        debug!("monitor {id}: send queue drains again");
                    }
                    m.dropping = false;
                    match pending {
                        Some(p) => m.stream.delivered(p),
                        None => m.stream.full_delivered(&frame),
                    }
                }
                Delivery::Dropped => m.skip(*id),
                // The close event removes it.
                Delivery::Closed => {}
            }
        }
        // Last, so the scene can be moved to the log's writer thread rather than copied.
        if let (Some(cycle), Some(r)) = (record, self.recorder.as_mut()) {
            r.record(cycle, self.structure, game, scene);
        }
        self.stats.micros = start.elapsed().as_secs_f64() * 1e6;
    }
}
