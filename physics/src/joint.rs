//! ODE's hinge, universal and fixed joints: the rows each adds to a step (`getInfo1/2`) and
//! the angles their perceptors read.
//!
//! Like ODE, a joint remembers its anchor and axes in each body's frame from the moment it
//! was set up; in later steps the two copies drift apart slightly (maximal coordinates) and the
//! rows pull them back with the world ERP. Body 1 is the moving child, body 2 the parent
//! (`None` = the static world); angles are body 1's rotation relative to body 2.

use nalgebra::{Matrix3, Vector3};

use super::body::{Body, q_conj, q_mul};
use super::limot::{Limit, LimitMotor};
use super::rows::{Row, Status};

/// A joint between two bodies (or a body and the world).
#[derive(Debug, Clone)]
pub struct Joint {
    /// Body 1 (the child).
    pub b1: usize,
    /// Body 2 (the parent); `None` = the world.
    pub b2: Option<usize>,
    /// Anchor in body 1's frame.
    anchor1: Vector3<f64>,
    /// Anchor in body 2's frame (world frame without body 2).
    anchor2: Vector3<f64>,
    /// What kind of joint.
    pub kind: JointKind,
}

/// Kind-specific state.
#[derive(Debug, Clone)]
pub enum JointKind {
    /// One rotational axis.
    Hinge {
        /// The axis in body 1's frame.
        axis1: Vector3<f64>,
        /// The axis in body 2's frame.
        axis2: Vector3<f64>,
        /// Body 1's rotation relative to body 2 at zero angle (ODE's `qrel`).
        qrel: [f64; 4],
        /// Limit and motor.
        limot: LimitMotor,
    },
    /// Two rotational axes (axis 1 fixed in body 1, axis 2 in body 2).
    Universal {
        /// Axis 1 in body 1's frame.
        axis1: Vector3<f64>,
        /// Axis 2 in body 2's frame.
        axis2: Vector3<f64>,
        /// Body 1 relative to the cross (the frame of the two axes) at zero angles.
        qrel1: [f64; 4],
        /// Body 2 relative to the cross at zero angles.
        qrel2: [f64; 4],
        /// Limit and motor of axis 1 and axis 2.
        limot: [LimitMotor; 2],
    },
    /// No relative motion.
    Fixed {
        /// Body 1's rotation relative to body 2 at setup.
        qrel: [f64; 4],
    },
}

fn cross_minus(a: &Vector3<f64>) -> [[f64; 3]; 3] {
    // Rows of −[a]×: (−[a]×) ω = ω × a.
    [[0.0, a.z, -a.y], [-a.z, 0.0, a.x], [a.y, -a.x, 0.0]]
}

fn row6(lin: [f64; 3], ang: [f64; 3]) -> [f64; 6] {
    [lin[0], lin[1], lin[2], ang[0], ang[1], ang[2]]
}

fn ang6(a: &Vector3<f64>) -> [f64; 6] {
    [0.0, 0.0, 0.0, a.x, a.y, a.z]
}

/// The rotation (w, x, y, z) of a frame whose x axis is `a` and whose y axis is `b` made
/// orthogonal to it (ODE's `dRFrom2Axes` then `dRtoQ`).
fn q_from_2_axes(a: &Vector3<f64>, b: &Vector3<f64>) -> [f64; 4] {
    let x = a.normalize();
    let y = (b - x * x.dot(b)).normalize();
    let z = x.cross(&y);
    let r = Matrix3::from_columns(&[x, y, z]);
    let u = nalgebra::UnitQuaternion::from_matrix(&r);
    [u.w, u.i, u.j, u.k]
}

/// ODE's `getHingeAngleFromRelativeQuat`: the angle about `axis` (in body 1's frame) of the
/// relative rotation `qrel` (body 1 → body 2 frame), in (−π, π].
pub(crate) fn angle_from_relative_quat(qrel: &[f64; 4], axis: &Vector3<f64>) -> f64 {
    let cost2 = qrel[0];
    let sint2 = (qrel[1] * qrel[1] + qrel[2] * qrel[2] + qrel[3] * qrel[3]).sqrt();
    let along = qrel[1] * axis.x + qrel[2] * axis.y + qrel[3] * axis.z;
    let mut theta = if along >= 0.0 {
        2.0 * sint2.atan2(cost2)
    } else {
        2.0 * sint2.atan2(-cost2)
    };
    if theta > std::f64::consts::PI {
        theta -= 2.0 * std::f64::consts::PI;
    }
    -theta
}

