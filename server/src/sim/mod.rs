//! The simulation loop: one thread owns the world, the agents and time, and talks to the
//! network tasks only through channels, so physics never waits on a socket.
//!
//! One cycle, in order:
//!
//! 1. **collect**: take in every event (connections, parsed commands, closes). In sync mode
//!    keep taking them in until every agent that was sent a perception has answered with
//!    `(syn)` (agents without a robot never block); an agent silent for the sync timeout is
//!    disconnected. In real-time mode also wait for the cycle's wall-clock deadline: sleep
//!    until shortly before it, then spin (`pacing::SPIN`).
//! 2. with SimSpark's timing only (`--timing simspark`): send the perceptions made at the end of the previous cycle
//!    (SimSpark's order, §1.5, so an action shows two perceptions later).
//! 3. **apply**: remove robots of closed connections, run trainer commands, build robots
//!    asked for with `scene`, then each agent's init, beam and joint commands, agents in
//!    client-id order and commands in arrival order: a fixed order, so runs are reproducible.
//! 4. **step** the world by 0.02 s.
//! 5. **sense**: build every agent's perception of the new state and send it (exact mode:
//!    the perception after an action shows its effect), or hold it for step 2 (lag mode).

mod agent;
mod apply;
mod feed;
pub mod hear;
mod models;
mod pacing;
pub mod percept;
pub mod teams;
#[cfg(test)]
mod tests;
mod trainer;
pub mod vision;

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::time::{Duration, Instant};

use spark_protocol::agent::Percept;
use spark_protocol::trainer::TrainerCommand;
use tracing::{debug, info};

pub use agent::{Agent, SYNC_FREE_PERCEPTIONS, SYNC_FREE_WAIT};
pub use pacing::{Lateness, PHASE_NAMES, Phases};

use crate::config::Config;
use crate::net::{ClientId, ClientKind, Doorbell, Event};
use crate::world::World;
use models::Models;
use pacing::{Pacer, Wait};
use percept::GsInfo;

/// How often an idle server (no robots, no real time) looks at the clock.
const IDLE_POLL: Duration = Duration::from_millis(100);

/// Length of one cycle in simulated time (§1.5).
pub const CYCLE: f64 = 0.02;

/// The loop's settings (the part of [`Config`] it uses).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// Wait for `(syn)` from every agent.
    pub sync: bool,
    /// Keep 50 cycles/s of wall time.
    pub real_time: bool,
    /// SimSpark's one-cycle action lag ([`crate::config::Timing::lags_actions`]).
    pub simspark_lag: bool,
    /// Disconnect a blocking agent silent this long.
    pub sync_timeout: Duration,
    /// Ground truth for every agent from the start.
    pub ground_truth: bool,
    /// Vision noise and seed.
    pub vision: vision::VisionConfig,
    /// The referee's parameters.
    pub rules: crate::game::Rules,
}

impl From<&Config> for SimConfig {
    fn from(c: &Config) -> Self {
        SimConfig {
            sync: c.sync,
            real_time: c.real_time,
            simspark_lag: c.timing.lags_actions(),
            sync_timeout: c.sync_timeout,
            ground_truth: c.ground_truth,
            vision: vision::VisionConfig {
                noise: c.vision_noise,
                seed: c.seed,
            },
            rules: c.rules,
        }
    }
}

use crate::monitor::{Feed, MonitorClient as Monitor};

/// Counters the loop keeps (returned when it stops).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SimStats {
    /// Cycles run.
    pub cycles: u64,
    /// Agents disconnected by the sync timeout.
    pub sync_timeouts: u64,
    /// Real-time mode: how late each cycle started against its schedule (empty otherwise).
    pub lateness: Lateness,
    /// Real-time mode: wall time of each cycle's work, from its start to the end of its
    /// monitor feed (the same histogram; its overrun count is unused).
    pub work: Lateness,
    /// Real-time mode: the same work per phase (mean and maximum).
    pub phases: Phases,
}

