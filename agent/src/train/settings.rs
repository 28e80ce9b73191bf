//! The settings of a training run, kept in the run folder as `run.json`.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};
use std::time::Duration;

use serde::{Deserialize, Serialize};
use spark_motions::clip::Clip;
use spark_motions::handmade::{Handmade, make};
use spark_motions::nao::NaoModel;

use crate::a3c::A3cConfig;
use crate::client::Handshake;
use crate::env::EnvConfig;
use crate::env::action::ControlConfig;
use crate::env::reference::Reference;
use crate::env::reward::RewardConfig;

/// A clip: a hand-made one by name (`wave`, `squat`, `walk-in-place`, `hands-opposite`) or a
/// clip file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum ClipSource {
    /// A hand-made clip.
    Handmade(String),
    /// A clip file (`spark-agent retarget` or `clip make` output).
    File(PathBuf),
}

impl ClipSource {
    /// A file if `s` names an existing file, otherwise a hand-made clip name.
    pub fn parse(s: &str) -> ClipSource {
        if Path::new(s).is_file() {
            ClipSource::File(PathBuf::from(s))
        } else {
            ClipSource::Handmade(s.to_string())
        }
    }

    /// Loads the clip.
    pub fn load(&self, robot_type: u8) -> Result<Clip, String> {
        match self {
            ClipSource::Handmade(name) => {
                let kind =
                    Handmade::from_name(name).map_err(|e| format!("{e}; or give a clip file"))?;
                let model = NaoModel::load(robot_type).map_err(|e| e.to_string())?;
                Ok(make(kind, &model))
            }
            ClipSource::File(path) => Clip::load(path).map_err(|e| e.to_string()),
        }
    }
}

/// A server to use: `HOST:PORT` (its agent port; the monitor port is PORT + 100, as 3100 and
/// 3200) or `HOST:PORT/MONITOR_PORT`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServerAddress {
    /// Agent port.
    pub agent: SocketAddr,
    /// Monitor port.
    pub monitor: SocketAddr,
}

impl std::str::FromStr for ServerAddress {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        let (agent, monitor_port) = match s.split_once('/') {
            Some((a, m)) => (a, Some(m)),
            None => (s, None),
        };
        let agent: SocketAddr = agent
            .parse()
            .map_err(|e| format!("`{s}`: {e} (expected HOST:PORT or HOST:PORT/MONITOR_PORT)"))?;
        let port = match monitor_port {
            Some(m) => m.parse().map_err(|e| format!("`{s}`: monitor port: {e}"))?,
            None => agent
                .port()
                .checked_add(100)
                .ok_or_else(|| format!("`{s}`: no monitor port above {}", agent.port()))?,
        };
        Ok(ServerAddress {
            agent,
            monitor: SocketAddr::new(agent.ip(), port),
        })
    }
}

/// Everything a run is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSettings {
    /// The clip.
    pub clip: ClipSource,
    /// Robot type 0-4 for hand-made clips (a clip file names its own).
    pub robot_type: u8,
    /// Workers (one world each).
    pub workers: usize,
    /// Seed of weights, start frames and exploration.
    pub seed: u64,
    /// Longest episode, steps.
    pub max_steps: usize,
    /// Reference state initialisation.
    pub random_start: bool,
    /// Controller.
    pub control: ControlConfig,
    /// Rewards.
    pub rewards: RewardConfig,
    /// Learning.
    pub a3c: A3cConfig,
    /// Extra flags for spawned servers.
    pub server_flags: Vec<String>,
    /// Deadline for every server answer, seconds.
    pub timeout_seconds: f64,
}

impl RunSettings {
    /// Default settings for a clip.
    pub fn new(clip: ClipSource) -> RunSettings {
        RunSettings {
            clip,
            robot_type: 0,
            workers: std::thread::available_parallelism().map_or(2, |n| n.get()),
            seed: 0,
            max_steps: 250,
            random_start: true,
            control: ControlConfig::default(),
            rewards: RewardConfig::default(),
            a3c: A3cConfig::default(),
            server_flags: Vec::new(),
            timeout_seconds: 5.0,
        }
    }

    /// The reference motion.
    pub fn reference(&self) -> Result<Reference, String> {
        let clip = self.clip.load(self.robot_type)?;
        clip.validate().map_err(|e| e.to_string())?;
        if clip.frames.len() < 2 {
            return Err("the clip needs at least two frames".into());
        }
        let model = NaoModel::load(clip.robot_type).map_err(|e| e.to_string())?;
        Ok(Reference::new(&clip, model))
    }

    /// The environment settings (addresses are set when the worker has a world).
    pub fn env_config(&self, server: Option<ServerAddress>) -> EnvConfig {
        let unset = SocketAddr::from(([127, 0, 0, 1], 0));
        EnvConfig {
            agent: server.map_or(unset, |s| s.agent),
            monitor: server.map_or(unset, |s| s.monitor),
            handshake: Handshake {
                robot_type: self.robot_type,
                team: "Learner".into(),
                unum: 1,
            },
            timeout: Duration::from_secs_f64(self.timeout_seconds),
            max_steps: self.max_steps,
            random_start: self.random_start,
            control: self.control,
            rewards: self.rewards,
        }
    }

    /// Writes `run.json` into a run folder.
    pub fn save(&self, dir: &Path) -> Result<(), String> {
        let json = serde_json::to_string_pretty(self).map_err(|e| e.to_string())?;
        std::fs::write(dir.join("run.json"), json)
            .map_err(|e| format!("{}: {e}", dir.join("run.json").display()))
    }

    /// Reads `run.json` of a run folder.
    pub fn load(dir: &Path) -> Result<RunSettings, String> {
        let path = dir.join("run.json");
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
    }
}
