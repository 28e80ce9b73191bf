//! BVH skeletons as point trees: forward kinematics, unit and up-axis normalisation, floor and T-pose
//! detection.
//!
//! Every BVH joint is a point; every `End Site` adds one more point named `<joint>_end`. A
//! [`Motion`] holds the world positions of all points for every frame in metres, Z up, floor at z = 0.

use nalgebra::{Point3, Rotation3, UnitQuaternion, Vector3};

use crate::bvh::Bvh;

/// Which source axis points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UpAxis {
    /// +Y up (most BVH files).
    Y,
    /// +Z up (AnimatedDrawings and some Blender exports).
    Z,
}

impl UpAxis {
    /// The rotation taking this convention to Z up (right-handed, so forward +Z of a Y-up file becomes −Y).
    pub fn to_z_up(self) -> Rotation3<f64> {
        match self {
            UpAxis::Y => {
                Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
            }
            UpAxis::Z => Rotation3::identity(),
        }
    }
}

/// The point tree of a BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Skeleton {
    /// Point names: joint names, then `<joint>_end` for end sites, in BVH joint order.
    pub names: Vec<String>,
    /// Parent point of each point.
    pub parents: Vec<Option<usize>>,
    /// The BVH joint of each point (`None` for end sites).
    pub joint: Vec<Option<usize>>,
    /// Rest offset of each point from its parent (file units, file axes).
    pub offsets: Vec<Vector3<f64>>,
}

impl Skeleton {
    /// Builds the point tree of a BVH file.
    pub fn from_bvh(bvh: &Bvh) -> Skeleton {
        let mut s = Skeleton {
            names: Vec::new(),
            parents: Vec::new(),
            joint: Vec::new(),
            offsets: Vec::new(),
        };
        for (i, j) in bvh.joints.iter().enumerate() {
            s.names.push(j.name.clone());
            s.parents.push(j.parent);
            s.joint.push(Some(i));
            s.offsets.push(j.offset);
        }
        for (i, j) in bvh.joints.iter().enumerate() {
            if let Some(e) = j.end_site {
                s.names.push(format!("{}_end", j.name));
                s.parents.push(Some(i));
                s.joint.push(None);
                s.offsets.push(e);
            }
        }
        s
    }

    /// Index of a point by name (exact, then case-insensitive).
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names
            .iter()
            .position(|n| n == name)
            .or_else(|| self.names.iter().position(|n| n.eq_ignore_ascii_case(name)))
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the skeleton has no point.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Rest-pose positions (all channels zero), file units and axes.
    pub fn rest_positions(&self) -> Vec<Point3<f64>> {
        let mut out: Vec<Point3<f64>> = Vec::with_capacity(self.len());
        for i in 0..self.len() {
            let p = match self.parents[i] {
                Some(p) => out[p] + self.offsets[i],
                None => Point3::from(self.offsets[i]),
            };
            out.push(p);
        }
        out
    }
}

/// Forward kinematics of one frame: world position of every point and world rotation of every BVH
/// joint (file units and axes). `rot` must have `bvh.joints.len()` entries, `pos` `skel.len()`.
pub fn forward_kinematics(
    bvh: &Bvh,
    skel: &Skeleton,
    frame: &[f64],
    pos: &mut Vec<Point3<f64>>,
    rot: &mut Vec<UnitQuaternion<f64>>,
) {
    pos.clear();
    rot.clear();
    for j in 0..bvh.joints.len() {
        let (t, r) = bvh.local_transform(j, frame);
        match bvh.joints[j].parent {
            Some(p) => {
                let pr = rot[p];
                pos.push(pos[p] + pr * t);
                rot.push(pr * r);
            }
            None => {
                pos.push(Point3::from(t));
                rot.push(r);
            }
        }
    }
    for i in bvh.joints.len()..skel.len() {
        if let Some(p) = skel.parents[i] {
            pos.push(pos[p] + rot[p] * skel.offsets[i]);
        }
    }
}

/// How to bring a BVH file to metres, Z up and floor at 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalisation {
    /// Up axis of the file.
    pub up: UpAxis,
    /// File units to metres.
    pub scale: f64,
    /// Drop frame 0 when it is a synthetic T-pose (detected by [`first_frame_is_tpose`]).
    pub drop_tpose: bool,
}

