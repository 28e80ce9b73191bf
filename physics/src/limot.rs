//! ODE's joint limit and motor (`dxJointLimitMotor`): the one extra row a powered or limited
//! axis adds, and the motor torque ODE applies directly while the axis sits at a stop.

use nalgebra::Vector3;

use super::body::Body;
use super::rows::{Row, Status};

/// Which stop an axis is at (ODE's `limit`: 0, 1 = low, 2 = high).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Limit {
    /// Strictly between the stops.
    #[default]
    None,
    /// At or below the low stop.
    Low,
    /// At or above the high stop.
    High,
}

/// Limit and motor parameters of one rotational axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitMotor {
    /// Desired velocity, rad/s (ODE's `dParamVel`).
    pub vel: f64,
    /// Maximum motor torque, N·m (`dParamFMax`; 0 = unpowered).
    pub fmax: f64,
    /// Low stop, rad (`-∞` = none).
    pub lo_stop: f64,
    /// High stop, rad (`+∞` = none).
    pub hi_stop: f64,
    /// Share of the motor torque applied when powering away from a stop (`dParamFudgeFactor`).
    pub fudge: f64,
    /// CFM of the motor row (`dParamCFM`).
    pub normal_cfm: f64,
    /// ERP of the stop row (`dParamStopERP`).
    pub stop_erp: f64,
    /// CFM of the stop row (`dParamStopCFM`).
    pub stop_cfm: f64,
    /// Restitution of the stops (`dParamBounce`).
    pub bounce: f64,
    /// The stop the axis was found at by the last [`LimitMotor::test`].
    pub limit: Limit,
    /// Angle past the stop, rad.
    pub limit_err: f64,
    /// Active-set status of the axis' row in the last step (warm start).
    pub status: Status,
}

impl LimitMotor {
    /// ODE's defaults for a world with global `erp` and `cfm`.
    pub fn new(erp: f64, cfm: f64) -> LimitMotor {
        LimitMotor {
            vel: 0.0,
            fmax: 0.0,
            lo_stop: f64::NEG_INFINITY,
            hi_stop: f64::INFINITY,
            fudge: 1.0,
            normal_cfm: cfm,
            stop_erp: erp,
            stop_cfm: cfm,
            bounce: 0.0,
            limit: Limit::None,
            limit_err: 0.0,
            status: Status::Free,
        }
    }

    /// Whether a stop test applies (ODE only tests rotational limits with a stop inside
    /// ±π and ordered stops).
    pub fn has_limits(&self) -> bool {
        (self.lo_stop >= -std::f64::consts::PI || self.hi_stop <= std::f64::consts::PI)
            && self.lo_stop <= self.hi_stop
    }

    /// ODE's `testRotationalLimit`: records whether `angle` is at or past a stop.
    pub fn test(&mut self, angle: f64) -> bool {
        if angle <= self.lo_stop {
            self.limit = Limit::Low;
            self.limit_err = angle - self.lo_stop;
            true
        } else if angle >= self.hi_stop {
            self.limit = Limit::High;
            self.limit_err = angle - self.hi_stop;
            true
        } else {
            self.limit = Limit::None;
            false
        }
    }

    /// Whether the axis adds a row this step.
    pub fn active(&self) -> bool {
        self.fmax > 0.0 || self.limit != Limit::None
    }

    /// ODE's `addLimot` for a rotational axis `ax` (world, unit) between `b1` and `b2`
    /// (`None` = the world): the row, and, at a stop while powered, the motor torque applied
    /// straight to the bodies (the full FMax into the stop, FMax × fudge out of it).
    pub fn row(
        &self,
        ax: &Vector3<f64>,
        fps: f64,
        bodies: &mut [Body],
        b1: usize,
        b2: Option<usize>,
    ) -> Option<Row> {
        if !self.active() {
            return None;
        }
        let a = [0.0, 0.0, 0.0, ax.x, ax.y, ax.z];
        let mut row = Row::equality(a, a.map(|v| -v), 0.0, self.normal_cfm);
        let mut powered = self.fmax > 0.0;
        if self.limit != Limit::None && self.lo_stop == self.hi_stop {
            powered = false;
        }
        if powered {
            row.cfm = self.normal_cfm;
            if self.limit == Limit::None {
                row.c = self.vel;
                row.lo = -self.fmax;
                row.hi = self.fmax;
            } else {
                let mut fm = self.fmax;
                if self.vel > 0.0 || (self.vel == 0.0 && self.limit == Limit::High) {
                    fm = -fm;
                }
                let away = (self.limit == Limit::Low && self.vel > 0.0)
                    || (self.limit == Limit::High && self.vel < 0.0);
                if away {
                    fm *= self.fudge;
                }
                bodies[b1].torque -= ax * fm;
                if let Some(b) = b2 {
                    bodies[b].torque += ax * fm;
                }
            }
        }
        if self.limit != Limit::None {
            row.c = -fps * self.stop_erp * self.limit_err;
            row.cfm = self.stop_cfm;
            if self.lo_stop == self.hi_stop {
                row.lo = f64::NEG_INFINITY;
                row.hi = f64::INFINITY;
            } else {
                if self.limit == Limit::Low {
                    row.lo = 0.0;
                    row.hi = f64::INFINITY;
                } else {
                    row.lo = f64::NEG_INFINITY;
                    row.hi = 0.0;
                }
                if self.bounce > 0.0 {
                    let mut vel = bodies[b1].ang_vel.dot(ax);
                    if let Some(b) = b2 {
                        vel -= bodies[b].ang_vel.dot(ax);
                    }
                    if self.limit == Limit::Low {
                        if vel < 0.0 {
                            let newc = -self.bounce * vel;
                            if newc > row.c {
                                row.c = newc;
                            }
                        }
                    } else if vel > 0.0 {
                        let newc = -self.bounce * vel;
                        if newc < row.c {
                            row.c = newc;
                        }
                    }
                }
            }
        }
        Some(row)
    }
}
