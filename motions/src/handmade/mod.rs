//! Hand-made clips in joint space from keyframes: hand wave, hands opposite, periodic squats and
//! walking in place (the four clips of the 2019 SimSpark imitation report).
//!
//! Keyframes are interpolated with a cosine ease, so speeds are zero at every keyframe. The torso
//! pose of every frame follows from a foot planted flat at its rest place on the ground. Stability by
//! construction: squats pitch both ankles until the centre of mass is over the middle of the feet;
//! walking in place first sways the body over the stance foot with equal hip and ankle rolls (both
//! feet stay flat), and only then lifts the other foot.

use nalgebra::Isometry3;

use crate::clip::{Clip, Contacts, DT, Effectors, Frame, TorsoPose};
use crate::error::MotionError;
use crate::nao::{NaoModel, torso_from_foot};

/// The hand-made clip kinds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Handmade {
    /// Right-hand wave.
    Wave,
    /// Arms swinging in opposition.
    HandsOpposite,
    /// Periodic squats.
    Squat,
    /// Walking in place.
    WalkInPlace,
}

impl Handmade {
    /// Parses `wave`, `hands-opposite`, `squat`, `walk-in-place`.
    pub fn from_name(s: &str) -> Result<Handmade, MotionError> {
        Ok(match s {
            "wave" => Handmade::Wave,
            "hands-opposite" => Handmade::HandsOpposite,
            "squat" => Handmade::Squat,
            "walk-in-place" => Handmade::WalkInPlace,
            _ => {
                return Err(MotionError::Invalid(format!(
                    "unknown clip `{s}` (wave, hands-opposite, squat, walk-in-place)"
                )));
            }
        })
    }

    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Handmade::Wave => "wave",
            Handmade::HandsOpposite => "hands-opposite",
            Handmade::Squat => "squat",
            Handmade::WalkInPlace => "walk-in-place",
        }
    }
}

