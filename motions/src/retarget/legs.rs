//! Leg solving with the stance feet as hard constraints, balancing through the torso, and swing
//! feet kept above the ground.
//!
//! Measured before: idle slid 4.8 cm although both feet stand all clip long. The source turns its
//! torso further than the Nao's one-sided hip yaw-pitch hinges (`lj1`, 0…−90° or 0…+90° per side) let
//! the legs follow, so the leg IK ended with a planted foot dragged along. A foot that stands is a
//! constraint, the torso target only a wish: after the legs are solved, the whole robot is moved
//! rigidly so the stance foot sits exactly where it was planted (both feet standing: halfway for
//! each, then the legs are solved again), and the centre of mass is balanced by shifting the torso,
//! never the feet.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::balance::Support;
use crate::nao::{IkSolver, LimbSites, NaoModel, OrientTask, PointTask};
use crate::quality::support::{convex_hull, inside_or_project};

/// Targets of one leg in one frame (world).
#[derive(Debug, Clone, Copy)]
pub(super) struct LegTargets {
    /// Knee.
    pub knee: Point3<f64>,
    /// Ankle (see `LimbSites::end`).
    pub ankle: Point3<f64>,
    /// Foot delta rotation.
    pub foot: UnitQuaternion<f64>,
    /// How much the foot is planted: 1 in a stance, blending to 0 before and after, 0 in the
    /// middle of a swing (the weight of its orientation goes with it).
    pub flat: f64,
}

/// Frames over which a planted foot's target blends in from and out to the source's.
pub(super) const BLEND: usize = 4;

/// Where a frame's centre of mass must be.
#[derive(Debug, Clone, Copy)]
pub(super) enum Balance<'a> {
    /// Over these support polygons (none: anywhere).
    Over(&'a [Option<Support>; 2]),
    /// At this point (xy): a walk's planned CoM.
    At([f64; 2]),
}

const NO_SUPPORT: [Option<Support>; 2] = [None, None];

/// Stance foot error (m) under which no rigid correction is made.
const PLANT_TOLERANCE: f64 = 5e-4;
/// Solve / correct rounds per frame.
const ROUNDS: usize = 6;
/// Weight per rad² of a stance foot's orientation (it is planted flat).
const STANCE_FLAT: f64 = 0.05;
/// Weight per rad² of a swing foot's orientation in the middle of a swing, blending to
/// [`STANCE_FLAT`] over the frames a plant blends in and out. The source's foot often points
/// where the Nao's ankle cannot turn it (a heel kicked up behind in 08_08's swing): at 0.01, and
/// still at 0.001, the swing leg took a hip-yaw-and-ankle-roll excursion to point it (53° of hip
/// yaw in 8 frames, faster than the motors, so the speed cap turned it into reversals).
const SWING_FLAT: f64 = 1e-5;

/// The legs of one model.
pub(super) struct LegSolver<'a> {
    /// Model.
    pub model: &'a NaoModel,
    /// IK settings.
    pub ik: &'a IkSolver,
    /// Leg chains (left, right), hip outwards, without toes.
    pub chains: [Vec<usize>; 2],
    /// Leg sites (left, right).
    pub sites: [LimbSites; 2],
    /// Inner margin of the support polygon (m).
    pub margin: f64,
}

