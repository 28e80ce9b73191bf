//! `spark-agent demo`: the main job. From real motion capture to a learned policy: a BVH
//! retargeted onto the Nao, the clip checked open loop on a real server, A3C trained on it,
//! the policy evaluated against the open-loop baseline, and the pictures drawn.

use std::path::{Path, PathBuf};

use clap::Args;
use spark_agent::train::settings::ClipSource;
use tracing::{info, warn};

use super::check::{CheckArgs, check};
use super::learn::{EvalArgs, RunArgs, TrainArgs, WorldArgs, eval, train};
use super::motions::{RetargetArgs, retarget};
use spark_agent::env::action::ActionMode;

/// The shared motion capture clip the demo learns by default (AnimatedDrawings' "hello" wave,
/// 7 s standing with the feet planted), looked for under `../shared/mocap/` from the working
/// directory and from the project the binary was built in.
pub const DEFAULT_BVH: &str = "fair1_wave_hello_animdrawings.bvh";

/// Episodes at least this long (steps of 0.02 s); a longer clip gets episodes of its length.
const EPISODE_STEPS: usize = 250;

/// `demo [--bvh FILE | --clip CLIP] [--minutes M] [--out DIR]`.
#[derive(Debug, Args)]
pub struct DemoArgs {
    /// BVH motion capture to retarget and learn [default: the shared mocap clips'
    /// fair1 wave when they are there, else the hand-made wave].
    #[arg(long, conflicts_with = "clip")]
    bvh: Option<PathBuf>,
    /// Learn a clip file or a hand-made clip (wave, squat, walk-in-place, hands-opposite)
    /// instead of a BVH.
    #[arg(long)]
    clip: Option<String>,
    /// Minutes of training.
    #[arg(long, default_value_t = 10.0)]
    minutes: f64,
    /// Run folder.
    #[arg(long, default_value = "runs/demo")]
    out: PathBuf,
}

/// Runs the demo.
pub fn demo(a: DemoArgs, world: &WorldArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out)?;
    let clip = match (&a.clip, a.bvh.clone().or_else(default_bvh)) {
        (Some(c), _) => c.clone(),
        (None, Some(bvh)) => prepare_mocap(&bvh, &a.out, world)?,
        (None, None) => {
            info!(
                "no --bvh and no shared mocap clip {DEFAULT_BVH} under ../shared/mocap: learning the hand-made wave"
            );
            "wave".into()
        }
    };
    let loaded = ClipSource::parse(&clip)
        .load(0)
        .map_err(anyhow::Error::msg)?;
    // A clip that does not loop is learned and evaluated over its whole length.
    let max_steps = if loaded.looping {
        EPISODE_STEPS
    } else {
        loaded.frames.len().max(EPISODE_STEPS)
    };
    println!(
        "learning {clip} ({} frames) for {} minutes",
        loaded.frames.len(),
        a.minutes
    );
    let run = RunArgs {
        clip: Some(clip),
        workers: None,
        seed: 0,
        rewards: None,
        max_steps,
        no_random_start: false,
        mode: ActionMode::Residual,
        kp: 10.0,
        residual_scale: 1.0,
        all_joints: false,
        learning_rate: None,
    };
    train(
        TrainArgs {
            run,
            minutes: Some(a.minutes),
            steps: None,
            out: Some(a.out.clone()),
            resume: false,
            checkpoint_every: 200,
        },
        world,
    )?;
    println!("evaluating the policy and the open-loop baseline");
    eval(
        EvalArgs {
            policy: a.out.clone(),
            clip: None,
            episodes: 5,
            out: None,
            max_steps: None,
            sample: false,
        },
        world,
    )?;
    println!(
        "learning curve: {}",
        a.out.join("learning_curve.png").display()
    );
    Ok(())
}

/// Retargets `bvh` into `out/clip.json` (with a contact sheet of source and Nao) and plays
/// it open loop on a real server; returns the clip's path. A clip the baseline cannot play
/// without falling is learned all the same, with a warning.
fn prepare_mocap(bvh: &Path, out: &Path, world: &WorldArgs) -> anyhow::Result<String> {
    let clip = out.join("clip.json");
    let sheet = out.join("retarget_sheet.png");
    println!("retargeting {} onto the Nao", bvh.display());
    retarget(RetargetArgs {
        input: bvh.to_path_buf(),
        out: Some(clip.clone()),
        robot_type: 0,
        map: None,
        write_map: None,
        sheet: Some(sheet.clone()),
        fps: None,
        speed: 1.0,
        loop_gait: None,
        lead_in: 0.0,
    })?;
    println!("source and Nao side by side: {}", sheet.display());
    println!("checking the clip open loop on a real server");
    let path = clip.to_string_lossy().into_owned();
    if let Err(e) = check(
        CheckArgs {
            clip: path.clone(),
            episodes: 1,
            out: Some(out.join("check")),
        },
        world,
    ) {
        warn!("{e}: learning it all the same");
    }
    Ok(path)
}

/// The shared fair1 wave, from the working directory or from the project of the binary.
fn default_bvh() -> Option<PathBuf> {
    let mut roots = vec![PathBuf::from("..")];
    // target/<profile>/spark-agent -> the project's parent.
    if let Some(project) = std::env::current_exe()
        .ok()
        .and_then(|e| e.ancestors().nth(4).map(Path::to_path_buf))
    {
        roots.push(project);
    }
    roots
        .into_iter()
        .map(|r| r.join("shared").join("mocap").join(DEFAULT_BVH))
        .find(|p| p.is_file())
}
