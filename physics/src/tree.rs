//! The exact constraint solve for an island whose bodies and constraints form a tree (a robot
//! standing on the static ground: its joints are a tree and every ground contact hangs off one
//! body), in time linear in the number of bodies.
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
//! bound by the active set are moved to the right-hand side.

use super::body::Body;
use super::linalg::{cholesky, cholesky_solve, cholesky_solve_columns};
use super::rows::{RowSet, Status};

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
    dim: Vec<usize>,
    /// Offsets of each node's D block, G block and vectors.
    d_off: Vec<usize>,
    g_off: Vec<usize>,
    v_off: Vec<usize>,
    d: Vec<f64>,
    g: Vec<f64>,
    y: Vec<f64>,
    x: Vec<f64>,
    /// For constraint nodes: the free rows (global indices) and their Jacobians, b1 then b2.
    free_start: Vec<usize>,
    free_rows: Vec<usize>,
    jac: Vec<f64>,
    /// The node of each island-local body and constraint.
    body_node: Vec<usize>,
    con_node: Vec<usize>,
    /// Body-to-constraint adjacency (CSR over island-local bodies).
    adj_start: Vec<usize>,
    adj: Vec<usize>,
    /// Per island-local body: `M v + h f` plus the clamped rows' impulses.
    rhs_body: Vec<[f64; 6]>,
    /// Per island-local body: the 6×6 mass matrix (row-major).
    mass: Vec<[f64; 36]>,
    seen_con: Vec<bool>,
    seen_body: Vec<bool>,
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
    /// Builds the elimination tree; `false` if the island's graph has a loop.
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
                        if Node::Body(l) == self.parent_node(n) {
                            continue;
                        }
                        if self.seen_body[l] {
                            return false;
                        }
                        self.seen_body[l] = true;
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
            let mut m = [0.0; 36];
            for k in 0..3 {
                m[k * 6 + k] = body.mass.mass;
                for l in 0..3 {
                    m[(3 + k) * 6 + 3 + l] = iw[(k, l)];
                }
            }
            self.mass.push(m);
            let p = body.lin_vel * body.mass.mass + body.force * h;
            let l = iw * body.ang_vel + body.torque * h;
            self.rhs_body.push([p.x, p.y, p.z, l.x, l.y, l.z]);
        }
    }

    /// One factor-and-solve with the statuses in `set`: writes λ of the free rows and returns
    /// the new body velocities through `velocities` (island-local, 6 per body).
    pub(crate) fn solve(
        &mut self,
        island: &IslandView<'_>,
        set: &mut RowSet,
        h: f64,
        velocities: &mut Vec<[f64; 6]>,
    ) -> bool {
        let nn = self.nodes.len();
        // Dimensions, free rows and Jacobians.
        self.dim.clear();
        self.free_start.clear();
        self.free_rows.clear();
        self.jac.clear();
        let mut rhs = self.rhs_body.clone();
        for n in 0..nn {
            self.free_start.push(self.free_rows.len());
            match self.nodes[n] {
                Node::Body(_) => self.dim.push(6),
                Node::Con(k) => {
                    let c = &set.constraints[island.constraints[k]];
                    let (l1, l2) = (island.local_of(Some(c.b1)), island.local_of(c.b2));
                    let mut k_free = 0;
                    for r in c.first..c.first + c.len {
                        let row = &set.rows[r];
                        let bound = match set.status[r] {
                            Status::Free => {
                                self.free_rows.push(r);
                                k_free += 1;
                                continue;
                            }
                            Status::AtLo => row.lo,
                            Status::AtHi => row.hi,
                        };
                        set.lambda[r] = bound;
                        let mu = bound * h;
                        if let Some(l) = l1 {
                            for (r, j) in rhs[l].iter_mut().zip(&row.j1) {
                                *r += j * mu;
                            }
                        }
                        if let Some(l) = l2 {
                            for (r, j) in rhs[l].iter_mut().zip(&row.j2) {
                                *r += j * mu;
                            }
                        }
                    }
                    self.dim.push(k_free);
                }
            }
        }
        self.free_start.push(self.free_rows.len());
        for n in 0..nn {
            if let Node::Con(_) = self.nodes[n] {
                for &r in &self.free_rows[self.free_start[n]..self.free_start[n + 1]] {
                    self.jac.extend_from_slice(&set.rows[r].j1);
                }
                for &r in &self.free_rows[self.free_start[n]..self.free_start[n + 1]] {
                    self.jac.extend_from_slice(&set.rows[r].j2);
                }
            }
        }
        // Offsets.
        self.d_off.clear();
        self.g_off.clear();
        self.v_off.clear();
        let (mut od, mut og, mut ov) = (0, 0, 0);
        for n in 0..nn {
            let d = self.dim[n];
            self.d_off.push(od);
            self.g_off.push(og);
            self.v_off.push(ov);
            od += d * d;
            let pd = if n == 0 { 0 } else { self.dim[self.parent[n]] };
            og += d * pd;
            ov += d;
        }
        self.d.clear();
        self.d.resize(od, 0.0);
        self.g.clear();
        self.g.resize(og, 0.0);
        self.y.clear();
        self.y.resize(ov, 0.0);
        self.x.clear();
        self.x.resize(ov, 0.0);
        // Jacobian offsets per constraint node (b1 block then b2 block).
        let mut jac_off = vec![0usize; nn];
        let mut o = 0;
        for (n, off) in jac_off.iter_mut().enumerate() {
            if let Node::Con(_) = self.nodes[n] {
                *off = o;
                o += 2 * 6 * self.dim[n];
            }
        }
        // Factor, leaves first, and the forward sweep of the solve with it.
        for n in (0..nn).rev() {
            let dn = self.dim[n];
            let (od, ov) = (self.d_off[n], self.v_off[n]);
            let mut dblk = vec![0.0; dn * dn];
            let mut y = vec![0.0; dn];
            match self.nodes[n] {
                Node::Body(b) => {
                    dblk.copy_from_slice(&self.mass[b]);
                    y.copy_from_slice(&rhs[b]);
                }
                Node::Con(_) => {
                    for (i, &r) in self.free_rows[self.free_start[n]..self.free_start[n + 1]]
                        .iter()
                        .enumerate()
                    {
                        dblk[i * dn + i] = -set.rows[r].cfm / h;
                        y[i] = set.rows[r].c;
                    }
                }
            }
            for &c in &self.children[self.child_start[n]..self.child_start[n + 1]] {
                let dc = self.dim[c];
                if dc == 0 || dn == 0 {
                    continue;
                }
                // K_{n,c} = K_{c,n}ᵀ; G_c = D_c⁻¹ K_{c,n} is dc × dn.
                let g = &self.g[self.g_off[c]..self.g_off[c] + dc * dn];
                let kcn: Vec<f64> = match self.nodes[c] {
                    // c is a body, n a constraint: K_{c,n} = J_nᵀ for body c (6 × dn).
                    Node::Body(_) => {
                        let j = jblock(
                            &self.nodes,
                            &self.dim,
                            &self.jac,
                            &jac_off,
                            island,
                            set,
                            n,
                            c,
                        );
                        let mut t = vec![0.0; 6 * dn];
                        for i in 0..dn {
                            for k in 0..6 {
                                t[k * dn + i] = j[i * 6 + k];
                            }
                        }
                        t
                    }
                    // c is a constraint, n a body: K_{c,n} = J_c for body n (dc × 6).
                    Node::Con(_) => jblock(
                        &self.nodes,
                        &self.dim,
                        &self.jac,
                        &jac_off,
                        island,
                        set,
                        c,
                        n,
                    )
                    .to_vec(),
                };
                // D_n -= K_{c,n}ᵀ G_c.
                for i in 0..dn {
                    for j in 0..dn {
                        let mut s = 0.0;
                        for k in 0..dc {
                            s += kcn[k * dn + i] * g[k * dn + j];
                        }
                        dblk[i * dn + j] -= s;
                    }
                }
                // y_n -= G_cᵀ y_c.
                let yc = &self.y[self.v_off[c]..self.v_off[c] + dc];
                for i in 0..dn {
                    let mut s = 0.0;
                    for k in 0..dc {
                        s += g[k * dn + i] * yc[k];
                    }
                    y[i] -= s;
                }
            }
            let negative = matches!(self.nodes[n], Node::Con(_));
            if negative {
                for v in dblk.iter_mut() {
                    *v = -*v;
                }
            }
            if !cholesky(&mut dblk, dn) {
                return false;
            }
            self.d[od..od + dn * dn].copy_from_slice(&dblk);
            self.y[ov..ov + dn].copy_from_slice(&y);
            if n > 0 {
                let p = self.parent[n];
                let dp = self.dim[p];
                if dp > 0 && dn > 0 {
                    let mut g: Vec<f64> = match self.nodes[n] {
                        Node::Body(_) => {
                            let j = jblock(
                                &self.nodes,
                                &self.dim,
                                &self.jac,
                                &jac_off,
                                island,
                                set,
                                p,
                                n,
                            );
                            let mut t = vec![0.0; 6 * dp];
                            for i in 0..dp {
                                for k in 0..6 {
                                    t[k * dp + i] = j[i * 6 + k];
                                }
                            }
                            t
                        }
                        Node::Con(_) => jblock(
                            &self.nodes,
                            &self.dim,
                            &self.jac,
                            &jac_off,
                            island,
                            set,
                            n,
                            p,
                        )
                        .to_vec(),
                    };
                    cholesky_solve_columns(&dblk, dn, &mut g, dp);
                    if negative {
                        for v in g.iter_mut() {
                            *v = -*v;
                        }
                    }
                    self.g[self.g_off[n]..self.g_off[n] + dn * dp].copy_from_slice(&g);
                }
            }
        }
        // z = D⁻¹ y, then the backward sweep x_n = z_n − G_n x_parent.
        for n in 0..nn {
            let dn = self.dim[n];
            let (od, ov) = (self.d_off[n], self.v_off[n]);
            let mut z = self.y[ov..ov + dn].to_vec();
            cholesky_solve(&self.d[od..od + dn * dn], dn, &mut z);
            if matches!(self.nodes[n], Node::Con(_)) {
                for v in z.iter_mut() {
                    *v = -*v;
                }
            }
            if n > 0 {
                let p = self.parent[n];
                let dp = self.dim[p];
                let g = &self.g[self.g_off[n]..self.g_off[n] + dn * dp];
                let xp = &self.x[self.v_off[p]..self.v_off[p] + dp];
                for i in 0..dn {
                    let mut s = 0.0;
                    for k in 0..dp {
                        s += g[i * dp + k] * xp[k];
                    }
                    z[i] -= s;
                }
            }
            self.x[ov..ov + dn].copy_from_slice(&z);
        }
        // Results.
        velocities.clear();
        velocities.resize(island.bodies.len(), [0.0; 6]);
        for n in 0..nn {
            let ov = self.v_off[n];
            match self.nodes[n] {
                Node::Body(b) => velocities[b].copy_from_slice(&self.x[ov..ov + 6]),
                Node::Con(_) => {
                    for (i, &r) in self.free_rows[self.free_start[n]..self.free_start[n + 1]]
                        .iter()
                        .enumerate()
                    {
                        set.lambda[r] = -self.x[ov + i] / h;
                    }
                }
            }
        }
        true
    }
}

/// The Jacobian block (k×6, row-major) of constraint node `cn` for the body of node `bn`.
#[allow(clippy::too_many_arguments)]
fn jblock<'a>(
    nodes: &[Node],
    dim: &[usize],
    jac: &'a [f64],
    jac_off: &[usize],
    island: &IslandView<'_>,
    set: &RowSet,
    cn: usize,
    bn: usize,
) -> &'a [f64] {
    let k = dim[cn];
    let (Node::Con(ki), Node::Body(bl)) = (nodes[cn], nodes[bn]) else {
        unreachable!("a constraint node and a body node")
    };
    let c = &set.constraints[island.constraints[ki]];
    let first = island.local_of(Some(c.b1)) == Some(bl);
    let start = jac_off[cn] + if first { 0 } else { 6 * k };
    &jac[start..start + 6 * k]
}
