//! Rigid-body dynamics with the semantics of ODE's `dWorldStep`, the step SimSpark takes.
//!
//! Walk engines and learned controllers are tuned to how ODE moves the Nao: bodies in maximal
//! coordinates whose joints are soft constraint rows (global ERP 0.2, CFM 1e-5, so a fast limb
//! stretches its joint slightly and is pulled back), motors that are velocity rows with a
//! force bound (FMax 10 N·m reached within one step whenever it suffices), stops with their own
//! ERP/CFM and a direct motor torque while at a stop, contacts with infinite friction softened
//! only by the slip CFM, explicit gyroscopic torques, and semi-implicit Euler on positions and
//! quaternions. This module reproduces those equations, not an approximation of their effect:
//!
//! * [`body`]: the body state and ODE's `dxStepBody` integration;
//! * [`joint`], [`limot`]: the hinge, universal and fixed joints' rows (`getInfo1/2`) and the
//!   joint angles (`dJointGetHingeAngle`);
//! * [`contact`]: the contact joint's rows and SimSpark's surface mixing;
//! * [`solve`] (with [`tree`], [`dense`]): the boxed LCP `A λ = b + w` with
//!   `A = J M⁻¹ Jᵀ + cfm/h`, solved exactly (every row has a positive CFM, so the solution is
//!   unique and equals what ODE's Dantzig solver finds, up to rounding), in time linear in the
//!   island's size;
//! * this file: the step itself (auto-disable, islands, loads, rows, solve, integration) as
//!   `dxProcessIslands` and `dInternalStepIsland` order it.
//!
//! [`collide`] has ODE's collision kernels for the shapes SimSpark uses; the caller runs the
//! collision pass and hands the step its contacts.

pub mod body;
pub mod collide;
pub mod contact;
mod convert;
mod dense;
pub mod joint;
pub mod limot;
mod linalg;
pub mod rows;
mod solve;
mod tree;

use nalgebra::Vector3;

pub use body::{Body, MassProps};
pub use contact::{Contact, ContactParams, Surface};
pub use joint::{Joint, JointKind};
pub use limot::LimitMotor;
pub use solve::SolveStats;

use rows::{RowSet, Status};
use tree::IslandView;

/// ODE's auto-disable settings (`dWorldSetAutoDisable*`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AutoDisable {
    /// Linear speed below which a body counts as idle, m/s.
    pub linear: f64,
    /// Angular speed below which a body counts as idle, rad/s.
    pub angular: f64,
    /// Idle steps before a body is disabled.
    pub steps: u32,
}

impl Default for AutoDisable {
    /// ODE's defaults: 0.01 m/s, 0.01 rad/s, 10 steps (one sample, no idle time).
    fn default() -> Self {
        AutoDisable {
            linear: 0.01,
            angular: 0.01,
            steps: 10,
        }
    }
}

/// World parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    /// Gravity, m/s².
    pub gravity: Vector3<f64>,
    /// Global ERP (joint error correction per step).
    pub erp: f64,
    /// Global CFM.
    pub cfm: f64,
    /// Contact parameters.
    pub contact: ContactParams,
    /// Auto-disable (`None` = off).
    pub auto_disable: Option<AutoDisable>,
    /// ODE's gyroscopic torque (on for every body in ODE 0.16, in its implicit form).
    pub gyroscopic: bool,
}

impl Default for Params {
    /// SimSpark's world (§4.5): gravity −9.81, CFM 1e-5, ODE's default ERP 0.2, surface
    /// layer 1 mm, no cap on the correcting velocity, auto-disable on with ODE's defaults.
    fn default() -> Self {
        Params {
            gravity: Vector3::new(0.0, 0.0, -9.81),
            erp: 0.2,
            cfm: 1e-5,
            contact: ContactParams {
                surface_layer: 0.001,
                max_correcting_vel: f64::INFINITY,
            },
            auto_disable: Some(AutoDisable::default()),
            gyroscopic: true,
        }
    }
}

/// What the last step did, for benchmarks and tests.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepStats {
    /// Islands stepped.
    pub islands: usize,
    /// Constraint rows in them.
    pub rows: usize,
    /// Active-set rounds summed over the islands.
    pub rounds: usize,
    /// Islands solved densely (the tree's pivots failed).
    pub dense_islands: usize,
    /// Islands whose active set did not converge.
    pub unconverged: usize,
}

