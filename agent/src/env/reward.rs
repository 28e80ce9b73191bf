//! Rewards for imitation with balance, weights from a TOML file (`config/rewards.toml` is the
//! default, built in).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::observation::Sensed;
use super::reference::{PoseFeatures, RefFrame};

/// The built-in reward file.
pub const DEFAULT_REWARDS: &str = include_str!("../../config/rewards.toml");

/// A term `weight * exp(-k * error)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Term {
    /// Weight of the term.
    pub weight: f64,
    /// Scale of the error.
    pub k: f64,
}

impl Term {
    fn value(&self, error: f64) -> f64 {
        if self.weight == 0.0 {
            0.0
        } else {
            self.weight * (-self.k * error).exp()
        }
    }
}

/// Balance bonuses.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Balance {
    /// Gyro magnitude (deg/s) below which the gyro bonus is paid.
    pub gyro_threshold_deg_s: f64,
    /// Gyro bonus per step.
    pub gyro_bonus: f64,
    /// Torso height (m) above which the height bonus is paid.
    pub height_threshold: f64,
    /// Height bonus per step.
    pub height_bonus: f64,
}

/// When an episode ends early.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Termination {
    /// A torso centre lower than this (m) is a fall, where the reference is not itself lower.
    pub fall_height: f64,
    /// Where the reference's torso is lower than `fall_height + fall_drop` (a deep squat), a torso
    /// more than this below the reference's (m) is a fall instead. The retargeted CMU 13_29 squats
    /// bottom out with the torso at 0.220 m: an absolute 0.22 m called the robot fallen
    /// whenever it tracked the squat to the bottom.
    #[serde(default = "default_fall_drop")]
    pub fall_drop: f64,
    /// A torso tilted more than this (degrees) is a fall.
    pub fall_tilt_deg: f64,
    /// Subtracted once when an episode ends by a fall.
    pub fall_penalty: f64,
}

/// Every reward setting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RewardConfig {
    /// The 2019 report's term over squared degree errors of the active joints.
    pub imitation: Term,
    /// DeepMimic pose term.
    pub pose: Term,
    /// DeepMimic velocity term.
    pub velocity: Term,
    /// DeepMimic end-effector term.
    pub end_effector: Term,
    /// DeepMimic centre-of-mass term.
    pub com: Term,
    /// DeepMimic root term, over the squared horizontal distance (m²) between the torso's travel
    /// since the episode's start and the clip's over the same frames (paid only with ground truth).
    #[serde(default = "no_term")]
    pub root: Term,
    /// Balance bonuses.
    pub balance: Balance,
    /// Falls.
    pub termination: Termination,
}

fn no_term() -> Term {
    Term {
        weight: 0.0,
        k: 0.0,
    }
}

fn default_fall_drop() -> f64 {
    0.08
}

/// Why a reward file was refused.
#[derive(Debug, thiserror::Error)]
pub enum RewardError {
    /// Unreadable file.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Bad TOML or settings.
    #[error("bad reward settings: {0}")]
    Toml(#[from] toml::de::Error),
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig::parse(DEFAULT_REWARDS).expect("the built-in reward file parses")
    }
}

impl RewardConfig {
    /// Parses reward settings.
    pub fn parse(text: &str) -> Result<RewardConfig, RewardError> {
        Ok(toml::from_str(text)?)
    }

    /// Reads a reward file.
    pub fn load(path: &Path) -> Result<RewardConfig, RewardError> {
        let text = std::fs::read_to_string(path).map_err(|source| RewardError::Io {
            path: path.display().to_string(),
            source,
        })?;
        RewardConfig::parse(&text)
    }

    /// Whether the robot has fallen, while the reference is at `r`. Without ground truth only
    /// the estimated tilt can tell.
    pub fn fallen(&self, s: &Sensed, r: &RefFrame) -> bool {
        let t = &self.termination;
        (s.truth && s.height() < self.fall_height(r)) || s.tilt_deg() > t.fall_tilt_deg
    }

    /// The torso height (m) under which the robot has fallen, while the reference is at `r`.
    pub fn fall_height(&self, r: &RefFrame) -> f64 {
        let t = &self.termination;
        t.fall_height
            .min(r.torso.translation.vector.z - t.fall_drop)
    }

