//! Checking a clip on a real server: play it open loop with the baseline controller (no
//! learning) from its first frame and compare what the robot did with what the clip asks.
//!
//! The robot's motion is measured like a clip: its joint angles and torso poses (ground truth)
//! from every perception, and a foot in contact where its force sensor (FRP) carries more than
//! [`crate::evaluate::CONTACT_FORCE_N`]. Its quality report then gives the foot slip (the largest
//! horizontal drift of a foot while it stays in contact) and the share of frames whose centre of
//! mass is over the support polygon of the feet in contact, beside the clip's own figures. This
//! works for dynamic clips (walks, kicks) as for standing ones; for those the clip's own CoM
//! share says whether the clip was meant to be statically balanced.

use std::fmt;
use std::path::Path;
use std::sync::Arc;

use spark_motions::clip::Clip;
use spark_motions::quality::QualityReport;

use crate::env::reference::Reference;
use crate::env::{EnvConfig, EnvError};
use crate::evaluate::{Driver, EvalWorld, evaluate};

/// One played episode.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayedEpisode {
    /// The robot fell.
    pub fell: bool,
    /// Seconds played (until the fall or the clip's end).
    pub seconds: f64,
    /// Mean tracking error over the clip's moving joints, degrees.
    pub tracking_deg: f64,
    /// The quality report of the robot's measured motion.
    pub robot: QualityReport,
}

/// What a check found.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// Clip name.
    pub clip_name: String,
    /// The clip's length, s.
    pub clip_seconds: f64,
    /// The clip's own quality report.
    pub clip: QualityReport,
    /// Every episode played.
    pub episodes: Vec<PlayedEpisode>,
}

impl CheckReport {
    /// Share of episodes that fell.
    pub fn fall_rate(&self) -> f64 {
        let n = self.episodes.len().max(1) as f64;
        self.episodes.iter().filter(|e| e.fell).count() as f64 / n
    }

    /// The largest foot slip over the episodes, cm.
    pub fn foot_slip_cm(&self) -> f64 {
        self.episodes
            .iter()
            .map(|e| e.robot.stance_slide_cm)
            .fold(0.0, f64::max)
    }

    /// The smallest CoM-over-support share over the episodes.
    pub fn robot_com_share(&self) -> f64 {
        self.episodes
            .iter()
            .map(|e| e.robot.com_support_share)
            .fold(1.0, f64::min)
    }
}

/// Plays `clip` (already made into `reference`) open loop for `episodes` episodes from frame 0
/// on `world`, recording them into `record_dir` if given (`episode-K.json`, and the robot's
/// motion as a clip, `robot-K.json`).
pub fn check_clip(
    clip: &Clip,
    reference: Arc<Reference>,
    config: EnvConfig,
    world: &EvalWorld,
    episodes: usize,
    record_dir: Option<&Path>,
) -> Result<CheckReport, EnvError> {
    let model = reference.model.clone();
    let report = evaluate(
        &Driver::Baseline,
        Arc::clone(&reference),
        config,
        world,
        episodes.max(1),
        record_dir,
    )?;
    Ok(CheckReport {
        clip_name: clip.name.clone(),
        clip_seconds: clip.duration(),
        clip: QualityReport::of(clip, &model),
        episodes: report
            .episodes
            .iter()
            .map(|e| PlayedEpisode {
                fell: e.fallen,
                seconds: e.steps as f64 * reference.dt,
                tracking_deg: e.tracking_deg,
                robot: QualityReport::of(&e.motion, &model),
            })
            .collect(),
    })
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{}: {:.2} s, played open loop {} time(s)",
            self.clip_name,
            self.clip_seconds,
            self.episodes.len()
        )?;
        writeln!(
            f,
            "{:<10} {:>8} {:>9} {:>10} {:>11} {:>10} {:>12}",
            "", "fell", "seconds", "tracking", "foot slip", "CoM share", "penetration"
        )?;
        let c = &self.clip;
        writeln!(
            f,
            "{:<10} {:>8} {:>9.2} {:>10} {:>8.2} cm {:>8.1} % {:>9.2} cm",
            "clip",
            "-",
            self.clip_seconds,
            "-",
            c.stance_slide_cm,
            100.0 * c.com_support_share,
            c.penetration_cm
        )?;
        for (k, e) in self.episodes.iter().enumerate() {
            writeln!(
                f,
                "{:<10} {:>8} {:>9.2} {:>8.2} ° {:>8.2} cm {:>8.1} % {:>9.2} cm",
                format!("robot {k}"),
                if e.fell { "yes" } else { "no" },
                e.seconds,
                e.tracking_deg,
                e.robot.stance_slide_cm,
                100.0 * e.robot.com_support_share,
                e.robot.penetration_cm
            )?;
        }
        write!(
            f,
            "falls {:.0} %, largest foot slip {:.2} cm, lowest CoM share {:.1} % (robot: feet in contact by their force sensors)",
            100.0 * self.fall_rate(),
            self.foot_slip_cm(),
            100.0 * self.robot_com_share()
        )
    }
}
