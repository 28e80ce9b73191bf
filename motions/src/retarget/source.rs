//! The source side of retargeting: normalised, resampled, smoothed point tracks, source torso frames,
//! stance detection.

use nalgebra::{Point3, Rotation3, UnitQuaternion, Vector3};

use super::map::{JointMap, MapIdx, SideIdx};
use crate::bvh::Bvh;
use crate::skeleton::{Motion, Normalisation, detect_up};

/// The source resampled to the clip's cycle.
#[derive(Debug, Clone)]
pub struct SourceTrack {
    /// Resolved map.
    pub idx: MapIdx,
    /// Point positions per output frame (m, Z up, floor 0).
    pub pos: Vec<Vec<Point3<f64>>>,
    /// Head joint world rotation per output frame.
    pub head_rot: Vec<UnitQuaternion<f64>>,
    /// Rest positions (m, Z up).
    pub rest: Vec<Point3<f64>>,
    /// Normalisation used.
    pub normalisation: Normalisation,
    /// Whether a T-pose frame 0 was dropped.
    pub dropped_tpose: bool,
    /// Seconds of the source between two frames (the clip's frame time divided by how much faster
    /// than the source it plays).
    pub dt: f64,
}

/// Source torso frame from positions: columns right, forward, up (the Nao torso axes).
pub fn torso_frame(p: &[Point3<f64>], idx: &MapIdx) -> Rotation3<f64> {
    let right =
        (p[idx.right.hip] - p[idx.left.hip]) + (p[idx.right.shoulder] - p[idx.left.shoulder]);
    let hipc = nalgebra::center(&p[idx.left.hip], &p[idx.right.hip]);
    let up0 = p[idx.neck] - hipc;
    let right = right.try_normalize(1e-12).unwrap_or_else(Vector3::x);
    let up = (up0 - right * right.dot(&up0))
        .try_normalize(1e-12)
        .unwrap_or_else(Vector3::z);
    let fwd = up.cross(&right);
    Rotation3::from_basis_unchecked(&[right, fwd, up])
}