    /// The reward of reaching `s` (with features `f`) when the reference is `r`; `root_error` is
    /// the squared travel error of the torso (m², see [`RewardConfig::root`]) where it is known.
    pub fn reward(
        &self,
        s: &Sensed,
        f: &PoseFeatures,
        r: &RefFrame,
        active: &[usize],
        root_error: Option<f64>,
    ) -> RewardParts {
        let sq = |a: f64, b: f64| (a - b) * (a - b);
        let pose_err: f64 = s
            .angles
            .iter()
            .zip(&r.angles)
            .map(|(a, b)| sq(*a, *b))
            .sum();
        let vel_err: f64 = s
            .velocities
            .iter()
            .zip(&r.velocities)
            .map(|(a, b)| sq(*a, *b))
            .sum();
        let deg_err: f64 = active
            .iter()
            .map(|&j| sq(s.angles[j].to_degrees(), r.angles[j].to_degrees()))
            .sum();
        let ee_err: f64 = f
            .effectors
            .iter()
            .zip(&r.features.effectors)
            .map(|(a, b)| (a - b).norm_squared())
            .sum();
        let com_err = (f.com - r.features.com).norm_squared();
        let gyro = s.gyro.iter().map(|g| g * g).sum::<f64>().sqrt();
        let b = &self.balance;
        let balance = if gyro < b.gyro_threshold_deg_s {
            b.gyro_bonus
        } else {
            0.0
        } + if s.height()
            > b.height_threshold
                .min(r.torso.translation.vector.z - 0.5 * self.termination.fall_drop)
        {
            b.height_bonus
        } else {
            0.0
        };
        RewardParts {
            imitation: self.imitation.value(deg_err),
            pose: self.pose.value(pose_err),
            velocity: self.velocity.value(vel_err),
            end_effector: self.end_effector.value(ee_err),
            com: self.com.value(com_err),
            root: root_error.map_or(0.0, |e| self.root.value(e)),
            balance,
            tracking_error_deg: if active.is_empty() {
                0.0
            } else {
                active
                    .iter()
                    .map(|&j| (s.angles[j] - r.angles[j]).abs().to_degrees())
                    .sum::<f64>()
                    / active.len() as f64
            },
        }
    }
}

/// The terms of one step's reward.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RewardParts {
    /// The report's imitation term.
    pub imitation: f64,
    /// Pose term.
    pub pose: f64,
    /// Velocity term.
    pub velocity: f64,
    /// End-effector term.
    pub end_effector: f64,
    /// Centre-of-mass term.
    pub com: f64,
    /// Root (travel) term.
    pub root: f64,
    /// Balance bonuses.
    pub balance: f64,
    /// Mean absolute angle error over the clip's active joints, degrees (not a reward: the
    /// figure evaluations report).
    pub tracking_error_deg: f64,
}

impl RewardParts {
    /// The step's reward.
    pub fn total(&self) -> f64 {
        self.imitation
            + self.pose
            + self.velocity
            + self.end_effector
            + self.com
            + self.root
            + self.balance
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_file_parses_and_unknown_keys_are_refused() {
        let c = RewardConfig::default();
        assert_eq!(c.pose.weight, 0.2);
        // Files written before the root term (run folders' run.json among them) still parse,
        // with the term off.
        let start = DEFAULT_REWARDS.find("[root]").unwrap();
        let end = start + DEFAULT_REWARDS[start..].find("\n\n").unwrap();
        let old = format!("{}{}", &DEFAULT_REWARDS[..start], &DEFAULT_REWARDS[end..]);
        let c = RewardConfig::parse(&old).unwrap();
        assert_eq!(c.root.weight, 0.0);
        assert_eq!(
            Term {
                weight: 0.5,
                k: 2.0
            }
            .value(0.0),
            0.5
        );
        assert!(
            (Term {
                weight: 0.5,
                k: 2.0
            }
            .value(1.0)
                - 0.5 * (-2.0f64).exp())
            .abs()
                < 1e-12
        );
        let bad = DEFAULT_REWARDS.replace("[pose]", "[pose]\nwieght = 1.0");
        assert!(RewardConfig::parse(&bad).is_err());
    }
}
