//! The quality report of a clip: tracking error after scaling, limit and speed violations, chatter
//! and peak joint speed and acceleration, foot sliding and penetration, and the share of frames
//! whose centre of mass is over the support polygon (with the worst distance outside it).

pub mod smoothness;
pub mod support;

use std::fmt;

use serde::Serialize;

use crate::clip::Clip;
use crate::nao::NaoModel;
pub use smoothness::{REVERSAL_STEP_DEG, Smoothness, smoothness};
use support::{convex_hull, inside_distance};

/// Figures of one clip (lengths in cm).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QualityReport {
    /// Frames.
    pub frames: usize,
    /// Mean hand error against the scaled targets (`None` without targets).
    pub hand_error_mean_cm: Option<f64>,
    /// Max hand error.
    pub hand_error_max_cm: Option<f64>,
    /// Mean foot (ankle) error against the (planted) scaled targets.
    pub foot_error_mean_cm: Option<f64>,
    /// Max foot error.
    pub foot_error_max_cm: Option<f64>,
    /// Angles outside the joint limits (frame × joint count).
    pub limit_violations: usize,
    /// Frames with a joint step faster than its motor's speed limit.
    pub speed_violations: usize,
    /// Largest horizontal drift of a foot during one stance (cm).
    pub stance_slide_cm: f64,
    /// Deepest sole corner below the ground (cm).
    pub penetration_cm: f64,
    /// Share of frames whose centre of mass is over the support polygon of the feet in contact.
    pub com_support_share: f64,
    /// Farthest the centre of mass is outside the support polygon in any frame with a foot in
    /// contact (cm, 0 when it is always inside).
    pub com_outside_max_cm: f64,
    /// Chatter, peak joint speed and acceleration.
    pub smoothness: Smoothness,
}

/// Soles within this height count as touching when a clip has no contact flags (m).
const CONTACT_HEIGHT: f64 = 0.005;

