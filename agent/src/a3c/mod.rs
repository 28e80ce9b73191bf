//! Asynchronous advantage actor-critic (Mnih et al. 2016) on tch.
//!
//! A global model and one shared Adam optimiser (its state checkpointed, `adam`) sit behind a
//! mutex ([`Global`]); each worker thread keeps its own local copy of the model and its own
//! world, collects an n-step rollout with the local copy, computes the actor-critic gradients locally, and then, under
//! the lock, writes them into the global variables, steps the optimiser and copies the new
//! weights back. tch tensors are `Send` but not `Sync`, which is why the global side is
//! only ever touched under the lock.

mod adam;
mod global;
mod model;
mod rollout;
mod worker;

pub use global::{Checkpoint, CheckpointError, Counters, Global, read_checkpoint};
pub use model::{ActorCritic, Forward, LOG_STD_MAX, LOG_STD_MIN, ModelShape, entropy, log_prob};
pub use rollout::{Rollout, advantages};
pub use worker::{Heal, Timing, Worker, WorkerEvent, WorldSource};

use serde::{Deserialize, Serialize};

/// Learning settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct A3cConfig {
    /// Units per hidden layer (two layers in the actor, two in the critic).
    pub hidden: i64,
    /// Steps per rollout (n-step returns).
    pub n_steps: usize,
    /// Discount.
    pub gamma: f64,
    /// GAE λ (1 = plain n-step returns).
    pub lambda: f64,
    /// Entropy bonus weight.
    pub entropy: f64,
    /// Value loss weight.
    pub value_coef: f64,
    /// Adam learning rate.
    pub learning_rate: f64,
    /// Largest gradient norm.
    pub grad_clip: f64,
    /// Initial log standard deviation of the policy.
    pub initial_log_std: f64,
}

impl Default for A3cConfig {
    fn default() -> Self {
        A3cConfig {
            hidden: 150,
            n_steps: 20,
            gamma: 0.95,
            lambda: 0.95,
            entropy: 1e-3,
            value_coef: 0.5,
            learning_rate: 1e-4,
            grad_clip: 0.5,
            initial_log_std: -2.0,
        }
    }
}
