//! The world's soccer queries: the ball, goal sensors, who touches the ball, which robots touch
//! each other, and robot footprints for the referee.

use nalgebra::{Isometry3, Point3, Translation3, Vector3};
use spark_protocol::agent::Side;

use super::{RobotId, World, finite};

impl World {
    /// The ball centre, world frame.
    pub fn ball_position(&self) -> Point3<f64> {
        self.field.ball_position(&self.dynamics)
    }

    /// The ball's pose (centre and spin orientation), for monitors.
    pub fn ball_pose(&self) -> Isometry3<f64> {
        let b = self.dynamics.body(self.field.ball).pose();
        Isometry3::from_parts(Translation3::from(b.translation.vector), b.rotation)
    }

    /// The ball's linear velocity, world frame, m/s.
    pub fn ball_velocity(&self) -> Vector3<f64> {
        self.dynamics.body(self.field.ball).lin_vel
    }

    /// Trainer `(ball (pos ..) (vel ..))`: teleports the ball (velocity kept) and/or sets its
    /// linear velocity (spin zeroed). Non-finite numbers are logged and ignored.
    pub fn set_ball(&mut self, pos: Option<[f64; 3]>, vel: Option<[f64; 3]>) {
        let ok = |v: &Option<[f64; 3]>| v.is_none_or(|v| finite("ball", &v).is_ok());
        if !ok(&pos) || !ok(&vel) {
            tracing::warn!(?pos, ?vel, "ball command with non-finite numbers ignored");
            return;
        }
        self.field.set_ball(
            &mut self.dynamics,
            pos.map(Vector3::from),
            vel.map(Vector3::from),
        );
    }

    /// Puts the ball at rest at `pos` (referee placement).
    pub fn place_ball(&mut self, pos: [f64; 3]) {
        self.set_ball(Some(pos), Some([0.0; 3]));
    }

    /// Whose goal's sensor volume (§5.2) the ball touches after the last step: `Left` is the
    /// goal at x = −15 that the left team defends.
    pub fn goal_touched(&self) -> Option<Side> {
        self.field
            .goal_touched(&self.dynamics)
            .map(|sign| if sign < 0.0 { Side::Left } else { Side::Right })
    }

    /// Robots in contact with the ball at any substep of the last step, in id order.
    pub fn ball_touchers(&self) -> &[RobotId] {
        &self.ball_touchers
    }

    /// Pairs of robots in physical contact after the last step (lower id first), in order.
    pub fn robot_contacts(&self) -> &[(RobotId, RobotId)] {
        &self.robot_contacts
    }

    /// The robot's footprint on the ground: the x-y bounding rectangle of its colliders,
    /// `[min_x, min_y, max_x, max_y]`.
    pub fn robot_footprint(&self, id: RobotId) -> Option<[f64; 4]> {
        let robot = self.robots.get(&id)?;
        let (lo, hi) = robot.aabb(&self.dynamics);
        lo.x.is_finite().then_some([lo.x, lo.y, hi.x, hi.y])
    }
}
