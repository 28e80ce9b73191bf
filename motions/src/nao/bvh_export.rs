//! The Nao hierarchy written out as a BVH file, so a clip can be looked at in any BVH viewer.
//!
//! The file is Y up (BVH's usual convention; Nao `(x, y, z)` becomes `(x, z, −y)`), in metres, with the
//! torso as `ROOT body` (6 channels) and one `JOINT` per hinge named by its perceptor at the hinge
//! anchor. A hinge whose axis is a coordinate axis has exactly one rotation channel. The hip yaw-pitch
//! hinges (axes at 45°) get helper joints `<name>_pre`/`<name>_post` with constant channels that turn
//! the frame so that the hinge is a single `Zrotation` channel, and turn it back.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};

use super::NaoModel;
use crate::bvh::{Bvh, BvhJoint, Channel};

/// Nao axes to BVH axes.
fn to_bvh_axes() -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0))
}

enum Plan {
    /// One channel with a sign.
    Single(Channel, f64),
    /// Helper joints around a `Zrotation`: the constant ZYX Euler angles (degrees) of the pre-rotation.
    Helpers([f64; 3]),
}

fn plan(axis: &Vector3<f64>) -> Plan {
    for (c, e) in [
        (Channel::Xrot, Vector3::x()),
        (Channel::Yrot, Vector3::y()),
        (Channel::Zrot, Vector3::z()),
    ] {
        let d = axis.dot(&e);
        if (d.abs() - 1.0).abs() < 1e-9 {
            return Plan::Single(c, d.signum());
        }
    }
    let q = UnitQuaternion::rotation_between(&Vector3::z(), axis)
        .unwrap_or_else(UnitQuaternion::identity);
    let (roll, pitch, yaw) = q.euler_angles();
    Plan::Helpers([yaw.to_degrees(), pitch.to_degrees(), roll.to_degrees()])
}

/// Writes a clip's frames (torso poses and angles in radians, clip joint order) as a BVH of the model.
pub fn to_bvh(
    model: &NaoModel,
    torso: &[Isometry3<f64>],
    angles: &[Vec<f64>],
    frame_time: f64,
) -> Bvh {
    let m = to_bvh_axes();
    let mut joints: Vec<BvhJoint> = Vec::new();
    let mut total = 0usize;
    let mut push = |joints: &mut Vec<BvhJoint>,
                    name: String,
                    parent: Option<usize>,
                    offset: Vector3<f64>,
                    channels: Vec<Channel>| {
        let first = total;
        total += channels.len();
        joints.push(BvhJoint {
            name,
            parent,
            offset,
            channels,
            end_site: None,
            first_channel: first,
        });
        joints.len() - 1
    };
    let root = push(
        &mut joints,
        "body".into(),
        None,
        Vector3::zeros(),
        vec![
            Channel::Xpos,
            Channel::Ypos,
            Channel::Zpos,
            Channel::Zrot,
            Channel::Yrot,
            Channel::Xrot,
        ],
    );
    // Per body: the BVH joint its children hang from, and that joint's position at rest (Nao frame).
    let mut attach = vec![(root, Point3::origin()); model.bodies.len()];
    // Per hinge: BVH joint of its angle channel and the sign.
    let mut channel_of = Vec::with_capacity(model.joints.len());
    let mut plans = Vec::with_capacity(model.joints.len());
    for j in &model.joints {
        let (parent, at) = attach[j.parent];
        let offset = m * (j.anchor - at);
        let p = plan(&(m * j.axis.into_inner()));
        let last = match &p {
            Plan::Single(c, s) => {
                let k = push(&mut joints, j.name.clone(), Some(parent), offset, vec![*c]);
                channel_of.push((k, *s));
                k
            }
            Plan::Helpers(_) => {
                let pre = push(
                    &mut joints,
                    format!("{}_pre", j.name),
                    Some(parent),
                    offset,
                    vec![Channel::Zrot, Channel::Yrot, Channel::Xrot],
                );
                let k = push(
                    &mut joints,
                    j.name.clone(),
                    Some(pre),
                    Vector3::zeros(),
                    vec![Channel::Zrot],
                );
                channel_of.push((k, 1.0));
                push(
                    &mut joints,
                    format!("{}_post", j.name),
                    Some(k),
                    Vector3::zeros(),
                    vec![Channel::Xrot, Channel::Yrot, Channel::Zrot],
                )
            }
        };
        plans.push(p);
        attach[j.child] = (last, j.anchor);
    }
    // Leaf bodies end at their centre (front edge for lower arms) so viewers draw a bone.
    for (b, body) in model.bodies.iter().enumerate() {
        let has_child = model.joints.iter().any(|j| j.parent == b);
        if !has_child && b != 0 {
            let (k, at) = attach[b];
            let tip = if body.name.ends_with("lowerarm") {
                body.rest * Point3::new(0.0, body.half_extents.map_or(0.05, |h| h.y), 0.0)
            } else {
                Point3::from(body.rest.translation.vector)
            };
            joints[k].end_site = Some(m * (tip - at));
        }
    }
    let mut frames = Vec::with_capacity(angles.len());
    for (t, a) in torso.iter().zip(angles) {
        let mut row = vec![0.0; total];
        let p = m * t.translation.vector;
        let r = m * t.rotation.to_rotation_matrix() * m.inverse();
        let (roll, pitch, yaw) = r.euler_angles();
        row[..6].copy_from_slice(&[
            p.x,
            p.y,
            p.z,
            yaw.to_degrees(),
            pitch.to_degrees(),
            roll.to_degrees(),
        ]);
        for (k, ((bj, s), pl)) in channel_of.iter().zip(&plans).enumerate() {
            let th = a.get(k).copied().unwrap_or(0.0).to_degrees();
            let first = joints[*bj].first_channel;
            row[first] = s * th;
            if let Plan::Helpers([z, y, x]) = pl {
                let pre = joints[*bj].parent.map_or(0, |p| joints[p].first_channel);
                row[pre..pre + 3].copy_from_slice(&[*z, *y, *x]);
                let post = first + 1;
                row[post..post + 3].copy_from_slice(&[-x, -y, -z]);
            }
        }
        frames.push(row);
    }
    Bvh {
        joints,
        frame_time,
        frames,
    }
}
