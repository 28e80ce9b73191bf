//! Arm solving: damped least squares warm-started from the previous frame, with closed-form
//! restarts where the warm start is stuck, all pulled towards the previous frame's pose.
//!
//! The Nao's arms are four hinges with one-sided elbows and a shoulder roll that stops just past
//! the body's side, so a warm-started DLS often ends pressed against a stop centimetres from a hand
//! target it could reach (measured before this solver: idle 3.6 cm, 08_08 walk 7.2 cm mean, with
//! every target reachable from some start). Where the warm start misses, the arm is re-seeded in
//! closed form from the elbow and hand targets, and from elbows turned about the shoulder-hand axis
//! (for a source elbow the Nao's yaw stops cannot copy while the hand alone is reachable); the
//! candidate with the lowest cost (the hand's and elbow's misses and the price of leaving the
//! previous pose, what the solves minimise) is kept, so the arm changes branch only where that
//! reaches much better.

use nalgebra::{Isometry3, Point3, Rotation3, Vector3};

use crate::nao::{IkSolver, LimbSites, NaoModel, PointTask, chain_site, window};

/// Hand error (m) above which the warm-started solve is retried from closed-form seeds.
const RETRY_ABOVE: f64 = 0.003;
/// Weight of the source's elbow position (the hand's is 1).
const ELBOW_WEIGHT: f64 = 0.2;

/// Solver of one arm.
pub(super) struct ArmSolver {
    chain: Vec<usize>,
    sites: LimbSites,
    /// Whether the hinges have the Nao's axes, which the closed-form seed assumes.
    standard: bool,
    /// Shoulder to elbow (m).
    upper: f64,
    /// Elbow to hand tip (m).
    lower: f64,
}

impl ArmSolver {
    /// An arm chain (`laj`/`raj` joints from the shoulder outwards) and its sites.
    pub(super) fn new(chain: Vec<usize>, sites: LimbSites, model: &NaoModel) -> ArmSolver {
        let axes = [Vector3::x(), Vector3::z(), Vector3::y(), Vector3::z()];
        let standard = chain.len() == 4
            && chain
                .iter()
                .zip(&axes)
                .all(|(&j, a)| model.joints[j].axis.dot(a).abs() > 0.999);
        let zero = vec![0.0; model.joints.len()];
        let d = model.deltas(&Isometry3::identity(), &zero);
        let (root, mid, end) = (
            model.site(&d, sites.root),
            model.site(&d, sites.middle),
            model.site(&d, sites.end),
        );
        ArmSolver {
            chain,
            sites,
            standard,
            upper: (mid - root).norm(),
            lower: (end - mid).norm(),
        }
    }

    /// Longest shoulder-to-hand distance (straight elbow) and shortest (elbow at its stop), m.
    pub(super) fn reach_band(&self, model: &NaoModel) -> (f64, f64) {
        let id = Isometry3::identity();
        let mut a = vec![0.0; model.joints.len()];
        let root = self.sites.root.rest;
        let far = (chain_site(model, &id, &a, &self.chain, self.sites.end) - root).norm();
        if let Some(&e) = self.chain.last() {
            let j = &model.joints[e];
            a[e] = if j.max.abs() > j.min.abs() {
                j.max
            } else {
                j.min
            };
        }
        let near = (chain_site(model, &id, &a, &self.chain, self.sites.end) - root).norm();
        (near.min(far), far)
    }

