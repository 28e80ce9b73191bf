//! Shared helpers of the integration tests: the shared clips, and the edits that make other
//! rigs and frame rates out of them (renaming, pruning, resampling) without copying any clip.

#![allow(dead_code)]

use spark_motions::bvh::{self, Bvh};

/// The six shared clips.
pub const ALL: [&str; 6] = [
    "cmu_02_01_walk_mb.bvh",
    "cmu_13_29_squats_mb_excerpt.bvh",
    "cmu_141_16_wave_mb_reexport.bvh",
    "cmu_10_01_idle_daz_excerpt.bvh",
    "cmu_08_08_walk_daz.bvh",
    "fair1_wave_hello_animdrawings.bvh",
];

/// Reads a shared clip from `../shared/mocap/`.
pub fn load(name: &str) -> Bvh {
    let p = format!("{}/../../shared/mocap/{name}", env!("CARGO_MANIFEST_DIR"));
    let s = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{p}: {e}"));
    bvh::parse(&s).unwrap_or_else(|e| panic!("{p}: {e}"))
}

/// Renames joints by `(old, new)` pairs; every old name must exist.
pub fn rename<A: AsRef<str>, B: AsRef<str>>(b: &mut Bvh, pairs: &[(A, B)]) {
    for (old, new) in pairs {
        let old = old.as_ref();
        let j = b
            .joint_index(old)
            .unwrap_or_else(|| panic!("no joint {old} to rename"));
        b.joints[j].name = new.as_ref().to_string();
    }
}

/// Removes the joint `name` and everything below it, with their channels; when `end_site` is
/// given, the parent gets an End Site at that offset (where the removed joint was).
pub fn prune(b: &mut Bvh, name: &str, end_site: bool) {
    let root = b
        .joint_index(name)
        .unwrap_or_else(|| panic!("no joint {name} to prune"));
    let mut gone = vec![false; b.joints.len()];
    gone[root] = true;
    for j in 0..b.joints.len() {
        if let Some(p) = b.joints[j].parent {
            if gone[p] {
                gone[j] = true;
            }
        }
    }
    let parent = b.joints[root].parent;
    let offset = b.joints[root].offset;
    let channels: Vec<bool> = b
        .joints
        .iter()
        .zip(&gone)
        .flat_map(|(j, g)| std::iter::repeat_n(*g, j.channels.len()))
        .collect();
    for f in &mut b.frames {
        let kept: Vec<f64> = f
            .iter()
            .zip(&channels)
            .filter(|(_, g)| !**g)
            .map(|(v, _)| *v)
            .collect();
        *f = kept;
    }
    let mut index = vec![usize::MAX; b.joints.len()];
    let mut joints = Vec::new();
    let mut first = 0;
    for (j, joint) in b.joints.iter().enumerate() {
        if gone[j] {
            continue;
        }
        let mut joint = joint.clone();
        index[j] = joints.len();
        joint.parent = joint.parent.map(|p| index[p]);
        joint.first_channel = first;
        first += joint.channels.len();
        joints.push(joint);
    }
    b.joints = joints;
    if let (Some(p), true) = (parent, end_site) {
        let p = index[p];
        let others = b.joints.iter().any(|j| j.parent == Some(p));
        if !others {
            b.joints[p].end_site = Some(offset);
        }
    }
}

/// Every `step`-th frame, with the frame time scaled to match (120 fps / 5 = 24 fps).
pub fn decimate(b: &Bvh, step: usize) -> Bvh {
    let mut d = b.clone();
    d.frames = b.frames.iter().step_by(step).cloned().collect();
    d.frame_time = b.frame_time * step as f64;
    d
}

/// Through the writer and the reader again, as a file from another tool would come in.
pub fn reread(b: &Bvh) -> Bvh {
    bvh::parse(&bvh::write(b)).expect("a written BVH reads back")
}