/// ODE 0.16's gyroscopic term (Lacoursière 2006, "Stabilizing gyroscopic forces in rigid
/// multibody simulations"): with `Ĩ = I − h [L]×`, the torque `(I Ĩ⁻¹ − 1) L / h`, which
/// applied explicitly with the old inertia gives the implicit update of `−ω × (I ω)` (to first
/// order it is exactly that term).
fn implicit_gyroscopic_torque(body: &Body, h: f64) -> Vector3<f64> {
    let i = body.world_inertia();
    let l = i * body.ang_vel;
    let itild = i - l.cross_matrix() * h;
    match itild.try_inverse() {
        Some(inv) => (i * inv - nalgebra::Matrix3::identity()) * (l / h),
        None => Vector3::zeros(),
    }
}

/// Bodies, joints and the step.
#[derive(Debug, Default)]
pub struct Dynamics {
    /// World parameters.
    pub params: Params,
    bodies: Vec<Body>,
    body_alive: Vec<bool>,
    joints: Vec<Joint>,
    joint_alive: Vec<bool>,
    /// Per body: how many live joints touch it (for auto-disable's "not in mid-air" rule).
    joint_count: Vec<u32>,
    solver: solve::Solver,
    set: RowSet,
    /// Per contact of the last step: the force on its body 1 (world), N.
    contact_force: Vec<Vector3<f64>>,
    scratch: Scratch,
    stats: StepStats,
}

#[derive(Debug, Default)]
struct Scratch {
    uf: Vec<usize>,
    local: Vec<usize>,
    island_of: Vec<usize>,
    islands: Vec<(Vec<usize>, Vec<usize>)>,
    rows: Vec<(rows::Row, Status)>,
    /// Constraint index of each joint this step (usize::MAX if not stepped).
    joint_con: Vec<usize>,
    /// Constraint index of each contact this step.
    contact_con: Vec<usize>,
}

fn find(uf: &mut [usize], mut i: usize) -> usize {
    while uf[i] != i {
        uf[i] = uf[uf[i]];
        i = uf[i];
    }
    i
}

fn union(uf: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(uf, a), find(uf, b));
    if ra != rb {
        // The lower index stays the root, so islands list their lowest body first.
        let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
        uf[hi] = lo;
    }
}

impl Dynamics {
    /// An empty world.
    pub fn new(params: Params) -> Dynamics {
        Dynamics {
            params,
            ..Dynamics::default()
        }
    }

    /// Adds a body and returns its index (indices of removed bodies are reused).
    pub fn add_body(&mut self, body: Body) -> usize {
        if let Some(i) = self.body_alive.iter().position(|a| !a) {
            self.bodies[i] = body;
            self.body_alive[i] = true;
            self.joint_count[i] = 0;
            return i;
        }
        self.bodies.push(body);
        self.body_alive.push(true);
        self.joint_count.push(0);
        self.bodies.len() - 1
    }

    /// Removes a body and every joint attached to it.
    pub fn remove_body(&mut self, b: usize) {
        if !self.body_alive.get(b).copied().unwrap_or(false) {
            return;
        }
        for j in 0..self.joints.len() {
            if self.joint_alive[j] && (self.joints[j].b1 == b || self.joints[j].b2 == Some(b)) {
                self.remove_joint(j);
            }
        }
        self.body_alive[b] = false;
    }

    /// Adds a joint between live bodies and returns its index.
    pub fn add_joint(&mut self, joint: Joint) -> usize {
        for b in [Some(joint.b1), joint.b2].into_iter().flatten() {
            self.joint_count[b] += 1;
        }
        if let Some(i) = self.joint_alive.iter().position(|a| !a) {
            self.joints[i] = joint;
            self.joint_alive[i] = true;
            return i;
        }
        self.joints.push(joint);
        self.joint_alive.push(true);
        self.joints.len() - 1
    }

    /// Removes a joint.
    pub fn remove_joint(&mut self, j: usize) {
        if !self.joint_alive.get(j).copied().unwrap_or(false) {
            return;
        }
        let joint = &self.joints[j];
        for b in [Some(joint.b1), joint.b2].into_iter().flatten() {
            self.joint_count[b] = self.joint_count[b].saturating_sub(1);
        }
        self.joint_alive[j] = false;
    }

