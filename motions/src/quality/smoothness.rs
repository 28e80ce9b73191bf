//! Smoothness of a clip in joint space: chatter (steps that reverse at once), peak joint speed and
//! peak joint acceleration.
//!
//! Chatter is what a speed limit hides: a joint that flips 7° forth and back every 0.02 s frame
//! stays under the Nao's top speed (about 7 rad/s × 0.02 s = 8°) and passes a speed check, yet no
//! motor follows it and a controller tracking it shakes the robot. A *reversal* is a step of more
//! than [`REVERSAL_STEP_DEG`] followed directly by a step of more than that size the other way; a
//! human motion at 50 frames per second almost never does that (a hand waving at 3 Hz turns round
//! 6 times a second, with steps of a few degrees just before and after the turn, so only a fast,
//! wide wave makes any).

use serde::Serialize;

/// Step size (degrees per frame) on both sides of a turn for it to count as a reversal.
pub const REVERSAL_STEP_DEG: f64 = 2.0;

/// Smoothness figures of a sequence of joint angle rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Smoothness {
    /// Reversals over all joints.
    pub reversals: usize,
    /// Reversals per second of clip (all joints together).
    pub reversals_per_s: f64,
    /// The joint with the most reversals and its count, if any reversed.
    pub worst_joint: Option<(String, usize)>,
    /// Highest joint speed (deg/s) and its joint.
    pub peak_speed_deg_s: f64,
    /// Joint of the highest speed.
    pub peak_speed_joint: Option<String>,
    /// Highest joint acceleration (deg/s², second differences) and its joint.
    pub peak_accel_deg_s2: f64,
    /// Joint of the highest acceleration.
    pub peak_accel_joint: Option<String>,
}

/// Measures `rows` (one angle row per frame, degrees, `names` order) sampled every `dt` seconds.
pub fn smoothness(rows: &[Vec<f64>], names: &[String], dt: f64) -> Smoothness {
    let joints = rows.first().map_or(0, Vec::len);
    let mut per_joint = vec![0usize; joints];
    let (mut peak_v, mut peak_a) = (0.0f64, 0.0f64);
    let (mut jv, mut ja) = (None, None);
    for k in 1..rows.len() {
        for j in 0..joints {
            let d1 = rows[k][j] - rows[k - 1][j];
            if d1.abs() / dt > peak_v {
                peak_v = d1.abs() / dt;
                jv = Some(j);
            }
            if k + 1 < rows.len() {
                let d2 = rows[k + 1][j] - rows[k][j];
                let acc = (d2 - d1).abs() / (dt * dt);
                if acc > peak_a {
                    peak_a = acc;
                    ja = Some(j);
                }
                if d1.abs() > REVERSAL_STEP_DEG && d2.abs() > REVERSAL_STEP_DEG && d1 * d2 < 0.0 {
                    per_joint[j] += 1;
                }
            }
        }
    }
    let reversals = per_joint.iter().sum();
    let seconds = (rows.len().saturating_sub(1)) as f64 * dt;
    let name = |j: usize| names.get(j).cloned().unwrap_or_else(|| format!("#{j}"));
    let worst_joint = per_joint
        .iter()
        .enumerate()
        .max_by_key(|(_, c)| **c)
        .filter(|(_, c)| **c > 0)
        .map(|(j, c)| (name(j), *c));
    Smoothness {
        reversals,
        reversals_per_s: if seconds > 0.0 {
            reversals as f64 / seconds
        } else {
            0.0
        },
        worst_joint,
        peak_speed_deg_s: peak_v,
        peak_speed_joint: jv.map(name),
        peak_accel_deg_s2: peak_a,
        peak_accel_joint: ja.map(name),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(n: usize) -> Vec<String> {
        (0..n).map(|j| format!("j{j}")).collect()
    }

    #[test]
    fn a_flipping_joint_reverses_every_frame() {
        // -17.6, -10.6, -17.6, ... : 7° steps that turn round every frame.
        let rows: Vec<Vec<f64>> = (0..51)
            .map(|k| vec![0.0, if k % 2 == 0 { -17.6 } else { -10.6 }])
            .collect();
        let s = smoothness(&rows, &names(2), 0.02);
        assert_eq!(s.reversals, 49);
        assert!((s.reversals_per_s - 49.0).abs() < 1e-9);
        assert_eq!(s.worst_joint, Some(("j1".into(), 49)));
        assert!((s.peak_speed_deg_s - 350.0).abs() < 1e-6);
        assert_eq!(s.peak_accel_joint.as_deref(), Some("j1"));
    }

    #[test]
    fn a_smooth_wave_does_not_reverse() {
        // 30° amplitude at 1 Hz: the largest step is 3.8°, but a turn has small steps round it.
        let rows: Vec<Vec<f64>> = (0..200)
            .map(|k| vec![30.0 * (2.0 * std::f64::consts::PI * k as f64 * 0.02).sin()])
            .collect();
        let s = smoothness(&rows, &names(1), 0.02);
        assert_eq!(s.reversals, 0);
        assert!(s.peak_speed_deg_s > 180.0 && s.peak_speed_deg_s < 190.0);
    }
}