impl QualityReport {
    /// Computes the report (FK from the clip's torso poses and angles).
    pub fn of(clip: &Clip, model: &NaoModel) -> QualityReport {
        let angles = clip.model_angles(model);
        let n = clip.frames.len();
        let (mut hand, mut foot) = (Vec::new(), Vec::new());
        let mut limit_violations = 0;
        let mut speed_violations = 0;
        let mut penetration: f64 = 0.0;
        let mut supported = 0usize;
        let mut outside: f64 = 0.0;
        let mut slide: f64 = 0.0;
        let mut run_start: [Option<[f64; 2]>; 2] = [None, None];
        for (k, f) in clip.frames.iter().enumerate() {
            let a = &angles[k];
            for (v, j) in a.iter().zip(&model.joints) {
                if *v < j.min - 1e-7 || *v > j.max + 1e-7 {
                    limit_violations += 1;
                }
            }
            if k > 0
                && a.iter()
                    .zip(&angles[k - 1])
                    .zip(&model.joints)
                    .any(|((v, p), j)| (v - p).abs() / clip.dt > j.max_speed * (1.0 + 1e-6))
            {
                speed_violations += 1;
            }
            let d = model.deltas(&f.torso_iso(model), a);
            let eff = crate::clip::Effectors::of(model, &d);
            if let Some(t) = &f.targets {
                let (e, t) = (eff.points(), t.points());
                hand.push((e[1] - t[1]).norm());
                hand.push((e[2] - t[2]).norm());
                foot.push((e[3] - t[3]).norm());
                foot.push((e[4] - t[4]).norm());
            }
            let soles = [
                model.side_sole_corners(&d, false),
                model.side_sole_corners(&d, true),
            ];
            let low = soles
                .iter()
                .flatten()
                .map(|p| p.z)
                .fold(f64::INFINITY, f64::min);
            penetration = penetration.max(-low);
            let contact = match f.contacts {
                Some(c) => [c.left, c.right],
                None => [0, 1].map(|s| {
                    soles[s].iter().map(|p| p.z).fold(f64::INFINITY, f64::min) < CONTACT_HEIGHT
                }),
            };
            let ankles = [eff.left_foot, eff.right_foot];
            for s in 0..2 {
                if contact[s] {
                    let p = [ankles[s][0], ankles[s][1]];
                    let st = *run_start[s].get_or_insert(p);
                    slide = slide.max(((p[0] - st[0]).powi(2) + (p[1] - st[1]).powi(2)).sqrt());
                } else {
                    run_start[s] = None;
                }
            }
            let pts: Vec<_> = (0..2)
                .filter(|&s| contact[s])
                .flat_map(|s| soles[s].iter().copied())
                .collect();
            let com = model.com(&d);
            if !pts.is_empty() {
                let inside = inside_distance(&convex_hull(&pts), [com.x, com.y]);
                if inside >= 0.0 {
                    supported += 1;
                } else if inside.is_finite() {
                    outside = outside.max(-inside);
                }
            }
        }
        let cm = |v: &[f64]| -> (Option<f64>, Option<f64>) {
            if v.is_empty() {
                (None, None)
            } else {
                (
                    Some(100.0 * v.iter().sum::<f64>() / v.len() as f64),
                    Some(100.0 * v.iter().copied().fold(0.0, f64::max)),
                )
            }
        };
        let deg: Vec<Vec<f64>> = clip.frames.iter().map(|f| f.angles_deg.clone()).collect();
        let smooth = smoothness(&deg, &clip.joints, clip.dt);
        let (hm, hx) = cm(&hand);
        let (fm, fx) = cm(&foot);
        QualityReport {
            frames: n,
            hand_error_mean_cm: hm,
            hand_error_max_cm: hx,
            foot_error_mean_cm: fm,
            foot_error_max_cm: fx,
            limit_violations,
            speed_violations,
            stance_slide_cm: 100.0 * slide,
            penetration_cm: 100.0 * penetration,
            com_support_share: if n == 0 {
                0.0
            } else {
                supported as f64 / n as f64
            },
            com_outside_max_cm: 100.0 * outside,
            smoothness: smooth,
        }
    }
}

impl fmt::Display for QualityReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let o = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.2}"));
        writeln!(f, "frames                 {}", self.frames)?;
        writeln!(
            f,
            "hand error mean/max    {} / {} cm",
            o(self.hand_error_mean_cm),
            o(self.hand_error_max_cm)
        )?;
        writeln!(
            f,
            "foot error mean/max    {} / {} cm",
            o(self.foot_error_mean_cm),
            o(self.foot_error_max_cm)
        )?;
        writeln!(f, "limit violations       {}", self.limit_violations)?;
        writeln!(f, "speed violations       {}", self.speed_violations)?;
        writeln!(f, "stance foot sliding    {:.2} cm", self.stance_slide_cm)?;
        writeln!(f, "foot penetration       {:.2} cm", self.penetration_cm)?;
        writeln!(
            f,
            "CoM over support       {:.1} % (at most {:.2} cm outside)",
            100.0 * self.com_support_share,
            self.com_outside_max_cm
        )?;
        let s = &self.smoothness;
        let worst = s
            .worst_joint
            .as_ref()
            .map_or(String::new(), |(j, c)| format!(", most on {j}: {c}"));
        writeln!(
            f,
            "chatter                {:.2} reversals/s ({} in all{worst})",
            s.reversals_per_s, s.reversals
        )?;
        let by = |j: &Option<String>| j.as_deref().map_or(String::new(), |j| format!(" ({j})"));
        writeln!(
            f,
            "peak joint speed       {:.0} deg/s{}",
            s.peak_speed_deg_s,
            by(&s.peak_speed_joint)
        )?;
        write!(
            f,
            "peak joint accel       {:.0} deg/s²{}",
            s.peak_accel_deg_s2,
            by(&s.peak_accel_joint)
        )
    }
}