impl Joint {
    fn with_anchor(bodies: &[Body], b1: usize, b2: Option<usize>, anchor: &Vector3<f64>) -> Joint {
        let p1 = &bodies[b1];
        let anchor1 = p1.rot.transpose() * (anchor - p1.pos);
        let anchor2 = match b2 {
            Some(b) => bodies[b].rot.transpose() * (anchor - bodies[b].pos),
            None => *anchor,
        };
        Joint {
            b1,
            b2,
            anchor1,
            anchor2,
            kind: JointKind::Fixed {
                qrel: [1.0, 0.0, 0.0, 0.0],
            },
        }
    }

    fn q2(bodies: &[Body], b2: Option<usize>) -> [f64; 4] {
        b2.map(|b| bodies[b].q).unwrap_or([1.0, 0.0, 0.0, 0.0])
    }

    fn rot2(bodies: &[Body], b2: Option<usize>) -> Matrix3<f64> {
        b2.map(|b| bodies[b].rot).unwrap_or_else(Matrix3::identity)
    }

    /// A hinge at world `anchor` about world `axis` (unit), angle 0 in the current poses.
    pub fn hinge(
        bodies: &[Body],
        b1: usize,
        b2: Option<usize>,
        anchor: &Vector3<f64>,
        axis: &Vector3<f64>,
        limot: LimitMotor,
    ) -> Joint {
        let mut j = Joint::with_anchor(bodies, b1, b2, anchor);
        let axis1 = bodies[b1].rot.transpose() * axis;
        let axis2 = Self::rot2(bodies, b2).transpose() * axis;
        let qrel = q_mul(&q_conj(&bodies[b1].q), &Self::q2(bodies, b2));
        j.kind = JointKind::Hinge {
            axis1,
            axis2,
            qrel,
            limot,
        };
        j
    }

    /// A universal joint at world `anchor` with world axes `axis1` (on body 1) and `axis2`
    /// (on body 2), angles 0 in the current poses.
    pub fn universal(
        bodies: &[Body],
        b1: usize,
        b2: Option<usize>,
        anchor: &Vector3<f64>,
        axes: [&Vector3<f64>; 2],
        limot: [LimitMotor; 2],
    ) -> Joint {
        let mut j = Joint::with_anchor(bodies, b1, b2, anchor);
        let cross = q_from_2_axes(axes[0], axes[1]);
        let cross2 = q_from_2_axes(axes[1], axes[0]);
        j.kind = JointKind::Universal {
            axis1: bodies[b1].rot.transpose() * axes[0],
            axis2: Self::rot2(bodies, b2).transpose() * axes[1],
            qrel1: q_mul(&q_conj(&bodies[b1].q), &cross),
            qrel2: q_mul(&q_conj(&Self::q2(bodies, b2)), &cross2),
            limot,
        };
        j
    }

    /// A fixed joint holding the current relative pose (anchored at body 1's centre).
    pub fn fixed(bodies: &[Body], b1: usize, b2: Option<usize>) -> Joint {
        let anchor = bodies[b1].pos;
        let mut j = Joint::with_anchor(bodies, b1, b2, &anchor);
        j.kind = JointKind::Fixed {
            qrel: q_mul(&q_conj(&bodies[b1].q), &Self::q2(bodies, b2)),
        };
        j
    }

    /// The joint's limit-motors (none for a fixed joint).
    pub fn limots(&self) -> &[LimitMotor] {
        match &self.kind {
            JointKind::Hinge { limot, .. } => std::slice::from_ref(limot),
            JointKind::Universal { limot, .. } => limot,
            JointKind::Fixed { .. } => &[],
        }
    }

    /// Mutable limit-motors.
    pub fn limots_mut(&mut self) -> &mut [LimitMotor] {
        match &mut self.kind {
            JointKind::Hinge { limot, .. } => std::slice::from_mut(limot),
            JointKind::Universal { limot, .. } => limot,
            JointKind::Fixed { .. } => &mut [],
        }
    }

