//! ODE's contact joint: one point where body 1 touches body 2 (or the static world), made
//! anew every step from the collision test, with the two surfaces' parameters mixed.

use nalgebra::Vector3;

use super::body::{Body, plane_space};
use super::rows::{Row, Status};

/// Contact surface parameters of one collider (SimSpark's `ContactJointHandler`). A mode that
/// is `None` is off.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Surface {
    /// Coulomb friction coefficient (`f64::INFINITY` = no sliding limit, SimSpark's default).
    pub mu: f64,
    /// Soft ERP of the normal row.
    pub soft_erp: Option<f64>,
    /// Soft CFM of the normal row.
    pub soft_cfm: Option<f64>,
    /// Force-dependent slip: the CFM of the friction rows.
    pub slip: Option<f64>,
    /// Restitution and the approach speed it needs.
    pub bounce: Option<(f64, f64)>,
}

impl Default for Surface {
    fn default() -> Self {
        Surface {
            mu: f64::INFINITY,
            soft_erp: None,
            soft_cfm: None,
            slip: None,
            bounce: None,
        }
    }
}

/// SimSpark's `MixValues`: the average where both surfaces set a mode, the one value where one
/// does, off where neither does.
fn mix(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(x), Some(y)) => Some((x + y) / 2.0),
        (Some(x), None) | (None, Some(x)) => Some(x),
        (None, None) => None,
    }
}

impl Surface {
    /// The surface of a contact between colliders with surfaces `self` and `other`
    /// (SimSpark's `CalcSurfaceParam`; μ is averaged as `μ₁/2 + μ₂/2` so ∞ stays ∞).
    pub fn mixed(&self, other: &Surface) -> Surface {
        let bounce = match (self.bounce, other.bounce) {
            (Some(a), Some(b)) => Some(((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0)),
            (Some(a), None) | (None, Some(a)) => Some(a),
            (None, None) => None,
        };
        Surface {
            mu: self.mu * 0.5 + other.mu * 0.5,
            soft_erp: mix(self.soft_erp, other.soft_erp),
            soft_cfm: mix(self.soft_cfm, other.soft_cfm),
            slip: mix(self.slip, other.slip),
            bounce,
        }
    }
}

/// One contact point (ODE's `dContactGeom` with the mixed surface).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Contact point, world frame.
    pub pos: Vector3<f64>,
    /// Unit normal, pointing the way body 1 must move to separate.
    pub normal: Vector3<f64>,
    /// Penetration depth, m (≥ 0).
    pub depth: f64,
    /// Body 1.
    pub b1: usize,
    /// Body 2 (`None` = the static world).
    pub b2: Option<usize>,
    /// The mixed surface.
    pub surface: Surface,
}

/// World contact parameters (ODE's `dWorldSetContactSurfaceLayer`, `...MaxCorrectingVel`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactParams {
    /// Depth left uncorrected, m.
    pub surface_layer: f64,
    /// Cap on the correcting velocity, m/s.
    pub max_correcting_vel: f64,
}

impl Contact {
    /// The contact's rows (ODE's `dxJointContact::getInfo2`): the normal row, then the two
    /// friction rows when μ > 0. `erp`/`cfm` are the world's, used where the surface has no
    /// soft ERP/CFM.
    pub fn rows(
        &self,
        bodies: &[Body],
        fps: f64,
        erp: f64,
        cfm: f64,
        params: &ContactParams,
        out: &mut Vec<(Row, Status)>,
    ) {
        let n = self.normal;
        let c1 = self.pos - bodies[self.b1].pos;
        let c2 = self.b2.map(|b| self.pos - bodies[b].pos);
        let jac = |d: &Vector3<f64>| -> ([f64; 6], [f64; 6]) {
            let a1 = c1.cross(d);
            let j1 = [d.x, d.y, d.z, a1.x, a1.y, a1.z];
            let j2 = match c2 {
                Some(c2) => {
                    let a2 = c2.cross(d);
                    [-d.x, -d.y, -d.z, -a2.x, -a2.y, -a2.z]
                }
                None => [0.0; 6],
            };
            (j1, j2)
        };
        let s = &self.surface;
        let (j1, j2) = jac(&n);
        let erp = s.soft_erp.unwrap_or(erp);
        let depth = (self.depth - params.surface_layer).max(0.0);
        let mut c = (fps * erp * depth).min(params.max_correcting_vel);
        if let Some((bounce, bounce_vel)) = s.bounce {
            let mut outgoing = super::rows::dot6(&j1, &vel6(&bodies[self.b1]));
            if let Some(b) = self.b2 {
                outgoing += super::rows::dot6(&j2, &vel6(&bodies[b]));
            }
            if bounce_vel >= 0.0 && -outgoing > bounce_vel {
                let newc = -bounce * outgoing;
                if newc > c {
                    c = newc;
                }
            }
        }
        out.push((
            Row {
                j1,
                j2,
                c,
                cfm: s.soft_cfm.unwrap_or(cfm),
                lo: 0.0,
                hi: f64::INFINITY,
            },
            Status::Free,
        ));
        if s.mu > 0.0 {
            let (t1, t2) = plane_space(&n);
            for t in [t1, t2] {
                let (j1, j2) = jac(&t);
                out.push((
                    Row {
                        j1,
                        j2,
                        c: 0.0,
                        cfm: s.slip.unwrap_or(cfm),
                        lo: -s.mu,
                        hi: s.mu,
                    },
                    Status::Free,
                ));
            }
        }
    }
}

fn vel6(b: &Body) -> [f64; 6] {
    let (v, w) = (b.lin_vel, b.ang_vel);
    [v.x, v.y, v.z, w.x, w.y, w.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn surfaces_mix_as_simspark() {
        let robot = Surface {
            soft_erp: Some(0.6),
            soft_cfm: Some(1e-4),
            slip: Some(5e-3),
            ..Surface::default()
        };
        let field = Surface {
            soft_erp: Some(0.2),
            slip: Some(5e-3),
            ..Surface::default()
        };
        let m = robot.mixed(&field);
        assert_eq!(m.mu, f64::INFINITY);
        assert!((m.soft_erp.unwrap() - 0.4).abs() < 1e-12);
        assert_eq!(m.soft_cfm, Some(1e-4));
        assert_eq!(m.bounce, None);
    }
}