impl SourceTrack {
    /// Normalises, drops a T-pose frame 0, resamples to `dt` seconds of the source per frame and
    /// smooths with a 5-tap binomial filter.
    pub fn build(bvh: &Bvh, map: &JointMap, dt: f64) -> Result<SourceTrack, crate::MotionError> {
        let skel = crate::skeleton::Skeleton::from_bvh(bvh);
        let idx = map.resolve(&skel)?;
        let rest_file = skel.rest_positions();
        let up = map
            .up
            .unwrap_or_else(|| detect_up(&rest_file, idx.head, idx.left.ankle));
        let scale = match map.unit_scale {
            Some(s) => s,
            None => {
                // Undocumented units: the head joint of an adult stands about 1.5 m above the ankles.
                let v = rest_file[idx.head] - rest_file[idx.left.ankle];
                let h = match up {
                    crate::skeleton::UpAxis::Y => v.y,
                    crate::skeleton::UpAxis::Z => v.z,
                };
                if h.abs() > 1e-9 { 1.5 / h.abs() } else { 1.0 }
            }
        };
        let norm = Normalisation {
            up,
            scale,
            drop_tpose: true,
        };
        let feet = [idx.left.ankle, idx.right.ankle, idx.left.toe, idx.right.toe];
        let motion = Motion::from_bvh(bvh, norm, &feet);
        if motion.len() < 2 {
            return Err(crate::MotionError::Invalid(format!(
                "{} frames: at least 2 are needed",
                motion.len()
            )));
        }
        let head_joint = skel.joint[idx.head].unwrap_or(0);
        let ft = motion.frame_time;
        let dur = (motion.len() - 1) as f64 * ft;
        let n = (dur / dt + 1e-9).floor() as usize + 1;
        let mut pos = Vec::with_capacity(n);
        let mut head_rot = Vec::with_capacity(n);
        for k in 0..n {
            let x = k as f64 * dt / ft;
            let i = (x.floor() as usize).min(motion.len() - 2);
            let a = (x - i as f64).clamp(0.0, 1.0);
            let (p0, p1) = (&motion.positions[i], &motion.positions[i + 1]);
            pos.push(
                p0.iter()
                    .zip(p1)
                    .map(|(u, v)| u + (v - u) * a)
                    .collect::<Vec<_>>(),
            );
            let (r0, r1) = (
                motion.rotations[i][head_joint],
                motion.rotations[i + 1][head_joint],
            );
            head_rot.push(r0.try_slerp(&r1, a, 1e-9).unwrap_or(r0));
        }
        smooth(&mut pos);
        Ok(SourceTrack {
            idx,
            pos,
            head_rot,
            rest: motion.rest,
            normalisation: norm,
            dropped_tpose: motion.dropped_tpose,
            dt,
        })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there is no frame.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Stance per frame for one side: the foot near the floor and either its ankle slow (flat, or
    /// on the heel) or its toes standing still on the floor while the heel rises (the push-off of a
    /// walking step, when the other foot has already landed: counting it as lifted left a walk's
    /// double supports with neither foot standing and the Nao's flat sole on an edge).
    pub fn stance(&self, side: &SideIdx, dt: f64) -> Vec<bool> {
        let n = self.len();
        let ground = local_floor(&self.pos, side.ankle);
        let speed = |k: usize, j: usize| {
            let a = if k + 1 < n { k + 1 } else { k };
            let b = a.saturating_sub(1);
            (self.pos[a][j] - self.pos[b][j]).xy().norm() / dt
        };
        let h = |k: usize| self.pos[k][side.ankle].z - ground[k];
        // Relative to the standing ankle's height, as `h`.
        let toe = |k: usize| self.pos[k][side.toe].z - ground[k];
        let mut s: Vec<bool> = (0..n)
            .map(|k| {
                // Flat, or on the heel with the toes up (141_16 stands with its right toes 10 cm
                // above the ankle all clip long).
                let on_heel_or_flat = toe(k) < 0.04 || toe(k) > h(k);
                let planted = h(k) < 0.035 && speed(k, side.ankle) < 0.3 && on_heel_or_flat;
                // A heel on the floor still rolling forward has landed (02_01's heel strikes
                // roll in at 0.3-0.5 m/s for 3 frames before the 0.3 m/s of a planted foot).
                let landed = h(k) < 0.01 && speed(k, side.ankle) < 0.5;
                planted || landed
            })
            .collect();
        // A standing foot stands on while it pushes off: its toes stay still on the floor (a flat
        // foot's toes are about 4 cm below its standing ankle; 02_01's stay 3.0-4.5 cm below)
        // while the ankle rises. Only a foot that stood: a foot coming down toes first (the
        // squats' left foot stepping into place) has not landed until its heel has, and planting
        // it there moved it 0.9 cm in its first frame.
        for k in 1..n {
            if s[k - 1] && !s[k] {
                s[k] = toe(k) < 0.0 && speed(k, side.toe) < 0.5 && h(k) < 0.08;
            }
        }
        // A foot lifted for less than 5 frames (0.1 s) is a shuffle, not a step: it stays
        // planted. The 13_29 squats lift the right foot for 3 frames: balancing onto the left
        // foot and back within 0.3 s asked the CoM for 0.3 m/s sideways, and on SimSpark's
        // physics the robot rolled over the standing foot's edge.
        clean_runs(&mut s, 5, 4);
        s
    }
}

/// Frames on either side over which the floor under a foot is found (0.6 s at 50 frames/s: a
/// stance of a walking step falls inside).
const FLOOR_WINDOW: usize = 30;

/// The height of a foot's ankle standing on the floor, per frame: the tenth lowest percent of its
/// heights within [`FLOOR_WINDOW`] (a stance fills more than half of any such window), smoothed over
/// the same window. A single floor for the whole clip (its lowest ankles) put the late steps of
/// CMU 02_01, whose standing ankle rises 5.4 cm over the 2.9 s (the capture's floor is not level),
/// above the stance threshold: its last 32 frames had neither foot standing. The lowest in the
/// window instead of the tenth percent took 08_08's glitched first frame (the ankle 7 cm below
/// its stance, moving at 7 m/s) for the floor, and no foot stood for 20 frames.
fn local_floor(pos: &[Vec<Point3<f64>>], ankle: usize) -> Vec<f64> {
    let n = pos.len();
    let low: Vec<f64> = pos.iter().map(|p| p[ankle].z).collect();
    let window = |k: usize| {
        (
            k.saturating_sub(FLOOR_WINDOW),
            (k + FLOOR_WINDOW + 1).min(n),
        )
    };
    let floor: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = window(k);
            let mut w = low[a..b].to_vec();
            w.sort_by(f64::total_cmp);
            w[w.len() / 10]
        })
        .collect();
    (0..n)
        .map(|k| {
            let (a, b) = window(k);
            floor[a..b].iter().sum::<f64>() / (b - a) as f64
        })
        .collect()
}

