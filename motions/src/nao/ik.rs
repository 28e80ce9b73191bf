//! Damped-least-squares inverse kinematics directly over the Nao's hinge axes.
//!
//! Each chain (an arm, a leg, the head) is solved on its own: the tasks are weighted point targets
//! and at most one body orientation target. One iteration solves
//! `(JᵀWJ + λ²I) Δθ = JᵀW e` (at most 6 × 6, fixed-size) with the joints a full step would push
//! past a limit held at it (an active set), so the result never leaves the limits and the other
//! joints make up for the held ones. An optional posture task pulls towards given angles.

use nalgebra::{Isometry3, Point3, SMatrix, SVector, UnitQuaternion, Vector3};

use super::{NaoModel, Site, hinge};

/// A point of a body that should reach a world target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointTask {
    /// The point.
    pub site: Site,
    /// World target.
    pub target: Point3<f64>,
    /// Weight (1 = main task).
    pub weight: f64,
}

/// A body whose delta rotation should reach a world target rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientTask {
    /// Body index.
    pub body: usize,
    /// Target delta rotation (`world = delta · rest`).
    pub target: UnitQuaternion<f64>,
    /// Weight per radian relative to a point task's weight per metre.
    pub weight: f64,
}

/// Solver settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkSolver {
    /// Maximum iterations per solve.
    pub iterations: usize,
    /// Damping λ (metres).
    pub damping: f64,
    /// Stop when the weighted squared error falls below this.
    pub tolerance: f64,
}

impl Default for IkSolver {
    fn default() -> Self {
        IkSolver {
            iterations: 30,
            damping: 0.004,
            tolerance: 1e-10,
        }
    }
}

const MAX_CHAIN: usize = 6;
/// Largest turn of one joint in one iteration (rad).
const MAX_STEP: f64 = 0.5;

impl IkSolver {
    /// Solves one chain in place within the joint limits; returns the final weighted squared error.
    ///
    /// `chain` lists joint indices from the torso outwards (at most 6); every task body must lie on
    /// the chain (or be the torso).
    pub fn solve(
        &self,
        model: &NaoModel,
        torso: &Isometry3<f64>,
        angles: &mut [f64],
        chain: &[usize],
        points: &[PointTask],
        orient: Option<&OrientTask>,
    ) -> f64 {
        self.solve_near(model, torso, angles, chain, points, orient, None, None)
    }

    /// Like [`IkSolver::solve`], with each chain joint `j` also kept inside `bounds[j]` (radians,
    /// indexed like `angles`; intersected with the joint limits), and with a posture task
    /// `near = (angles, weight)`: the chain's joints are also pulled towards those angles with
    /// `weight` per rad² (a point task's weight is per m²).
    ///
    /// Retargeting passes the previous frame's angles with a small weight: where the targets fix
    /// the pose it changes nothing, but where they leave freedom (an elbow's swivel, a straight
    /// arm's yaw, the redundancy of the legs) the pose stays where it was instead of following
    /// the solver's path from the warm start, so the answer moves continuously with the targets.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_near(
        &self,
        model: &NaoModel,
        torso: &Isometry3<f64>,
        angles: &mut [f64],
        chain: &[usize],
        points: &[PointTask],
        orient: Option<&OrientTask>,
        bounds: Option<&[(f64, f64)]>,
        near: Option<(&[f64], f64)>,
    ) -> f64 {
        let n = chain.len().min(MAX_CHAIN);
        let chain = &chain[..n];
        // Chain position of each task's body (None = torso).
        let level = |body: usize| chain.iter().rposition(|&k| model.joints[k].child == body);
        let point_levels: Vec<Option<usize>> = points.iter().map(|t| level(t.site.body)).collect();
        let orient_level = orient.map(|o| level(o.body));
        let mut err = f64::INFINITY;
        let mut d = [Isometry3::identity(); MAX_CHAIN];
        for _ in 0..self.iterations {
            let mut acc = *torso;
            for (i, &k) in chain.iter().enumerate() {
                acc *= hinge(&model.joints[k], angles[k]);
                d[i] = acc;
            }
            let frame = |lvl: Option<usize>| lvl.map_or(*torso, |i| d[i]);
            let parent_frame = |i: usize| if i == 0 { *torso } else { d[i - 1] };
            let mut a = SMatrix::<f64, MAX_CHAIN, MAX_CHAIN>::zeros();
            let mut b = SVector::<f64, MAX_CHAIN>::zeros();
            let mut e2 = 0.0;
            for (t, lvl) in points.iter().zip(&point_levels) {
                let p = frame(*lvl) * t.site.rest;
                let e = t.target - p;
                e2 += t.weight * e.norm_squared();
                let mut cols = [Vector3::zeros(); MAX_CHAIN];
                for (i, &k) in chain.iter().enumerate() {
                    if lvl.is_some_and(|l| i <= l) {
                        let pf = parent_frame(i);
                        let ax = pf.rotation * model.joints[k].axis.into_inner();
                        let an = pf * model.joints[k].anchor;
                        cols[i] = ax.cross(&(p - an));
                    }
                }
                accumulate(&mut a, &mut b, &cols, &e, t.weight, n);
            }
            if let (Some(o), Some(lvl)) = (orient, orient_level) {
                let cur = frame(lvl).rotation;
                let e = (o.target * cur.inverse()).scaled_axis();
                e2 += o.weight * e.norm_squared();
                let mut cols = [Vector3::zeros(); MAX_CHAIN];
                for (i, &k) in chain.iter().enumerate() {
                    if lvl.is_some_and(|l| i <= l) {
                        cols[i] = parent_frame(i).rotation * model.joints[k].axis.into_inner();
                    }
                }
                accumulate(&mut a, &mut b, &cols, &e, o.weight, n);
            }
            if let Some((q, w)) = near {
                for (i, &k) in chain.iter().enumerate() {
                    let d = q.get(k).copied().unwrap_or(angles[k]) - angles[k];
                    e2 += w * d * d;
                    a[(i, i)] += w;
                    b[i] += w * d;
                }
            }
            err = e2;
            if e2 < self.tolerance {
                break;
            }
            let l2 = self.damping * self.damping;
            for i in 0..MAX_CHAIN {
                a[(i, i)] += if i < n { l2 } else { 1.0 };
            }
            let limits: Vec<(f64, f64)> = chain
                .iter()
                .map(|&k| window(&model.joints[k], bounds.and_then(|b| b.get(k))))
                .collect();
            let Some(step) = held_step(&a, &b, &angles_of(angles, chain), &limits) else {
                break;
            };
            // Cap a single step so a far target does not flip the chain through a singularity,
            // scaling the whole step so it keeps its direction.
            let largest = (0..n).map(|i| step[i].abs()).fold(0.0, f64::max);
            let scale = MAX_STEP / largest.max(MAX_STEP);
            for (i, &k) in chain.iter().enumerate() {
                let (lo, hi) = limits[i];
                angles[k] = (angles[k] + step[i] * scale).clamp(lo, hi);
            }
        }
        err
    }
}