    /// A body (panics on an index never returned by [`Dynamics::add_body`]).
    pub fn body(&self, b: usize) -> &Body {
        &self.bodies[b]
    }

    /// A body, mutably.
    pub fn body_mut(&mut self, b: usize) -> &mut Body {
        &mut self.bodies[b]
    }

    /// All bodies (removed ones included, as left).
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// A joint.
    pub fn joint(&self, j: usize) -> &Joint {
        &self.joints[j]
    }

    /// A joint, mutably.
    pub fn joint_mut(&mut self, j: usize) -> &mut Joint {
        &mut self.joints[j]
    }

    /// The angle of a joint's DoF `k`, rad.
    pub fn joint_angle(&self, j: usize, k: usize) -> f64 {
        self.joints[j].angle(&self.bodies, k)
    }

    /// The rate of a joint's DoF `k`, rad/s.
    pub fn joint_rate(&self, j: usize, k: usize) -> f64 {
        self.joints[j].rate(&self.bodies, k)
    }

    /// The force the solve put on body 1 of contact `i` of the last step (world frame).
    pub fn contact_force(&self, i: usize) -> Vector3<f64> {
        self.contact_force
            .get(i)
            .copied()
            .unwrap_or_else(Vector3::zeros)
    }

    /// What the last step did.
    pub fn stats(&self) -> StepStats {
        self.stats
    }

    /// Solve every island with the dense reference solver (tests compare the two solvers).
    #[cfg(test)]
    pub(crate) fn force_dense(&mut self, on: bool) {
        self.solver.force_dense = on;
    }

    /// Wakes a body (ODE's `dBodyEnable`).
    pub fn enable(&mut self, b: usize) {
        let body = &mut self.bodies[b];
        body.enabled = true;
        body.idle_steps = 0;
    }

