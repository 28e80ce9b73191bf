//! The soccer field's physical part (§5.1-§5.2): the ground plane, goals, boundary walls, the
//! goal sensor volumes and the ball, built from the project's field scene
//! (`spark_rsg::SOCCER_FIELD`).
//!
//! As in SimSpark, every body-less box collider is a static solid (goal posts, crossbar, back
//! wall and the four boundary walls: SimSpark gives a collider without a contact handler its
//! default one, bounce 0.8 from 2 m/s, so they are solid, not the pass-through §10 item 23
//! supposed); a box collider with a recorder is a goal's sensor volume; the one body is the
//! ball, a sphere with SimSpark's surface (bounce 0.8 from 0.8 m/s, slip 0.6, soft ERP 0.5,
//! soft CFM 0.05) and drag (linear 0.01, angular 0.00005).

use nalgebra::{Matrix3, Point3, Vector3};
use spark_rsg::PhysicsView;
use spark_rsg::robot::Shape;

use super::build::{f32r, geom, surface};
use spark_physics::collide::{Geom, Placed};
use spark_physics::{Body, Dynamics, MassProps, Surface};

/// Ball radius, m (§5.1).
pub const BALL_RADIUS: f64 = 0.042;
/// Ball mass, kg (§5.1).
pub const BALL_MASS: f64 = 0.026;
/// SimSpark's ball drag (§4.5): linear (N per m/s) and angular (N·m per rad/s).
const BALL_DRAG: (f64, f64) = (0.01, 0.00005);

/// A static solid of the field.
pub(crate) struct Static {
    pub(crate) shape: Placed,
    pub(crate) surface: Surface,
}

/// The ground, goals, walls and ball in the world.
pub(crate) struct Field {
    /// The field plane's surface.
    pub(crate) ground: Surface,
    pub(crate) statics: Vec<Static>,
    /// Goal sensor volumes with the sign of their goal's x (−1 left goal, +1 right goal).
    pub(crate) goal_sensors: Vec<(Placed, f64)>,
    /// The ball's body.
    pub(crate) ball: usize,
    pub(crate) ball_radius: f64,
    pub(crate) ball_surface: Surface,
    pub(crate) ball_drag: (f64, f64),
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

/// The ball's surface if the field file has none.
fn ball_default_surface() -> Surface {
    Surface {
        mu: f64::INFINITY,
        soft_erp: Some(f32r(0.5)),
        soft_cfm: Some(f32r(0.05)),
        slip: Some(f32r(0.6)),
        bounce: Some((f32r(0.8), f32r(0.8))),
    }
}

/// Builds the field into `d`.
pub(crate) fn add_field(d: &mut Dynamics) -> Field {
    let view = field_view();
    let mut statics = Vec::new();
    let mut goal_sensors = Vec::new();
    let mut ground = surface(None);
    let mut ball_home = Vector3::new(0.0, 0.0, BALL_RADIUS);
    let mut ball_radius = BALL_RADIUS;
    let mut ball_mass = BALL_MASS;
    let mut ball_surface = ball_default_surface();
    let mut ball_drag = BALL_DRAG;
    if let Some(view) = &view {
        for c in view.colliders.iter() {
            match (c.body, c.shape) {
                (None, Some(Shape::Plane { .. })) => ground = surface(c.surfaces.first()),
                (None, Some(shape @ Shape::Box { .. })) => {
                    let Some(g) = geom(&shape) else {
                        continue;
                    };
                    let placed = Placed {
                        geom: g,
                        pos: c.pose.translation.vector.map(f32r),
                        rot: c.pose.rotation.to_rotation_matrix().into_inner(),
                    };
                    if c.recorder {
                        goal_sensors.push((placed, c.pose.translation.vector.x.signum()));
                    } else {
                        statics.push(Static {
                            shape: placed,
                            surface: surface(c.surfaces.first()),
                        });
                    }
                }
                (Some(b), Some(Shape::Sphere { radius })) if view.bodies[b].name == "Ball" => {
                    ball_radius = f32r(radius);
                    ball_surface = surface(c.surfaces.first());
                }
                _ => {}
            }
        }
        if let Some(b) = view.bodies.iter().find(|b| b.name == "Ball") {
            ball_home = b.pose.translation.vector;
            ball_mass = f32r(b.mass.unwrap_or(BALL_MASS));
            if let Some(drag) = b.drag {
                ball_drag = (
                    f32r(drag.linear.unwrap_or(BALL_DRAG.0)),
                    f32r(drag.angular.unwrap_or(BALL_DRAG.1)),
                );
            }
        }
    }
    let inertia = Vector3::repeat(0.4 * ball_mass * ball_radius * ball_radius);
    let pose = nalgebra::Isometry3::translation(ball_home.x, ball_home.y, ball_home.z);
    let body = Body::new(&pose, MassProps::diagonal(ball_mass, inertia))
        .expect("the ball's mass properties are positive");
    let ball = d.add_body(body);
    Field {
        ground,
        statics,
        goal_sensors,
        ball,
        ball_radius,
        ball_surface,
        ball_drag,
    }
}

impl Field {
    /// The ball as a collision shape now.
    pub(crate) fn ball_shape(&self, d: &Dynamics) -> Placed {
        Placed {
            geom: Geom::Sphere(self.ball_radius),
            pos: d.body(self.ball).pos,
            rot: Matrix3::identity(),
        }
    }

