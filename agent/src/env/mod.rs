//! A Gym-like environment over the wire: [`Env::reset`] and [`Env::step`] against a
//! `spark-server` in exact sync mode, so the observation after `step(a)` shows `a`'s effect.
//!
//! * [`reference`]: the clip as frames of angles, velocities and kinematic features.
//! * [`observation`]: the robot's state from a perception and the normalised observation.
//! * [`action`]: the baseline controller and how an action adds to it.
//! * [`reward`]: imitation and balance rewards, early termination.
//! * [`attitude`]: the torso's tilt estimated from GYR and ACC, what the actor sees of it.
//! * [`reset`]: putting the robot at an episode's start, with or without Spark-RS's extensions.

pub mod action;
pub mod attitude;
pub mod observation;
pub mod reference;
pub mod reset;
pub mod reward;

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use rand::{Rng as _, SeedableRng as _};
use rand_chacha::ChaCha8Rng;
use spark_protocol::agent::{Command, Perception};
use spark_protocol::trainer::{Team, TrainerCommand};
use tracing::debug;

use crate::client::{AgentSession, ClientError, Handshake, TrainerLink};
use crate::episode::Recorder;
use action::{ControlConfig, Controller};
use observation::{Sensed, actor_observation_len, observation_len, observe};
use reference::{PoseFeatures, Reference};
use reset::ResetReport;
use reward::{RewardConfig, RewardParts};

/// Where and how the environment runs.
#[derive(Debug, Clone)]
pub struct EnvConfig {
    /// The server's agent port.
    pub agent: SocketAddr,
    /// The server's monitor port (training controls).
    pub monitor: SocketAddr,
    /// Team, number and robot type.
    pub handshake: Handshake,
    /// Deadline for every answer of the server.
    pub timeout: Duration,
    /// Longest episode in steps (a non-looping clip also ends at its last frame).
    pub max_steps: usize,
    /// Reference state initialisation: start each episode at a random frame.
    pub random_start: bool,
    /// Controller settings.
    pub control: ControlConfig,
    /// Reward settings.
    pub rewards: RewardConfig,
}

/// Why a step or reset failed.
#[derive(Debug, thiserror::Error)]
pub enum EnvError {
    /// The connection failed (the episode is lost; [`Env::reset`] reconnects).
    #[error(transparent)]
    Client(#[from] ClientError),
    /// The server never showed the reset pose.
    #[error(
        "the server did not show the reset pose of frame {start} within {cycles} cycles (closest: {joint} {error_deg:.2}° off)"
    )]
    ResetNotApplied {
        /// Cycles waited.
        cycles: usize,
        /// The start frame.
        start: usize,
        /// The joint farthest from the pose when it came closest.
        joint: String,
        /// Its error then, degrees.
        error_deg: f64,
    },
    /// The world could not be started, or a recording not written.
    #[error("{0}")]
    World(String),
    /// `step` without a `reset`.
    #[error("step before reset")]
    NotReset,
}

/// What one step returns besides the observation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StepInfo {
    /// The reward terms.
    pub parts: RewardParts,
    /// The episode ended by a fall.
    pub fallen: bool,
    /// The episode ended by length.
    pub truncated: bool,
    /// Simulation time of the perception, s.
    pub sim_time: f64,
    /// Wall time from sending the commands to having the perception parsed (server and
    /// network), s.
    pub wire_seconds: f64,
}

/// The result of [`Env::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Observation after the action.
    pub observation: Vec<f32>,
    /// Reward.
    pub reward: f64,
    /// The episode is over.
    pub done: bool,
    /// Details.
    pub info: StepInfo,
}

/// The environment.
pub struct Env {
    config: EnvConfig,
    reference: Arc<Reference>,
    controller: Controller,
    session: Option<(AgentSession, TrainerLink)>,
    state: Option<Sensed>,
    start: usize,
    k: usize,
    rng: ChaCha8Rng,
    commands: Vec<Command>,
    joints: Vec<String>,
    recorder: Option<Recorder>,
    reconnects: u64,
    connected_once: bool,
    /// Whether the server has Spark-RS's training extensions (unknown before the first reset).
    extensions: Option<bool>,
    /// How the last episode was reset.
    last_reset: Option<ResetReport>,
    /// The robot's torso position when the episode started (ground truth), for the root term.
    origin: Option<nalgebra::Vector3<f64>>,
}

