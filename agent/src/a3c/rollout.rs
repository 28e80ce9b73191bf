//! One worker's n-step rollout and its returns.

use tch::Tensor;

/// Transitions collected with the local model.
#[derive(Debug, Default)]
pub struct Rollout {
    /// Observations, one per step.
    pub observations: Vec<Vec<f32>>,
    /// Actions taken (before clamping).
    pub actions: Vec<Vec<f32>>,
    /// Rewards.
    pub rewards: Vec<f64>,
    /// Whether the step ended the episode.
    pub dones: Vec<bool>,
    /// Value estimates of the observations.
    pub values: Vec<f64>,
}

impl Rollout {
    /// Steps held.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// Whether it holds nothing.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// Empties it.
    pub fn clear(&mut self) {
        self.observations.clear();
        self.actions.clear();
        self.rewards.clear();
        self.dones.clear();
        self.values.clear();
    }

    /// Observations as a `[steps, observation]` tensor.
    pub fn observation_tensor(&self) -> Tensor {
        stack(&self.observations)
    }

    /// Actions as a `[steps, action]` tensor.
    pub fn action_tensor(&self) -> Tensor {
        stack(&self.actions)
    }
}

fn stack(rows: &[Vec<f32>]) -> Tensor {
    let width = rows.first().map_or(0, Vec::len);
    let flat: Vec<f32> = rows.iter().flatten().copied().collect();
    Tensor::from_slice(&flat).view([rows.len() as i64, width as i64])
}

/// Generalised advantage estimates and value targets of a rollout, bootstrapped from
/// `last_value` (the value of the observation after the last step; ignored when that step
/// ended the episode). Returns `(advantages, returns)`.
pub fn advantages(r: &Rollout, last_value: f64, gamma: f64, lambda: f64) -> (Vec<f64>, Vec<f64>) {
    let n = r.len();
    let mut adv = vec![0.0; n];
    let mut next_value = last_value;
    let mut running = 0.0;
    for t in (0..n).rev() {
        let live = if r.dones[t] { 0.0 } else { 1.0 };
        let delta = r.rewards[t] + gamma * next_value * live - r.values[t];
        running = delta + gamma * lambda * live * running;
        adv[t] = running;
        next_value = r.values[t];
    }
    let returns = adv.iter().zip(&r.values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn n_step_returns_with_lambda_one() {
        let r = Rollout {
            observations: vec![vec![0.0]; 3],
            actions: vec![vec![0.0]; 3],
            rewards: vec![1.0, 1.0, 1.0],
            dones: vec![false, false, false],
            values: vec![0.0, 0.0, 0.0],
        };
        let (_, ret) = advantages(&r, 10.0, 0.5, 1.0);
        // 1 + 0.5 (1 + 0.5 (1 + 0.5 * 10))
        assert!((ret[0] - (1.0 + 0.5 * (1.0 + 0.5 * (1.0 + 5.0)))).abs() < 1e-12);
        let mut done = r;
        done.dones[1] = true;
        let (_, ret) = advantages(&done, 10.0, 0.5, 1.0);
        assert!((ret[0] - 1.5).abs() < 1e-12, "{ret:?}");
        assert!((ret[2] - 6.0).abs() < 1e-12, "{ret:?}");
    }
}
