//! Where the centre of mass must be, frame by frame: the support polygons the leg solve balances the
//! torso over.
//!
//! Measured on the squats clip (13_29): every frame whose CoM was off the support polygon was on one
//! foot (the source steps into place at the start and shuffles a foot 4.5 cm sideways in the
//! middle), none was at the deepest squat. Balancing only where both feet stand left those frames
//! 0.7-3 cm outside; balancing over the single foot from the frame it lifts asked the CoM to cross
//! 4.6 cm in one 0.02 s frame, faster than the motors allow, and the planted feet slid 2.6 cm. So
//! the weight shift is planned ahead, as a person does it: the CoM is moved over the foot that will
//! stand during [`RAMP`] frames before the other lifts, and released as long after it is back down.

use super::source::SourceTrack;

/// A polygon the centre of mass must be over in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Support {
    /// Feet (left, right) whose soles span the polygon.
    pub feet: [bool; 2],
    /// How far outside the polygon the CoM may still be (m, 0 = inside): the partial weight shift
    /// while ramping onto one foot.
    pub slack: f64,
}

/// Source hip speed, in leg lengths per second, under which a run on one foot counts as standing
/// still. Measured: the squat clip's steps peak at 0.46 /s, the walks stay above 1.2 /s.
const STILL_SPEED: f64 = 0.7;

/// Horizontal distance, in source hip widths, within which the source's hip centre must stay over the
/// standing ankle for a run on one foot to count as standing on it. Measured: the squat clip's steps
/// stay within 0.44-0.71; 141_16 has "single-stance" runs 1.3-1.7 hip widths away from the foot,
/// where the other foot stands too but its contact was not detected.
const OVER_FOOT: f64 = 1.0;

/// Frames over which the weight is shifted onto a standing foot before a still single-stance run, and
/// released after it (0.16 s: 4.6 cm of CoM travel needs about 0.3 m/s, well inside the motors).
const RAMP: usize = 8;

/// The supports of every frame: both feet where both stand; on one foot while the source stands still
/// on it (during the whole run the hip centre's horizontal speed stays under [`STILL_SPEED`] and the
/// hip centre over that foot, [`OVER_FOOT`]); and
/// around such runs, the standing foot with a slack shrinking from `foot_gap` to 0. A walking person
/// does not hold the CoM over the stance foot (that balance is dynamic), so walking runs keep the
/// source's motion.
pub(super) fn plan(
    src: &SourceTrack,
    stance: &[Vec<bool>],
    src_leg_len: f64,
    foot_gap: f64,
) -> Vec<[Option<Support>; 2]> {
    let n = src.len().min(stance.first().map_or(0, Vec::len));
    let (Some(left), Some(right)) = (stance.first(), stance.get(1)) else {
        return vec![[None, None]; n];
    };
    let idx = src.idx;
    let hip = |k: usize| nalgebra::center(&src.pos[k][idx.left.hip], &src.pos[k][idx.right.hip]);
    let speed = |k: usize| hip_speed(src, k, src_leg_len);
    let mut out: Vec<[Option<Support>; 2]> = (0..n)
        .map(|k| {
            let both = (left[k] && right[k]).then_some(Support {
                feet: [true, true],
                slack: 0.0,
            });
            [both, None]
        })
        .collect();
    let single = |k: usize| left[k] != right[k];
    let mut k = 0;
    while k < n {
        if !single(k) {
            k += 1;
            continue;
        }
        let e = (k..n)
            .find(|&j| !single(j) || left[j] != left[k])
            .unwrap_or(n);
        let ankle = if left[k] {
            idx.left.ankle
        } else {
            idx.right.ankle
        };
        let over_foot = |j: usize| {
            let p = &src.pos[j];
            let width = (p[idx.left.hip] - p[idx.right.hip]).xy().norm();
            (hip(j) - p[ankle]).xy().norm() <= OVER_FOOT * width
        };
        if (k..e).all(|j| speed(j) < STILL_SPEED && over_foot(j)) {
            let feet = [left[k], right[k]];
            for sup in &mut out[k..e] {
                sup[0] = Some(Support { feet, slack: 0.0 });
            }
            let before = (k.saturating_sub(RAMP)..k).map(|j| (j, k - j));
            let after = (e..(e + RAMP).min(n)).map(|j| (j, j + 1 - e));
            for (j, steps) in before.chain(after) {
                // Only frames where that foot stands too (a run may follow another directly).
                if !(left[j] && right[j]) {
                    continue;
                }
                let slack = foot_gap * steps as f64 / (RAMP + 1) as f64;
                let tighter = out[j][1].is_none_or(|s| slack < s.slack);
                if tighter {
                    out[j][1] = Some(Support { feet, slack });
                }
            }
        }
        k = e;
    }
    out
}

/// The source's hip-centre speed at frame `k`, in leg lengths per second.
fn hip_speed(src: &SourceTrack, k: usize, src_leg_len: f64) -> f64 {
    let n = src.len();
    let idx = src.idx;
    let hip = |k: usize| nalgebra::center(&src.pos[k][idx.left.hip], &src.pos[k][idx.right.hip]);
    let (a, b) = (k.saturating_sub(1), (k + 1).min(n.saturating_sub(1)));
    let steps = (b - a).max(1) as f64;
    (hip(b) - hip(a)).xy().norm() / (steps * src.dt * src_leg_len.max(1e-6))
}

/// Whether the source walks: it stands on one foot at some frame while its hips travel faster
/// than [`STILL_SPEED`]. Such a clip's balance is dynamic (see `retarget::zmp`).
pub(super) fn walks(src: &SourceTrack, stance: &[Vec<bool>], src_leg_len: f64) -> bool {
    let (Some(left), Some(right)) = (stance.first(), stance.get(1)) else {
        return false;
    };
    (0..src.len().min(left.len()))
        .any(|k| left[k] != right[k] && hip_speed(src, k, src_leg_len) >= STILL_SPEED)
}
