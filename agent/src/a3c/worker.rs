//! One A3C worker: its own world (a server it started, or one it was given), its own
//! environment and local model; it heals itself when the world fails.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use tch::{Kind, Tensor};
use tracing::{info, warn};

use super::model::gaussian;

use super::{A3cConfig, ActorCritic, Counters, Global, Rollout, advantages, entropy, log_prob};
use crate::client::ClientError;
use crate::env::{Env, EnvError};
use crate::servers::{ServerProcess, ServerSpec};

/// Longest wait between two reconnection attempts.
const MAX_BACKOFF: Duration = Duration::from_secs(5);
/// First wait after a failure.
const FIRST_BACKOFF: Duration = Duration::from_millis(100);

/// Where a worker's world comes from.
#[derive(Debug, Clone)]
pub enum WorldSource {
    /// The worker starts (and restarts) its own server.
    Spawn(ServerSpec),
    /// A server someone else runs.
    External {
        /// Agent port.
        agent: SocketAddr,
        /// Monitor port.
        monitor: SocketAddr,
    },
}

/// A failure the worker recovered from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Heal {
    /// What went wrong.
    pub reason: String,
    /// Whether the worker restarted its server.
    pub restarted_server: bool,
}

/// Wall time spent in one update's parts, seconds.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Timing {
    /// Waiting for the server (simulation and network).
    pub wire: f64,
    /// Policy inference.
    pub inference: f64,
    /// Gradients and the optimiser step (including waiting for the lock).
    pub learn: f64,
}

/// What workers tell the trainer.
#[derive(Debug, Clone, PartialEq)]
pub enum WorkerEvent {
    /// An episode ended.
    Episode {
        /// Worker index.
        worker: usize,
        /// Sum of rewards.
        ret: f64,
        /// Steps.
        steps: usize,
        /// Mean tracking error over the episode, degrees.
        tracking_deg: f64,
        /// Ended by a fall.
        fallen: bool,
    },
    /// An update was applied.
    Update {
        /// Worker index.
        worker: usize,
        /// Global counters after it.
        counters: Counters,
        /// Where the time went.
        timing: Timing,
        /// Environment steps in it.
        steps: usize,
    },
    /// The worker recovered from a failure.
    Healed {
        /// Worker index.
        worker: usize,
        /// What happened.
        heal: Heal,
    },
}

/// Running sums of the episode in flight.
#[derive(Debug, Default)]
struct EpisodeSums {
    ret: f64,
    steps: usize,
    tracking: f64,
}

/// One worker.
pub struct Worker {
    id: usize,
    global: Arc<Mutex<Global>>,
    config: A3cConfig,
    env: Env,
    local: ActorCritic,
    source: WorldSource,
    server: Option<ServerProcess>,
    rng: ChaCha8Rng,
    events: Sender<WorkerEvent>,
    stop: Arc<AtomicBool>,
    failures: u32,
    step_budget: Option<u64>,
}

impl Worker {
    /// A worker; its world is started or connected on the first episode.
    pub fn new(
        id: usize,
        global: Arc<Mutex<Global>>,
        env: Env,
        source: WorldSource,
        seed: u64,
        events: Sender<WorkerEvent>,
        stop: Arc<AtomicBool>,
    ) -> Worker {
        let (shape, config) = {
            let g = global.lock().unwrap_or_else(|p| p.into_inner());
            (g.model().shape(), *g.config())
        };
        Worker {
            id,
            local: ActorCritic::new(shape, config.initial_log_std),
            config,
            global,
            env,
            source,
            server: None,
            rng: ChaCha8Rng::seed_from_u64(seed),
            events,
            stop,
            failures: 0,
            step_budget: None,
        }
    }

    /// Stops the whole run (sets the stop flag) after the update that brings the global
    /// step count to `steps`: with one worker, runs of the same seed then end after the
    /// same update.
    pub fn with_step_budget(mut self, steps: Option<u64>) -> Worker {
        self.step_budget = steps;
        self
    }

    /// The pid of the server this worker started, if it runs one.
    pub fn server_pid(&self) -> Option<u32> {
        self.server.as_ref().map(ServerProcess::pid)
    }

