//! Collision tests between the world's shapes, as ODE 0.16's kernels compute them for the pairs
//! SimSpark meets: box, sphere and capsule against the field plane, the ball (a sphere)
//! against boxes, spheres and capsules. The count, position and depth of contact points
//! decide how a foot's load spreads (ODE gives a flat box on a plane its four bottom corners;
//! a tilted one its deepest corner and the neighbours that still touch), so these follow ODE
//! point for point. Box–box and capsule–box or capsule–capsule pairs (robots touching each
//! other or a goal post) use parry's contact manifolds, at most four points.
//!
//! Every contact's normal points the way the first shape must move to separate.

use nalgebra::{Isometry3, Matrix3, Vector3};
use rapier3d::parry::query::{
    self, ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher,
};
use rapier3d::parry::shape::{Ball, Capsule, Cuboid, Shape};

/// Most contact points per shape pair (SimSpark asks ODE for 4).
pub const MAX_CONTACTS: usize = 4;

/// A collision shape in the model's conventions (capsules along their local z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Geom {
    /// A box with full side lengths.
    Box(Vector3<f64>),
    /// A sphere of radius.
    Sphere(f64),
    /// A capsule: radius and length of the cylindrical part, along local z.
    Capsule(f64, f64),
}

/// A shape at a world pose.
#[derive(Debug, Clone, Copy)]
pub struct Placed {
    /// The shape.
    pub geom: Geom,
    /// Its centre, world frame.
    pub pos: Vector3<f64>,
    /// Its orientation (shape frame → world).
    pub rot: Matrix3<f64>,
}

/// One contact point from a kernel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Contact point, world frame.
    pub pos: Vector3<f64>,
    /// Unit normal: the way the first shape must move to separate.
    pub normal: Vector3<f64>,
    /// Penetration depth, m.
    pub depth: f64,
}

impl Placed {
    /// World-axis bounding box (min, max), ODE's per-shape AABB.
    pub fn aabb(&self) -> (Vector3<f64>, Vector3<f64>) {
        let ext = match self.geom {
            Geom::Box(side) => {
                let r = &self.rot;
                Vector3::from_fn(|i, _| {
                    0.5 * (r[(i, 0)].abs() * side.x
                        + r[(i, 1)].abs() * side.y
                        + r[(i, 2)].abs() * side.z)
                })
            }
            Geom::Sphere(r) => Vector3::repeat(r),
            Geom::Capsule(r, l) => {
                let z = self.rot.column(2);
                Vector3::from_fn(|i, _| 0.5 * l * z[i].abs() + r)
            }
        };
        (self.pos - ext, self.pos + ext)
    }
}

/// Whether two bounding boxes overlap.
pub fn overlap(a: &(Vector3<f64>, Vector3<f64>), b: &(Vector3<f64>, Vector3<f64>)) -> bool {
    (0..3).all(|i| a.0[i] <= b.1[i] && b.0[i] <= a.1[i])
}

/// Contacts of a shape with the ground plane z = 0 (normal +z).
pub fn with_ground(s: &Placed, out: &mut Vec<Point>) {
    match s.geom {
        Geom::Box(side) => box_plane(s, side, out),
        Geom::Sphere(r) => {
            let depth = r - s.pos.z;
            if depth >= 0.0 {
                out.push(Point {
                    pos: Vector3::new(s.pos.x, s.pos.y, s.pos.z - r),
                    normal: Vector3::z(),
                    depth,
                });
            }
        }
        Geom::Capsule(r, l) => {
            let zc = s.rot.column(2).into_owned();
            let sign = if zc.z > 0.0 { -1.0 } else { 1.0 };
            for end in [sign, -sign] {
                let p = s.pos + zc * (l * 0.5 * end);
                let depth = r - p.z;
                if depth >= 0.0 {
                    out.push(Point {
                        pos: Vector3::new(p.x, p.y, p.z - r),
                        normal: Vector3::z(),
                        depth,
                    });
                } else if end == sign {
                    return;
                }
            }
        }
    }
}