    /// The world axes of the joint's rotational DoFs (axis 1 from body 1, axis 2 from body 2).
    pub fn world_axes(&self, bodies: &[Body]) -> [Option<Vector3<f64>>; 2] {
        match &self.kind {
            JointKind::Hinge { axis1, .. } => [Some(bodies[self.b1].rot * axis1), None],
            JointKind::Universal { axis1, axis2, .. } => [
                Some(bodies[self.b1].rot * axis1),
                Some(Self::rot2(bodies, self.b2) * axis2),
            ],
            JointKind::Fixed { .. } => [None, None],
        }
    }

    /// The angle of DoF `k` (0 or 1), rad.
    pub fn angle(&self, bodies: &[Body], k: usize) -> f64 {
        let q1 = &bodies[self.b1].q;
        let q2 = Self::q2(bodies, self.b2);
        match &self.kind {
            JointKind::Hinge { axis1, qrel, .. } if k == 0 => {
                let qq = q_mul(&q_conj(q1), &q2);
                angle_from_relative_quat(&q_mul(&qq, &q_conj(qrel)), axis1)
            }
            JointKind::Universal {
                axis1,
                axis2,
                qrel1,
                qrel2,
                ..
            } => {
                let [Some(a1), Some(a2)] = self.world_axes(bodies) else {
                    return 0.0;
                };
                if k == 0 {
                    let cross = q_from_2_axes(&a1, &a2);
                    let qq = q_mul(&q_conj(q1), &cross);
                    angle_from_relative_quat(&q_mul(&qq, &q_conj(qrel1)), axis1)
                } else {
                    let cross = q_from_2_axes(&a2, &a1);
                    let qq = q_mul(&q_conj(&q2), &cross);
                    -angle_from_relative_quat(&q_mul(&qq, &q_conj(qrel2)), axis2)
                }
            }
            _ => 0.0,
        }
    }

    /// The rate of DoF `k`: the relative angular velocity about its world axis, rad/s.
    pub fn rate(&self, bodies: &[Body], k: usize) -> f64 {
        let Some(ax) = self.world_axes(bodies)[k.min(1)] else {
            return 0.0;
        };
        let mut w = bodies[self.b1].ang_vel;
        if let Some(b) = self.b2 {
            w -= bodies[b].ang_vel;
        }
        w.dot(&ax)
    }

    /// The three ball-and-socket rows (ODE's `setBall`).
    fn ball_rows(&self, bodies: &[Body], k: f64, out: &mut Vec<(Row, Status)>) {
        let p1 = &bodies[self.b1];
        let a1 = p1.rot * self.anchor1;
        let cm1 = cross_minus(&a1);
        let (a2, p2, cp2) = match self.b2 {
            Some(b) => {
                let body = &bodies[b];
                let a2 = body.rot * self.anchor2;
                let m = cross_minus(&a2);
                // +[a2]× = −(−[a2]×).
                let cp = [m[0].map(|v| -v), m[1].map(|v| -v), m[2].map(|v| -v)];
                (a2, body.pos, cp)
            }
            None => (self.anchor2, Vector3::zeros(), [[0.0; 3]; 3]),
        };
        for i in 0..3 {
            let mut e = [0.0; 3];
            e[i] = 1.0;
            let j1 = row6(e, cm1[i]);
            let j2 = row6(e.map(|v| -v), cp2[i]);
            let c = k * (a2[i] + p2[i] - a1[i] - p1.pos[i]);
            out.push((Row::equality(j1, j2, c, 0.0), Status::Free));
        }
    }