impl Env {
    /// An environment for a reference motion; it connects on the first reset.
    pub fn new(config: EnvConfig, reference: Arc<Reference>, seed: u64) -> Env {
        let model = &reference.model;
        let learned = if config.control.all_joints || reference.active.is_empty() {
            (0..model.joints.len()).collect()
        } else {
            reference.active.clone()
        };
        let controller = Controller::new(
            config.control,
            model.joints.iter().map(|j| j.effector.clone()).collect(),
            model.joints.iter().map(|j| j.max_speed).collect(),
            learned,
        );
        Env {
            joints: reference.joint_names(),
            config,
            reference,
            controller,
            session: None,
            state: None,
            start: 0,
            k: 0,
            rng: ChaCha8Rng::seed_from_u64(seed),
            commands: Vec::with_capacity(32),
            recorder: None,
            reconnects: 0,
            connected_once: false,
            extensions: None,
            last_reset: None,
            origin: None,
        }
    }

    /// Length of an observation (the actor's part, then the critic's).
    pub fn observation_len(&self) -> usize {
        observation_len(self.joints.len())
    }

    /// Length of the actor's part of an observation: what SimSpark's perceptors give.
    pub fn actor_observation_len(&self) -> usize {
        actor_observation_len(self.joints.len())
    }

    /// How the last episode was reset (`None` before the first).
    pub fn last_reset(&self) -> Option<&ResetReport> {
        self.last_reset.as_ref()
    }

    /// Length of an action.
    pub fn action_len(&self) -> usize {
        self.controller.action_len()
    }

    /// The reference motion.
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The robot's state in the last perception of the episode in flight.
    pub fn sensed(&self) -> Option<&Sensed> {
        self.state.as_ref()
    }

    /// Connections made after the first.
    pub fn reconnects(&self) -> u64 {
        self.reconnects
    }

    /// Records the episodes from the next reset on (see [`crate::episode`]).
    pub fn record(&mut self, recorder: Option<Recorder>) {
        self.recorder = recorder;
    }

    /// Takes the recorder with what it recorded.
    pub fn take_recorder(&mut self) -> Option<Recorder> {
        self.recorder.take()
    }

    /// Points the environment at another server (takes effect at the next connection).
    pub fn set_addresses(&mut self, agent: SocketAddr, monitor: SocketAddr) {
        if self.config.agent != agent || self.config.monitor != monitor {
            self.disconnect();
        }
        self.config.agent = agent;
        self.config.monitor = monitor;
    }

    /// Drops the connection (the next reset reconnects).
    pub fn disconnect(&mut self) {
        self.session = None;
        self.state = None;
    }

    fn connect(&mut self) -> Result<(), ClientError> {
        let c = &self.config;
        let (session, first, raw) = AgentSession::connect(c.agent, &c.handshake, c.timeout)?;
        let mut trainer = TrainerLink::connect(c.monitor, c.timeout)?;
        let gt = TrainerLink::ground_truth(Team::Left, i64::from(c.handshake.unum));
        trainer.send(std::slice::from_ref(&gt))?;
        if let Some(r) = &mut self.recorder {
            r.connected(&c.handshake, &raw);
            r.trainer(std::slice::from_ref(&gt));
        }
        debug!(
            "connected to {} (first perception at t = {:?})",
            session.peer(),
            first.time()
        );
        self.session = Some((session, trainer));
        Ok(())
    }

    /// Starts an episode at a random frame (with reference state initialisation) or frame 0;
    /// connects first if needed. Returns the first observation.
    pub fn reset(&mut self) -> Result<Vec<f32>, EnvError> {
        let start = if self.config.random_start && self.reference.len() > 1 {
            let last = if self.reference.looping {
                self.reference.len()
            } else {
                // Leave at least a second of clip.
                self.reference.len().saturating_sub(50).max(1)
            };
            self.rng.random_range(0..last)
        } else {
            0
        };
        self.reset_at(start)
    }

