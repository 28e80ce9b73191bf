//! The `--config` TOML file: the same settings as the flags, every key optional.

use std::net::IpAddr;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{ConfigError, RuleSettings};

/// The TOML file: every key optional, unknown keys refused so a typo is not silently ignored.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub(super) struct FileConfig {
    pub(super) bind: Option<IpAddr>,
    pub(super) agent_port: Option<u16>,
    pub(super) monitor_port: Option<u16>,
    pub(super) sync: Option<bool>,
    pub(super) real_time: Option<bool>,
    pub(super) train: Option<bool>,
    pub(super) simspark_lag: Option<bool>,
    pub(super) timing: Option<super::Timing>,
    pub(super) sync_timeout: Option<f64>,
    pub(super) send_queue: Option<usize>,
    pub(super) max_frame_len: Option<usize>,
    pub(super) ground_truth: Option<bool>,
    pub(super) net_threads: Option<usize>,
    pub(super) vision_noise: Option<bool>,
    pub(super) seed: Option<u64>,
    pub(super) monitor_bind: Option<IpAddr>,
    pub(super) trainer: Option<bool>,
    pub(super) record: Option<PathBuf>,
    pub(super) record_step: Option<f64>,
    pub(super) substeps: Option<usize>,
    pub(super) spawn: Option<crate::world::Spawn>,
    pub(super) auto_disable: Option<bool>,
    pub(super) rules: Option<RuleSettings>,
    pub(super) hold_cpus_awake: Option<bool>,
}

pub(super) fn read_file(path: &Path) -> Result<FileConfig, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| ConfigError::Toml {
        path: path.to_owned(),
        message: e.to_string(),
    })
}
