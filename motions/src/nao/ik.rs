//! Damped-least-squares inverse kinematics directly over the Nao's hinge axes.
//!
//! Each chain (an arm, a leg, the head) is solved on its own: the tasks are weighted point targets
//! and at most one body orientation target. One iteration solves
//! `(JᵀWJ + λ²I) Δθ = JᵀW e` (at most 6 × 6, fixed-size, no allocation) and clamps the angles into the
//! joint limits, so the result never leaves them.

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
        self.solve_within(model, torso, angles, chain, points, orient, None)
    }

    /// Like [`IkSolver::solve`], with each chain joint `j` also kept inside `bounds[j]` (radians,
    /// indexed like `angles`; intersected with the joint limits).
    ///
    /// Retargeting passes the previous frame's angles ± the motor's speed limit × 0.02 s, so the
    /// solve itself respects the speed limit: capping afterwards would move planted feet and leave
    /// hands lagging behind targets the window could have tracked.
    #[allow(clippy::too_many_arguments)]
    pub fn solve_within(
        &self,
        model: &NaoModel,
        torso: &Isometry3<f64>,
        angles: &mut [f64],
        chain: &[usize],
        points: &[PointTask],
        orient: Option<&OrientTask>,
        bounds: Option<&[(f64, f64)]>,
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
            err = e2;
            if e2 < self.tolerance {
                break;
            }
            let l2 = self.damping * self.damping;
            for i in 0..MAX_CHAIN {
                a[(i, i)] += if i < n { l2 } else { 1.0 };
            }
            let Some(ch) = a.cholesky() else { break };
            let step = ch.solve(&b);
            for (i, &k) in chain.iter().enumerate() {
                let j = &model.joints[k];
                // Cap a single step so a far target does not flip the chain through a singularity.
                let s = step[i].clamp(-0.5, 0.5);
                let (lo, hi) = window(j, bounds.and_then(|b| b.get(k)));
                angles[k] = (angles[k] + s).clamp(lo, hi);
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