/// The simulation: world, agents, time.
pub struct Sim {
    cfg: SimConfig,
    world: World,
    events: Receiver<Event>,
    agents: BTreeMap<ClientId, Agent>,
    monitors: BTreeMap<ClientId, Monitor>,
    teams: teams::Teams,
    models: Models,
    game: crate::game::Game,
    trainer_queue: Vec<(ClientId, TrainerCommand)>,
    spawn_slots: BTreeSet<usize>,
    ground_truth_all: bool,
    pacer: Pacer,
    sight: vision::Sight,
    feed: Feed,
    /// Rung by the network side when an event needs the loop (`net::Doorbell`); without
    /// one the loop wakes for every event.
    bell: Option<Arc<Doorbell>>,
    stats: SimStats,
    stop: bool,
}

impl Sim {
    /// A simulation of `world` fed by `events`.
    pub fn new(cfg: SimConfig, world: World, events: Receiver<Event>) -> Self {
        Sim {
            cfg,
            world,
            events,
            agents: BTreeMap::new(),
            monitors: BTreeMap::new(),
            teams: teams::Teams::with_rules(&cfg.rules),
            models: Models::new(),
            game: crate::game::Game::new(cfg.rules),
            trainer_queue: Vec::new(),
            spawn_slots: BTreeSet::new(),
            ground_truth_all: cfg.ground_truth,
            pacer: Pacer::new(),
            sight: vision::Sight::new(cfg.vision),
            feed: Feed::new(),
            bell: None,
            stats: SimStats::default(),
            stop: false,
        }
    }

    /// Waits on `bell` instead of on every event: in sync mode the network side rings it only
    /// for the reply that completes a cycle (and for everything that is not a `(syn)`).
    pub fn with_doorbell(mut self, bell: Arc<Doorbell>) -> Self {
        self.bell = Some(bell);
        self
    }

    /// Runs until `(killsim)` or until every event sender is gone.
    pub fn run(self) -> SimStats {
        self.run_while(|_| true)
    }

    /// As [`Sim::run`], also calling `go_on` after every cycle and stopping when it returns
    /// false (the bench uses it to restart [`SimStats::lateness`] after a warm-up and to stop).
    pub fn run_while(mut self, mut go_on: impl FnMut(&mut Sim) -> bool) -> SimStats {
        self.models.preload_naos();
        while self.cycle() && go_on(&mut self) {}
        let l = &self.stats.lateness;
        if l.cycles() > 0 {
            info!(
                "simulation stopped after {} cycles; cycle start lateness p50 {:.2} ms, p99 {:.2} ms, max {:.2} ms, {} cycles 2 ms late or more ({} of them overran)",
                self.stats.cycles,
                l.percentile(0.5).as_secs_f64() * 1e3,
                l.percentile(0.99).as_secs_f64() * 1e3,
                l.max().as_secs_f64() * 1e3,
                l.at_least(Duration::from_millis(2)),
                l.late_overruns()
            );
        } else {
            info!("simulation stopped after {} cycles", self.stats.cycles);
        }
        self.stats
    }

    /// The counters so far.
    pub fn stats(&self) -> &SimStats {
        &self.stats
    }

    /// Forgets the cycle start lateness and work times recorded so far (e.g. a warm-up's).
    pub fn restart_lateness(&mut self) {
        self.stats.lateness = Lateness::new();
        self.stats.work = Lateness::new();
        self.stats.phases = Phases::default();
    }

    /// One cycle (see the module doc); false once the simulation should stop.
    pub fn cycle(&mut self) -> bool {
        self.collect();
        if self.stop {
            return false;
        }
        let now = Instant::now();
        if self.cfg.simspark_lag {
            for a in self.agents.values_mut() {
                if let Some(m) = a.held.take() {
                    a.deliver(m, now);
                }
            }
        }
        self.apply();
        let stepped = Instant::now();
        self.world.step();
        let refereed = Instant::now();
        self.referee();
        self.stats.cycles += 1;
        let sensed = Instant::now();
        self.sense();
        let fed = Instant::now();
        self.feed_cycle();
        if self.cfg.real_time {
            let end = Instant::now();
            self.stats.work.record(end - now, false);
            self.stats
                .phases
                .record(&[now, stepped, refereed, sensed, fed, end]);
        }
        true
    }