/// A BVH clip in metres, Z up, floor at z = 0.
#[derive(Debug, Clone)]
pub struct Motion {
    /// The point tree.
    pub skeleton: Skeleton,
    /// Seconds per frame.
    pub frame_time: f64,
    /// World point positions per frame.
    pub positions: Vec<Vec<Point3<f64>>>,
    /// World rotation of every BVH joint per frame (Z-up world).
    pub rotations: Vec<Vec<UnitQuaternion<f64>>>,
    /// Rest-pose positions in the same units and axes (floor not applied).
    pub rest: Vec<Point3<f64>>,
    /// The normalisation applied.
    pub normalisation: Normalisation,
    /// Height of the floor that was subtracted, in metres.
    pub floor: f64,
    /// Whether a T-pose frame 0 was dropped.
    pub dropped_tpose: bool,
}

/// Whether frame 0 is a synthetic rest/T-pose: the pose jumps between frames 0 and 1 by far more
/// than between any later neighbours (5 × their 99th percentile, or 12 × their median), or than
/// the two steps right after (8 ×). `pos` are FK positions relative to the root.
pub fn first_frame_is_tpose(rel: &[Vec<Vector3<f64>>]) -> bool {
    if rel.len() < 4 {
        return false;
    }
    let step = |a: &[Vector3<f64>], b: &[Vector3<f64>]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm())
            .fold(0.0, f64::max)
    };
    let first = step(&rel[0], &rel[1]);
    let mut later: Vec<f64> = rel.windows(2).skip(1).map(|w| step(&w[0], &w[1])).collect();
    later.sort_by(f64::total_cmp);
    let p99 = later[(later.len() * 99 / 100).min(later.len() - 1)];
    // The median guards against files whose later frames have a few glitches of their own (08_08:
    // finger and eye joints jump by 18 cm at its 99th percentile, above a fifth of its T-pose jump).
    let median = later[later.len() / 2];
    // And a T-pose is a jump the next frames do not continue: at low frame rates every step is
    // large (02_01 at 24 fps: its T-pose jump was only 4.3 times the 99th percentile), but the
    // steps right after the jump are still small.
    let next = step(&rel[1], &rel[2]).max(step(&rel[2], &rel[3]));
    first > 5.0 * p99.max(1e-9) || first > 12.0 * median.max(1e-9) || first > 8.0 * next.max(1e-9)
}

impl Motion {
    /// Runs FK over all frames and normalises. `feet` are point indices used to find the floor (the
    /// lowest 2 % of their heights).
    pub fn from_bvh(bvh: &Bvh, norm: Normalisation, feet: &[usize]) -> Motion {
        let skeleton = Skeleton::from_bvh(bvh);
        let to_z = norm.up.to_z_up();
        let q_z = UnitQuaternion::from_rotation_matrix(&to_z);
        let mut positions = Vec::with_capacity(bvh.frames.len());
        let mut rotations = Vec::with_capacity(bvh.frames.len());
        let (mut p, mut r) = (Vec::new(), Vec::new());
        for f in &bvh.frames {
            forward_kinematics(bvh, &skeleton, f, &mut p, &mut r);
            positions.push(
                p.iter()
                    .map(|x| Point3::from(to_z * x.coords * norm.scale))
                    .collect::<Vec<_>>(),
            );
            rotations.push(r.iter().map(|q| q_z * q).collect::<Vec<_>>());
        }
        let mut dropped = false;
        if norm.drop_tpose {
            let rel: Vec<Vec<Vector3<f64>>> = positions
                .iter()
                .map(|ps: &Vec<Point3<f64>>| ps.iter().map(|x| x - ps[0]).collect())
                .collect();
            if first_frame_is_tpose(&rel) {
                positions.remove(0);
                rotations.remove(0);
                dropped = true;
                tracing::debug!("dropped a T-pose frame 0");
            }
        }
        let mut heights: Vec<f64> = positions
            .iter()
            .flat_map(|ps| feet.iter().filter_map(|&i| ps.get(i).map(|p| p.z)))
            .collect();
        heights.sort_by(f64::total_cmp);
        let floor = if heights.is_empty() {
            0.0
        } else {
            heights[heights.len() * 2 / 100]
        };
        for ps in &mut positions {
            for x in ps.iter_mut() {
                x.z -= floor;
            }
        }
        let rest = skeleton
            .rest_positions()
            .iter()
            .map(|x| Point3::from(to_z * x.coords * norm.scale))
            .collect();
        Motion {
            skeleton,
            frame_time: bvh.frame_time,
            positions,
            rotations,
            rest,
            normalisation: norm,
            floor,
            dropped_tpose: dropped,
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there is no frame.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
}

/// Guesses the up axis from the rest pose: the coordinate axis closest to `head − foot`.
pub fn detect_up(rest: &[Point3<f64>], head: usize, foot: usize) -> UpAxis {
    let v = rest[head] - rest[foot];
    if v.z.abs() > v.y.abs() {
        UpAxis::Z
    } else {
        UpAxis::Y
    }
}
