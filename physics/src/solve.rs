//! The exact boxed LCP of one island (ODE's `dSolveLCP` result, by another route): an active
//! set over the bounded rows around an exact linear solve.
//!
//! Every row carries a positive CFM, so `A = J M⁻¹ Jᵀ + cfm/h` is positive definite and the
//! boxed LCP has exactly one solution; any method that finds it agrees with ODE's Dantzig
//! solver up to rounding. Each round solves the equality system with the rows at a bound held
//! there, then moves every row that breaks its conditions (a free force past a bound, or a
//! bound force whose row would rather pull the other way) to the other side: block principal
//! pivoting (Júdice & Pires). It is warm-started with the statuses the rows had in the last
//! step, so a step usually needs one or two rounds. If the number of violations stops falling,
//! it switches to moving one row at a time (Murty's least-index rule), which always ends for a
//! positive definite matrix.

use super::body::Body;
use super::dense::DenseSolver;
use super::rows::{RowSet, Status, dot6};
use super::tree::{IslandView, TreeSolver};

/// Rounds after which the solve stops and keeps its last iterate, bounds enforced (never
/// reached by a robot on its own in tests).
const MAX_ROUNDS: usize = 200;
/// The same for an island with many loop rows (robots in a pile, [`PILE_ROWS`]): each of its
/// rounds also solves the Schur complement of the loop rows, so a pile of robots built inside
/// each other is held to a bounded cost per step.
const MAX_ROUNDS_PILE: usize = 25;
/// Loop rows from which an island counts as a pile (two robots bumping have a dozen or two).
const PILE_ROWS: usize = 60;
/// Rounds without fewer violations before moving one row at a time for good (10 halves the
/// rounds of a robot's first step, when no warm start exists, against 3; steady steps need
/// 1-2 either way).
const STALL_ROUNDS: usize = 10;
/// Slack on a force bound before a free row counts as past it (relative to the bound).
const LAMBDA_TOL: f64 = 1e-9;
/// Slack on a bound row's velocity residual, m/s or rad/s.
const W_TOL: f64 = 1e-11;

/// What one island's solve took.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SolveStats {
    /// Active-set rounds (factorisations).
    pub rounds: usize,
    /// Whether the island needed the dense solver (a pivot block was not definite).
    pub dense: bool,
    /// Whether the active set converged.
    pub converged: bool,
}

/// Solver state reused across islands and steps.
#[derive(Debug, Default)]
pub(crate) struct Solver {
    tree: TreeSolver,
    dense: DenseSolver,
    w: Vec<f64>,
    vel: Vec<[f64; 6]>,
    /// (row, violation) of the last round.
    violators: Vec<(usize, Status)>,
    /// Always use the dense solver (tests compare the two).
    pub(crate) force_dense: bool,
}

