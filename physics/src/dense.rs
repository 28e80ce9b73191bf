//! The constraint solve as ODE's `dWorldStep` writes it, with dense matrices: `A = J M⁻¹ Jᵀ +
//! cfm/h`, `b = c/h − J (v/h + M⁻¹ f)`, and `A λ = b + w` with the boxed complementarity
//! conditions. The reference the tree solver is checked against in tests, and its fallback
//! should a pivot block lose definiteness to rounding. Its cost grows with the cube of the
//! island's row count.

use super::body::Body;
use super::linalg::{cholesky, cholesky_solve};
use super::rows::{RowSet, Status, dot6};
use super::tree::IslandView;

/// Reusable buffers for [`DenseSolver`].
#[derive(Debug, Default)]
pub(crate) struct DenseSolver {
    rows: Vec<usize>,
    /// Island-local bodies of each row (first, second).
    row_bodies: Vec<(Option<usize>, Option<usize>)>,
    /// `M⁻¹ Jᵀ` per row, for its first and second body.
    minv_jt: Vec<([f64; 6], [f64; 6])>,
    a: Vec<f64>,
    b: Vec<f64>,
    /// Per island body: `v/h + M⁻¹ f` (linear, angular).
    free_vel: Vec<[f64; 6]>,
    /// Per island body: inverse inertia, world frame.
    inv_i: Vec<nalgebra::Matrix3<f64>>,
    inv_m: Vec<f64>,
    /// Scratch for the free subsystem.
    sub: Vec<f64>,
    sub_rhs: Vec<f64>,
    free_idx: Vec<usize>,
}

impl DenseSolver {
    /// Builds `A` and `b` for the island.
    pub(crate) fn build(&mut self, island: &IslandView<'_>, bodies: &[Body], set: &RowSet, h: f64) {
        self.rows.clear();
        self.row_bodies.clear();
        for &ci in island.constraints {
            let c = &set.constraints[ci];
            let l = (island.local_of(Some(c.b1)), island.local_of(c.b2));
            for r in c.first..c.first + c.len {
                self.rows.push(r);
                self.row_bodies.push(l);
            }
        }
        self.inv_i.clear();
        self.inv_m.clear();
        self.free_vel.clear();
        for &b in island.bodies {
            let body = &bodies[b];
            let ii = body.world_inv_inertia();
            let lin = body.lin_vel / h + body.force * body.inv_mass;
            let ang = body.ang_vel / h + ii * body.torque;
            self.free_vel
                .push([lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]);
            self.inv_i.push(ii);
            self.inv_m.push(body.inv_mass);
        }
        let minv = |s: &Self, l: usize, j: &[f64; 6]| -> [f64; 6] {
            let a = s.inv_i[l] * nalgebra::Vector3::new(j[3], j[4], j[5]);
            let m = s.inv_m[l];
            [j[0] * m, j[1] * m, j[2] * m, a.x, a.y, a.z]
        };
        self.minv_jt.clear();
        for (k, &r) in self.rows.iter().enumerate() {
            let row = &set.rows[r];
            let (l1, l2) = self.row_bodies[k];
            let a = l1.map(|l| minv(self, l, &row.j1)).unwrap_or([0.0; 6]);
            let b = l2.map(|l| minv(self, l, &row.j2)).unwrap_or([0.0; 6]);
            self.minv_jt.push((a, b));
        }
        let m = self.rows.len();
        self.a.clear();
        self.a.resize(m * m, 0.0);
        self.b.clear();
        for i in 0..m {
            let ri = &set.rows[self.rows[i]];
            let (i1, i2) = self.row_bodies[i];
            for j in 0..=i {
                let (j1, j2) = self.row_bodies[j];
                let (mj1, mj2) = &self.minv_jt[j];
                let mut s = 0.0;
                if i1.is_some() && i1 == j1 {
                    s += dot6(&ri.j1, mj1);
                }
                if i1.is_some() && i1 == j2 {
                    s += dot6(&ri.j1, mj2);
                }
                if i2.is_some() && i2 == j1 {
                    s += dot6(&ri.j2, mj1);
                }
                if i2.is_some() && i2 == j2 {
                    s += dot6(&ri.j2, mj2);
                }
                self.a[i * m + j] = s;
                self.a[j * m + i] = s;
            }
            self.a[i * m + i] += ri.cfm / h;
            let mut jv = 0.0;
            if let Some(l) = i1 {
                jv += dot6(&ri.j1, &self.free_vel[l]);
            }
            if let Some(l) = i2 {
                jv += dot6(&ri.j2, &self.free_vel[l]);
            }
            self.b.push(ri.c / h - jv);
        }
    }

    /// One solve with the statuses in `set`: λ of every row into `set.lambda`, `w = A λ − b`
    /// of every row into `w`. `false` if the free subsystem is not positive definite.
    pub(crate) fn solve(&mut self, set: &mut RowSet, w: &mut Vec<f64>) -> bool {
        let m = self.rows.len();
        self.free_idx.clear();
        let mut lam = vec![0.0; m];
        for (k, &r) in self.rows.iter().enumerate() {
            match set.status[r] {
                Status::Free => self.free_idx.push(k),
                Status::AtLo => lam[k] = set.rows[r].lo,
                Status::AtHi => lam[k] = set.rows[r].hi,
            }
        }
        let nf = self.free_idx.len();
        self.sub.clear();
        self.sub.resize(nf * nf, 0.0);
        self.sub_rhs.clear();
        for (i, &fi) in self.free_idx.iter().enumerate() {
            for (j, &fj) in self.free_idx.iter().enumerate() {
                self.sub[i * nf + j] = self.a[fi * m + fj];
            }
            let mut r = self.b[fi];
            for (k, (&row, &l)) in self.rows.iter().zip(&lam).enumerate() {
                if set.status[row] != Status::Free {
                    r -= self.a[fi * m + k] * l;
                }
            }
            self.sub_rhs.push(r);
        }
        if !cholesky(&mut self.sub, nf) {
            return false;
        }
        cholesky_solve(&self.sub, nf, &mut self.sub_rhs);
        for (i, &fi) in self.free_idx.iter().enumerate() {
            lam[fi] = self.sub_rhs[i];
        }
        w.clear();
        for i in 0..m {
            let row = &self.a[i * m..(i + 1) * m];
            let s: f64 = row.iter().zip(&lam).map(|(a, l)| a * l).sum::<f64>() - self.b[i];
            w.push(s);
        }
        for (k, &r) in self.rows.iter().enumerate() {
            set.lambda[r] = lam[k];
        }
        true
    }

    /// The new velocities `v + h M⁻¹ (f + Jᵀ λ)` (island-local, 6 per body).
    pub(crate) fn velocities(&self, set: &RowSet, h: f64, out: &mut Vec<[f64; 6]>) {
        out.clear();
        out.extend(self.free_vel.iter().map(|v| v.map(|x| x * h)));
        for (k, &r) in self.rows.iter().enumerate() {
            let l = set.lambda[r] * h;
            let (a, b) = &self.minv_jt[k];
            let (l1, l2) = self.row_bodies[k];
            if let Some(i) = l1 {
                for c in 0..6 {
                    out[i][c] += a[c] * l;
                }
            }
            if let Some(i) = l2 {
                for c in 0..6 {
                    out[i][c] += b[c] * l;
                }
            }
        }
    }
}
