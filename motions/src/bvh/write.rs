//! The BVH writer.

use std::fmt::Write;

use super::Bvh;

/// Writes a BVH file (LF line endings, tab indentation, 6 decimals).
///
/// Joints must be in parent-before-child order, as [`super::parse`] returns them.
pub fn write(bvh: &Bvh) -> String {
    let mut s = String::from("HIERARCHY\n");
    let roots: Vec<usize> = (0..bvh.joints.len())
        .filter(|&j| bvh.joints[j].parent.is_none())
        .collect();
    for r in roots {
        write_joint(bvh, r, 0, &mut s);
    }
    let _ = writeln!(
        s,
        "MOTION\nFrames: {}\nFrame Time: {:.7}",
        bvh.frames.len(),
        bvh.frame_time
    );
    for f in &bvh.frames {
        let line: Vec<String> = f.iter().map(|v| format!("{v:.6}")).collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    s
}

fn write_joint(bvh: &Bvh, j: usize, depth: usize, s: &mut String) {
    let ind = "\t".repeat(depth);
    let joint = &bvh.joints[j];
    let kw = if joint.parent.is_none() {
        "ROOT"
    } else {
        "JOINT"
    };
    let o = joint.offset;
    let _ = writeln!(
        s,
        "{ind}{kw} {}\n{ind}{{\n{ind}\tOFFSET {:.6} {:.6} {:.6}",
        joint.name, o.x, o.y, o.z
    );
    if !joint.channels.is_empty() {
        let names: Vec<&str> = joint.channels.iter().map(|c| c.name()).collect();
        let _ = writeln!(s, "{ind}\tCHANNELS {} {}", names.len(), names.join(" "));
    }
    for c in (0..bvh.joints.len()).filter(|&c| bvh.joints[c].parent == Some(j)) {
        write_joint(bvh, c, depth + 1, s);
    }
    if let Some(e) = joint.end_site {
        let _ = writeln!(
            s,
            "{ind}\tEnd Site\n{ind}\t{{\n{ind}\t\tOFFSET {:.6} {:.6} {:.6}\n{ind}\t}}",
            e.x, e.y, e.z
        );
    }
    let _ = writeln!(s, "{ind}}}");
}