impl Solver {
    /// Solves the island's constraint forces (into `set.lambda`, statuses into `set.status`)
    /// and writes the bodies' new velocities. `force`/`torque` of each body are the external
    /// loads of the step.
    pub(crate) fn solve_island(
        &mut self,
        island: &IslandView<'_>,
        bodies: &mut [Body],
        set: &mut RowSet,
        h: f64,
    ) -> SolveStats {
        let mut stats = SolveStats::default();
        let mut use_tree = !self.force_dense && self.tree.build(island, set);
        if use_tree {
            self.tree.load_bodies(island, bodies, h);
        } else {
            self.dense.build(island, bodies, set, h);
            stats.dense = true;
        }
        let mut best = usize::MAX;
        let mut stalled = 0;
        let mut single = false;
        let max_rounds = if use_tree && self.tree.cut_rows(island, set) > PILE_ROWS {
            MAX_ROUNDS_PILE
        } else {
            MAX_ROUNDS
        };
        for round in 0..max_rounds {
            stats.rounds += 1;
            let ok = if use_tree {
                let ok = self.tree.solve(island, set, h, &mut self.vel);
                if ok {
                    self.tree_residuals(island, set);
                }
                ok
            } else {
                self.dense.solve(set, &mut self.w)
            };
            if !ok {
                if use_tree {
                    // A pivot lost definiteness to rounding: the dense solve is the reference.
                    tracing::debug!("tree solve not definite, using the dense solver");
                    use_tree = false;
                    self.dense.build(island, bodies, set, h);
                    stats.dense = true;
                    continue;
                }
                tracing::warn!("constraint system not positive definite; island left as is");
                return stats;
            }
            self.find_violators(island, set);
            if self.violators.is_empty() {
                stats.converged = true;
                break;
            }
            let n = self.violators.len();
            if n < best {
                best = n;
                stalled = 0;
            } else {
                stalled += 1;
                if stalled >= STALL_ROUNDS {
                    single = true;
                }
            }
            if round + 1 == max_rounds {
                // Out of rounds: hold every force past a bound at that bound and solve once
                // more, so no contact pulls and no motor exceeds FMax.
                for &(r, s) in &self.violators {
                    if set.status[r] == Status::Free {
                        set.status[r] = s;
                    }
                }
                let ok = if use_tree {
                    self.tree.solve(island, set, h, &mut self.vel)
                } else {
                    self.dense.solve(set, &mut self.w)
                };
                if !ok {
                    tracing::warn!("constraint system not positive definite; island left as is");
                    return stats;
                }
                break;
            }
            let take = if single { 1 } else { n };
            for &(r, s) in &self.violators[..take] {
                set.status[r] = s;
            }
        }
        if !stats.converged {
            tracing::debug!(
                rounds = stats.rounds,
                "constraint solve stopped before converging"
            );
        }
        if !use_tree {
            self.dense.velocities(set, h, &mut self.vel);
        }
        if self.vel.iter().flatten().any(|v| !v.is_finite()) {
            // Never let a non-finite state into the world (it would spread to every body the
            // island touches next): the island stops for this step.
            tracing::warn!("constraint solve gave a non-finite velocity; island stopped");
            for &b in island.bodies {
                bodies[b].stop();
            }
            for &ci in island.constraints {
                let c = &set.constraints[ci];
                set.lambda[c.first..c.first + c.len].fill(0.0);
            }
            return stats;
        }
        for (l, &b) in island.bodies.iter().enumerate() {
            let v = &self.vel[l];
            bodies[b].lin_vel = nalgebra::Vector3::new(v[0], v[1], v[2]);
            bodies[b].ang_vel = nalgebra::Vector3::new(v[3], v[4], v[5]);
        }
        stats
    }

    /// `w = J u + cfm λ − c` of every row from the tree solve's velocities (only the rows at a
    /// bound are read), indexed like the dense solver's rows: island constraint order.
    fn tree_residuals(&mut self, island: &IslandView<'_>, set: &RowSet) {
        self.w.clear();
        for &ci in island.constraints {
            let c = &set.constraints[ci];
            let (l1, l2) = (island.local_of(Some(c.b1)), island.local_of(c.b2));
            for r in c.first..c.first + c.len {
                let row = &set.rows[r];
                let mut w = row.cfm * set.lambda[r] - row.c;
                if let Some(l) = l1 {
                    w += dot6(&row.j1, &self.vel[l]);
                }
                if let Some(l) = l2 {
                    w += dot6(&row.j2, &self.vel[l]);
                }
                self.w.push(w);
            }
        }
    }

    /// Rows breaking their complementarity conditions, with the status each should move to,
    /// in row order.
    fn find_violators(&mut self, island: &IslandView<'_>, set: &RowSet) {
        self.violators.clear();
        let mut k = 0;
        for &ci in island.constraints {
            let c = &set.constraints[ci];
            for r in c.first..c.first + c.len {
                let row = &set.rows[r];
                let w = self.w[k];
                k += 1;
                let l = set.lambda[r];
                let to = match set.status[r] {
                    Status::Free => {
                        if l < row.lo - LAMBDA_TOL * (1.0 + row.lo.abs()) {
                            Some(Status::AtLo)
                        } else if l > row.hi + LAMBDA_TOL * (1.0 + row.hi.abs()) {
                            Some(Status::AtHi)
                        } else {
                            None
                        }
                    }
                    Status::AtLo => (w < -W_TOL).then_some(Status::Free),
                    Status::AtHi => (w > W_TOL).then_some(Status::Free),
                };
                if let Some(s) = to {
                    self.violators.push((r, s));
                }
            }
        }
    }
}