/// A keyframe: time (s) and joint angles (degrees) by perceptor name; unnamed joints keep the neutral pose.
type Key = (f64, Vec<(&'static str, f64)>);

/// Neutral pose: arms down beside the body, knees slightly bent.
fn neutral() -> Vec<(&'static str, f64)> {
    let mut v = vec![
        ("raj1", -80.0),
        ("laj1", -80.0),
        ("raj2", -8.0),
        ("laj2", 8.0),
        ("raj4", 20.0),
        ("laj4", -20.0),
    ];
    v.extend(legs_bend(12.0));
    v
}

/// Hip, knee and ankle pitch that keep the foot parallel to the torso: a, −2a, a.
fn legs_bend(a: f64) -> Vec<(&'static str, f64)> {
    vec![
        ("rlj3", a),
        ("llj3", a),
        ("rlj4", -2.0 * a),
        ("llj4", -2.0 * a),
        ("rlj5", a),
        ("llj5", a),
    ]
}

fn with(base: &[(&'static str, f64)], over: &[(&'static str, f64)]) -> Vec<(&'static str, f64)> {
    let mut v = base.to_vec();
    for &(n, a) in over {
        match v.iter_mut().find(|(m, _)| *m == n) {
            Some(e) => e.1 = a,
            None => v.push((n, a)),
        }
    }
    v
}

fn keys(kind: Handmade) -> Vec<Key> {
    let n = neutral();
    match kind {
        Handmade::Wave => {
            let up = with(
                &n,
                &[
                    ("raj1", 100.0),
                    ("raj2", -30.0),
                    ("raj3", 90.0),
                    ("raj4", 30.0),
                ],
            );
            let out = with(&up, &[("raj4", 75.0)]);
            vec![
                (0.0, n.clone()),
                (1.0, up.clone()),
                (1.4, out.clone()),
                (1.8, up.clone()),
                (2.2, out),
                (2.6, up),
                (3.6, n),
            ]
        }
        Handmade::HandsOpposite => {
            let a = with(&n, &[("raj1", -20.0), ("laj1", -140.0 + 30.0)]);
            let b = with(&n, &[("raj1", -110.0), ("laj1", -20.0)]);
            vec![
                (0.0, n.clone()),
                (0.8, a.clone()),
                (1.6, b.clone()),
                (2.4, a),
                (3.2, b),
                (4.0, n),
            ]
        }
        Handmade::Squat => {
            let arms = [("raj1", 0.0), ("laj1", 0.0), ("raj4", 5.0), ("laj4", -5.0)];
            let down = with(&with(&n, &arms), &legs_bend(50.0));
            let mid = with(&n, &arms);
            vec![
                (0.0, n.clone()),
                (0.8, mid.clone()),
                (2.3, down.clone()),
                (3.8, mid.clone()),
                (5.3, down),
                (6.8, mid),
                (7.6, n),
            ]
        }
        Handmade::WalkInPlace => {
            let sway = |s: f64| vec![("rlj2", s), ("llj2", s), ("rlj6", -s), ("llj6", -s)];
            let right = with(&n, &sway(13.0));
            let left = with(&n, &sway(-13.0));
            let lift = |base: &[(&'static str, f64)], p: &'static str| {
                let j = |k: &str| -> &'static str {
                    match (p, k) {
                        ("l", "3") => "llj3",
                        ("l", "4") => "llj4",
                        ("l", "5") => "llj5",
                        ("r", "3") => "rlj3",
                        ("r", "4") => "rlj4",
                        _ => "rlj5",
                    }
                };
                with(base, &[(j("3"), 35.0), (j("4"), -70.0), (j("5"), 35.0)])
            };
            let lift_l = lift(&right, "l");
            let lift_r = lift(&left, "r");
            vec![
                (0.0, n.clone()),
                (0.6, right.clone()),
                (1.0, lift_l),
                (1.4, right),
                (2.0, n.clone()),
                (2.6, left.clone()),
                (3.0, lift_r),
                (3.4, left),
                (4.0, n),
            ]
        }
    }
}

fn angles_at(model: &NaoModel, ks: &[Key], t: f64) -> Vec<f64> {
    let vec_of = |k: &Key| {
        let mut a = vec![0.0; model.joints.len()];
        for (n, v) in &k.1 {
            if let Some(i) = model.joint_index(n) {
                a[i] = v.to_radians();
            }
        }
        a
    };
    let i = ks.iter().rposition(|k| k.0 <= t).unwrap_or(0);
    if i + 1 >= ks.len() {
        return vec_of(&ks[ks.len() - 1]);
    }
    let (a, b) = (vec_of(&ks[i]), vec_of(&ks[i + 1]));
    let u = ((t - ks[i].0) / (ks[i + 1].0 - ks[i].0)).clamp(0.0, 1.0);
    let w = 0.5 - 0.5 * (std::f64::consts::PI * u).cos();
    a.iter().zip(&b).map(|(x, y)| x + (y - x) * w).collect()
}

/// Makes a hand-made clip for a robot type's model.
pub fn make(kind: Handmade, model: &NaoModel) -> Clip {
    let ks = keys(kind);
    let dur = ks.last().map_or(0.0, |k| k.0);
    let n = (dur / DT).round() as usize + 1;
    let mut clip = Clip::new(kind.name(), Some("handmade".into()), model, true);
    let stand = Isometry3::translation(0.0, 0.0, model.stand_height);
    let (rf, lf) = (model.foot(true), model.foot(false));
    for k in 0..n {
        let mut a = angles_at(model, &ks, k as f64 * DT);
        model.clamp(&mut a);
        let right = model.joint_index("rlj3").map_or(0.0, |i| a[i]);
        let left = model.joint_index("llj3").map_or(0.0, |i| a[i]);
        // The lifted foot is the one whose hip pitch exceeds the other's; both stand otherwise.
        let (lc, rc) = (left <= right + 1e-3, right <= left + 1e-3);
        let stance_foot = if rc { rf } else { lf };
        balance_pitch(model, &mut a, stance_foot, &stand, [lc, rc]);
        let torso = torso_from_foot(model, &a, stance_foot, &stand);
        let d = model.deltas(&torso, &a);
        clip.frames.push(Frame {
            angles_deg: a.iter().map(|x| x.to_degrees()).collect(),
            torso: Some(TorsoPose::from_iso(&torso)),
            contacts: Some(Contacts {
                left: lc,
                right: rc,
            }),
            effectors: Some(Effectors::of(model, &d)),
            targets: None,
        });
    }
    clip
}

/// Pitches both ankles by one common offset until the centre of mass is over the support feet's
/// centre front to back (secant steps; the feet stay flat because both ankle axes are collinear).
fn balance_pitch(
    model: &NaoModel,
    a: &mut [f64],
    stance_foot: usize,
    stand: &Isometry3<f64>,
    contact: [bool; 2],
) {
    let (Some(r5), Some(l5)) = (model.joint_index("rlj5"), model.joint_index("llj5")) else {
        return;
    };
    let err = |a: &[f64]| {
        let torso = torso_from_foot(model, a, stance_foot, stand);
        let d = model.deltas(&torso, a);
        let com = model.com(&d);
        let pts: Vec<_> = [false, true]
            .iter()
            .zip(contact)
            .filter(|(_, c)| *c)
            .flat_map(|(r, _)| model.side_sole_corners(&d, *r))
            .collect();
        let cy = pts.iter().map(|p| p.y).sum::<f64>() / pts.len().max(1) as f64;
        com.y - cy
    };
    let mut delta = 0.0;
    for _ in 0..6 {
        let mut b = a.to_vec();
        b[r5] += delta;
        b[l5] += delta;
        let e0 = err(&b);
        if e0.abs() < 1e-4 {
            break;
        }
        b[r5] += 1e-3;
        b[l5] += 1e-3;
        let g = (err(&b) - e0) / 1e-3;
        if g.abs() < 1e-9 {
            break;
        }
        delta -= e0 / g;
    }
    a[r5] = (a[r5] + delta).clamp(model.joints[r5].min, model.joints[r5].max);
    a[l5] = (a[l5] + delta).clamp(model.joints[l5].min, model.joints[l5].max);
}
