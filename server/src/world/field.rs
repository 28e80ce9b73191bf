//! The soccer field's physical part (§5.1-§5.2): goals, boundary walls, the goal sensor
//! volumes and the ball, built from the project's field scene (`spark_rsg::SOCCER_FIELD`).
//!
//! The ground plane is [`super::contact::add_ground`]. Everything else comes from the field
//! file: every body-less box collider is a static solid (goal posts, crossbar, back wall and
//! the four boundary walls), a box collider with a recorder is a goal's sensor volume, and the
//! one body is the ball.
//!
//! # What differs from SimSpark
//!
//! * **Posts, crossbar, back wall and walls are solid** for the ball and the robots. SimSpark's
//!   colliders for them have no contact handler, so as the code reads they let everything
//!   through (§10 item 23, open question §11.1).
//! * **Ball surface**: restitution 0.8 against everything (SimSpark: bounce 0.8 once the
//!   approach is faster than 0.8 m/s; rapier has no per-contact threshold, and its restitution
//!   is solved after the step, so slow contacts barely bounce anyway). The ball's soft
//!   ERP/CFM are not modelled: contact softness is one world-wide setting in rapier.
//! * **Drag**: SimSpark's `DragController` force −0.01·v and torque −0.00005·ω become rapier's
//!   implicit damping of the same size (0.01 / mass, 0.00005 / inertia, in 1/s).
//! * The ball has continuous collision detection, so a hard shot cannot tunnel through a 4 cm
//!   post in one 20 ms step.
//! * **Rolling on the ground is solved analytically** ([`Field::roll`]): with a 20 ms step a
//!   rolling 4.2 cm ball turns about 1 rad per step, and rapier's contact then loses most of
//!   its speed (measured: a ball sent sliding at 3 m/s rolled at 0.8 m/s after 0.5 s, at
//!   dt = 5 ms at the 2.14 m/s a rigid sphere keeps). While the ball touches nothing but the
//!   ground, each step keeps its angular momentum about the contact point (what an infinitely
//!   rough ground, ODE's μ = ∞, conserves), less SimSpark's drag, and sets the rolling state
//!   it implies; spin about the vertical is kept. Kicks, bounces and posts stay rapier's.

use nalgebra::{Isometry3, Point3, Vector3};
use rapier3d::prelude::*;
use spark_rsg::PhysicsView;
use spark_rsg::robot::Shape;

use super::contact::{self, ContactConfig};
use super::convert::{pose_to_r, vec_from_r, vec_to_r};

/// Ball radius, m (§5.1).
pub const BALL_RADIUS: f64 = 0.042;
/// Ball mass, kg (§5.1).
pub const BALL_MASS: f64 = 0.026;
/// Ball restitution (§4.5).
const BALL_BOUNCE: f32 = 0.8;
/// SimSpark's ball drag (§4.5): linear (N per m/s) and angular (N·m per rad/s).
const BALL_DRAG: (f64, f64) = (0.01, 0.00005);

/// The collision-group bit of the ball: robots (bits 1-30) and statics touch it, and the goal
/// sensors see only it.
pub(crate) const BALL_BIT: u32 = 31;

/// The goals, walls and ball in the world.
pub(crate) struct Field {
    /// The ball's body.
    pub(crate) ball: RigidBodyHandle,
    /// The ball's collider.
    pub(crate) ball_collider: ColliderHandle,
    /// Goal sensor volumes with the sign of their goal's x (−1 left goal, +1 right goal).
    pub(crate) goal_sensors: Vec<(ColliderHandle, f64)>,
    /// Where the ball starts (the centre spot).
    pub(crate) ball_home: Vector3<f64>,
}

/// The field scene's physics view (the built-in file; `None` with a log line if it fails).
fn field_view() -> Option<PhysicsView> {
    match spark_rsg::load_robot(&spark_rsg::SearchPath::new(), spark_rsg::SOCCER_FIELD, &[]) {
        Ok(v) => Some(v),
        Err(e) => {
            tracing::error!("cannot load the soccer field scene: {e}");
            None
        }
    }
}

/// Collision groups of the static field parts (same as the ground).
fn static_groups() -> InteractionGroups {
    InteractionGroups::new(Group::GROUP_1, Group::ALL, InteractionTestMode::And)
}

