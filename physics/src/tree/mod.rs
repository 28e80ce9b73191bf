//! The exact constraint solve of an island in time linear in its size: a robot's joints form
//! a tree and every ground contact hangs off one body, so the system is solved on a spanning
//! tree, and the few constraints that close loops (robots touching each other at several
//! places, a ball between two feet) are coupled back by a small Schur complement.
//!
//! The step's equations for the new velocities `u` and the row impulses `μ = h·λ` are the
//! symmetric quasi-definite system
//!
//! ```text
//! [ M   Jᵀ ] [  u ]   [ M v + h f ]
//! [ J  −D  ] [ −μ ] = [     c     ]      D = diag(cfm / h)
//! ```
//!
//! whose second block row is ODE's `J u = c − cfm·λ`. Its graph has a node per body (6
//! unknowns) and per constraint (one unknown per row), and an edge between a constraint and
//! each of its bodies; when that graph is a tree, eliminating nodes from the leaves to the root
//! (Baraff, "Linear-time dynamics using Lagrange multipliers", 1996) creates no fill-in and
//! every pivot block is definite (bodies positive, constraints negative). Rows held at a force
//! bound by the active set are moved to the right-hand side. For the cut rows `B`, the tree's
//! response `W = K⁻¹ Bᵀ` (one substitution per row) gives the Schur complement
//! `B W + cfm/h`, a dense system of their size only.

use nalgebra::{Cholesky, Matrix6, Vector6};

mod schur;

use super::body::Body;
use super::rows::{Row, RowSet, Status};

/// A node of the elimination tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Node {
    /// Island-local body index.
    Body(usize),
    /// Island-local constraint index.
    Con(usize),
}

/// Reusable buffers for [`TreeSolver`].
#[derive(Debug, Default)]
pub(crate) struct TreeSolver {
    nodes: Vec<Node>,
    parent: Vec<usize>,
    /// Children of each node, CSR.
    child_start: Vec<usize>,
    children: Vec<usize>,
    /// The node of each island-local body and constraint.
    body_node: Vec<usize>,
    con_node: Vec<usize>,
    /// Body-to-constraint adjacency (CSR over island-local bodies).
    adj_start: Vec<usize>,
    adj: Vec<usize>,
    seen_con: Vec<bool>,
    seen_body: Vec<bool>,
    /// Island-local constraints left out of the tree (they close loops).
    cut: Vec<usize>,
    /// Free rows of the cut constraints this round: (row, first body's node, second body's
    /// node), their responses `K⁻¹ Bᵀ` per node, and the Schur complement and its right side.
    cut_rows: Vec<(usize, Option<usize>, Option<usize>)>,
    cut_resp: Vec<Vec<Vector6<f64>>>,
    schur: Vec<f64>,
    schur_rhs: Vec<f64>,
    /// Scratch right-hand side per node.
    scratch: Vec<Vector6<f64>>,
    /// Per island-local body: the mass matrix and `M v + h f`.
    mass: Vec<Matrix6<f64>>,
    rhs_body: Vec<Vector6<f64>>,
    /// Per island-local body: its momentum plus the clamped rows' impulses.
    rhs: Vec<Vector6<f64>>,
    /// Per node: the diagonal block, the right-hand side, for constraints the free rows'
    /// Jacobians (first body, second body) and row indices (`usize::MAX` = padding).
    k_nn: Vec<Matrix6<f64>>,
    b_n: Vec<Vector6<f64>>,
    jac: Vec<(Matrix6<f64>, Matrix6<f64>)>,
    free_rows: Vec<[usize; 6]>,
    /// Whether the blocks below hold this step's factorisation (cleared by `build`), and the
    /// free rows and right-hand sides it was made with, for refactoring only what changed.
    factored: bool,
    prev_free: Vec<[usize; 6]>,
    prev_b: Vec<Vector6<f64>>,
    refactor: Vec<bool>,
    reforward: Vec<bool>,
    /// Per node: D⁻¹, G = D⁻¹ K_{n,parent}, the forward and the final solution.
    dinv: Vec<Matrix6<f64>>,
    g: Vec<Matrix6<f64>>,
    y: Vec<Vector6<f64>>,
    x: Vec<Vector6<f64>>,
}