    /// Simulated time after the last step, s.
    pub fn time(&self) -> f64 {
        self.stats.cycles as f64 * CYCLE
    }

    /// The world (for tests).
    pub fn world(&self) -> &World {
        &self.world
    }

    fn has_robots(&self) -> bool {
        self.agents
            .values()
            .any(|a| !a.closed && (a.robot.is_some() || a.scene.is_some()))
    }

    /// Phase 1 (see the module doc).
    fn collect(&mut self) {
        // Real time: had the deadline passed before the loop came to wait (work overran)?
        let overran = self.cfg.real_time && {
            let now = Instant::now();
            now > self.pacer.deadline(now)
        };
        while let Ok(ev) = self.events.try_recv() {
            self.handle(ev);
        }
        loop {
            if self.stop {
                return;
            }
            let now = Instant::now();
            // Without real time, a server with no robots waits for one instead of stepping an
            // empty world flat out: no CPU burnt, and simulated time starts with the first
            // robot, so the same command stream gives the same perceptions on every run.
            let idle = !self.cfg.real_time && !self.has_robots();
            let pace = if self.cfg.real_time {
                Some(self.pacer.wait(now))
            } else {
                None
            };
            let sync_expiry = if self.cfg.sync {
                self.expire_silent(now)
            } else {
                None
            };
            let until = match (sync_expiry, pace) {
                _ if idle => now + IDLE_POLL,
                (None, None | Some(Wait::Go)) => break,
                // Nobody to be punctual for: an idle real-time server does not spin.
                (None, Some(Wait::Spin)) if !self.has_robots() => self.pacer.deadline(now),
                // The last stretch before the deadline: spin (taking in events) rather than
                // trust a wake-up to be on time (pacing::SPIN).
                (None, Some(Wait::Spin)) => {
                    self.drain();
                    std::hint::spin_loop();
                    continue;
                }
                (None, Some(Wait::Sleep(t))) => t,
                (Some(e), _) => e,
            };
            let wait = until.saturating_duration_since(now);
            if let Some(bell) = self.bell.clone() {
                bell.wait(wait);
                self.drain();
                continue;
            }
            match self.events.recv_timeout(wait) {
                Ok(ev) => self.handle(ev),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => self.stop = true,
            }
        }
        if self.cfg.real_time {
            let late = self.pacer.advance(Instant::now());
            self.stats.lateness.record(late, overran);
        }
    }