    /// One step of `h` seconds with `contacts` (ODE's `dWorldStep` after the collision pass).
    pub fn step(&mut self, h: f64, contacts: &[Contact]) {
        let fps = 1.0 / h;
        let params = self.params;
        let nb = self.bodies.len();
        self.auto_disable(contacts);
        // Islands: components of the body graph whose edges are joints and contacts; a
        // component with one enabled body is enabled whole (ODE's auto-enable).
        let s = &mut self.scratch;
        s.uf.clear();
        s.uf.extend(0..nb);
        for (j, joint) in self.joints.iter().enumerate() {
            if self.joint_alive[j]
                && let Some(b2) = joint.b2
            {
                union(&mut s.uf, joint.b1, b2);
            }
        }
        for c in contacts {
            if let Some(b2) = c.b2 {
                union(&mut s.uf, c.b1, b2);
            }
        }
        let mut root_enabled = vec![false; nb];
        for b in 0..nb {
            if self.body_alive[b] && self.bodies[b].enabled {
                let r = find(&mut s.uf, b);
                root_enabled[r] = true;
            }
        }
        s.island_of.clear();
        s.island_of.resize(nb, usize::MAX);
        s.local.clear();
        s.local.resize(nb, usize::MAX);
        for isl in s.islands.iter_mut() {
            isl.0.clear();
            isl.1.clear();
        }
        let mut n_islands = 0;
        let mut island_of_root = vec![usize::MAX; nb];
        for b in 0..nb {
            if !self.body_alive[b] {
                continue;
            }
            let r = find(&mut s.uf, b);
            if !root_enabled[r] {
                continue;
            }
            self.bodies[b].enabled = true;
            if island_of_root[r] == usize::MAX {
                island_of_root[r] = n_islands;
                if s.islands.len() <= n_islands {
                    s.islands.push((Vec::new(), Vec::new()));
                }
                n_islands += 1;
            }
            let i = island_of_root[r];
            s.island_of[b] = i;
            s.local[b] = s.islands[i].0.len();
            s.islands[i].0.push(b);
        }
        // Loads of the stepped bodies: gravity and the gyroscopic torque (on top of what the
        // caller added: drag, user forces).
        for b in 0..nb {
            if s.island_of[b] == usize::MAX {
                continue;
            }
            let body = &mut self.bodies[b];
            if body.gravity {
                body.force += params.gravity * body.mass.mass;
            }
            if params.gyroscopic {
                body.torque += implicit_gyroscopic_torque(body, h);
            }
        }
        // Rows: joints (which may add motor torques at a stop), then contacts.
        self.set.clear();
        s.joint_con.clear();
        s.joint_con.resize(self.joints.len(), usize::MAX);
        for j in 0..self.joints.len() {
            if !self.joint_alive[j] || s.island_of[self.joints[j].b1] == usize::MAX {
                continue;
            }
            s.rows.clear();
            self.joints[j].rows(&mut self.bodies, fps, params.erp, params.cfm, &mut s.rows);
            let joint = &self.joints[j];
            let ci = self.set.push(joint.b1, joint.b2, s.rows.drain(..));
            s.joint_con[j] = ci;
            s.islands[s.island_of[joint.b1]].1.push(ci);
        }
        s.contact_con.clear();
        for c in contacts {
            if s.island_of[c.b1] == usize::MAX {
                s.contact_con.push(usize::MAX);
                continue;
            }
            s.rows.clear();
            c.rows(
                &self.bodies,
                fps,
                params.erp,
                params.cfm,
                &params.contact,
                &mut s.rows,
            );
            let ci = self.set.push(c.b1, c.b2, s.rows.drain(..));
            s.contact_con.push(ci);
            s.islands[s.island_of[c.b1]].1.push(ci);
        }
        // Solve each island, then integrate its bodies.
        let mut stats = StepStats {
            islands: n_islands,
            rows: self.set.rows.len(),
            ..StepStats::default()
        };
        for i in 0..n_islands {
            let (bodies, cons) = &s.islands[i];
            let view = IslandView {
                bodies,
                constraints: cons,
                local: &s.local,
            };
            let st = self
                .solver
                .solve_island(&view, &mut self.bodies, &mut self.set, h);
            stats.rounds += st.rounds;
            stats.dense_islands += usize::from(st.dense);
            stats.unconverged += usize::from(!st.converged);
            for &b in bodies {
                let body = &mut self.bodies[b];
                body.integrate(h);
                body.force = Vector3::zeros();
                body.torque = Vector3::zeros();
            }
        }
        self.stats = stats;
        // Warm starts and contact feedback.
        for j in 0..self.joints.len() {
            let ci = s.joint_con[j];
            if ci == usize::MAX {
                continue;
            }
            let c = &self.set.constraints[ci];
            self.joints[j].keep_statuses(&self.set.status[c.first..c.first + c.len]);
        }
        self.contact_force.clear();
        for &ci in &s.contact_con {
            let mut f = Vector3::zeros();
            if ci != usize::MAX {
                let c = &self.set.constraints[ci];
                for r in c.first..c.first + c.len {
                    let row = &self.set.rows[r];
                    let l = self.set.lambda[r];
                    f += Vector3::new(row.j1[0], row.j1[1], row.j1[2]) * l;
                }
            }
            self.contact_force.push(f);
        }
    }

    /// ODE's `dInternalHandleAutoDisabling`: a body that touches a joint or contact and moved
    /// slower than the thresholds for the set number of steps is disabled (velocities zeroed).
    fn auto_disable(&mut self, contacts: &[Contact]) {
        let Some(ad) = self.params.auto_disable else {
            return;
        };
        let mut touched = vec![false; self.bodies.len()];
        for c in contacts {
            touched[c.b1] = true;
            if let Some(b) = c.b2 {
                touched[b] = true;
            }
        }
        for (b, body) in self.bodies.iter_mut().enumerate() {
            if !self.body_alive[b] || !body.enabled {
                continue;
            }
            if self.joint_count[b] == 0 && !touched[b] {
                continue;
            }
            let idle = body.lin_vel.norm_squared() <= ad.linear * ad.linear
                && body.ang_vel.norm_squared() <= ad.angular * ad.angular;
            if idle {
                body.idle_steps += 1;
            } else {
                body.idle_steps = 0;
            }
            if body.idle_steps >= ad.steps {
                body.enabled = false;
                body.stop();
            }
        }
    }
}

#[cfg(test)]
mod tests;