/// The island handed to a solver: which bodies and constraints, with the map from world body
/// index to island-local index.
pub(crate) struct IslandView<'a> {
    /// World body indices, island order.
    pub bodies: &'a [usize],
    /// Constraint indices into the row set.
    pub constraints: &'a [usize],
    /// World body index → island-local index (`usize::MAX` outside the island).
    pub local: &'a [usize],
}

impl IslandView<'_> {
    /// Island-local index of a world body, `None` for the static world or a body outside.
    pub(crate) fn local_of(&self, b: Option<usize>) -> Option<usize> {
        b.and_then(|b| self.local.get(b).copied())
            .filter(|&l| l != usize::MAX)
    }
}

impl TreeSolver {
    /// Builds the elimination tree: a spanning tree of the island's graph, breadth first from
    /// body 0; constraints that would close a loop (robots touching at two places) are cut
    /// out and coupled back by a Schur complement in [`TreeSolver::solve`]. `false` if the
    /// island is not connected.
    pub(crate) fn build(&mut self, island: &IslandView<'_>, set: &RowSet) -> bool {
        let nb = island.bodies.len();
        let nc = island.constraints.len();
        // Adjacency body → constraints.
        self.adj_start.clear();
        self.adj_start.resize(nb + 1, 0);
        for &ci in island.constraints {
            let c = &set.constraints[ci];
            for b in [Some(c.b1), c.b2] {
                if let Some(l) = island.local_of(b) {
                    self.adj_start[l + 1] += 1;
                }
            }
        }
        for i in 0..nb {
            self.adj_start[i + 1] += self.adj_start[i];
        }
        self.adj.clear();
        self.adj.resize(self.adj_start[nb], 0);
        let mut fill = self.adj_start.clone();
        for (k, &ci) in island.constraints.iter().enumerate() {
            let c = &set.constraints[ci];
            for b in [Some(c.b1), c.b2] {
                if let Some(l) = island.local_of(b) {
                    self.adj[fill[l]] = k;
                    fill[l] += 1;
                }
            }
        }
        // Breadth-first from body 0: parents always come before their children.
        self.nodes.clear();
        self.parent.clear();
        self.body_node.clear();
        self.body_node.resize(nb, usize::MAX);
        self.con_node.clear();
        self.con_node.resize(nc, usize::MAX);
        self.seen_body.clear();
        self.seen_body.resize(nb, false);
        self.seen_con.clear();
        self.seen_con.resize(nc, false);
        self.cut.clear();
        self.factored = false;
        if nb == 0 {
            return true;
        }
        self.nodes.push(Node::Body(0));
        self.parent.push(usize::MAX);
        self.body_node[0] = 0;
        self.seen_body[0] = true;
        let mut head = 0;
        while head < self.nodes.len() {
            let n = head;
            head += 1;
            match self.nodes[n] {
                Node::Body(b) => {
                    for &k in &self.adj[self.adj_start[b]..self.adj_start[b + 1]] {
                        if self.seen_con[k] {
                            continue;
                        }
                        self.seen_con[k] = true;
                        // The constraint's other body, if it has one: claimed now, so that a
                        // second path to it (a loop) is found at once and cut.
                        let c = &set.constraints[island.constraints[k]];
                        let other = [Some(c.b1), c.b2]
                            .into_iter()
                            .filter_map(|x| island.local_of(x))
                            .find(|&l| l != b);
                        if let Some(o) = other {
                            if self.seen_body[o] {
                                self.cut.push(k);
                                continue;
                            }
                            self.seen_body[o] = true;
                        }
                        self.con_node[k] = self.nodes.len();
                        self.nodes.push(Node::Con(k));
                        self.parent.push(n);
                    }
                }
                Node::Con(k) => {
                    let c = &set.constraints[island.constraints[k]];
                    for b in [Some(c.b1), c.b2] {
                        let Some(l) = island.local_of(b) else {
                            continue;
                        };
                        if Node::Body(l) == self.parent_node(n) || self.body_node[l] != usize::MAX {
                            continue;
                        }
                        self.body_node[l] = self.nodes.len();
                        self.nodes.push(Node::Body(l));
                        self.parent.push(n);
                    }
                }
            }
        }
        if self.body_node.contains(&usize::MAX) {
            // Not connected: the caller's island is wrong; let the dense solver handle it.
            return false;
        }
        // Children lists.
        let nn = self.nodes.len();
        self.child_start.clear();
        self.child_start.resize(nn + 1, 0);
        for &p in &self.parent[1..] {
            self.child_start[p + 1] += 1;
        }
        for i in 0..nn {
            self.child_start[i + 1] += self.child_start[i];
        }
        self.children.clear();
        self.children.resize(nn - 1, 0);
        let mut fill = self.child_start.clone();
        for (n, &p) in self.parent.iter().enumerate().skip(1) {
            self.children[fill[p]] = n;
            fill[p] += 1;
        }
        true
    }