    /// Appends this step's rows (CFM 0 on the joint's own rows: the caller sets the world
    /// CFM on them) and applies the explicit motor torques of axes at a stop. `fps` = 1/h,
    /// `erp` and `cfm` = the world's.
    pub fn rows(
        &mut self,
        bodies: &mut [Body],
        fps: f64,
        erp: f64,
        cfm: f64,
        out: &mut Vec<(Row, Status)>,
    ) {
        let k = fps * erp;
        let start = out.len();
        self.ball_rows(bodies, k, out);
        // Angles first (immutable borrow), then the limit tests.
        let angles = [self.angle(bodies, 0), self.angle(bodies, 1)];
        let axes = self.world_axes(bodies);
        let (b1, b2) = (self.b1, self.b2);
        match &mut self.kind {
            JointKind::Hinge { axis2, limot, .. } => {
                let ax1 = axes[0].unwrap_or_else(Vector3::z);
                let ax2 = Self::rot2(bodies, b2) * *axis2;
                let (p, q) = super::body::plane_space(&ax1);
                let b = ax1.cross(&ax2);
                for d in [p, q] {
                    out.push((
                        Row::equality(ang6(&d), ang6(&-d), k * b.dot(&d), 0.0),
                        Status::Free,
                    ));
                }
                for v in out[start..].iter_mut() {
                    v.0.cfm = cfm;
                }
                test_limit(limot, angles[0]);
                if let Some(r) = limot.row(&ax1, fps, bodies, b1, b2) {
                    out.push((r, limot.status));
                }
            }
            JointKind::Universal { limot, .. } => {
                let (Some(ax1), Some(ax2)) = (axes[0], axes[1]) else {
                    return;
                };
                let p = ax1.cross(&ax2);
                let n = p.norm();
                let p = if n > 0.0 { p / n } else { Vector3::x() };
                out.push((
                    Row::equality(ang6(&p), ang6(&-p), -k * ax1.dot(&ax2), 0.0),
                    Status::Free,
                ));
                for v in out[start..].iter_mut() {
                    v.0.cfm = cfm;
                }
                for (i, ax) in [ax1, ax2].iter().enumerate() {
                    test_limit(&mut limot[i], angles[i]);
                    if let Some(r) = limot[i].row(ax, fps, bodies, b1, b2) {
                        out.push((r, limot[i].status));
                    }
                }
            }
            JointKind::Fixed { qrel } => {
                let q1 = bodies[b1].q;
                let qq = q_mul(&q_conj(&q1), &Self::q2(bodies, b2));
                let mut qerr = q_mul(&qq, &q_conj(qrel));
                if qerr[0] < 0.0 {
                    qerr = [qerr[0], -qerr[1], -qerr[2], -qerr[3]];
                }
                let e = bodies[b1].rot * Vector3::new(qerr[1], qerr[2], qerr[3]);
                for i in 0..3 {
                    let mut a = Vector3::zeros();
                    a[i] = 1.0;
                    out.push((
                        Row::equality(ang6(&a), ang6(&-a), 2.0 * k * e[i], 0.0),
                        Status::Free,
                    ));
                }
                for v in out[start..].iter_mut() {
                    v.0.cfm = cfm;
                }
            }
        }
    }

    /// Stores the statuses the solve left on the joint's limit-motor rows (`rows` as pushed by
    /// [`Joint::rows`]) for the next step's warm start.
    pub fn keep_statuses(&mut self, statuses: &[Status]) {
        let fixed_rows = match self.kind {
            JointKind::Hinge { .. } => 5,
            JointKind::Universal { .. } => 4,
            JointKind::Fixed { .. } => 6,
        };
        let mut i = fixed_rows;
        for l in self.limots_mut() {
            if l.active() {
                if let Some(&s) = statuses.get(i) {
                    l.status = s;
                }
                i += 1;
            } else {
                l.status = Status::Free;
            }
        }
    }
}

/// ODE's per-step stop test; a changed stop state forgets the warm start (the row means
/// something else now).
fn test_limit(limot: &mut LimitMotor, angle: f64) {
    let before = limot.limit;
    if limot.has_limits() {
        limot.test(angle);
    }
    if limot.limit != before {
        limot.status = Status::Free;
    }
    if limot.limit == Limit::None && limot.fmax <= 0.0 {
        limot.status = Status::Free;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hinge_angle_is_the_childs_counter_clockwise_turn() {
        for angle in [0.3f64, -1.2, 2.9, -3.0] {
            let rel = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::x_axis(), angle);
            let q1 = [rel.w, rel.i, rel.j, rel.k];
            let qrel = [1.0, 0.0, 0.0, 0.0];
            let q = q_mul(&q_mul(&q_conj(&q1), &[1.0, 0.0, 0.0, 0.0]), &q_conj(&qrel));
            let a = angle_from_relative_quat(&q, &Vector3::x());
            assert!((a - angle).abs() < 1e-12, "{a} vs {angle}");
        }
    }
}