    /// Starts an episode at frame `start`.
    pub fn reset_at(&mut self, start: usize) -> Result<Vec<f32>, EnvError> {
        if self.session.is_none() {
            self.connect()?;
            if self.connected_once {
                self.reconnects += 1;
            }
            self.connected_once = true;
        }
        self.start = start.min(self.reference.len().saturating_sub(1));
        self.k = 0;
        self.state = None;
        let s = self.put_at_start()?;
        self.origin = s.truth.then_some(s.torso.translation.vector);
        let mut obs = Vec::with_capacity(self.observation_len());
        let next = self.reference.frame(self.start, 1);
        observe(
            &s,
            &next.angles,
            self.reference.phase(self.start, 0),
            next.torso.translation.vector.z,
            &mut obs,
        );
        self.state = Some(s);
        Ok(obs)
    }

    fn send_trainer(&mut self, commands: &[TrainerCommand]) -> Result<(), ClientError> {
        let (_, trainer) = self.session.as_mut().ok_or(ClientError::Closed)?;
        let sent = trainer.send(commands);
        if sent.is_err() {
            self.session = None;
        }
        sent?;
        if let Some(r) = &mut self.recorder {
            r.trainer(commands);
        }
        Ok(())
    }

    /// Sends joint velocities (model order) and returns the perception.
    fn exchange(&mut self, velocities: &[f64]) -> Result<(Perception, f64), ClientError> {
        self.controller.commands(velocities, &mut self.commands);
        let (session, _) = self.session.as_mut().ok_or(ClientError::Closed)?;
        let t0 = Instant::now();
        let result = session.step(&self.commands);
        let wire = t0.elapsed().as_secs_f64();
        match result {
            Ok((p, raw)) => {
                if let Some(r) = &mut self.recorder {
                    r.step(session.last_message(), &raw);
                }
                Ok((p, wire))
            }
            Err(e) => {
                self.session = None;
                Err(e)
            }
        }
    }

    /// Applies an action (one value in [-1, 1] per learned joint) for one cycle.
    pub fn step(&mut self, action: &[f32]) -> Result<Step, EnvError> {
        let state = self.state.take().ok_or(EnvError::NotReset)?;
        // A handle on the shared reference, so its frames are borrowed, not copied, while
        // `self` is mutated.
        let reference = Arc::clone(&self.reference);
        let current = reference.frame(self.start, self.k);
        let next = reference.frame(self.start, self.k + 1);
        let v = self
            .controller
            .velocities(&state.angles, next, current, action);
        let (p, wire) = self.exchange(&v)?;
        let s = Sensed::read(&p, &self.joints, Some(&state), None).inspect_err(|_| {
            self.session = None;
        })?;
        self.k += 1;
        let model = &self.reference.model;
        let features = PoseFeatures::of(model, &s.torso, &s.angles);
        let rewards = &self.config.rewards;
        // The root term compares travel since the start: the robot stands where the server put
        // it, not at the clip's absolute position.
        let root_error = self.origin.filter(|_| s.truth).map(|o| {
            let robot = s.torso.translation.vector - o;
            let clip = next.torso.translation.vector
                - reference.frame(self.start, 0).torso.translation.vector;
            (robot - clip).xy().norm_squared()
        });
        let parts = rewards.reward(&s, &features, next, &reference.active, root_error);
        let fallen = rewards.fallen(&s, next);
        let clip_over = !self.reference.looping && self.start + self.k + 1 >= self.reference.len();
        let truncated = !fallen && (self.k >= self.config.max_steps || clip_over);
        let mut reward = parts.total();
        if fallen {
            reward -= rewards.termination.fall_penalty;
        }
        let mut observation = Vec::with_capacity(self.observation_len());
        let target = self.reference.frame(self.start, self.k + 1);
        observe(
            &s,
            &target.angles,
            self.reference.phase(self.start, self.k),
            target.torso.translation.vector.z,
            &mut observation,
        );
        let info = StepInfo {
            parts,
            fallen,
            truncated,
            sim_time: s.time,
            wire_seconds: wire,
        };
        self.state = Some(s);
        Ok(Step {
            observation,
            reward,
            done: fallen || truncated,
            info,
        })
    }
}