    /// Rows of the constraints the last [`TreeSolver::build`] cut out (the island's loops).
    pub(crate) fn cut_rows(&self, island: &IslandView<'_>, set: &RowSet) -> usize {
        self.cut
            .iter()
            .map(|&k| set.constraints[island.constraints[k]].len)
            .sum()
    }

    fn parent_node(&self, n: usize) -> Node {
        match self.parent.get(n) {
            Some(&p) if p != usize::MAX => self.nodes[p],
            _ => Node::Con(usize::MAX),
        }
    }

    /// Sets up the bodies' mass matrices and momenta for a step of `h`.
    pub(crate) fn load_bodies(&mut self, island: &IslandView<'_>, bodies: &[Body], h: f64) {
        self.mass.clear();
        self.rhs_body.clear();
        for &b in island.bodies {
            let body = &bodies[b];
            let iw = body.world_inertia();
            let mut m = Matrix6::zeros();
            for k in 0..3 {
                m[(k, k)] = body.mass.mass;
                for l in 0..3 {
                    m[(3 + k, 3 + l)] = iw[(k, l)];
                }
            }
            self.mass.push(m);
            let p = body.lin_vel * body.mass.mass + body.force * h;
            let l = iw * body.ang_vel + body.torque * h;
            self.rhs_body
                .push(Vector6::new(p.x, p.y, p.z, l.x, l.y, l.z));
        }
    }

