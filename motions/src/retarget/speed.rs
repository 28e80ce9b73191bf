//! The motor limits applied to a solved motion: each joint's step capped at its motor's top
//! speed, and turning points at the cap rounded off. The solves are not held to the speed window
//! themselves: a solve held to it swung between two poses on alternate frames (chatter).

use crate::clip::DT;
use crate::nao::NaoModel;
use crate::quality::smoothness::REVERSAL_STEP_DEG;

/// Times turning points are rounded off (see [`round_turns`]).
const ROUNDING_PASSES: usize = 3;

/// Share of the motor speed limit a retargeted step may use (slightly inside the limit).
const SPEED_MARGIN: f64 = 0.995;

/// Caps the motion (rows of joint angles, rad, model order) at the motors' speed limits and
/// ranges, rounding off turning points the cap leaves too sharp. A joint at the speed cap that
/// turns at once turns harder than a motor can: 08_08's swing knees, read at 30 frames/s, peaked
/// at 350°/s and came straight back (3 reversals in 2.4 s).
pub(super) fn limit(all: &mut [Vec<f64>], model: &NaoModel) {
    cap_speed(all, model);
    for _ in 0..ROUNDING_PASSES {
        if !round_turns(all) {
            break;
        }
        cap_speed(all, model);
    }
}

/// Caps every joint's step at its motor's speed limit (slightly inside it) and its range.
fn cap_speed(all: &mut [Vec<f64>], model: &NaoModel) {
    for k in 1..all.len() {
        for (j, jt) in model.joints.iter().enumerate() {
            let cap = jt.max_speed * DT * SPEED_MARGIN;
            let prev = all[k - 1][j];
            all[k][j] = all[k][j]
                .clamp(prev - cap, prev + cap)
                .clamp(jt.min, jt.max);
        }
    }
}

/// Rounds off every frame where a joint steps more than the chatter threshold one way and then
/// more than it back (a 1-2-1 average over the three frames); returns whether one was found.
fn round_turns(all: &mut [Vec<f64>]) -> bool {
    let step = REVERSAL_STEP_DEG.to_radians();
    let mut found = false;
    for k in 1..all.len().saturating_sub(1) {
        for j in 0..all[k].len() {
            let (a, b, c) = (all[k - 1][j], all[k][j], all[k + 1][j]);
            let (d1, d2) = (b - a, c - b);
            if d1.abs() > step && d2.abs() > step && d1 * d2 < 0.0 {
                all[k][j] = (a + 2.0 * b + c) / 4.0;
                found = true;
            }
        }
    }
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sharp_turns_are_rounded_and_the_speed_cap_holds() {
        let model = NaoModel::load(0).unwrap();
        let j = model.joint_index("rlj4").unwrap();
        let n = model.joints.len();
        // A knee racing at the cap and turning straight back, then alternating by 5°.
        let cap = model.joints[j].max_speed * DT;
        let path: Vec<f64> = [
            0.0,
            -1.0,
            -2.0,
            -3.0,
            -2.0,
            -1.0,
            -0.8,
            -0.8 - 5f64.to_radians(),
        ]
        .iter()
        .map(|x| x * cap)
        .collect();
        let mut all: Vec<Vec<f64>> = path
            .iter()
            .map(|q| {
                let mut row = vec![0.0; n];
                row[j] = *q;
                row
            })
            .collect();
        limit(&mut all, &model);
        let q: Vec<f64> = all.iter().map(|r| r[j]).collect();
        let step = REVERSAL_STEP_DEG.to_radians();
        for k in 1..q.len() {
            assert!(
                (q[k] - q[k - 1]).abs() <= cap * SPEED_MARGIN + 1e-12,
                "{q:?}"
            );
        }
        for k in 1..q.len() - 1 {
            let (d1, d2) = (q[k] - q[k - 1], q[k + 1] - q[k]);
            assert!(
                !(d1.abs() > step && d2.abs() > step && d1 * d2 < 0.0),
                "a reversal is left at frame {k}: {q:?}"
            );
        }
        // The other joints stay where they were.
        assert!(
            all.iter()
                .all(|r| r.iter().enumerate().all(|(i, v)| i == j || *v == 0.0))
        );
    }
}
