//! The collision pass before each step (SimSpark's `DoCollisions`): every pair that can touch,
//! its contact points with the two surfaces mixed, and who owns each point, so that after the
//! step the force resistance perceptors, the ball-touch record and the robot-contact record
//! can be filled.
//!
//! Pairs: robot parts, the ball and robots' feet against the ground plane; the ball against
//! robot parts and the field's static solids; robot parts against static solids and against
//! other robots' parts. A robot's parts never collide with each other (SimSpark disables inner
//! collisions of the robot's space). The robot part is always body 1 of its contacts, as the
//! robot's geom is ODE's `o1` against the field plane.

use std::collections::BTreeMap;

use super::RobotId;
use super::field::Field;
use super::robot::Robot;
use spark_physics::collide::{self, Placed, Point};
use spark_physics::{Contact, Dynamics};

/// Who a contact's body belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Owner {
    /// The field plane or a static solid.
    Field,
    /// The ball.
    Ball,
    /// A robot's collider `collider`.
    Robot { id: RobotId, collider: usize },
}

/// The owners of a contact's two sides.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Meta {
    pub(crate) first: Owner,
    pub(crate) second: Owner,
}

/// One step's contacts and their owners (kept allocated between steps).
#[derive(Default)]
pub(crate) struct Pass {
    pub(crate) contacts: Vec<Contact>,
    pub(crate) meta: Vec<Meta>,
    points: Vec<Point>,
    shapes: Vec<PartShape>,
}

/// A robot collider this step: its robot, its index, its world shape and bounding box.
type PartShape = (
    RobotId,
    usize,
    Placed,
    (nalgebra::Vector3<f64>, nalgebra::Vector3<f64>),
);

impl Pass {
    fn push_points(
        &mut self,
        b1: usize,
        b2: Option<usize>,
        surface: spark_physics::Surface,
        meta: Meta,
    ) {
        for p in self.points.drain(..) {
            self.contacts.push(Contact {
                pos: p.pos,
                normal: p.normal,
                depth: p.depth,
                b1,
                b2,
                surface,
            });
            self.meta.push(meta);
        }
    }