    /// One factor-and-solve with the statuses in `set`: writes λ of the free rows and returns
    /// the new body velocities through `velocities` (island-local, 6 per body). `false` if a
    /// pivot block is not definite or a constraint has more than six rows (the caller then
    /// solves densely).
    ///
    /// Every block is at most 6×6 (a body, a hinge with its motor or stop, a contact), so
    /// blocks are fixed-size 6×6 matrices; a constraint with fewer free rows is padded with
    /// decoupled rows (zero Jacobian, pivot −1) that solve to 0.
    pub(crate) fn solve(
        &mut self,
        island: &IslandView<'_>,
        set: &mut RowSet,
        h: f64,
        velocities: &mut Vec<[f64; 6]>,
    ) -> bool {
        let nn = self.nodes.len();
        self.rhs.clear();
        self.rhs.extend_from_slice(&self.rhs_body);
        self.jac.clear();
        self.jac.resize(nn, (Matrix6::zeros(), Matrix6::zeros()));
        self.free_rows.clear();
        self.free_rows.resize(nn, [usize::MAX; 6]);
        self.k_nn.clear();
        self.k_nn.resize(nn, Matrix6::zeros());
        self.b_n.clear();
        self.b_n.resize(nn, Vector6::zeros());
        // Node blocks: the diagonal block, the right-hand side, the Jacobians of the free
        // rows; clamped rows move their force into the bodies' momenta.
        for n in 0..nn {
            match self.nodes[n] {
                Node::Body(b) => {
                    self.k_nn[n] = self.mass[b];
                }
                Node::Con(k) => {
                    let c = &set.constraints[island.constraints[k]];
                    let (l1, l2) = (island.local_of(Some(c.b1)), island.local_of(c.b2));
                    let mut d = Matrix6::from_diagonal_element(-1.0);
                    let mut free = 0;
                    for r in c.first..c.first + c.len {
                        let row = &set.rows[r];
                        let bound = match set.status[r] {
                            Status::Free => {
                                if free == 6 {
                                    return false;
                                }
                                self.free_rows[n][free] = r;
                                d[(free, free)] = -row.cfm / h;
                                self.b_n[n][free] = row.c;
                                for i in 0..6 {
                                    self.jac[n].0[(free, i)] = row.j1[i];
                                    self.jac[n].1[(free, i)] = row.j2[i];
                                }
                                free += 1;
                                continue;
                            }
                            Status::AtLo => row.lo,
                            Status::AtHi => row.hi,
                        };
                        set.lambda[r] = bound;
                        push_bound(&mut self.rhs, l1, l2, row, bound * h);
                    }
                    self.k_nn[n] = d;
                }
            }
        }
        // Cut constraints: bound rows push like the tree's, free rows go to the Schur system.
        self.cut_rows.clear();
        for i in 0..self.cut.len() {
            let c = &set.constraints[island.constraints[self.cut[i]]];
            let (l1, l2) = (island.local_of(Some(c.b1)), island.local_of(c.b2));
            for r in c.first..c.first + c.len {
                let row = &set.rows[r];
                let bound = match set.status[r] {
                    Status::Free => {
                        self.cut_rows.push((
                            r,
                            l1.map(|l| self.body_node[l]),
                            l2.map(|l| self.body_node[l]),
                        ));
                        continue;
                    }
                    Status::AtLo => row.lo,
                    Status::AtHi => row.hi,
                };
                set.lambda[r] = bound;
                push_bound(&mut self.rhs, l1, l2, row, bound * h);
            }
        }
        for n in 0..nn {
            if let Node::Body(b) = self.nodes[n] {
                self.b_n[n] = self.rhs[b];
            }
        }
        // Factor leaves first, with the forward sweep of the solve:
        //   D_n = K_nn − Σ_c K_{c,n}ᵀ G_c,   y_n = b_n − Σ_c G_cᵀ y_c,   G_n = D_n⁻¹ K_{n,p}.
        // A later round of the same step changes only the rows whose status moved, so only
        // their nodes and the nodes above them are factored again (a path to the root, a
        // fraction of the tree); nodes whose right-hand side alone changed redo only y.
        let incremental = self.factored && self.prev_free.len() == nn;
        if !incremental {
            self.dinv.clear();
            self.dinv.resize(nn, Matrix6::zeros());
            self.g.clear();
            self.g.resize(nn, Matrix6::zeros());
            self.y.clear();
            self.y.resize(nn, Vector6::zeros());
        }
        self.refactor.clear();
        self.refactor.resize(nn, !incremental);
        self.reforward.clear();
        self.reforward.resize(nn, !incremental);
        if incremental {
            for n in 0..nn {
                if self.free_rows[n] != self.prev_free[n] {
                    self.refactor[n] = true;
                    // A body below a changed constraint couples to it through new rows.
                    for ci in self.child_start[n]..self.child_start[n + 1] {
                        self.refactor[self.children[ci]] = true;
                    }
                }
                if self.b_n[n] != self.prev_b[n] {
                    self.reforward[n] = true;
                }
            }
        }
        for n in (0..nn).rev() {
            if self.refactor[n] {
                if !self.factor_node(island, set, n) {
                    self.factored = false;
                    return false;
                }
            } else if self.reforward[n] {
                self.forward_node(n);
            } else {
                continue;
            }
            if n > 0 {
                let p = self.parent[n];
                if self.refactor[n] {
                    self.refactor[p] = true;
                }
                self.reforward[p] = true;
            }
        }
        self.prev_free.clone_from(&self.free_rows);
        self.prev_b.clone_from(&self.b_n);
        self.factored = true;
        // z = D⁻¹ y, then root first x_n = z_n − G_n x_parent.
        self.x.clear();
        self.x.resize(nn, Vector6::zeros());
        for n in 0..nn {
            let mut x = self.dinv[n] * self.y[n];
            if n > 0 {
                x -= self.g[n] * self.x[self.parent[n]];
            }
            self.x[n] = x;
        }
        if !self.cut_rows.is_empty() && !self.couple_cut_rows(set, h) {
            return false;
        }
        velocities.clear();
        velocities.resize(island.bodies.len(), [0.0; 6]);
        for n in 0..nn {
            match self.nodes[n] {
                Node::Body(b) => velocities[b].copy_from_slice(self.x[n].as_slice()),
                Node::Con(_) => {
                    for (i, &r) in self.free_rows[n].iter().enumerate() {
                        if r != usize::MAX {
                            set.lambda[r] = -self.x[n][i] / h;
                        }
                    }
                }
            }
        }
        true
    }