    /// Takes in every event already there.
    fn drain(&mut self) {
        loop {
            match self.events.try_recv() {
                Ok(ev) => self.handle(ev),
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    self.stop = true;
                    break;
                }
            }
        }
    }

    /// Disconnects blocking agents silent past the sync timeout; returns when the next one
    /// would expire, or `None` if no agent blocks. An agent still free of `(syn)` is not
    /// disconnected: after [`SYNC_FREE_WAIT`] the cycle goes on without its answer.
    fn expire_silent(&mut self, now: Instant) -> Option<Instant> {
        let timeout = self.cfg.sync_timeout;
        let free_wait = SYNC_FREE_WAIT.min(timeout);
        let mut next: Option<Instant> = None;
        for a in self.agents.values_mut().filter(|a| a.blocks()) {
            if a.sync_free() {
                let expiry = a.awaiting_since + free_wait;
                if now >= expiry {
                    debug!(
                        "agent {}: no answer to perception {} within {:.1} s, cycle goes on",
                        a.id,
                        a.perceptions,
                        free_wait.as_secs_f64()
                    );
                    a.answered = true;
                } else {
                    next = Some(next.map_or(expiry, |n| n.min(expiry)));
                }
                continue;
            }
            let expiry = a.last_heard.max(a.awaiting_since) + timeout;
            if now >= expiry {
                a.warn(
                    crate::warnings::kind::SYNC_TIMEOUT,
                    format_args!(
                        "no (syn) for {:.1} s in sync mode, disconnecting",
                        timeout.as_secs_f64()
                    ),
                );
                a.close();
                self.stats.sync_timeouts += 1;
            } else {
                next = Some(next.map_or(expiry, |n| n.min(expiry)));
            }
        }
        next
    }

    fn handle(&mut self, ev: Event) {
        match ev {
            Event::Connected {
                client,
                kind: ClientKind::Agent,
                peer,
                outbox,
            } => {
                debug!("agent {client} ({peer}) connected");
                self.agents.insert(
                    client,
                    Agent::new(client, peer, outbox, self.ground_truth_all),
                );
            }
            Event::Connected {
                client,
                kind: ClientKind::Monitor,
                peer,
                outbox,
            } => {
                debug!("monitor {client} ({peer}) connected");
                self.monitors.insert(client, Monitor::new(outbox));
                // The full state goes out at once: an idle server may not cycle for a while.
                self.update_monitors(Some(client));
            }
            Event::Agent { client, commands } => {
                let Some(a) = self.agents.get_mut(&client) else {
                    return;
                };
                if let Some(o) = &a.outbox {
                    o.handled();
                }
                if a.closed {
                    return;
                }
                a.last_heard = Instant::now();
                a.answered = true;
                let models = &mut self.models;
                for c in commands {
                    a.take(c, |path, params| models.load(path, params));
                }
            }
            Event::Trainer { client, commands } => {
                if let Some(m) = self.monitors.get_mut(&client) {
                    m.outbox.handled();
                    if commands
                        .iter()
                        .any(|c| matches!(c, TrainerCommand::RequestFullState))
                    {
                        m.stream.request_full();
                    }
                    // killsim acts at once: an idle server runs no apply phase.
                    if commands
                        .iter()
                        .any(|c| matches!(c, TrainerCommand::KillSim))
                    {
                        info!("monitor {client}: killsim, shutting down");
                        self.stop = true;
                    }
                    // Acknowledgements are answered as soon as everything before them is
                    // queued: those commands then run in the apply phase of the cycle being
                    // collected, the same as agent commands arriving before it completes.
                    for c in commands {
                        match c {
                            TrainerCommand::Ack(id) => m.acknowledge(&id),
                            c => self.trainer_queue.push((client, c)),
                        }
                    }
                }
            }
            Event::Closed { client } => {
                if let Some(a) = self.agents.get_mut(&client) {
                    a.close();
                    // Without a robot there is nothing to undo at the apply phase; dropping
                    // it now keeps an idle server's memory flat under connection churn.
                    if a.robot.is_none() {
                        self.agents.remove(&client);
                    }
                }
                self.monitors.remove(&client);
            }
        }
    }

    /// Phase 5: perceptions of the new state.
    fn sense(&mut self) {
        let now = Instant::now();
        let time = self.time();
        let lag = self.cfg.simspark_lag;
        let snapshot = self.vision_snapshot();
        for a in self.agents.values_mut() {
            let Some(robot) = a.robot.filter(|_| !a.closed) else {
                continue;
            };
            let mut sense = self.world.sense(robot);
            if let Some(seen) =
                self.sight
                    .perceive(&mut a.eye, robot, &self.world, snapshot.as_ref())
            {
                let at = sense.vision_slot.min(sense.percepts.len());
                sense.percepts.insert(at, Percept::Vision(seen));
            }
            let torso = sense.torso;
            let gs = GsInfo {
                announce: if a.announce {
                    a.registration.map(|(side, unum)| (unum, side))
                } else {
                    None
                },
                game_time: self.game.time(),
                play_mode: self.game.play_mode(),
                scores: self.game.scores(),
            };
            a.announce = false;
            let team = a.registration.and_then(|(s, _)| self.teams.name(s));
            let heard = a.ears.take(gs.game_time, team);
            let extensions = percept::Extensions {
                ground_truth: a.ground_truth.then_some(&torso),
                errors: &a.errors,
            };
            let message = percept::build(time, gs, heard, extensions, sense);
            a.errors.clear();
            if lag {
                a.held = Some(message);
            } else {
                a.deliver(message, now);
            }
        }
    }
}