/// Adds goals, walls, sensors and the ball. Without a field scene only a ball is added.
pub(crate) fn add_field(phys: &mut PhysicsWorld, cfg: &ContactConfig) -> Field {
    let view = field_view();
    let statics = phys.bodies.insert(RigidBodyBuilder::fixed().build());
    let mut goal_sensors = Vec::new();
    let mut ball_home = Vector3::new(0.0, 0.0, BALL_RADIUS);
    if let Some(view) = &view {
        for c in view.colliders.iter().filter(|c| c.body.is_none()) {
            let Some(shape @ Shape::Box { .. }) = c.shape else {
                continue;
            };
            let Some(shared) = contact::shape(&shape) else {
                continue;
            };
            let builder = ColliderBuilder::new(shared).position(pose_to_r(&c.pose));
            let builder = if c.recorder {
                builder
                    .sensor(true)
                    .collision_groups(InteractionGroups::new(
                        Group::GROUP_1,
                        Group::from_bits_truncate(1 << BALL_BIT),
                        InteractionTestMode::And,
                    ))
            } else {
                builder
                    .friction(cfg.friction as f32)
                    .restitution(0.0)
                    .collision_groups(static_groups())
            };
            let h = phys
                .colliders
                .insert_with_parent(builder, statics, &mut phys.bodies);
            if c.recorder {
                goal_sensors.push((h, c.pose.translation.vector.x.signum()));
            }
        }
        if let Some(b) = view.bodies.iter().find(|b| b.name == "Ball") {
            ball_home = b.pose.translation.vector;
        }
    }
    let (ball, ball_collider) = add_ball(phys, cfg, ball_home);
    Field {
        ball,
        ball_collider,
        goal_sensors,
        ball_home,
    }
}

/// The ball: a sphere of SimSpark's mass and radius, uniform inertia, drag as damping.
fn add_ball(
    phys: &mut PhysicsWorld,
    cfg: &ContactConfig,
    at: Vector3<f64>,
) -> (RigidBodyHandle, ColliderHandle) {
    let inertia = 0.4 * BALL_MASS * BALL_RADIUS * BALL_RADIUS;
    let body = RigidBodyBuilder::dynamic()
        .pose(pose_to_r(&Isometry3::translation(at.x, at.y, at.z)))
        .additional_mass_properties(MassProperties::new(
            Vector::ZERO,
            BALL_MASS as f32,
            Vector::splat(inertia as f32),
        ))
        .linear_damping((BALL_DRAG.0 / BALL_MASS) as f32)
        .angular_damping((BALL_DRAG.1 / inertia) as f32)
        .ccd_enabled(true)
        .can_sleep(false)
        .build();
    let body = phys.bodies.insert(body);
    let me = Group::from_bits_truncate(1 << BALL_BIT);
    let collider = ColliderBuilder::ball(BALL_RADIUS as f32)
        .density(0.0)
        .friction(cfg.friction as f32)
        .restitution(BALL_BOUNCE)
        .restitution_combine_rule(CoefficientCombineRule::Max)
        .collision_groups(InteractionGroups::new(
            me,
            Group::ALL,
            InteractionTestMode::And,
        ));
    let collider = phys
        .colliders
        .insert_with_parent(collider, body, &mut phys.bodies);
    (body, collider)
}

/// The ball's velocities before a step, for [`Field::roll`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct BallBefore {
    v: Vector3<f64>,
    w: Vector3<f64>,
    on_ground: bool,
}

impl Field {
    /// The ball's state before a step.
    pub(crate) fn before_step(&self, phys: &PhysicsWorld) -> Option<BallBefore> {
        let b = phys.bodies.get(self.ball)?;
        let z = b.translation().z as f64;
        let v = vec_from_r(b.linvel());
        Some(BallBefore {
            v,
            w: vec_from_r(b.angvel()),
            on_ground: z <= BALL_RADIUS + 0.003 && v.z.abs() < 0.1,
        })
    }

    /// After a step of `dt`: a ball that was and is on the ground touching nothing else rolls
    /// without slipping with the angular momentum about its contact point it had before the
    /// step, reduced by SimSpark's drag (see the module doc).
    pub(crate) fn roll(&self, phys: &mut PhysicsWorld, before: Option<BallBefore>, dt: f64) {
        let Some(pre) = before.filter(|b| b.on_ground) else {
            return;
        };
        let me = self.ball_collider;
        let mut ground = false;
        for pair in phys
            .contact_pairs_with(me)
            .filter(|p| p.has_any_active_contact())
        {
            let other = if pair.collider1 == me {
                pair.collider2
            } else {
                pair.collider1
            };
            match phys.colliders.get(other) {
                Some(c) if c.shape().as_halfspace().is_some() => ground = true,
                _ => return,
            }
        }
        let Some(b) = phys.bodies.get_mut(self.ball) else {
            return;
        };
        if !ground || b.translation().z as f64 > BALL_RADIUS + 0.003 {
            return;
        }
        let (m, r) = (BALL_MASS, BALL_RADIUS);
        let inertia = 0.4 * m * r * r;
        let up = Vector3::z();
        let mut l = pre.w * inertia + (up * r).cross(&pre.v) * m;
        l.z = 0.0;
        // Rolling decay rate of a rough sphere under linear and angular drag.
        let rate = (BALL_DRAG.0 + BALL_DRAG.1 / (r * r)) / (m + inertia / (r * r));
        let l = l / (1.0 + dt * rate);
        let v = l.cross(&up) / (inertia / r + m * r);
        let spin = vec_from_r(b.angvel()).z;
        let w = up.cross(&v) / r + up * spin;
        let vz = b.linvel().z as f64;
        b.set_linvel(vec_to_r(&Vector3::new(v.x, v.y, vz)), true);
        b.set_angvel(vec_to_r(&w), true);
    }

