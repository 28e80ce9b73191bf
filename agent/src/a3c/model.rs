//! The actor and the critic: two separate multilayer perceptrons over the observation.
//!
//! * Actor: two shared hidden layers of ReLU units over the observation's first
//!   [`ModelShape::actor_observation`] values (what SimSpark's perceptors give, see
//!   `env::observation`), then a mean head squashed to [-1, 1] with tanh (the action range)
//!   and a learned, state-independent log standard deviation clamped to [`LOG_STD_MIN`,
//!   [`LOG_STD_MAX`].
//! * Critic: its own two hidden layers over the whole observation (the actor's part and the
//!   server's ground truth) and a scalar value head. Only training needs the critic, so a
//!   trained actor runs where there is no ground truth.

use rand::Rng as _;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use tch::nn::{self, Module as _};
use tch::{Kind, Tensor};

/// Smallest log standard deviation.
pub const LOG_STD_MIN: f64 = -3.0;
/// Largest log standard deviation.
pub const LOG_STD_MAX: f64 = 0.5;

/// Network sizes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ModelShape {
    /// Observation length (the critic's input).
    pub observation: i64,
    /// Length of the observation's first part the actor sees (0: all of it, as checkpoints from
    /// before the split have it).
    #[serde(default)]
    pub actor_observation: i64,
    /// Action length.
    pub action: i64,
    /// Units per hidden layer.
    pub hidden: i64,
}

impl ModelShape {
    /// Inputs of the actor.
    pub fn actor_len(&self) -> i64 {
        if self.actor_observation > 0 {
            self.actor_observation.min(self.observation)
        } else {
            self.observation
        }
    }
}

/// The policy and value networks on one variable store.
#[derive(Debug)]
pub struct ActorCritic {
    /// The variables (weights).
    pub vs: nn::VarStore,
    actor: nn::Sequential,
    mean: nn::Linear,
    log_std: Tensor,
    critic: nn::Sequential,
    shape: ModelShape,
}

/// One forward pass.
#[derive(Debug)]
pub struct Forward {
    /// Action means, `[batch, action]`.
    pub mean: Tensor,
    /// Log standard deviations, `[action]`.
    pub log_std: Tensor,
    /// Values, `[batch]`.
    pub value: Tensor,
}

fn mlp(p: &nn::Path<'_>, input: i64, hidden: i64) -> nn::Sequential {
    nn::seq()
        .add(nn::linear(p / "l1", input, hidden, Default::default()))
        .add_fn(|x| x.relu())
        .add(nn::linear(p / "l2", hidden, hidden, Default::default()))
        .add_fn(|x| x.relu())
}

/// Serialises every draw from tch's process-wide generator made here, so a seeded model is
/// the same whatever other threads (other runs, tests) build at the same time.
static GENERATOR: std::sync::Mutex<()> = std::sync::Mutex::new(());

impl ActorCritic {
    /// A new model with freshly initialised weights on the CPU.
    pub fn new(shape: ModelShape, initial_log_std: f64) -> ActorCritic {
        let _generator = GENERATOR.lock().unwrap_or_else(|p| p.into_inner());
        ActorCritic::build(shape, initial_log_std)
    }

    /// A new model whose weights depend only on `seed`.
    pub fn seeded(shape: ModelShape, initial_log_std: f64, seed: i64) -> ActorCritic {
        let _generator = GENERATOR.lock().unwrap_or_else(|p| p.into_inner());
        tch::manual_seed(seed);
        ActorCritic::build(shape, initial_log_std)
    }

    fn build(shape: ModelShape, initial_log_std: f64) -> ActorCritic {
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let root = vs.root();
        let actor = mlp(&(&root / "actor"), shape.actor_len(), shape.hidden);
        let mean = nn::linear(
            &root / "actor" / "mean",
            shape.hidden,
            shape.action,
            nn::LinearConfig {
                // Small initial means: the first policy stays near the baseline controller.
                ws_init: nn::Init::Uniform {
                    lo: -0.01,
                    up: 0.01,
                },
                ..Default::default()
            },
        );
        let log_std =
            (&root / "actor").var("log_std", &[shape.action], nn::Init::Const(initial_log_std));
        let critic_path = &root / "critic";
        let critic = mlp(&critic_path, shape.observation, shape.hidden).add(nn::linear(
            &critic_path / "value",
            shape.hidden,
            1,
            Default::default(),
        ));
        ActorCritic {
            vs,
            actor,
            mean,
            log_std,
            critic,
            shape,
        }
    }

    /// The sizes.
    pub fn shape(&self) -> ModelShape {
        self.shape
    }

    /// Runs both networks on a batch of observations `[batch, observation]`.
    pub fn forward(&self, obs: &Tensor) -> Forward {
        let h = self
            .actor
            .forward(&obs.narrow(-1, 0, self.shape.actor_len()));
        Forward {
            mean: self.mean.forward(&h).tanh(),
            log_std: self.log_std.clamp(LOG_STD_MIN, LOG_STD_MAX),
            value: self.critic.forward(obs).squeeze_dim(-1),
        }
    }

    /// The deterministic action (the mean) for one observation: a whole one, or only its
    /// actor's part (the critic's is not needed to act).
    pub fn act_deterministic(&self, obs: &[f32]) -> Vec<f32> {
        let n = (self.shape.actor_len() as usize).min(obs.len());
        tch::no_grad(|| {
            let x = Tensor::from_slice(&obs[..n]).unsqueeze(0);
            let h = self.actor.forward(&x);
            Vec::<f32>::try_from(self.mean.forward(&h).tanh().squeeze_dim(0)).unwrap_or_default()
        })
    }
}

impl ActorCritic {
    /// An action drawn from the policy's Gaussian for one observation (its mean plus its
    /// exploration noise), as a worker acts while training.
    pub fn act_sampled(&self, obs: &[f32], rng: &mut ChaCha8Rng) -> Vec<f32> {
        let mean = self.act_deterministic(obs);
        let log_std = tch::no_grad(|| {
            Vec::<f32>::try_from(self.log_std.clamp(LOG_STD_MIN, LOG_STD_MAX)).unwrap_or_default()
        });
        mean.iter()
            .zip(&log_std)
            .map(|(m, ls)| m + ls.exp() * gaussian(rng) as f32)
            .collect()
    }
}

/// A standard normal sample (Box-Muller).
pub(crate) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Log-density of Gaussian actions `[batch, action]` under `f`, summed over the action
/// dimensions: `[batch]`.
pub fn log_prob(f: &Forward, actions: &Tensor) -> Tensor {
    let var = (&f.log_std * 2.0).exp();
    let d = actions - &f.mean;
    let per_dim: Tensor =
        -(&d * &d) / (var * 2.0) - &f.log_std - 0.5 * (2.0 * std::f64::consts::PI).ln();
    per_dim.sum_dim_intlist(-1, false, Kind::Float)
}

/// Entropy of the Gaussian policy (independent of the state): a scalar.
pub fn entropy(f: &Forward) -> Tensor {
    (&f.log_std + 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln()).sum(Kind::Float)
}
