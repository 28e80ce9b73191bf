//! Evaluation: run a policy (the deterministic mean of a trained actor) or the open-loop
//! baseline (the clip's joint velocities with a proportional correction, no learning) for
//! a number of episodes from the clip's first frame, record every episode, and report the
//! tracking error, fall rate and return.
//!
//! Each episode runs on a fresh server when the evaluation starts its own, so every
//! recorded episode can be replayed against a fresh server (see [`crate::episode`]). Beside
//! each recording (`episode-K.json`) the robot's motion is written as a clip (`robot-K.json`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rand::SeedableRng as _;
use rand_chacha::ChaCha8Rng;
use spark_motions::clip::{Clip, Contacts, Frame, TorsoPose};
use tracing::{info, warn};

/// Times an evaluation episode is tried before the evaluation fails.
const EPISODE_ATTEMPTS: usize = 3;

/// A foot whose force sensor (FRP) carries more than this (N, vertical) is in contact in the
/// robot's recorded motion (the Nao weighs about 45 N; a foot just touching reads a few N).
pub const CONTACT_FORCE_N: f64 = 2.0;

use crate::a3c::ActorCritic;
use crate::env::reference::{PoseFeatures, Reference};
use crate::env::reset::ResetReport;
use crate::env::{Env, EnvConfig, EnvError};
use crate::episode::Recorder;
use crate::servers::{ServerProcess, ServerSpec};
use crate::train::ServerAddress;

/// What drives the robot.
pub enum Driver<'a> {
    /// A trained actor's mean action.
    Policy(&'a ActorCritic),
    /// A trained actor's actions drawn with its exploration noise, episode `k` from seed
    /// `seed + k`: on a deterministic server, episodes from the same start are otherwise
    /// identical, so this is how an evaluation asks how robust a policy is.
    Sampled(&'a ActorCritic, u64),
    /// The baseline controller alone (a zero residual).
    Baseline,
}

/// One evaluated episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeResult {
    /// Sum of rewards.
    pub ret: f64,
    /// Mean tracking error over the clip's moving joints, degrees.
    pub tracking_deg: f64,
    /// Ended by a fall.
    pub fallen: bool,
    /// Steps.
    pub steps: usize,
    /// How high each ankle rose above its lowest point in the episode, m (left, right).
    pub foot_lift: [f64; 2],
    /// How far the torso went along the clip's direction of travel from the episode's start to
    /// its end (where it fell, for a fall), m.
    pub travel_m: f64,
    /// How far the clip's torso went along the same direction over the same frames, m.
    pub clip_travel_m: f64,
    /// Where the recording went.
    pub recording: Option<PathBuf>,
    /// The robot's motion as a clip (measured angles, torso poses, and feet in contact by their
    /// force sensors).
    pub motion: Clip,
}

/// The summary of an evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Every episode.
    pub episodes: Vec<EpisodeResult>,
    /// How the last episode was reset (what could not be, on a server without Spark-RS's
    /// extensions).
    pub reset: Option<ResetReport>,
}

impl Report {
    /// Mean tracking error, degrees.
    pub fn tracking_deg(&self) -> f64 {
        mean(self.episodes.iter().map(|e| e.tracking_deg))
    }

    /// Share of episodes that fell.
    pub fn fall_rate(&self) -> f64 {
        mean(self.episodes.iter().map(|e| f64::from(u8::from(e.fallen))))
    }

    /// Mean lift of the left and right ankle, m.
    pub fn foot_lift(&self) -> [f64; 2] {
        [0, 1].map(|i| mean(self.episodes.iter().map(|e| e.foot_lift[i])))
    }

    /// Mean episode length, s of simulated time.
    pub fn seconds(&self) -> f64 {
        mean(self.episodes.iter().map(|e| e.steps as f64 * 0.02))
    }

    /// Mean return.
    pub fn mean_return(&self) -> f64 {
        mean(self.episodes.iter().map(|e| e.ret))
    }

    /// Mean travel along the clip's direction, m: the robot's and the clip's over the same frames.
    pub fn travel_m(&self) -> (f64, f64) {
        (
            mean(self.episodes.iter().map(|e| e.travel_m)),
            mean(self.episodes.iter().map(|e| e.clip_travel_m)),
        )
    }
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (s, n) = it.fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { s / n as f64 }
}

/// Where evaluation episodes run.
pub enum EvalWorld {
    /// A fresh server per episode.
    Spawn(ServerSpec),
    /// One running server (episodes reconnect to it).
    External(ServerAddress),
}