impl LegSolver<'_> {
    /// Solves both legs for one frame, moving `torso` (starting at its target) as the stance feet and
    /// balance require. The last step is always a leg solve, so the legs match the final torso.
    /// `balance` says where the centre of mass must be; the torso is shifted until it is there.
    pub(super) fn solve(
        &self,
        angles: &mut [f64],
        torso: &mut Isometry3<f64>,
        t: &[LegTargets; 2],
        stance: [bool; 2],
        balance: Balance<'_>,
        near: Option<(&[f64], f64)>,
    ) {
        let (support, com_target) = match balance {
            Balance::Over(s) => (s, None),
            Balance::At(c) => (&NO_SUPPORT, Some(c)),
        };
        let m = self.model;
        let torso0 = torso.translation.vector;
        let feet = [m.foot(false), m.foot(true)];
        let plant: [Isometry3<f64>; 2] = [0, 1].map(|s| foot_delta(&self.sites[s], &t[s]));
        for round in 0..ROUNDS {
            for s in 0..2 {
                let tasks = [
                    PointTask {
                        site: self.sites[s].end,
                        target: t[s].ankle,
                        weight: 1.0,
                    },
                    PointTask {
                        site: self.sites[s].middle,
                        target: t[s].knee + (torso.translation.vector - torso0),
                        weight: 0.02,
                    },
                ];
                let or = OrientTask {
                    body: feet[s],
                    target: t[s].foot,
                    weight: if stance[s] {
                        STANCE_FLAT
                    } else {
                        SWING_FLAT + (STANCE_FLAT - SWING_FLAT) * t[s].flat
                    },
                };
                self.ik.solve_near(
                    m,
                    torso,
                    angles,
                    &self.chains[s],
                    &tasks,
                    Some(&or),
                    None,
                    near,
                );
            }
            if round + 1 == ROUNDS {
                break;
            }
            let d = m.deltas(torso, angles);
            // Rigid corrections that would put each stance foot exactly on its plant.
            let fix: Vec<Isometry3<f64>> = (0..2)
                .filter(|&s| stance[s])
                .filter(|&s| (m.site(&d, self.sites[s].end) - t[s].ankle).norm() > PLANT_TOLERANCE)
                .map(|s| plant[s] * d[feet[s]].inverse())
                .collect();
            let both = stance[0] && stance[1];
            let mut moved = false;
            if let Some(c) = match fix.as_slice() {
                [c] if !both => Some(*c),
                // One foot standing well and one not: meet halfway, the next solve closes the gap.
                [c] => Some(halfway(&Isometry3::identity(), c)),
                [a, b] => Some(halfway(a, b)),
                _ => None,
            } {
                *torso = c * *torso;
                moved = true;
            }
            if let Some(target) = com_target {
                let com = m.com(&m.deltas(torso, angles));
                let off = [target[0] - com.x, target[1] - com.y];
                if off[0].hypot(off[1]) > PLANT_TOLERANCE {
                    // As for the support polygon: the feet stay, the torso carries the CoM.
                    torso.translation.vector.x += off[0];
                    torso.translation.vector.y += off[1];
                    moved = true;
                }
            } else if support.iter().any(Option::is_some) {
                let d = m.deltas(torso, angles);
                let sides = [
                    m.side_sole_corners(&d, false),
                    m.side_sole_corners(&d, true),
                ];
                for sup in support.iter().flatten() {
                    let com = m.com(&m.deltas(torso, angles));
                    let soles: Vec<Point3<f64>> = (0..2)
                        .filter(|&s| sup.feet[s])
                        .flat_map(|s| sides[s].iter().copied())
                        .collect();
                    let hull = convex_hull(&soles);
                    let margin = self.margin - sup.slack;
                    if let Some(p) = inside_or_project(&hull, [com.x, com.y], margin) {
                        // The feet stay where they are: only the torso (and with it the CoM) moves.
                        torso.translation.vector.x += p[0] - com.x;
                        torso.translation.vector.y += p[1] - com.y;
                        moved = true;
                    }
                }
            }
            if !moved {
                break;
            }
        }
    }
}

/// The foot body delta that puts the ankle site at the target with the target rotation.
fn foot_delta(leg: &LimbSites, t: &LegTargets) -> Isometry3<f64> {
    let at = t.foot * leg.end.rest;
    Isometry3::from_parts(Translation3::from(t.ankle - at), t.foot)
}

/// The rigid motion halfway between two.
fn halfway(a: &Isometry3<f64>, b: &Isometry3<f64>) -> Isometry3<f64> {
    let r = a
        .rotation
        .try_slerp(&b.rotation, 0.5, 1e-9)
        .unwrap_or(a.rotation);
    let p = (a.translation.vector + b.translation.vector) * 0.5;
    Isometry3::from_parts(Translation3::from(p), r)
}

/// Sole corners of one foot relative to its ankle site at rest: with a foot rotation `q` the lowest
/// corner lies `min (q·c).z` below the ankle, so a swing-foot ankle target at least that high keeps
/// the sole above the ground.
pub(super) fn sole_offsets(model: &NaoModel, leg: &LimbSites, right: bool) -> Vec<Vector3<f64>> {
    let zero = vec![0.0; model.joints.len()];
    let d = model.deltas(&Isometry3::identity(), &zero);
    let ankle = model.site(&d, leg.end);
    model
        .side_sole_corners(&d, right)
        .iter()
        .map(|c| c - ankle)
        .collect()
}

