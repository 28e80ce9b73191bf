//! The global model and the shared optimiser, and their checkpoints.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use tch::{Kind, TchError, Tensor};

use super::adam::Adam;

use super::{A3cConfig, ActorCritic, ModelShape};

/// Progress counters, kept with every checkpoint so a resumed run counts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Optimiser steps.
    pub updates: u64,
    /// Environment steps that went into updates.
    pub steps: u64,
    /// Episodes finished.
    pub episodes: u64,
}

/// What a checkpoint folder holds besides the weights (`checkpoint.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Network sizes.
    pub shape: ModelShape,
    /// Learning settings.
    pub config: A3cConfig,
    /// Counters at the time of saving.
    pub counters: Counters,
}

/// The global model, its optimiser and the counters.
pub struct Global {
    model: ActorCritic,
    optimizer: Adam,
    variables: Vec<(String, Tensor)>,
    config: A3cConfig,
    /// Progress so far.
    pub counters: Counters,
}

impl Global {
    /// A fresh global model.
    pub fn new(shape: ModelShape, config: A3cConfig) -> Result<Global, TchError> {
        Global::with_model(ActorCritic::new(shape, config.initial_log_std), config)
    }

    /// A fresh global model whose weights depend only on `seed`.
    pub fn seeded(shape: ModelShape, config: A3cConfig, seed: i64) -> Result<Global, TchError> {
        Global::with_model(
            ActorCritic::seeded(shape, config.initial_log_std, seed),
            config,
        )
    }

    fn with_model(model: ActorCritic, config: A3cConfig) -> Result<Global, TchError> {
        let mut variables: Vec<(String, Tensor)> = model.vs.variables().into_iter().collect();
        variables.sort_by(|a, b| a.0.cmp(&b.0));
        let optimizer = Adam::new(&variables, config.learning_rate);
        // Workers copy their gradients into the global variables' gradient tensors, which
        // exist only after a backward pass: run one that leaves them all zero.
        let zero: Tensor = variables.iter().map(|(_, v)| v.sum(Kind::Float)).fold(
            Tensor::zeros([], (Kind::Float, tch::Device::Cpu)),
            |a, b| a + b,
        ) * 0.0;
        zero.backward();
        Ok(Global {
            model,
            optimizer,
            variables,
            config,
            counters: Counters::default(),
        })
    }

    /// The global model.
    pub fn model(&self) -> &ActorCritic {
        &self.model
    }

    /// The learning settings.
    pub fn config(&self) -> &A3cConfig {
        &self.config
    }

    /// Copies the global weights into a worker's local model.
    pub fn pull(&self, local: &mut ActorCritic) -> Result<(), TchError> {
        local.vs.copy(&self.model.vs)
    }

    /// Applies a worker's local gradients: copies them into the global variables, steps the
    /// optimiser and counts `steps` environment steps.
    pub fn apply(&mut self, local: &HashMap<String, Tensor>, steps: u64) -> Result<(), TchError> {
        tch::no_grad(|| -> Result<(), TchError> {
            for (name, var) in &self.variables {
                let mut g = var.grad();
                match local.get(name).map(Tensor::grad) {
                    Some(lg) if lg.defined() => {
                        g.f_copy_(&lg)?;
                    }
                    _ => {
                        let _ = g.f_zero_()?;
                    }
                }
            }
            Ok(())
        })?;
        self.optimizer.step(&self.variables)?;
        self.counters.updates += 1;
        self.counters.steps += steps;
        Ok(())
    }