/// Frames within which one foot's stance ending and the other's beginning count as one change of
/// feet (a walk has no flight phase).
const STEP_GAP: usize = 4;
/// Frames both feet stand at least where a walk changes feet.
const DOUBLE_SUPPORT: usize = 2;

/// Gives every change of feet a double support: where one foot's stance ends less than
/// [`STEP_GAP`] frames before the other's begins (or after, by less than [`DOUBLE_SUPPORT`]), the
/// first foot stands on until the second has stood [`DOUBLE_SUPPORT`] frames. CMU 08_08, a brisk
/// walk, changed feet with no frame or one of neither standing; the legs took the weight over in
/// a single frame and their joints jumped out and back (2 reversals per second).
pub fn double_supports(stance: &mut [Vec<bool>; 2]) {
    let n = stance[0].len().min(stance[1].len());
    for s in 0..2 {
        let o = 1 - s;
        let mut k = 1;
        while k < n {
            // `s` lifts at k (stood at k - 1).
            if stance[s][k - 1] && !stance[s][k] {
                let landing = (k.saturating_sub(DOUBLE_SUPPORT)..(k + STEP_GAP).min(n))
                    .find(|&j| stance[o][j] && (j == 0 || !stance[o][j - 1]));
                if let Some(j) = landing {
                    let until = (j + DOUBLE_SUPPORT).min(n);
                    for x in stance[s][k..until.max(k)].iter_mut() {
                        *x = true;
                    }
                    for x in stance[o][j..until].iter_mut() {
                        *x = true;
                    }
                    k = until.max(k + 1);
                    continue;
                }
            }
            k += 1;
        }
    }
}

/// Fills false gaps shorter than `gap` and removes true runs shorter than `min_run`.
pub fn clean_runs(s: &mut [bool], gap: usize, min_run: usize) {
    for (val, len) in [(false, gap), (true, min_run)] {
        let mut i = 0;
        while i < s.len() {
            if s[i] == val {
                let j = (i..s.len()).find(|&j| s[j] != val).unwrap_or(s.len());
                let interior = i > 0 && j < s.len();
                if j - i < len && (interior || val) {
                    s[i..j].iter_mut().for_each(|x| *x = !val);
                }
                i = j;
            } else {
                i += 1;
            }
        }
    }
}

/// 5-tap binomial smoothing along time, edges clamped.
fn smooth(pos: &mut [Vec<Point3<f64>>]) {
    let n = pos.len();
    if n < 3 {
        return;
    }
    let src = pos.to_vec();
    let w = [1.0, 4.0, 6.0, 4.0, 1.0];
    for k in 0..n {
        for j in 0..src[k].len() {
            let mut acc = Vector3::zeros();
            for (t, wt) in w.iter().enumerate() {
                let i = (k as isize + t as isize - 2).clamp(0, n as isize - 1) as usize;
                acc += src[i][j].coords * *wt;
            }
            pos[k][j] = Point3::from(acc / 16.0);
        }
    }
}