    /// Makes sure the world exists (starting the worker's server if it owns one) and points
    /// the environment at it.
    fn ensure_world(&mut self, restart: bool) -> Result<bool, String> {
        let WorldSource::Spawn(spec) = &self.source else {
            if let WorldSource::External { agent, monitor } = self.source {
                self.env.set_addresses(agent, monitor);
            }
            return Ok(false);
        };
        let dead = self.server.as_mut().is_none_or(|s| !s.alive());
        if !(restart || dead) {
            return Ok(false);
        }
        self.server = None;
        let server = ServerProcess::spawn(spec).map_err(|e| e.to_string())?;
        self.env.set_addresses(server.agent, server.monitor);
        self.server = Some(server);
        Ok(true)
    }

    /// Runs until the stop flag is set.
    pub fn run(mut self) {
        let mut rollout = Rollout::default();
        let mut obs: Option<Vec<f32>> = None;
        let mut sums = EpisodeSums::default();
        if let Err(reason) = self.ensure_world(false) {
            self.heal(format!("cannot start the world: {reason}"), false);
        }
        while !self.stop.load(Ordering::Relaxed) {
            if let Err(e) = self.pull() {
                warn!("worker {}: cannot copy the global weights: {e}", self.id);
                break;
            }
            rollout.clear();
            let mut timing = Timing::default();
            let mut failed = false;
            while rollout.len() < self.config.n_steps && !self.stop.load(Ordering::Relaxed) {
                let o = match obs.take() {
                    Some(o) => o,
                    None => match self.env.reset() {
                        Ok(o) => {
                            sums = EpisodeSums::default();
                            o
                        }
                        Err(e) => {
                            failed = true;
                            self.on_env_error(e);
                            break;
                        }
                    },
                };
                let t0 = Instant::now();
                let (action, value) = self.sample(&o);
                timing.inference += t0.elapsed().as_secs_f64();
                match self.env.step(&action) {
                    Ok(step) => {
                        timing.wire += step.info.wire_seconds;
                        rollout.observations.push(o);
                        rollout.actions.push(action);
                        rollout.rewards.push(step.reward);
                        rollout.dones.push(step.done);
                        rollout.values.push(value);
                        sums.ret += step.reward;
                        sums.steps += 1;
                        sums.tracking += step.info.parts.tracking_error_deg;
                        if step.done {
                            let _ = self.events.send(WorkerEvent::Episode {
                                worker: self.id,
                                ret: sums.ret,
                                steps: sums.steps,
                                tracking_deg: sums.tracking / sums.steps.max(1) as f64,
                                fallen: step.info.fallen,
                            });
                            self.failures = 0;
                        } else {
                            obs = Some(step.observation);
                        }
                    }
                    Err(e) => {
                        failed = true;
                        self.on_env_error(e);
                        break;
                    }
                }
            }
            if failed {
                // The episode in flight is lost with its transitions; nothing half-done
                // reaches the global model.
                obs = None;
                continue;
            }
            if rollout.is_empty() {
                continue;
            }
            let t0 = Instant::now();
            let last_value = obs.as_ref().map_or(0.0, |o| self.value(o));
            match self.learn(&rollout, last_value) {
                Ok(counters) => {
                    timing.learn = t0.elapsed().as_secs_f64();
                    if self.step_budget.is_some_and(|b| counters.steps >= b) {
                        self.stop.store(true, Ordering::Relaxed);
                    }
                    let _ = self.events.send(WorkerEvent::Update {
                        worker: self.id,
                        counters,
                        timing,
                        steps: rollout.len(),
                    });
                }
                Err(e) => {
                    warn!("worker {}: update failed: {e}", self.id);
                }
            }
        }
        info!("worker {} stopped", self.id);
    }

    fn pull(&mut self) -> Result<(), tch::TchError> {
        let g = self.global.lock().unwrap_or_else(|p| p.into_inner());
        g.pull(&mut self.local)
    }

