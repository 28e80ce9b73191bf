//! The loops of an island: the rows of the constraints [`TreeSolver::build`] cut out of the
//! spanning tree, coupled back into the tree's solution by a Schur complement of their size.

use nalgebra::Vector6;

use super::TreeSolver;
use crate::rows::RowSet;

impl TreeSolver {
    /// Couples the cut rows back into the tree's solution `x`: with `B` their Jacobian and
    /// `W = K⁻¹ Bᵀ` the tree's response to each, `(B W + cfm/h) y = B x − c` gives their
    /// (negated) impulses `y`, and `x − W y` the solution with them.
    pub(super) fn couple_cut_rows(&mut self, set: &mut RowSet, h: f64) -> bool {
        let m = self.cut_rows.len();
        let nn = self.nodes.len();
        let row_at = |node: Option<usize>, j: &[f64; 6], v: &[Vector6<f64>]| -> f64 {
            node.map_or(0.0, |n| (0..6).map(|i| j[i] * v[n][i]).sum())
        };
        self.cut_resp.resize_with(m, Vec::new);
        for k in 0..m {
            let (r, n1, n2) = self.cut_rows[k];
            let row = set.rows[r];
            self.scratch.clear();
            self.scratch.resize(nn, Vector6::zeros());
            if let Some(n) = n1 {
                self.scratch[n] += Vector6::from_column_slice(&row.j1);
            }
            if let Some(n) = n2 {
                self.scratch[n] += Vector6::from_column_slice(&row.j2);
            }
            let mut w = std::mem::take(&mut self.cut_resp[k]);
            self.substitute(&self.scratch, &mut w);
            self.cut_resp[k] = w;
        }
        self.schur.clear();
        self.schur.resize(m * m, 0.0);
        self.schur_rhs.clear();
        for a in 0..m {
            let (r, n1, n2) = self.cut_rows[a];
            let row = set.rows[r];
            for b in 0..m {
                let w = &self.cut_resp[b];
                self.schur[a * m + b] = row_at(n1, &row.j1, w) + row_at(n2, &row.j2, w);
            }
            self.schur[a * m + a] += row.cfm / h;
            self.schur_rhs
                .push(row_at(n1, &row.j1, &self.x) + row_at(n2, &row.j2, &self.x) - row.c);
        }
        // B W is symmetric in exact arithmetic; make it so for the factorisation.
        for a in 0..m {
            for b in 0..a {
                let v = 0.5 * (self.schur[a * m + b] + self.schur[b * m + a]);
                self.schur[a * m + b] = v;
                self.schur[b * m + a] = v;
            }
        }
        if !crate::linalg::cholesky(&mut self.schur, m) {
            return false;
        }
        crate::linalg::cholesky_solve(&self.schur, m, &mut self.schur_rhs);
        for k in 0..m {
            let y = self.schur_rhs[k];
            for n in 0..nn {
                self.x[n] -= self.cut_resp[k][n] * y;
            }
            set.lambda[self.cut_rows[k].0] = -y / h;
        }
        true
    }
}