    /// Collects this step's contacts.
    pub(crate) fn collect(
        &mut self,
        d: &Dynamics,
        field: &Field,
        robots: &BTreeMap<RobotId, Robot>,
    ) {
        self.contacts.clear();
        self.meta.clear();
        self.shapes.clear();
        for (&id, robot) in robots {
            for (ci, c) in robot.colliders.iter().enumerate() {
                let placed = robot.placed(d, c);
                let aabb = placed.aabb();
                self.shapes.push((id, ci, placed, aabb));
            }
        }
        let ball = field.ball_shape(d);
        let ball_box = ball.aabb();
        // Robot parts on the ground.
        for k in 0..self.shapes.len() {
            let (id, ci, placed, aabb) = self.shapes[k];
            if aabb.0.z > 0.0 {
                continue;
            }
            let c = &robots[&id].colliders[ci];
            collide::with_ground(&placed, &mut self.points);
            let b1 = robots[&id].links[c.link].body;
            let meta = Meta {
                first: Owner::Robot { id, collider: ci },
                second: Owner::Field,
            };
            self.push_points(b1, None, c.surface.mixed(&field.ground), meta);
        }
        // The ball on the ground and against the static solids.
        collide::with_ground(&ball, &mut self.points);
        let ball_meta = Meta {
            first: Owner::Ball,
            second: Owner::Field,
        };
        self.push_points(
            field.ball,
            None,
            field.ball_surface.mixed(&field.ground),
            ball_meta,
        );
        for s in &field.statics {
            if collide::overlap(&ball_box, &s.shape.aabb()) {
                collide::sphere_with(ball.pos, field.ball_radius, &s.shape, &mut self.points);
                self.push_points(
                    field.ball,
                    None,
                    field.ball_surface.mixed(&s.surface),
                    ball_meta,
                );
            }
        }
        // Robot parts against the ball and the static solids.
        for k in 0..self.shapes.len() {
            let (id, ci, placed, aabb) = self.shapes[k];
            let robot = &robots[&id];
            let c = &robot.colliders[ci];
            let b1 = robot.links[c.link].body;
            if collide::overlap(&aabb, &ball_box) {
                collide::sphere_with(ball.pos, field.ball_radius, &placed, &mut self.points);
                // The kernel's normal moves the ball; the robot part is body 1.
                for p in &mut self.points {
                    p.normal = -p.normal;
                }
                let meta = Meta {
                    first: Owner::Robot { id, collider: ci },
                    second: Owner::Ball,
                };
                self.push_points(
                    b1,
                    Some(field.ball),
                    c.surface.mixed(&field.ball_surface),
                    meta,
                );
            }
            for s in &field.statics {
                if collide::overlap(&aabb, &s.shape.aabb()) {
                    collide::generic(&placed, &s.shape, &mut self.points);
                    let meta = Meta {
                        first: Owner::Robot { id, collider: ci },
                        second: Owner::Field,
                    };
                    self.push_points(b1, None, c.surface.mixed(&s.surface), meta);
                }
            }
        }
        // Robots against each other, lower id first.
        let ids: Vec<RobotId> = robots.keys().copied().collect();
        let boxes: Vec<_> = ids.iter().map(|id| robots[id].aabb(d)).collect();
        for i in 0..ids.len() {
            for j in i + 1..ids.len() {
                if !collide::overlap(&boxes[i], &boxes[j]) {
                    continue;
                }
                let (ra, rb) = (&robots[&ids[i]], &robots[&ids[j]]);
                let first = self.contacts.len();
                for (ca, a) in ra.colliders.iter().enumerate() {
                    let pa = ra.placed(d, a);
                    let ba = pa.aabb();
                    if !collide::overlap(&ba, &boxes[j]) {
                        continue;
                    }
                    for (cb, b) in rb.colliders.iter().enumerate() {
                        let pb = rb.placed(d, b);
                        if !collide::overlap(&ba, &pb.aabb()) {
                            continue;
                        }
                        collide::generic(&pa, &pb, &mut self.points);
                        let meta = Meta {
                            first: Owner::Robot {
                                id: ids[i],
                                collider: ca,
                            },
                            second: Owner::Robot {
                                id: ids[j],
                                collider: cb,
                            },
                        };
                        let (b1, b2) = (ra.links[a.link].body, rb.links[b.link].body);
                        self.push_points(b1, Some(b2), a.surface.mixed(&b.surface), meta);
                    }
                }
                self.keep_deepest(first, MAX_ROBOT_PAIR_CONTACTS);
            }
        }
    }

    /// Keeps only the `n` deepest of the contacts from index `first` on (stable order).
    fn keep_deepest(&mut self, first: usize, n: usize) {
        let count = self.contacts.len() - first;
        if count <= n {
            return;
        }
        let mut order: Vec<usize> = (first..self.contacts.len()).collect();
        order.sort_by(|&a, &b| self.contacts[b].depth.total_cmp(&self.contacts[a].depth));
        order.truncate(n);
        order.sort_unstable();
        let (c, m): (Vec<Contact>, Vec<Meta>) = order
            .iter()
            .map(|&k| (self.contacts[k], self.meta[k]))
            .unzip();
        self.contacts.truncate(first);
        self.meta.truncate(first);
        self.contacts.extend(c);
        self.meta.extend(m);
    }
}

/// Most contact points kept between two robots (the deepest). SimSpark keeps up to 4 per pair
/// of colliders, for every pair; robots built inside each other (SimSpark's spawn) then make
/// an island of a thousand coupled rows, which takes ODE and the exact solve alike a minute.
/// Two robots bumping touch at a few points, far below this.
const MAX_ROBOT_PAIR_CONTACTS: usize = 12;
