//! BVH (Biovision hierarchy) motion files: the data model, a tolerant reader and a writer.
//!
//! The reader accepts what real exporters write (see `shared/mocap/SOURCES.md`): CRLF, CR and mixed line
//! endings, tabs, numbers like `.0083333`, per-joint rotation orders (mixed within one file), channels on
//! joints that have no children, `End Site` blocks, and `Frames:`/`Frame Time:` separated by tabs.
//! Every error carries the 1-based line number.

mod parse;
mod write;

pub use parse::parse;
pub use write::write;

use nalgebra::{UnitQuaternion, Vector3};

/// One channel of a BVH joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// `Xposition`.
    Xpos,
    /// `Yposition`.
    Ypos,
    /// `Zposition`.
    Zpos,
    /// `Xrotation` (degrees).
    Xrot,
    /// `Yrotation` (degrees).
    Yrot,
    /// `Zrotation` (degrees).
    Zrot,
}

impl Channel {
    /// The BVH keyword.
    pub fn name(self) -> &'static str {
        match self {
            Channel::Xpos => "Xposition",
            Channel::Ypos => "Yposition",
            Channel::Zpos => "Zposition",
            Channel::Xrot => "Xrotation",
            Channel::Yrot => "Yrotation",
            Channel::Zrot => "Zrotation",
        }
    }

    /// Parses a BVH keyword (case-insensitive, as some exporters write `XROTATION`).
    pub fn from_name(s: &str) -> Option<Channel> {
        Some(match s.to_ascii_lowercase().as_str() {
            "xposition" => Channel::Xpos,
            "yposition" => Channel::Ypos,
            "zposition" => Channel::Zpos,
            "xrotation" => Channel::Xrot,
            "yrotation" => Channel::Yrot,
            "zrotation" => Channel::Zrot,
            _ => return None,
        })
    }

    /// Whether this is a rotation channel.
    pub fn is_rotation(self) -> bool {
        matches!(self, Channel::Xrot | Channel::Yrot | Channel::Zrot)
    }
}

/// A joint of the hierarchy (`ROOT`/`JOINT`), with its optional `End Site`.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// Joint name.
    pub name: String,
    /// Index of the parent joint; `None` for a root.
    pub parent: Option<usize>,
    /// `OFFSET` from the parent joint, in the parent's frame (file units).
    pub offset: Vector3<f64>,
    /// Channels in file order.
    pub channels: Vec<Channel>,
    /// `End Site` offset, if the joint has one.
    pub end_site: Option<Vector3<f64>>,
    /// Index of this joint's first value within a frame.
    pub first_channel: usize,
}

/// A whole BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// Joints in file order (parents before children).
    pub joints: Vec<BvhJoint>,
    /// Seconds per frame (`Frame Time:`).
    pub frame_time: f64,
    /// Channel values, one row per frame, `channel_count()` values each.
    pub frames: Vec<Vec<f64>>,
}

impl Bvh {
    /// Total channels per frame.
    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Index of a joint by exact name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Local transform of joint `j` in frame `f`: translation (offset plus position channels) and rotation.
    ///
    /// Rotation channels compose in file order, `R = R_c1 · R_c2 · R_c3` (the usual BVH reading that
    /// reproduces horizontal T-pose arms for all three shared conventions).
    pub fn local_transform(&self, j: usize, frame: &[f64]) -> (Vector3<f64>, UnitQuaternion<f64>) {
        let joint = &self.joints[j];
        let mut t = joint.offset;
        let mut r = UnitQuaternion::identity();
        for (k, ch) in joint.channels.iter().enumerate() {
            let v = frame.get(joint.first_channel + k).copied().unwrap_or(0.0);
            match ch {
                Channel::Xpos => t.x = joint.offset.x + v,
                Channel::Ypos => t.y = joint.offset.y + v,
                Channel::Zpos => t.z = joint.offset.z + v,
                Channel::Xrot => {
                    r *= UnitQuaternion::from_axis_angle(&Vector3::x_axis(), v.to_radians())
                }
                Channel::Yrot => {
                    r *= UnitQuaternion::from_axis_angle(&Vector3::y_axis(), v.to_radians())
                }
                Channel::Zrot => {
                    r *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), v.to_radians())
                }
            }
        }
        (t, r)
    }
}