    /// Factors node `n` from its children (its D⁻¹, G and forward value y); `false` if its
    /// pivot block is not definite.
    fn factor_node(&mut self, island: &IslandView<'_>, set: &RowSet, n: usize) -> bool {
        let mut d = self.k_nn[n];
        let mut y = self.b_n[n];
        for ci in self.child_start[n]..self.child_start[n + 1] {
            let c = self.children[ci];
            let kcn = self.coupling(island, set, c, n);
            d -= kcn.transpose() * self.g[c];
            y -= self.g[c].transpose() * self.y[c];
        }
        let inv = if matches!(self.nodes[n], Node::Con(_)) {
            Cholesky::new(-d).map(|ch| -ch.inverse())
        } else {
            Cholesky::new(d).map(|ch| ch.inverse())
        };
        let Some(inv) = inv else {
            return false;
        };
        self.dinv[n] = inv;
        self.y[n] = y;
        if n > 0 {
            let knp = self.coupling(island, set, n, self.parent[n]);
            self.g[n] = inv * knp;
        }
        true
    }

    /// Node `n`'s forward value y from its right-hand side and its children, the
    /// factorisation unchanged.
    fn forward_node(&mut self, n: usize) {
        let mut y = self.b_n[n];
        for ci in self.child_start[n]..self.child_start[n + 1] {
            let c = self.children[ci];
            y -= self.g[c].transpose() * self.y[c];
        }
        self.y[n] = y;
    }

    /// Solves `K x = b` with the factorisation (forward leaves to root, then back).
    fn substitute(&self, b: &[Vector6<f64>], x: &mut Vec<Vector6<f64>>) {
        let nn = self.nodes.len();
        let mut y = b.to_vec();
        for n in (0..nn).rev() {
            for ci in self.child_start[n]..self.child_start[n + 1] {
                let c = self.children[ci];
                let yc = y[c];
                y[n] -= self.g[c].transpose() * yc;
            }
        }
        x.clear();
        x.resize(nn, Vector6::zeros());
        for n in 0..nn {
            let mut v = self.dinv[n] * y[n];
            if n > 0 {
                v -= self.g[n] * x[self.parent[n]];
            }
            x[n] = v;
        }
    }

    /// The off-diagonal block `K_{a,b}` between adjacent nodes `a` and `b`: a constraint's
    /// free-row Jacobian for one of its bodies, or its transpose.
    fn coupling(&self, island: &IslandView<'_>, set: &RowSet, a: usize, b: usize) -> Matrix6<f64> {
        match (self.nodes[a], self.nodes[b]) {
            (Node::Con(k), Node::Body(bl)) => {
                let c = &set.constraints[island.constraints[k]];
                if island.local_of(Some(c.b1)) == Some(bl) {
                    self.jac[a].0
                } else {
                    self.jac[a].1
                }
            }
            (Node::Body(_), Node::Con(_)) => self.coupling(island, set, b, a).transpose(),
            _ => Matrix6::zeros(),
        }
    }
}

/// Adds a row held at a bound to the right-hand sides of its bodies (local indices `l1`, `l2`;
/// `None` for the world): its impulse `mu` (bound × step) along its Jacobian halves.
#[inline]
fn push_bound(rhs: &mut [Vector6<f64>], l1: Option<usize>, l2: Option<usize>, row: &Row, mu: f64) {
    for (l, jac) in [(l1, &row.j1), (l2, &row.j2)] {
        if let Some(l) = l {
            for (x, j) in rhs[l].iter_mut().zip(jac) {
                *x += j * mu;
            }
        }
    }
}
