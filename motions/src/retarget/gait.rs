//! Walks longer than their capture: one gait cycle of the source repeated, the body carried forward
//! by the cycle's own advance each time.
//!
//! The shared CMU walks are 2.9 s (02_01) and 2.4 s (08_08) long, and a learner asked to walk for
//! 5 s needs a reference that lasts. A cycle runs from one touchdown of the left foot to the next.
//! Its end does not meet its start exactly (the capture's floor rises 5.4 cm over 02_01, and no two
//! human steps are alike), so the mismatch of every point, less the common horizontal advance, is
//! spread linearly over the cycle: each repetition begins exactly where the last one ended, and
//! the stance feet of later cycles stand on the same level floor.

use nalgebra::{Point3, Vector3};

use super::source::SourceTrack;
use crate::error::MotionError;

/// Where a repeatable cycle lies in a source, in frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GaitCycle {
    /// The left foot's touchdown that starts the cycle.
    pub start: usize,
    /// Its next touchdown, which ends it.
    pub end: usize,
}

impl GaitCycle {
    /// The cycle between two successive touchdowns of the left foot nearest the middle of the
    /// source, or `None` where the left foot does not touch down twice.
    pub fn find(src: &SourceTrack) -> Option<GaitCycle> {
        let stance = src.stance(&src.idx.left, src.dt);
        let downs: Vec<usize> = (1..stance.len())
            .filter(|&k| stance[k] && !stance[k - 1])
            .collect();
        let middle = src.len() as f64 / 2.0;
        downs
            .windows(2)
            .map(|w| GaitCycle {
                start: w[0],
                end: w[1],
            })
            .min_by(|a, b| {
                let centre = |c: &GaitCycle| ((c.start + c.end) as f64 / 2.0 - middle).abs();
                centre(a).total_cmp(&centre(b))
            })
    }

    /// Frames in one cycle.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether the cycle is empty (never, for a found one).
    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }
}

/// The source's middle gait cycle repeated for `seconds` of clip (at the track's frame rate,
/// `frame_dt` seconds of clip per frame), starting at the cycle's left touchdown.
pub fn loop_gait(
    src: &SourceTrack,
    seconds: f64,
    frame_dt: f64,
) -> Result<SourceTrack, MotionError> {
    let cycle = GaitCycle::find(src).ok_or_else(|| {
        MotionError::Invalid(
            "no gait cycle to repeat: the left foot does not touch down twice in the source".into(),
        )
    })?;
    let (a, b) = (cycle.start, cycle.end);
    let len = cycle.len();
    let idx = src.idx;
    let hip = |k: usize| nalgebra::center(&src.pos[k][idx.left.hip], &src.pos[k][idx.right.hip]);
    let mut advance = hip(b) - hip(a);
    advance.z = 0.0;
    let mismatch: Vec<Vector3<f64>> = src.pos[b]
        .iter()
        .zip(&src.pos[a])
        .map(|(pb, pa)| pb - pa - advance)
        .collect();
    let n = ((seconds / frame_dt) + 1e-9).floor() as usize + 1;
    let mut pos = Vec::with_capacity(n);
    let mut head_rot = Vec::with_capacity(n);
    for k in 0..n {
        let (c, i) = (k / len, k % len);
        let w = i as f64 / len as f64;
        let carried = advance * c as f64;
        pos.push(
            src.pos[a + i]
                .iter()
                .zip(&mismatch)
                .map(|(p, m)| Point3::from(p.coords - m * w + carried))
                .collect(),
        );
        head_rot.push(src.head_rot[a + i]);
    }
    Ok(SourceTrack {
        idx,
        pos,
        head_rot,
        rest: src.rest.clone(),
        normalisation: src.normalisation,
        dropped_tpose: src.dropped_tpose,
        dt: src.dt,
    })
}

/// The track with its first frame held for `seconds` (at `frame_dt` seconds per frame) before the
/// motion starts. A robot is put at a clip's first pose at rest: a walk that starts mid-stride at
/// walking speed threw it forward (02_01 open loop: 4° more pitch than the clip within 0.12 s),
/// and the CoM plan of a walk starts the weight shift during the held frames.
pub fn lead_in(src: &SourceTrack, seconds: f64, frame_dt: f64) -> SourceTrack {
    let hold = (seconds / frame_dt + 1e-9).floor() as usize;
    let mut out = src.clone();
    if let (Some(p), Some(h)) = (src.pos.first(), src.head_rot.first()) {
        out.pos.splice(0..0, std::iter::repeat_n(p.clone(), hold));
        out.head_rot.splice(0..0, std::iter::repeat_n(*h, hold));
    }
    out
}