    /// Saves the weights, the optimiser state and the counters into `dir`
    /// (`model.safetensors`, `optimizer.safetensors`, `checkpoint.json`), each written
    /// atomically.
    pub fn save(&self, dir: &Path) -> Result<(), CheckpointError> {
        std::fs::create_dir_all(dir).map_err(|e| CheckpointError::io(dir, e))?;
        write_atomically(dir, WEIGHTS, |tmp| Ok(self.model.vs.save(tmp)?))?;
        write_atomically(dir, OPTIMIZER, |tmp| Ok(self.optimizer.save(tmp)?))?;
        let meta = Checkpoint {
            shape: self.model.shape(),
            config: self.config,
            counters: self.counters,
        };
        let json = serde_json::to_string_pretty(&meta).map_err(|e| CheckpointError::Format {
            path: dir.display().to_string(),
            reason: e.to_string(),
        })?;
        write_atomically(dir, "checkpoint.json", |tmp| {
            std::fs::write(tmp, &json).map_err(|e| CheckpointError::io(tmp, e))
        })
    }

    /// Loads a checkpoint folder: weights, counters and the optimiser state (a checkpoint
    /// written before the state was saved resumes with fresh moments, and says so).
    pub fn load(dir: &Path) -> Result<Global, CheckpointError> {
        let meta = read_checkpoint(dir)?;
        let mut g = Global::new(meta.shape, meta.config)?;
        g.model.vs.load(dir.join(WEIGHTS))?;
        let state = dir.join(OPTIMIZER);
        if state.exists() {
            g.optimizer.load(&state)?;
        } else {
            tracing::info!(
                "{}: no optimiser state, Adam's moments start at zero",
                dir.display()
            );
        }
        g.counters = meta.counters;
        Ok(g)
    }

    /// Optimiser updates behind the current state (equals `counters.updates` unless the
    /// checkpoint predates saved optimiser state).
    pub fn optimizer_steps(&self) -> i64 {
        self.optimizer.steps()
    }

    /// The first variable (by name) whose weights differ bit for bit from `other`'s, or whose
    /// name only one of the two has; `None` when both models are identical.
    pub fn first_difference(&self, other: &Global) -> Option<String> {
        let mut mine: Vec<(String, Tensor)> = self.model.vs.variables().into_iter().collect();
        let theirs = other.model.vs.variables();
        mine.sort_by(|a, b| a.0.cmp(&b.0));
        if mine.len() != theirs.len() {
            return Some(format!("{} variables against {}", mine.len(), theirs.len()));
        }
        mine.into_iter()
            .find(|(name, t)| !theirs.get(name).is_some_and(|u| t.equal(u)))
            .map(|(name, _)| name)
    }
}

/// The weights in a checkpoint folder.
const WEIGHTS: &str = "model.safetensors";
/// The optimiser state in a checkpoint folder.
const OPTIMIZER: &str = "optimizer.safetensors";

/// Writes `dir/name` through `write` on a temporary name (`tmp.NAME`, keeping the extension
/// that tells tch the format) and renames it into place, so a crash never leaves half a file.
fn write_atomically(
    dir: &Path,
    name: &str,
    write: impl FnOnce(&Path) -> Result<(), CheckpointError>,
) -> Result<(), CheckpointError> {
    let tmp = dir.join(format!("tmp.{name}"));
    write(&tmp)?;
    let path = dir.join(name);
    std::fs::rename(&tmp, &path).map_err(|e| CheckpointError::io(&path, e))
}

/// Reads `checkpoint.json` of a checkpoint folder.
pub fn read_checkpoint(dir: &Path) -> Result<Checkpoint, CheckpointError> {
    let path = dir.join("checkpoint.json");
    let text = std::fs::read_to_string(&path).map_err(|e| CheckpointError::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| CheckpointError::Format {
        path: path.display().to_string(),
        reason: e.to_string(),
    })
}

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// File error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// Bad metadata.
    #[error("{path}: {reason}")]
    Format {
        /// The file.
        path: String,
        /// Why.
        reason: String,
    },
    /// tch failed.
    #[error("torch: {0}")]
    Torch(#[from] TchError),
}

impl CheckpointError {
    fn io(path: &Path, source: std::io::Error) -> CheckpointError {
        CheckpointError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
