//! The Spark-RS agent: it teaches the simulated Nao motion clips by reinforcement learning
//! against `spark-server` over the wire.
//!
//! * [`client`]: the agent connection (sync loop) and the trainer connection.
//! * [`env`]: a Gym-like environment with imitation rewards ([`env::Env`]).
//! * [`a3c`]: asynchronous advantage actor-critic on tch.
//! * [`servers`]: `spark-server` processes the agent starts for its workers.
//! * [`train`]: the training run: workers, progress, checkpoints, logs, the learning curve.
//! * [`evaluate`]: deterministic evaluation, the open-loop baseline, recorded episodes.
//! * [`check`]: a clip played open loop on a real server: falls, foot slip, CoM share.
//! * [`episode`]: recorded episodes and their replay over the wire.

pub mod a3c;
pub mod check;
pub mod client;
pub mod env;
pub mod episode;
pub mod evaluate;
pub mod servers;
pub mod train;