/// Runs `episodes` episodes and records each into `record_dir` (if given) as
/// `episode-K.json`.
pub fn evaluate(
    driver: &Driver<'_>,
    reference: Arc<Reference>,
    mut config: EnvConfig,
    world: &EvalWorld,
    episodes: usize,
    record_dir: Option<&Path>,
) -> Result<Report, EnvError> {
    config.random_start = false;
    let mut results = Vec::with_capacity(episodes);
    let mut reset = None;
    for k in 0..episodes {
        let mut attempt = 0;
        let (mut result, mut env, _server) = loop {
            attempt += 1;
            let server = match world {
                EvalWorld::Spawn(spec) => {
                    let s =
                        ServerProcess::spawn(spec).map_err(|e| EnvError::World(e.to_string()))?;
                    config.agent = s.agent;
                    config.monitor = s.monitor;
                    Some(s)
                }
                EvalWorld::External(a) => {
                    config.agent = a.agent;
                    config.monitor = a.monitor;
                    None
                }
            };
            let mut env = Env::new(config.clone(), Arc::clone(&reference), k as u64);
            if record_dir.is_some() {
                env.record(Some(Recorder::new(&reference.name)));
            }
            let episode_driver = match driver {
                Driver::Sampled(model, seed) => Driver::Sampled(model, seed + k as u64),
                Driver::Policy(model) => Driver::Policy(model),
                Driver::Baseline => Driver::Baseline,
            };
            match run_episode(&episode_driver, &mut env) {
                Ok(r) => break (r, env, server),
                // A failed episode is run again from the start (on a fresh server when the
                // evaluation starts its own), like a training worker heals.
                Err(e) if attempt < EPISODE_ATTEMPTS => {
                    warn!("evaluation episode {k} failed ({e}); running it again");
                }
                Err(e) => return Err(e),
            }
        };
        reset = env.last_reset().cloned();
        if let (Some(dir), Some(rec)) = (record_dir, env.take_recorder()) {
            std::fs::create_dir_all(dir)
                .map_err(|e| EnvError::World(format!("{}: {e}", dir.display())))?;
            let path = dir.join(format!("episode-{k}.json"));
            rec.finish(Some(result.ret))
                .save(&path)
                .map_err(|e| EnvError::World(e.to_string()))?;
            result.recording = Some(path);
            // The robot's motion as a clip, to render or inspect like any clip.
            let motion = dir.join(format!("robot-{k}.json"));
            result
                .motion
                .save(&motion)
                .map_err(|e| EnvError::World(format!("{}: {e}", motion.display())))?;
        }
        info!(
            "episode {k}: return {:.3}, tracking {:.2}°, {} steps, travelled {:.2} m (clip {:.2} m){}",
            result.ret,
            result.tracking_deg,
            result.steps,
            result.travel_m,
            result.clip_travel_m,
            if result.fallen { ", fell" } else { "" }
        );
        results.push(result);
    }
    Ok(Report {
        episodes: results,
        reset,
    })
}

/// One episode from frame 0.
pub fn run_episode(driver: &Driver<'_>, env: &mut Env) -> Result<EpisodeResult, EnvError> {
    let mut obs = env.reset_at(0)?;
    let reference = env.reference().clone();
    let mut motion = Clip {
        format: spark_motions::clip::FORMAT.into(),
        version: spark_motions::clip::VERSION,
        name: format!("{} (robot)", reference.name),
        source: Some("spark-agent eval".into()),
        robot_type: reference.model.robot_type,
        looping: false,
        dt: reference.dt,
        joints: reference.joint_names(),
        frames: Vec::new(),
    };
    let zero = vec![0.0f32; env.action_len()];
    let mut rng = match driver {
        Driver::Sampled(_, seed) => ChaCha8Rng::seed_from_u64(*seed),
        _ => ChaCha8Rng::seed_from_u64(0),
    };
    let start = env.sensed().map(|s| s.torso.translation.vector);
    let along = reference.travel_direction();
    let along_of = |v: nalgebra::Vector3<f64>| v.x * along.x + v.y * along.y;
    let (mut ret, mut tracking, mut steps) = (0.0, 0.0, 0);
    let mut ankle_range = [(f64::MAX, f64::MIN); 2];
    loop {
        let action = match driver {
            Driver::Policy(model) => model.act_deterministic(&obs),
            Driver::Sampled(model, _) => model.act_sampled(&obs, &mut rng),
            Driver::Baseline => zero.clone(),
        };
        let step = env.step(&action)?;
        ret += step.reward;
        tracking += step.info.parts.tracking_error_deg;
        steps += 1;
        if let Some(s) = env.sensed() {
            let f = PoseFeatures::of(&reference.model, &s.torso, &s.angles);
            for (range, ankle) in ankle_range.iter_mut().zip(&f.effectors[2..4]) {
                let z = s.torso.translation.vector.z + ankle.z;
                *range = (range.0.min(z), range.1.max(z));
            }
            motion.frames.push(Frame {
                angles_deg: s.angles.iter().map(|a| a.to_degrees()).collect(),
                torso: Some(TorsoPose::from_iso(&s.torso)),
                contacts: Some(Contacts {
                    left: s.foot_force[0] > CONTACT_FORCE_N,
                    right: s.foot_force[1] > CONTACT_FORCE_N,
                }),
                effectors: None,
                targets: None,
            });
        }
        if step.done {
            let end = env.sensed().map(|s| s.torso.translation.vector);
            let travel_m = match (start, end) {
                (Some(a), Some(b)) => along_of(b - a),
                _ => 0.0,
            };
            let clip_at = |k: usize| reference.frame(0, k).torso.translation.vector;
            return Ok(EpisodeResult {
                travel_m,
                clip_travel_m: along_of(clip_at(steps) - clip_at(0)),
                ret,
                tracking_deg: tracking / steps as f64,
                fallen: step.info.fallen,
                steps,
                foot_lift: ankle_range.map(|(lo, hi)| (hi - lo).max(0.0)),
                recording: None,
                motion,
            });
        }
        obs = step.observation;
    }
}