/// ODE's `dCollideBoxPlane` for the plane z = 0 with up to four points: the deepest corner,
/// its neighbours along the two sides that project shortest on the normal while they still
/// touch, and the fourth corner of that face when it is inside too.
fn box_plane(s: &Placed, side: Vector3<f64>, out: &mut Vec<Point>) {
    let r = &s.rot;
    // Q_i = n · (box axis i); n = +z.
    let a = [side.x * r[(2, 0)], side.y * r[(2, 1)], side.z * r[(2, 2)]];
    let b = a.map(f64::abs);
    let depth = 0.5 * (b[0] + b[1] + b[2]) - s.pos.z;
    if depth < 0.0 {
        return;
    }
    let col = |i: usize| r.column(i).into_owned();
    let mut p = s.pos;
    for i in 0..3 {
        if a[i] > 0.0 {
            p -= col(i) * (0.5 * side[i]);
        } else {
            p += col(i) * (0.5 * side[i]);
        }
    }
    let first = out.len();
    out.push(Point {
        pos: p,
        normal: Vector3::z(),
        depth,
    });
    let neighbour = |j: usize| -> Option<Point> {
        let d = depth - b[j];
        if d < 0.0 {
            return None;
        }
        let pos = if a[j] > 0.0 {
            p + col(j) * side[j]
        } else {
            p - col(j) * side[j]
        };
        Some(Point {
            pos,
            normal: Vector3::z(),
            depth: d,
        })
    };
    // ODE's choice of the two shortest-projecting sides, in its order.
    let (s1, s2) = if b[0] < b[1] {
        if b[2] < b[0] {
            (2, if b[0] < b[1] { 0 } else { 1 })
        } else {
            (0, if b[1] < b[2] { 1 } else { 2 })
        }
    } else if b[2] < b[1] {
        (2, if b[0] < b[1] { 0 } else { 1 })
    } else {
        (1, if b[0] < b[2] { 0 } else { 2 })
    };
    let Some(c1) = neighbour(s1) else {
        return;
    };
    out.push(c1);
    let Some(c2) = neighbour(s2) else {
        return;
    };
    out.push(c2);
    let d4 = c1.depth + c2.depth - depth;
    if d4 > 0.0 && out.len() - first == 3 {
        out.push(Point {
            pos: c1.pos + c2.pos - p,
            normal: Vector3::z(),
            depth: d4,
        });
    }
}

/// ODE's `dCollideSpheres`: sphere 1 at `p1` against sphere 2 at `p2`.
fn spheres(p1: Vector3<f64>, r1: f64, p2: Vector3<f64>, r2: f64, out: &mut Vec<Point>) {
    let d = (p1 - p2).norm();
    if d > r1 + r2 {
        return;
    }
    if d <= 0.0 {
        out.push(Point {
            pos: p1,
            normal: Vector3::x(),
            depth: r1 + r2,
        });
        return;
    }
    let n = (p1 - p2) / d;
    let k = 0.5 * (r2 - r1 - d);
    out.push(Point {
        pos: p1 + n * k,
        normal: n,
        depth: r1 + r2 - d,
    });
}

/// ODE's `dCollideSphereBox`: the sphere (first) against a box.
fn sphere_box(c: Vector3<f64>, radius: f64, b: &Placed, side: Vector3<f64>, out: &mut Vec<Point>) {
    let p = c - b.pos;
    let l = side * 0.5;
    let mut t = b.rot.transpose() * p;
    let mut onborder = false;
    for i in 0..3 {
        if t[i] < -l[i] {
            t[i] = -l[i];
            onborder = true;
        }
        if t[i] > l[i] {
            t[i] = l[i];
            onborder = true;
        }
    }
    if !onborder {
        // The centre is inside: push out through the nearest face.
        let mut mini = 0;
        let mut min_distance = l[0] - t[0].abs();
        for i in 1..3 {
            let face = l[i] - t[i].abs();
            if face < min_distance {
                min_distance = face;
                mini = i;
            }
        }
        let mut tmp = Vector3::zeros();
        tmp[mini] = if t[mini] > 0.0 { 1.0 } else { -1.0 };
        out.push(Point {
            pos: c,
            normal: b.rot * tmp,
            depth: min_distance + radius,
        });
        return;
    }
    let q = b.rot * t;
    let r = p - q;
    let dist = r.norm();
    let depth = radius - dist;
    if depth < 0.0 {
        return;
    }
    let normal = if dist > 0.0 { r / dist } else { Vector3::z() };
    out.push(Point {
        pos: q + b.pos,
        normal,
        depth,
    });
}

/// Contacts of the sphere (first shape) of radius `radius` at `c` with shape `other`.
pub fn sphere_with(c: Vector3<f64>, radius: f64, other: &Placed, out: &mut Vec<Point>) {
    match other.geom {
        Geom::Box(side) => sphere_box(c, radius, other, side, out),
        Geom::Sphere(r2) => spheres(c, radius, other.pos, r2, out),
        Geom::Capsule(r2, l) => {
            // ODE's dCollideCapsuleSphere, with the normal turned to point into the sphere.
            let z = other.rot.column(2).into_owned();
            let alpha = z.dot(&(c - other.pos)).clamp(-0.5 * l, 0.5 * l);
            let p = other.pos + z * alpha;
            spheres(c, radius, p, r2, out);
        }
    }
}

fn parry_shape(g: &Geom) -> Box<dyn Shape> {
    match *g {
        Geom::Box(side) => Box::new(Cuboid::new(rapier3d::math::Vector::new(
            (side.x * 0.5) as f32,
            (side.y * 0.5) as f32,
            (side.z * 0.5) as f32,
        ))),
        Geom::Sphere(r) => Box::new(Ball::new(r as f32)),
        Geom::Capsule(r, l) => Box::new(Capsule::new_z((l * 0.5) as f32, r as f32)),
    }
}