    /// Solves the arm in place towards hand and elbow targets (torso frame), pulled towards the
    /// previous frame's pose `near` (see [`IkSolver::solve_near`]); returns the hand error (m).
    pub(super) fn solve(
        &self,
        model: &NaoModel,
        ik: &IkSolver,
        angles: &mut [f64],
        hand: Point3<f64>,
        elbow: Point3<f64>,
        near: Option<(&[f64], f64)>,
    ) -> f64 {
        let id = Isometry3::identity();
        let tasks = [
            PointTask {
                site: self.sites.end,
                target: hand,
                weight: 1.0,
            },
            PointTask {
                site: self.sites.middle,
                target: elbow,
                weight: ELBOW_WEIGHT,
            },
        ];
        let site = |a: &[f64], at| chain_site(model, &id, a, &self.chain, at);
        let err = |a: &[f64]| (site(a, self.sites.end) - hand).norm();
        // A candidate's cost is what the solves minimise: the hand's and the elbow's squared
        // misses and the posture task's price of leaving the previous pose. Choosing restarts by
        // the hand alone while the solves also weighed the elbow made the two disagree, and the
        // arm took turns between an elbow-true and a hand-true branch frame by frame (squats:
        // raj1 40 reversals).
        let cost = |a: &[f64]| {
            let e = err(a);
            let el = (site(a, self.sites.middle) - elbow).norm();
            let moved = near.map_or(0.0, |(q, w)| {
                w * self
                    .chain
                    .iter()
                    .map(|&k| (a[k] - q.get(k).copied().unwrap_or(a[k])).powi(2))
                    .sum::<f64>()
            });
            e * e + ELBOW_WEIGHT * el * el + moved
        };
        let mut best = angles.to_vec();
        ik.solve_near(model, &id, &mut best, &self.chain, &tasks, None, None, near);
        let mut best_err = err(&best);
        if best_err <= RETRY_ABOVE || !self.standard {
            angles.copy_from_slice(&best);
            return best_err;
        }
        let mut best_cost = cost(&best);
        let mut trial = angles.to_vec();
        for e in self.swivel_elbows(hand, elbow) {
            trial.copy_from_slice(angles);
            self.seed(model, &mut trial, hand, e);
            // Onto the branch of the swivelled elbow, then the same objective as the warm start.
            let towards = [
                tasks[0],
                PointTask {
                    target: e,
                    weight: 0.05,
                    ..tasks[1]
                },
            ];
            ik.solve_near(
                model,
                &id,
                &mut trial,
                &self.chain,
                &towards,
                None,
                None,
                near,
            );
            ik.solve_near(
                model,
                &id,
                &mut trial,
                &self.chain,
                &tasks,
                None,
                None,
                near,
            );
            let c = cost(&trial);
            if c < best_cost {
                best_err = err(&trial);
                best_cost = c;
                best.copy_from_slice(&trial);
            }
            if best_err <= RETRY_ABOVE {
                break;
            }
        }
        angles.copy_from_slice(&best);
        best_err
    }

    /// Elbow positions for a hand target: the source's elbow first, then turned about the
    /// shoulder-hand axis in 45° steps (the elbow circle of a two-segment arm).
    fn swivel_elbows(&self, hand: Point3<f64>, elbow: Point3<f64>) -> Vec<Point3<f64>> {
        let s = self.sites.root.rest;
        let (l1, l2) = (self.upper, self.lower);
        let Some(n) = (hand - s).try_normalize(1e-9) else {
            return vec![elbow];
        };
        let d = (hand - s)
            .norm()
            .clamp((l1 - l2).abs() + 1e-6, l1 + l2 - 1e-6);
        let a = (d * d + l1 * l1 - l2 * l2) / (2.0 * d);
        let r = (l1 * l1 - a * a).max(0.0).sqrt();
        let c = s + n * a;
        let off = elbow - c;
        let u = (off - n * n.dot(&off))
            .try_normalize(1e-9)
            .or_else(|| n.cross(&Vector3::z()).try_normalize(1e-9))
            .unwrap_or_else(Vector3::x);
        let v = n.cross(&u);
        let mut out = vec![elbow];
        for k in 0..8 {
            let phi = k as f64 * std::f64::consts::FRAC_PI_4;
            out.push(c + (u * phi.cos() + v * phi.sin()) * r);
        }
        out
    }

    /// Closed-form seed from the target directions, for the Nao's axes (pitch x and roll z at the
    /// shoulder, yaw along the upper arm and elbow z at the elbow), ignoring the small offsets the
    /// DLS refines. Where a hinge is undetermined (upper arm straight sideways, elbow straight) the
    /// current angle is kept, which keeps the seed continuous.
    fn seed(&self, model: &NaoModel, angles: &mut [f64], hand: Point3<f64>, elbow: Point3<f64>) {
        let [j1, j2, j3, j4] = [self.chain[0], self.chain[1], self.chain[2], self.chain[3]];
        let clamp = |j: usize, v: f64| {
            let (lo, hi) = window(&model.joints[j], None);
            v.clamp(lo, hi)
        };
        let Some(d) = (elbow - self.sites.root.rest).try_normalize(1e-9) else {
            return;
        };
        // d = Rx(a1)·Rz(a2)·y = (−sin a2, cos a2·cos a1, cos a2·sin a1).
        angles[j2] = clamp(j2, -d.x.clamp(-1.0, 1.0).asin());
        if d.y.hypot(d.z) > 0.15 {
            angles[j1] = clamp(j1, d.z.atan2(d.y));
        }
        let upper = Rotation3::from_axis_angle(&Vector3::x_axis(), angles[j1])
            * Rotation3::from_axis_angle(&Vector3::z_axis(), angles[j2]);
        let Some(f) = (hand - elbow).try_normalize(1e-9) else {
            return;
        };
        // In the upper arm's frame f = Ry(a3)·Rz(a4)·y = (−sin a4·cos a3, cos a4, sin a4·sin a3).
        let f = upper.inverse() * f;
        let bend = f.y.clamp(-1.0, 1.0).acos();
        let j = &model.joints[j4];
        let sign = if j.max > -j.min { 1.0 } else { -1.0 };
        angles[j4] = clamp(j4, sign * bend);
        if bend > 0.15 {
            angles[j3] = clamp(j3, (sign * f.z).atan2(-sign * f.x));
        }
    }
}