    /// The ball centre, world frame.
    pub(crate) fn ball_position(&self, phys: &PhysicsWorld) -> Point3<f64> {
        phys.bodies
            .get(self.ball)
            .map(|b| Point3::from(vec_from_r(b.translation())))
            .unwrap_or_else(|| Point3::from(self.ball_home))
    }

    /// The ball's linear velocity, world frame.
    pub(crate) fn ball_velocity(&self, phys: &PhysicsWorld) -> Vector3<f64> {
        phys.bodies
            .get(self.ball)
            .map(|b| vec_from_r(b.linvel()))
            .unwrap_or_else(Vector3::zeros)
    }

    /// Teleports the ball (velocities kept) and/or sets its linear velocity (spin zeroed).
    pub(crate) fn set_ball(
        &self,
        phys: &mut PhysicsWorld,
        pos: Option<Vector3<f64>>,
        vel: Option<Vector3<f64>>,
    ) {
        let Some(b) = phys.bodies.get_mut(self.ball) else {
            return;
        };
        if let Some(p) = pos {
            b.set_translation(vec_to_r(&p), true);
        }
        if let Some(v) = vel {
            b.set_linvel(vec_to_r(&v), true);
            b.set_angvel(Vector::ZERO, true);
        }
    }

    /// The sign of the goal (−1 left, +1 right) whose sensor volume the ball touches.
    pub(crate) fn goal_touched(&self, phys: &PhysicsWorld) -> Option<f64> {
        self.goal_sensors
            .iter()
            .find(|(h, _)| phys.intersection_pair(*h, self.ball_collider) == Some(true))
            .map(|(_, sign)| *sign)
    }

    /// Colliders in contact with the ball after the last step.
    pub(crate) fn ball_contacts<'a>(
        &self,
        phys: &'a PhysicsWorld,
    ) -> impl Iterator<Item = ColliderHandle> + 'a {
        let me = self.ball_collider;
        phys.contact_pairs_with(me)
            .filter(|p| p.has_any_active_contact())
            .map(move |p| {
                if p.collider1 == me {
                    p.collider2
                } else {
                    p.collider1
                }
            })
    }
}

#[cfg(test)]
mod tests {
    use crate::world::{World, WorldConfig};

    fn run(world: &mut World, cycles: usize) {
        for _ in 0..cycles {
            world.step();
        }
    }

    #[test]
    fn the_ball_rests_on_the_centre_spot_and_a_rolled_ball_stops() {
        let mut world = World::new(WorldConfig::default());
        run(&mut world, 50);
        let b = world.ball_position();
        assert!(b.x.abs() < 1e-3 && b.y.abs() < 1e-3, "{b:?}");
        assert!(
            (b.z - super::BALL_RADIUS).abs() < 2e-3,
            "resting on the ground: {b:?}"
        );
        world.set_ball(None, Some([3.0, 0.0, 0.0]));
        world.step();
        let v = world.ball_velocity().x;
        assert!((v - 3.0 * 5.0 / 7.0).abs() < 0.05, "rolling at once: {v}");
        run(&mut world, 1500);
        let b = world.ball_position();
        let v = world.ball_velocity().norm();
        assert!(v < 0.05, "stopped after 30 s: {v} m/s at {b:?}");
        // A rough sphere: 5/7 of the slide becomes rolling (2.14 m/s), which SimSpark's drag
        // takes down at about 1.05/s: some 2 m.
        assert!(b.x > 1.7 && b.x < 2.5, "rolled about 2 m: {b:?}");
    }

    #[test]
    fn posts_crossbar_and_walls_stop_the_ball() {
        let mut world = World::new(WorldConfig::default());
        // At the right goal's +y post (y = 1.07, 4 cm thick, from x = 15 to 15.6).
        world.set_ball(Some([14.0, 1.07, 0.3]), Some([8.0, 0.0, 0.0]));
        run(&mut world, 30);
        let b = world.ball_position();
        assert!(b.x < 15.0, "bounced off the post: {b:?}");
        // Into the back wall of the left goal through the mouth: it stays in the goal.
        world.set_ball(Some([-14.0, 0.0, 0.2]), Some([-10.0, 0.0, 0.0]));
        run(&mut world, 30);
        let b = world.ball_position();
        assert!(b.x > -15.6, "held by the back wall: {b:?}");
        // Over the crossbar (z = 0.82) it cannot pass under: the bar stops a ball at z 0.8.
        world.set_ball(Some([13.0, 0.0, 0.82]), Some([10.0, 0.0, 0.0]));
        run(&mut world, 10);
        assert!(world.ball_position().x < 15.0 + super::BALL_RADIUS);
        // A boundary wall (x = 25) turns the ball back.
        world.set_ball(Some([22.0, 5.0, 0.5]), Some([15.0, 0.0, 0.0]));
        run(&mut world, 50);
        let b = world.ball_position();
        assert!(b.x < 24.5, "stopped by the wall: {b:?}");
    }
}