/// Height (m, ≥ 0) the ankle must have for no corner of [`sole_offsets`] under `q` to be below 0.
pub(super) fn ankle_clearance(offsets: &[Vector3<f64>], q: &UnitQuaternion<f64>) -> f64 {
    -offsets.iter().map(|c| (q * c).z).fold(0.0, f64::min)
}

/// Lowers the torso (and the knee targets with it) where a leg would have to stretch beyond 97 %
/// of its length, smoothly over neighbouring frames.
pub(super) fn lower_torso(
    torso_pos: &mut [Point3<f64>],
    leg_t: &mut [[LegTargets; 2]],
    torso_rot: &[UnitQuaternion<f64>],
    legs: &[LimbSites; 2],
    leg_len: &[f64; 2],
) {
    let drop: Vec<f64> = torso_pos
        .iter()
        .zip(torso_rot)
        .zip(leg_t.iter())
        .map(|((p, r), t)| {
            let torso = Isometry3::from_parts(Translation3::from(p.coords), *r);
            (0..2)
                .map(|s| ((torso * legs[s].root.rest) - t[s].ankle).norm() - 0.97 * leg_len[s])
                .fold(0.0, f64::max)
        })
        .collect();
    let drop = moving(&moving(&drop, 8, f64::max), 8, |a, b| a + b);
    for ((p, t), d) in torso_pos.iter_mut().zip(leg_t.iter_mut()).zip(drop) {
        p.z -= d;
        for side in t.iter_mut() {
            side.knee.z -= d;
        }
    }
}

/// Moves the plant of side `s`'s stance run `start..end` by `off`, blending back out after the run
/// the way planting blended in (the foot then leaves from where it stood).
pub(super) fn replant(
    leg_t: &mut [[LegTargets; 2]],
    s: usize,
    start: usize,
    end: usize,
    off: Vector3<f64>,
) {
    let stop = (end + BLEND).min(leg_t.len());
    for (j, t) in leg_t.iter_mut().enumerate().take(stop).skip(start) {
        let w = if j < end {
            1.0
        } else {
            1.0 - (j + 1 - end) as f64 / (BLEND + 1) as f64
        };
        t[s].ankle += off * w;
    }
}

/// Centred moving window fold (`f` = max or sum; a sum is turned into a mean).
fn moving(v: &[f64], half: usize, f: fn(f64, f64) -> f64) -> Vec<f64> {
    let n = v.len();
    let is_sum = f(1.0, 1.0) == 2.0;
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(half), (k + half + 1).min(n));
            let init = if is_sum { 0.0 } else { f64::NEG_INFINITY };
            let r = v[a..b].iter().copied().fold(init, f);
            if is_sum { r / (b - a) as f64 } else { r }
        })
        .collect()
}

/// Holds side `s`'s foot flat in every frame, turning its heading during each swing from the plant
/// it left to the plant it lands on. Turning it to the source's heading instead sent the swing
/// hip's yaw-pitch joint on excursions at the motor limit and straight back (02_01: 17° in 3
/// frames, 2 reversals per second).
pub(super) fn flat_swing(leg_t: &mut [[LegTargets; 2]], s: usize, stance: &[bool]) {
    let n = leg_t.len().min(stance.len());
    let yaw = |t: &LegTargets| {
        let f = t.foot * Vector3::y();
        f64::atan2(-f.x, f.y)
    };
    let own: Vec<f64> = leg_t.iter().map(|t| yaw(&t[s])).collect();
    let mut k = 0;
    while k < n {
        let e = (k..n).find(|&j| stance[j] != stance[k]).unwrap_or(n);
        if !stance[k] {
            let from = if k > 0 { own[k - 1] } else { own[k] };
            let to = if e < n { own[e] } else { own[n - 1] };
            // Shortest way round.
            let turn = (to - from + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            for (j, t) in leg_t.iter_mut().enumerate().take(e).skip(k) {
                let w = (j + 1 - k) as f64 / (e - k + 1) as f64;
                t[s].foot = foot_rot(from + turn * w, 0.0);
            }
        } else {
            for (t, y) in leg_t[k..e].iter_mut().zip(&own[k..e]) {
                t[s].foot = foot_rot(*y, 0.0);
            }
        }
        for t in &mut leg_t[k..e] {
            t[s].flat = 1.0;
        }
        k = e;
    }
}

/// A foot rotation: yaw about z (0 = +y forward), then pitch about x (toes up > 0).
pub(super) fn foot_rot(yaw: f64, pitch: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), pitch)
}
