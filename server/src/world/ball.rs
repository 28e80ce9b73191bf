//! The world's soccer queries: the ball, goal sensors, who touches the ball, which robots touch
//! each other, and robot footprints for the referee.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::prelude::*;
use spark_protocol::agent::Side;

use super::convert::rot_from_r;
use super::{RobotId, World, finite};

impl World {
    /// The ball centre, world frame.
    pub fn ball_position(&self) -> Point3<f64> {
        self.field.ball_position(&self.phys)
    }

    /// The ball's pose (centre and spin orientation), for monitors.
    pub fn ball_pose(&self) -> Isometry3<f64> {
        let p = self.ball_position();
        let rot = self
            .phys
            .bodies
            .get(self.field.ball)
            .map(|b| rot_from_r(*b.rotation()))
            .unwrap_or_else(UnitQuaternion::identity);
        Isometry3::from_parts(Translation3::from(p.coords), rot)
    }

    /// The ball's linear velocity, world frame, m/s.
    pub fn ball_velocity(&self) -> Vector3<f64> {
        self.field.ball_velocity(&self.phys)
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
            &mut self.phys,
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
        self.field.goal_touched(&self.phys).map(
            |sign| {
                if sign < 0.0 { Side::Left } else { Side::Right }
            },
        )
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
        let mut r = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for &h in &robot.colliders {
            let Some(c) = self.phys.colliders.get(h) else {
                continue;
            };
            let aabb = c.compute_aabb();
            r[0] = r[0].min(aabb.mins.x as f64);
            r[1] = r[1].min(aabb.mins.y as f64);
            r[2] = r[2].max(aabb.maxs.x as f64);
            r[3] = r[3].max(aabb.maxs.y as f64);
        }
        r[0].is_finite().then_some(r)
    }

    /// The robot owning a collider (robot colliders carry id + 1 as user data, see
    /// [`World::spawn_robot`]).
    fn owner(&self, h: ColliderHandle) -> Option<RobotId> {
        let tag = self.phys.colliders.get(h)?.user_data;
        let id = RobotId(u32::try_from(tag.checked_sub(1)?).ok()?);
        self.robots.contains_key(&id).then_some(id)
    }

    /// Adds the robots touching the ball after one substep.
    pub(super) fn collect_ball_touches(&mut self) {
        let touching: Vec<ColliderHandle> = self.field.ball_contacts(&self.phys).collect();
        for h in touching {
            if let Some(id) = self.owner(h)
                && let Err(at) = self.ball_touchers.binary_search(&id)
            {
                self.ball_touchers.insert(at, id);
            }
        }
    }

    /// Finds the pairs of robots in contact after the step.
    pub(super) fn collect_robot_contacts(&mut self) {
        self.robot_contacts.clear();
        if self.robots.len() < 2 {
            return;
        }
        let mut pairs = Vec::new();
        for (&id, robot) in &self.robots {
            for &h in &robot.colliders {
                for pair in self.phys.contact_pairs_with(h) {
                    if !pair.has_any_active_contact() {
                        continue;
                    }
                    let other = if pair.collider1 == h {
                        pair.collider2
                    } else {
                        pair.collider1
                    };
                    if let Some(o) = self.owner(other)
                        && o > id
                    {
                        pairs.push((id, o));
                    }
                }
            }
        }
        pairs.sort();
        pairs.dedup();
        self.robot_contacts = pairs;
    }
}