    /// A Gaussian action around the local policy's mean, and the value estimate.
    fn sample(&mut self, obs: &[f32]) -> (Vec<f32>, f64) {
        let (mean, log_std, value) = tch::no_grad(|| {
            let f = self.local.forward(&Tensor::from_slice(obs).unsqueeze(0));
            (
                Vec::<f32>::try_from(f.mean.squeeze_dim(0)).unwrap_or_default(),
                Vec::<f32>::try_from(&f.log_std).unwrap_or_default(),
                f.value.double_value(&[0]),
            )
        });
        let action = mean
            .iter()
            .zip(&log_std)
            .map(|(m, ls)| m + ls.exp() * gaussian(&mut self.rng) as f32)
            .collect();
        (action, value)
    }

    fn value(&self, obs: &[f32]) -> f64 {
        tch::no_grad(|| {
            self.local
                .forward(&Tensor::from_slice(obs).unsqueeze(0))
                .value
                .double_value(&[0])
        })
    }

    /// Local gradients of the actor-critic loss, clipped, applied to the global model.
    fn learn(&mut self, r: &Rollout, last_value: f64) -> Result<Counters, tch::TchError> {
        let c = self.config;
        let (adv, ret) = advantages(r, last_value, c.gamma, c.lambda);
        let to_t = |v: &[f64]| Tensor::from_slice(&v.iter().map(|x| *x as f32).collect::<Vec<_>>());
        let (adv, ret) = (to_t(&adv), to_t(&ret));
        let f = self.local.forward(&r.observation_tensor());
        let policy_loss = -(log_prob(&f, &r.action_tensor()) * &adv).mean(Kind::Float);
        let value_loss = (&ret - &f.value).square().mean(Kind::Float);
        let loss = policy_loss + value_loss * c.value_coef - entropy(&f) * c.entropy;
        let vars = self.local.vs.trainable_variables();
        for v in &vars {
            let mut v = v.shallow_clone();
            v.zero_grad();
        }
        loss.f_backward()?;
        clip_grad_norm(&vars, c.grad_clip);
        let named: HashMap<String, Tensor> = self.local.vs.variables();
        let mut g = self.global.lock().unwrap_or_else(|p| p.into_inner());
        g.apply(&named, r.len() as u64)?;
        Ok(g.counters)
    }

    /// Logs a failure, drops the connection, restarts the worker's server when it died or
    /// stopped answering, and waits with exponential backoff before the next try.
    fn on_env_error(&mut self, e: EnvError) {
        let server_suspect = matches!(
            e,
            EnvError::Client(ClientError::Timeout | ClientError::Closed | ClientError::Io(_))
                | EnvError::ResetNotApplied { .. }
        );
        self.env.disconnect();
        let dead = self.server.as_mut().is_some_and(|s| !s.alive());
        self.heal(
            e.to_string(),
            server_suspect && (dead || matches!(e, EnvError::Client(ClientError::Timeout))),
        );
    }

    fn heal(&mut self, reason: String, restart: bool) {
        let backoff = FIRST_BACKOFF
            .saturating_mul(1 << self.failures.min(6))
            .min(MAX_BACKOFF);
        self.failures += 1;
        warn!(
            "worker {}: {reason}; episode discarded, reconnecting in {backoff:?}",
            self.id
        );
        std::thread::sleep(backoff);
        let restarted = match self.ensure_world(restart) {
            Ok(r) => r,
            Err(e) => {
                warn!("worker {}: cannot start a server: {e}", self.id);
                false
            }
        };
        if restarted {
            info!("worker {}: server restarted", self.id);
        }
        let _ = self.events.send(WorkerEvent::Healed {
            worker: self.id,
            heal: Heal {
                reason,
                restarted_server: restarted,
            },
        });
    }
}

/// Scales gradients so their joint L2 norm is at most `max`.
fn clip_grad_norm(vars: &[Tensor], max: f64) {
    tch::no_grad(|| {
        let mut total = 0.0;
        for v in vars {
            let g = v.grad();
            if g.defined() {
                total += g.square().sum(Kind::Double).double_value(&[]);
            }
        }
        let norm = total.sqrt();
        if norm > max {
            let scale = max / (norm + 1e-6);
            for v in vars {
                let mut g = v.grad();
                if g.defined() {
                    let _ = g.g_mul_scalar_(scale);
                }
            }
        }
    });
}
