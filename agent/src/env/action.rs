//! From the policy's action to joint velocity commands.
//!
//! Every joint gets the baseline controller's command toward the next reference frame:
//! `v = v_ref + kp * (q_ref(t+1) - q)`, the velocity feed-forward of the clip plus a
//! proportional correction. The policy's action, one value in [-1, 1] per learned joint,
//! adds `residual_scale * a` rad/s on top (residual mode, the default), or replaces the
//! command with `max_speed * a` (absolute mode). Commands are clamped to each motor's limit.
//! With a zero action the residual policy is exactly the open-loop baseline that
//! `spark-agent play` runs.

use serde::{Deserialize, Serialize};
use spark_protocol::agent::Command;

use super::reference::RefFrame;

/// How an action becomes joint velocities.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ActionMode {
    /// Baseline controller plus a learned correction.
    #[default]
    Residual,
    /// The learned velocity alone.
    Absolute,
}

/// Controller settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ControlConfig {
    /// Residual or absolute.
    pub mode: ActionMode,
    /// Proportional gain, 1/s.
    pub kp: f64,
    /// Largest correction (rad/s) in residual mode.
    pub residual_scale: f64,
    /// Learn every joint, not only those the clip moves.
    pub all_joints: bool,
}

impl Default for ControlConfig {
    fn default() -> Self {
        ControlConfig {
            mode: ActionMode::Residual,
            kp: 10.0,
            residual_scale: 1.0,
            all_joints: false,
        }
    }
}

/// Turns actions into effector commands for one robot.
#[derive(Debug, Clone)]
pub struct Controller {
    config: ControlConfig,
    effectors: Vec<String>,
    max_speed: Vec<f64>,
    /// Model-order indices of the joints the action drives.
    learned: Vec<usize>,
}

impl Controller {
    /// A controller for joints with these effector names and speed limits (model order);
    /// the action drives `learned`.
    pub fn new(
        config: ControlConfig,
        effectors: Vec<String>,
        max_speed: Vec<f64>,
        learned: Vec<usize>,
    ) -> Controller {
        Controller {
            config,
            effectors,
            max_speed,
            learned,
        }
    }

    /// Number of action values.
    pub fn action_len(&self) -> usize {
        self.learned.len()
    }

    /// The joints the action drives (model order).
    pub fn learned(&self) -> &[usize] {
        &self.learned
    }

    /// The settings.
    pub fn config(&self) -> &ControlConfig {
        &self.config
    }

    /// Joint velocities (rad/s, model order) for `action` from angles `q` toward `next`.
    pub fn velocities(
        &self,
        q: &[f64],
        next: &RefFrame,
        current: &RefFrame,
        action: &[f32],
    ) -> Vec<f64> {
        let mut v: Vec<f64> = q
            .iter()
            .enumerate()
            .map(|(j, qj)| current.velocities[j] + self.config.kp * (next.angles[j] - qj))
            .collect();
        for (&j, &a) in self.learned.iter().zip(action) {
            let a = f64::from(a).clamp(-1.0, 1.0);
            v[j] = match self.config.mode {
                ActionMode::Residual => v[j] + self.config.residual_scale * a,
                ActionMode::Absolute => self.max_speed[j] * a,
            };
        }
        for (vj, max) in v.iter_mut().zip(&self.max_speed) {
            *vj = vj.clamp(-max, *max);
        }
        v
    }

    /// The effector commands for joint velocities (model order).
    pub fn commands(&self, velocities: &[f64], out: &mut Vec<Command>) {
        out.clear();
        out.extend(
            self.effectors
                .iter()
                .zip(velocities)
                .map(|(name, &velocity)| Command::Hinge {
                    name: name.as_str().into(),
                    velocity,
                }),
        );
    }
}