fn parry_pose(p: &Placed) -> rapier3d::math::Pose {
    let rot = nalgebra::UnitQuaternion::from_matrix(&p.rot);
    crate::convert::pose_to_r(&Isometry3::from_parts(p.pos.into(), rot))
}

/// Contacts between two shapes by parry's manifolds (deepest first, at most four).
pub fn generic(a: &Placed, b: &Placed, out: &mut Vec<Point>) {
    let (sa, sb) = (parry_shape(&a.geom), parry_shape(&b.geom));
    let (pa, pb) = (parry_pose(a), parry_pose(b));
    let pab = pa.inv_mul(&pb);
    let mut manifolds: Vec<ContactManifold<(), ()>> = Vec::new();
    let mut ws = None;
    if DefaultQueryDispatcher
        .contact_manifolds(&pab, sa.as_ref(), sb.as_ref(), 0.0, &mut manifolds, &mut ws)
        .is_err()
    {
        // Unsupported pair: the single deepest point.
        if let Ok(Some(c)) = query::contact(&pa, sa.as_ref(), &pb, sb.as_ref(), 0.0) {
            let n = crate::convert::vec_from_r(-c.normal1);
            let p = crate::convert::vec_from_r((c.point1 + c.point2) * 0.5);
            out.push(Point {
                pos: p,
                normal: n,
                depth: -(c.dist as f64),
            });
        }
        return;
    }
    let mut pts: Vec<Point> = Vec::new();
    for m in &manifolds {
        let n = crate::convert::vec_from_r(pa.rotation * -m.local_n1);
        for c in &m.points {
            if c.dist > 0.0 {
                continue;
            }
            let p1 = pa * c.local_p1;
            let p2 = pb * c.local_p2;
            pts.push(Point {
                pos: crate::convert::vec_from_r((p1 + p2) * 0.5),
                normal: n,
                depth: -(c.dist as f64),
            });
        }
    }
    pts.sort_by(|x, y| y.depth.total_cmp(&x.depth));
    out.extend(pts.into_iter().take(MAX_CONTACTS));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn placed(geom: Geom, pos: Vector3<f64>, rot: Matrix3<f64>) -> Placed {
        Placed { geom, pos, rot }
    }

    #[test]
    fn a_flat_box_touches_the_ground_at_its_four_bottom_corners() {
        let b = placed(
            Geom::Box(Vector3::new(0.08, 0.16, 0.02)),
            Vector3::new(0.0, 0.0, 0.009),
            Matrix3::identity(),
        );
        let mut out = Vec::new();
        with_ground(&b, &mut out);
        assert_eq!(out.len(), 4, "{out:?}");
        for c in &out {
            assert!((c.depth - 0.001).abs() < 1e-12 && (c.pos.z + 0.001).abs() < 1e-12);
            assert!((c.pos.x.abs() - 0.04).abs() < 1e-12 && (c.pos.y.abs() - 0.08).abs() < 1e-12);
        }
        // Tilted about x so that only the heel touches: two corners.
        let rot = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), 0.1).into_inner();
        let b = placed(b.geom, Vector3::new(0.0, 0.0, 0.0085), rot);
        out.clear();
        with_ground(&b, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(out.iter().all(|c| c.pos.y < 0.0));
        // In the air: none.
        let b = placed(b.geom, Vector3::new(0.0, 0.0, 0.5), Matrix3::identity());
        out.clear();
        with_ground(&b, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn sphere_kernels_push_the_sphere_out() {
        let mut out = Vec::new();
        let b = placed(
            Geom::Box(Vector3::new(0.2, 0.2, 0.2)),
            Vector3::zeros(),
            Matrix3::identity(),
        );
        sphere_with(Vector3::new(0.13, 0.0, 0.0), 0.042, &b, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].normal - Vector3::x()).norm() < 1e-12);
        assert!((out[0].depth - 0.012).abs() < 1e-12);
        out.clear();
        let s = placed(Geom::Sphere(0.065), Vector3::zeros(), Matrix3::identity());
        sphere_with(Vector3::new(0.0, 0.1, 0.0), 0.042, &s, &mut out);
        assert!(
            (out[0].normal - Vector3::y()).norm() < 1e-12 && (out[0].depth - 0.007).abs() < 1e-12
        );
    }

    #[test]
    fn boxes_touching_give_a_manifold() {
        let a = placed(
            Geom::Box(Vector3::new(0.1, 0.1, 0.1)),
            Vector3::zeros(),
            Matrix3::identity(),
        );
        let b = placed(
            Geom::Box(Vector3::new(0.1, 0.1, 0.1)),
            Vector3::new(0.095, 0.0, 0.0),
            Matrix3::identity(),
        );
        let mut out = Vec::new();
        generic(&a, &b, &mut out);
        assert!(!out.is_empty() && out.len() <= MAX_CONTACTS, "{out:?}");
        for c in &out {
            assert!(
                (c.normal + Vector3::x()).norm() < 1e-5,
                "a moves -x to separate: {c:?}"
            );
            assert!((c.depth - 0.005).abs() < 1e-4);
        }
    }
}
