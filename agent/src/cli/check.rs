//! `clip check CLIP`: a clip played open loop on a real server.

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use spark_agent::check::check_clip;
use spark_agent::train::RunSettings;
use spark_agent::train::settings::ClipSource;

use super::learn::WorldArgs;

/// `clip check CLIP [--episodes N] [--out DIR]` (with the global `--server HOST:PORT` or
/// `--server-bin FILE`).
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// A clip file, or a hand-made clip (wave, squat, walk-in-place, hands-opposite).
    pub(crate) clip: String,
    /// Times the clip is played (each on a fresh server when the check starts its own).
    #[arg(long, default_value_t = 1)]
    pub(crate) episodes: usize,
    /// Folder for the recorded episodes (default: none kept).
    #[arg(long)]
    pub(crate) out: Option<PathBuf>,
}

/// Runs `clip check`: prints the clip's figures beside the robot's and fails when it fell.
pub fn check(a: CheckArgs, world: &WorldArgs) -> anyhow::Result<()> {
    let mut settings = RunSettings::new(ClipSource::parse(&a.clip));
    let clip = settings.clip.load(0).map_err(anyhow::Error::msg)?;
    settings.robot_type = clip.robot_type;
    // The whole clip, from its first frame.
    settings.max_steps = clip.frames.len().max(2);
    settings.random_start = false;
    let reference = Arc::new(settings.reference().map_err(anyhow::Error::msg)?);
    let world = world.eval_world(a.out.as_ref().map(|d| d.join("server.log")))?;
    let report = check_clip(
        &clip,
        reference,
        settings.env_config(None),
        &world,
        a.episodes,
        a.out.as_deref(),
    )?;
    println!("{report}");
    if report.fall_rate() > 0.0 {
        anyhow::bail!("the robot fell playing {}", a.clip);
    }
    Ok(())
}
