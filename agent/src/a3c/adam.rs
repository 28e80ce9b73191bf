//! Adam (Kingma and Ba 2015) over the global variables, with its state in the checkpoint.
//!
//! tch's `nn::Optimizer` keeps Adam's moment estimates inside libtorch with no way to read or
//! restore them, so a resumed run used to start them again at zero: its first updates were a
//! fresh Adam's, scaled by the first few gradients alone, on weights that had long left that
//! regime. This is the same update as PyTorch's `torch.optim.Adam` without weight decay or
//! AMSGrad (checked against it below), whose moments and step count go to
//! `optimizer.safetensors` beside the weights.

use std::path::Path;

use tch::{Kind, TchError, Tensor};

/// Adam's decay of the first moment (PyTorch's default).
pub const BETA1: f64 = 0.9;
/// Adam's decay of the second moment (PyTorch's default).
pub const BETA2: f64 = 0.999;
/// Added to the root of the second moment (PyTorch's default).
pub const EPS: f64 = 1e-8;

/// Name of the step count in the state file.
const STEP: &str = "step";

/// The optimiser state for a fixed, named list of variables.
pub struct Adam {
    learning_rate: f64,
    /// Updates made so far (the `t` of the bias corrections).
    step: i64,
    /// Per variable, in the order of the variables given to [`Adam::step`]: (name, first
    /// moment, second moment).
    moments: Vec<(String, Tensor, Tensor)>,
}

impl Adam {
    /// Fresh state (zero moments) for `variables`.
    pub fn new(variables: &[(String, Tensor)], learning_rate: f64) -> Adam {
        Adam {
            learning_rate,
            step: 0,
            moments: variables
                .iter()
                .map(|(name, v)| (name.clone(), v.zeros_like(), v.zeros_like()))
                .collect(),
        }
    }

    /// Updates made so far.
    pub fn steps(&self) -> i64 {
        self.step
    }

    /// One update of `variables` (the list given to [`Adam::new`], same order) from their
    /// gradients; a variable without a gradient is left alone.
    pub fn step(&mut self, variables: &[(String, Tensor)]) -> Result<(), TchError> {
        self.step += 1;
        let t = self.step as f64;
        let step_size = self.learning_rate / (1.0 - BETA1.powf(t));
        let correction2 = (1.0 - BETA2.powf(t)).sqrt();
        // PyTorch's p -= step_size * m / (sqrt(v) / c2 + eps), written as
        // p += m / ((sqrt(v) + eps * c2) * (-1 / (step_size * c2))) so that one temporary
        // and seven tensor calls per variable do it (the update runs under the global lock).
        let scale = -1.0 / (step_size * correction2);
        tch::no_grad(|| -> Result<(), TchError> {
            for ((_, var), (_, m, v)) in variables.iter().zip(&mut self.moments) {
                let g = var.grad();
                if !g.defined() {
                    continue;
                }
                // The in-place calls return the tensor they changed; nothing to keep.
                let _ = m.f_lerp_(&g, 1.0 - BETA1)?;
                let _ = v.f_lerp_(&g.f_square()?, 1.0 - BETA2)?;
                let mut denom = v.f_sqrt()?;
                let _ = denom.f_add_scalar_(EPS * correction2)?;
                let _ = denom.f_mul_scalar_(scale)?;
                let _ = var.shallow_clone().f_addcdiv_(m, &denom)?;
            }
            Ok(())
        })
    }

    /// Writes the step count and the moments to `path` (safetensors).
    pub fn save(&self, path: &Path) -> Result<(), TchError> {
        let mut named: Vec<(String, Tensor)> = Vec::with_capacity(1 + 2 * self.moments.len());
        named.push((STEP.to_owned(), Tensor::from_slice(&[self.step])));
        for (name, m, v) in &self.moments {
            named.push((format!("m.{name}"), m.shallow_clone()));
            named.push((format!("v.{name}"), v.shallow_clone()));
        }
        Tensor::write_safetensors(&named, path)
    }