    /// SimSpark's ball `DragController` (every pre-physics).
    pub(crate) fn apply_drag(&self, d: &mut Dynamics) {
        let (lin, ang) = self.ball_drag;
        let b = d.body_mut(self.ball);
        b.force -= b.lin_vel.map(f32r) * lin;
        b.torque -= b.ang_vel.map(f32r) * ang;
    }

    /// The ball centre, world frame.
    pub(crate) fn ball_position(&self, d: &Dynamics) -> Point3<f64> {
        Point3::from(d.body(self.ball).pos)
    }

    /// Trainer `(ball (pos ..) (vel ..))` (SimSpark's `ParseBallCommand`): `pos` moves the
    /// ball keeping its velocity, `vel` sets the linear velocity and stops the spin; both
    /// wake it.
    pub(crate) fn set_ball(
        &self,
        d: &mut Dynamics,
        pos: Option<Vector3<f64>>,
        vel: Option<Vector3<f64>>,
    ) {
        if let Some(p) = pos {
            let b = d.body_mut(self.ball);
            let pose = nalgebra::Isometry3::from_parts(p.map(f32r).into(), b.pose().rotation);
            b.set_pose(&pose);
        }
        if let Some(v) = vel {
            let b = d.body_mut(self.ball);
            b.lin_vel = v.map(f32r);
            b.ang_vel = Vector3::zeros();
        }
        d.enable(self.ball);
    }

    /// The sign of the goal (−1 left, +1 right) whose sensor volume the ball touches.
    pub(crate) fn goal_touched(&self, d: &Dynamics) -> Option<f64> {
        let c = d.body(self.ball).pos;
        let mut pts = Vec::new();
        self.goal_sensors.iter().find_map(|(s, sign)| {
            pts.clear();
            spark_physics::collide::sphere_with(c, self.ball_radius, s, &mut pts);
            (!pts.is_empty()).then_some(*sign)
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
        run(&mut world, 5);
        let v = world.ball_velocity().x;
        // Infinite friction with slip: the slide turns into rolling at 5/7 of the speed.
        assert!((v - 3.0 * 5.0 / 7.0).abs() < 0.2, "rolling at once: {v}");
        run(&mut world, 1500);
        let b = world.ball_position();
        let v = world.ball_velocity().norm();
        assert!(v < 0.05, "stopped after 30 s: {v} m/s at {b:?}");
        assert!(b.x > 1.0 && b.x < 3.0, "rolled a couple of metres: {b:?}");
    }

    /// Solid, and without continuous collision as in ODE: a ball that moves less than its
    /// radius per step bounces (a faster one can end a step inside a 4 cm post and leave it
    /// sideways, as in SimSpark).
    #[test]
    fn posts_crossbar_and_walls_stop_the_ball() {
        let mut world = World::new(WorldConfig::default());
        // At the right goal's +y post (y = 1.07, 4 cm thick, from x = 15 to 15.6).
        world.set_ball(Some([14.5, 1.07, 0.3]), Some([2.0, 0.0, 0.0]));
        run(&mut world, 30);
        let b = world.ball_position();
        assert!(b.x < 15.0, "bounced off the post: {b:?}");
        // Into the back wall of the left goal through the mouth: it stays in the goal.
        world.set_ball(Some([-14.5, 0.0, 0.2]), Some([-2.0, 0.0, 0.0]));
        run(&mut world, 60);
        let b = world.ball_position();
        assert!(b.x > -15.6, "held by the back wall: {b:?}");
        // A boundary wall (x = 25) turns the ball back.
        world.set_ball(Some([24.0, 5.0, 0.5]), Some([2.0, 0.0, 0.0]));
        run(&mut world, 60);
        let b = world.ball_position();
        assert!(b.x < 24.5, "stopped by the wall: {b:?}");
    }
}