/// World position of a site on a chain (joints from the torso outwards) under `torso`.
pub fn chain_site(
    model: &NaoModel,
    torso: &Isometry3<f64>,
    angles: &[f64],
    chain: &[usize],
    site: Site,
) -> Point3<f64> {
    let mut acc = *torso;
    for &k in chain {
        acc *= hinge(&model.joints[k], angles[k]);
        if model.joints[k].child == site.body {
            return acc * site.rest;
        }
    }
    if site.body == 0 {
        *torso * site.rest
    } else {
        acc * site.rest
    }
}

/// A joint's limits intersected with an optional window (an empty intersection keeps the limits).
pub fn window(j: &super::NaoJoint, b: Option<&(f64, f64)>) -> (f64, f64) {
    match b {
        Some(&(lo, hi)) if lo.max(j.min) <= hi.min(j.max) => (lo.max(j.min), hi.min(j.max)),
        _ => (j.min, j.max),
    }
}

fn angles_of(angles: &[f64], chain: &[usize]) -> [f64; MAX_CHAIN] {
    let mut out = [0.0; MAX_CHAIN];
    for (o, &k) in out.iter_mut().zip(chain) {
        *o = angles[k];
    }
    out
}

/// The damped step `a·step = b` with the joints a full step would push past a limit held at that
/// limit (an active set, at most four passes): the other joints then make up for them. Clamping
/// a full step instead leaves the solve where the clamped joint's share of the step is missing, a
/// few millimetres off a target it could reach (measured: an idle arm hanging with its elbow yaw
/// at the 120° stop, the restarts then taking turns with the warm start frame by frame).
fn held_step(
    a: &SMatrix<f64, MAX_CHAIN, MAX_CHAIN>,
    b: &SVector<f64, MAX_CHAIN>,
    q: &[f64; MAX_CHAIN],
    limits: &[(f64, f64)],
) -> Option<SVector<f64, MAX_CHAIN>> {
    let mut held: [Option<f64>; MAX_CHAIN] = [None; MAX_CHAIN];
    let mut step = SVector::<f64, MAX_CHAIN>::zeros();
    for _pass in 0..4 {
        let (mut m, mut r) = (*a, *b);
        for (i, h) in held.iter().enumerate() {
            let Some(fixed) = *h else { continue };
            for k in 0..MAX_CHAIN {
                r[k] -= m[(k, i)] * fixed;
                m[(i, k)] = 0.0;
                m[(k, i)] = 0.0;
            }
            m[(i, i)] = 1.0;
            r[i] = fixed;
        }
        step = m.cholesky()?.solve(&r);
        let mut more = false;
        for (i, &(lo, hi)) in limits.iter().enumerate() {
            let next = q[i] + step[i];
            if held[i].is_none() && (next > hi + 1e-12 || next < lo - 1e-12) {
                held[i] = Some(next.clamp(lo, hi) - q[i]);
                more = true;
            }
        }
        if !more {
            break;
        }
    }
    Some(step)
}

fn accumulate(
    a: &mut SMatrix<f64, MAX_CHAIN, MAX_CHAIN>,
    b: &mut SVector<f64, MAX_CHAIN>,
    cols: &[Vector3<f64>; MAX_CHAIN],
    e: &Vector3<f64>,
    w: f64,
    n: usize,
) {
    for i in 0..n {
        b[i] += w * cols[i].dot(e);
        for k in 0..n {
            a[(i, k)] += w * cols[i].dot(&cols[k]);
        }
    }
}