    /// Reads what [`Adam::save`] wrote for the same variables; a missing, extra or misshapen
    /// entry is an error and leaves the state as it was.
    pub fn load(&mut self, path: &Path) -> Result<(), TchError> {
        let mut read: std::collections::HashMap<String, Tensor> =
            Tensor::read_safetensors(path)?.into_iter().collect();
        let missing = |what: &str| TchError::FileFormat(format!("{}: no {what}", path.display()));
        let step = read.remove(STEP).ok_or_else(|| missing(STEP))?;
        let step = step.f_int64_value(&[0])?;
        let mut loaded = Vec::with_capacity(self.moments.len());
        for (name, m, v) in &self.moments {
            let mut take = |prefix: &str, like: &Tensor| -> Result<Tensor, TchError> {
                let key = format!("{prefix}.{name}");
                let t = read.remove(&key).ok_or_else(|| missing(&key))?;
                if t.size() != like.size() {
                    return Err(TchError::Shape(format!(
                        "{}: {key} has shape {:?}, the model {:?}",
                        path.display(),
                        t.size(),
                        like.size()
                    )));
                }
                t.f_to_kind(Kind::Float)
            };
            loaded.push((name.clone(), take("m", m)?, take("v", v)?));
        }
        if let Some(extra) = read.keys().next() {
            return Err(TchError::FileFormat(format!(
                "{}: {extra} belongs to no variable of the model",
                path.display()
            )));
        }
        self.step = step;
        self.moments = loaded;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tch::nn::{self, OptimizerConfig as _};

    fn variables(vs: &nn::VarStore) -> Vec<(String, Tensor)> {
        let mut v: Vec<(String, Tensor)> = vs.variables().into_iter().collect();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    }

    fn model(seed: i64) -> nn::VarStore {
        tch::manual_seed(seed);
        let vs = nn::VarStore::new(tch::Device::Cpu);
        let _ = nn::linear(vs.root() / "a", 5, 7, Default::default());
        let _ = nn::linear(vs.root() / "b", 7, 3, Default::default());
        vs
    }

    /// A loss with a gradient that changes with the weights.
    fn backward(vars: &[(String, Tensor)], k: i64) {
        let mut loss = Tensor::zeros([], (Kind::Float, tch::Device::Cpu));
        for (i, (_, v)) in vars.iter().enumerate() {
            let target = (i as f64 + k as f64 * 0.1).sin();
            loss += (v - target).square().sum(Kind::Float) * (1.0 + i as f64);
        }
        loss.backward();
    }

    fn zero_grads(vars: &[(String, Tensor)]) {
        for (_, v) in vars {
            let mut g = v.grad();
            if g.defined() {
                let _ = g.zero_();
            }
        }
    }

    #[test]
    fn matches_torch_adam() {
        // Same weights by copy: the seed is global to libtorch and other tests draw from it
        // in parallel.
        let (ours_vs, mut torch_vs) = (model(3), model(3));
        torch_vs.copy(&ours_vs).unwrap();
        let (ours, theirs) = (variables(&ours_vs), variables(&torch_vs));
        let mut adam = Adam::new(&ours, 1e-2);
        let mut torch_adam = nn::Adam::default().build(&torch_vs, 1e-2).unwrap();
        for k in 0..200 {
            zero_grads(&ours);
            backward(&ours, k);
            adam.step(&ours).unwrap();
            torch_adam.zero_grad();
            backward(&theirs, k);
            torch_adam.step();
        }
        assert_eq!(adam.steps(), 200);
        for ((name, a), (_, b)) in ours.iter().zip(&theirs) {
            let diff = (a - b).abs().max().double_value(&[]);
            assert!(diff < 1e-5, "{name}: differs from torch's Adam by {diff}");
            // And the weights did move.
            assert!(a.abs().max().double_value(&[]) > 0.0);
        }
    }

    #[test]
    fn saved_state_resumes_the_same_trajectory() {
        let dir = std::env::temp_dir().join(format!("spark-adam-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("optimizer.safetensors");
        let run_vs = model(5);
        let run = variables(&run_vs);
        let mut adam = Adam::new(&run, 1e-2);
        for k in 0..30 {
            zero_grads(&run);
            backward(&run, k);
            adam.step(&run).unwrap();
        }
        adam.save(&path).unwrap();
        // A second model with the same weights and the loaded state, and one with fresh state.
        let (mut resumed_vs, mut fresh_vs) = (model(9), model(9));
        resumed_vs.copy(&run_vs).unwrap();
        fresh_vs.copy(&run_vs).unwrap();
        let (resumed, fresh) = (variables(&resumed_vs), variables(&fresh_vs));
        let mut resumed_adam = Adam::new(&resumed, 1e-2);
        resumed_adam.load(&path).unwrap();
        assert_eq!(resumed_adam.steps(), 30);
        let mut fresh_adam = Adam::new(&fresh, 1e-2);
        for k in 30..40 {
            for (vars, opt) in [
                (&run, &mut adam),
                (&resumed, &mut resumed_adam),
                (&fresh, &mut fresh_adam),
            ] {
                zero_grads(vars);
                backward(vars, k);
                opt.step(vars).unwrap();
            }
        }
        let max_diff = |x: &[(String, Tensor)]| {
            run.iter()
                .zip(x)
                .map(|((_, a), (_, b))| (a - b).abs().max().double_value(&[]))
                .fold(0.0, f64::max)
        };
        assert_eq!(
            max_diff(&resumed),
            0.0,
            "resumed state continues bit for bit"
        );
        assert!(max_diff(&fresh) > 1e-4, "fresh moments take another path");

        // A state file for another model is refused and changes nothing.
        let other_vs = nn::VarStore::new(tch::Device::Cpu);
        let _ = nn::linear(other_vs.root() / "a", 5, 8, Default::default());
        let other = variables(&other_vs);
        let mut other_adam = Adam::new(&other, 1e-2);
        assert!(other_adam.load(&path).is_err());
        assert_eq!(other_adam.steps(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
