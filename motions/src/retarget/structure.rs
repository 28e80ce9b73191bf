//! Finding a source skeleton's limbs from its structure: the tree below the root and the rest
//! pose, with joint names only as hints.
//!
//! * The **hips** are the first point below the root where the tree branches.
//! * Of the hips' branches, the one with the most leaves is the **upper body**; the two others that
//!   reach farthest are the **legs**. Up is from the leg tips towards the upper body (snapped to the
//!   file's Y or Z axis).
//! * Down a leg, the **hip** is the top and the **ankle** the bottom of the long downward run (a
//!   short first segment, a pelvis helper, is not part of it), the **knee** the run's point nearest
//!   its middle, the **toe** the leg's tip. The feet point **forward**; right is forward × up, and a
//!   leg or arm is left or right by which side of the hips it lies.
//! * The highest leaf of the upper body ends the **head** path; the leaves farthest out to each side
//!   end the **arms**. Where an arm leaves the head path is the chest; the head path's next joint
//!   is the **neck**. Along an arm the **hand** is where the fingers branch (or the last joint), the
//!   **elbow** and **shoulder** the two points before it (a clavicle before those is skipped).
//! * Names help only where geometry cannot decide: a joint named `head` is the head, and joints
//!   named `twist` or `roll` are not elbows or knees.
//!
//! Points that coincide with their parent (zero-offset helpers such as CMU's `LHipJoint`) are
//! skipped. What was found is kept in a [`MapDraft`], which also names the chains when the skeleton
//! cannot be mapped and writes a map template to fill in.

use nalgebra::{Point3, Vector3};

pub use super::draft::{MapDraft, SideDraft};
use super::map::side_of;
use crate::skeleton::{Skeleton, UpAxis};

/// A segment is part of a leg's downward run when it points at least this much down (cos 45°).
const DOWNWARD: f64 = 0.7;
/// A first segment of a leg's run shorter than this share of the run's longest is a pelvis
/// helper, not the thigh.
const HELPER_SHARE: f64 = 0.35;
/// An arm tip must be at least this far to the side, as a share of the head tip's height above
/// the hips (T-poses reach about 1, A-poses about 0.6).
const ARM_SIDEWAYS: f64 = 0.25;

/// The tree and rest pose the analysis works on.
struct Tree<'a> {
    skel: &'a Skeleton,
    children: Vec<Vec<usize>>,
    /// Rest positions in the candidate Z-up frame (file axes until the up axis is known).
    pos: Vec<Point3<f64>>,
    /// Distance under which two points coincide.
    eps: f64,
}

impl Tree<'_> {
    fn name(&self, i: usize) -> String {
        self.skel.names[i].clone()
    }

    /// Points of the subtree under `i` (with `i`).
    fn subtree(&self, i: usize) -> Vec<usize> {
        let mut out = vec![i];
        let mut k = 0;
        while k < out.len() {
            out.extend(self.children[out[k]].iter().copied());
            k += 1;
        }
        out
    }

    fn leaves(&self, i: usize) -> Vec<usize> {
        self.subtree(i)
            .into_iter()
            .filter(|&p| self.children[p].is_empty())
            .collect()
    }

    /// Path from `from` (exclusive) down to `to` (inclusive).
    fn path(&self, from: usize, to: usize) -> Vec<usize> {
        let mut out = Vec::new();
        let mut k = Some(to);
        while let Some(p) = k {
            if p == from {
                break;
            }
            out.push(p);
            k = self.skel.parents[p];
        }
        out.reverse();
        out
    }

    /// `path` without points that coincide with the point before them (or with `from`), keeping
    /// the first name at each place.
    fn distinct(&self, from: usize, path: &[usize]) -> Vec<usize> {
        let mut out: Vec<usize> = Vec::new();
        let mut last = self.pos[from];
        for &p in path {
            if (self.pos[p] - last).norm() > self.eps {
                out.push(p);
                last = self.pos[p];
            }
        }
        out
    }

    fn chain_text(&self, kind: &str, pts: &[usize]) -> String {
        let names: Vec<String> = pts.iter().map(|&p| self.name(p)).collect();
        format!("{kind}: {}", names.join(" > "))
    }
}

fn named_like(name: &str, words: &[&str]) -> bool {
    let n = name.to_ascii_lowercase();
    words.iter().any(|w| n.contains(w))
}

/// Analyses a skeleton; see the module documentation.
pub fn analyse(skel: &Skeleton) -> MapDraft {
    let mut draft = MapDraft::default();
    if let Err(problem) = analyse_into(skel, &mut draft) {
        draft.problem = Some(problem);
    }
    draft
}

fn analyse_into(skel: &Skeleton, d: &mut MapDraft) -> Result<(), String> {
    let n = skel.len();
    if n == 0 {
        return Err("the skeleton has no joint".into());
    }
    let mut children = vec![Vec::new(); n];
    for (i, p) in skel.parents.iter().enumerate() {
        if let Some(p) = p {
            children[*p].push(i);
        }
    }
    let file = skel.rest_positions();
    let (lo, hi) = file.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), p| (lo.inf(&p.coords), hi.sup(&p.coords)),
    );
    let size = (hi - lo).norm();
    if size.is_nan() || size <= 0.0 {
        return Err("every point of the rest pose is at the same place".into());
    }
    let mut t = Tree {
        skel,
        children,
        pos: file.clone(),
        eps: 1e-4 * size,
    };
    // Hips: the first branching point below the root.
    let root = (0..n).find(|&i| skel.parents[i].is_none()).unwrap_or(0);
    let mut hips = root;
    while t.children[hips].len() == 1 {
        hips = t.children[hips][0];
    }
    if t.children[hips].len() < 3 {
        return Err(format!(
            "the tree below `{}` never branches into three (legs and upper body)",
            t.name(root)
        ));
    }
    d.hips = Some(t.name(hips));
    let mut branches: Vec<usize> = t.children[hips].clone();
    branches.sort_by_key(|&b| std::cmp::Reverse(t.leaves(b).len()));
    let upper = branches[0];
    if t.leaves(upper).len() < 3 {
        return Err(format!(
            "no branch of `{}` has the three tips of an upper body (head and two hands)",
            t.name(hips)
        ));
    }
    let reach = |t: &Tree<'_>, b: usize| {
        t.subtree(b)
            .iter()
            .map(|&p| (t.pos[p] - t.pos[hips]).norm())
            .fold(0.0, f64::max)
    };
    let mut others: Vec<usize> = branches[1..].to_vec();
    others.sort_by(|&a, &b| reach(&t, b).total_cmp(&reach(&t, a)));
    for &b in others.iter().skip(2) {
        d.chains.push(format!("ignored branch: {}", t.name(b)));
    }
    let legs = [others[0], others[1]];
    // Up: from the leg tips towards the upper body, snapped to an axis.
    let centroid = |t: &Tree<'_>, pts: &[usize]| {
        pts.iter()
            .fold(Vector3::zeros(), |a, &p| a + t.pos[p].coords)
            / pts.len().max(1) as f64
    };
    let leg_pts: Vec<usize> = legs.iter().flat_map(|&b| t.subtree(b)).collect();
    let up = centroid(&t, &t.subtree(upper)) - centroid(&t, &leg_pts);
    let axis = if up.y.abs() >= up.x.abs() && up.y.abs() >= up.z.abs() && up.y > 0.0 {
        UpAxis::Y
    } else if up.z.abs() >= up.x.abs() && up.z.abs() >= up.y.abs() && up.z > 0.0 {
        UpAxis::Z
    } else {
        return Err(format!(
            "the upper body (`{}`) is not above the legs along +Y or +Z of the file",
            t.name(upper)
        ));
    };
    d.up = Some(axis);
    let to_z = axis.to_z_up();
    t.pos = file.iter().map(|p| to_z * p).collect();
    // Legs.
    let mut found_legs = Vec::new();
    for &b in &legs {
        found_legs.push(leg(&t, hips, b, d)?);
    }
    // A problem that leaves the rest findable is noted and the analysis goes on, so the template
    // has everything else filled in.
    let mut problem = None;
    for l in &found_legs {
        if l.toe.is_none() && problem.is_none() {
            problem = Some(format!(
                "no toe point after the ankle `{}` (add an End Site to the foot)",
                t.name(l.ankle)
            ));
        }
    }
    let fwd = found_legs
        .iter()
        .filter_map(|l| l.toe.map(|toe| t.pos[toe] - t.pos[l.ankle]))
        .fold(Vector3::zeros(), |a, v| a + v);
    let fwd = Vector3::new(fwd.x, fwd.y, 0.0);
    let right = match fwd.try_normalize(1e-9) {
        Some(f) => f.cross(&Vector3::z()),
        // No way forward from the feet: the names say which leg is which, if they do.
        None => match found_legs
            .iter()
            .map(|l| side_of(&t.skel.names[l.hip]).0)
            .collect::<Vec<_>>()[..]
        {
            [Some(a), Some(b)] if a != b => {
                let (l, r) = if a == 'l' { (0, 1) } else { (1, 0) };
                let v = t.pos[found_legs[r].hip] - t.pos[found_legs[l].hip];
                Vector3::new(v.x, v.y, 0.0)
                    .try_normalize(1e-9)
                    .ok_or("both hips are at the same place")?
            }
            _ => {
                return Err(problem.unwrap_or_default()
                    + "; the feet do not point forward and the names do not say left and right");
            }
        },
    };
    let side = |p: usize| (t.pos[p] - t.pos[hips]).dot(&right);
    let (l0, l1) = (side(found_legs[0].hip), side(found_legs[1].hip));
    if l0 * l1 >= 0.0 {
        return Err("both legs are on the same side of the hips".into());
    }
    let (left_leg, right_leg) = if l0 < l1 {
        (&found_legs[0], &found_legs[1])
    } else {
        (&found_legs[1], &found_legs[0])
    };
    for (s, l) in [(&mut d.left, left_leg), (&mut d.right, right_leg)] {
        s.hip = Some(t.name(l.hip));
        s.knee = Some(t.name(l.knee));
        s.ankle = Some(t.name(l.ankle));
        s.toe = l.toe.map(|p| t.name(p));
    }
    upper_body(&t, hips, upper, right, d)?;
    match problem {
        Some(p) => Err(p),
        None => Ok(()),
    }
}

/// The roles found on one leg.
struct Leg {
    hip: usize,
    knee: usize,
    ankle: usize,
    /// The leg's tip beyond the ankle, if it has one.
    toe: Option<usize>,
}

fn leg(t: &Tree<'_>, hips: usize, branch: usize, d: &mut MapDraft) -> Result<Leg, String> {
    // The tip: the leaf farthest from the hips.
    let tip = t
        .leaves(branch)
        .into_iter()
        .max_by(|&a, &b| {
            (t.pos[a] - t.pos[hips])
                .norm()
                .total_cmp(&(t.pos[b] - t.pos[hips]).norm())
        })
        .unwrap_or(branch);
    let pts = t.distinct(hips, &t.path(hips, tip));
    d.chains.push(t.chain_text("leg", &pts));
    let down = |i: usize| {
        let s = t.pos[pts[i + 1]] - t.pos[pts[i]];
        -s.z >= DOWNWARD * s.norm()
    };
    // The longest downward run of segments.
    let (mut best, mut k) = ((0, 0), 0);
    while k + 1 < pts.len() {
        if down(k) {
            let e = (k..pts.len() - 1)
                .find(|&j| !down(j))
                .unwrap_or(pts.len() - 1);
            let len = |a: usize, b: usize| (t.pos[pts[b]] - t.pos[pts[a]]).norm();
            if len(k, e) > len(best.0, best.1) {
                best = (k, e);
            }
            k = e;
        } else {
            k += 1;
        }
    }
    let (mut a, e) = best;
    let seg = |i: usize| (t.pos[pts[i + 1]] - t.pos[pts[i]]).norm();
    let longest = (a..e).map(seg).fold(0.0, f64::max);
    while a + 1 < e && seg(a) < HELPER_SHARE * longest {
        a += 1;
    }
    let chain = t.chain_text("leg", &pts);
    if e < a + 2 {
        return Err(format!(
            "no thigh and shin going down on {chain} (a leg needs hip, knee and ankle points)"
        ));
    }
    let ankle = pts[e];
    let toe = pts.last().copied().filter(|&p| p != ankle);
    let knee = middle(t, &pts[a..=e]).ok_or_else(|| format!("no knee on {chain}"))?;
    Ok(Leg {
        hip: pts[a],
        knee,
        ankle,
        toe,
    })
}

/// The inner point of a chain nearest the middle of its length, not named as a twist bone.
fn middle(t: &Tree<'_>, pts: &[usize]) -> Option<usize> {
    let mut along = vec![0.0];
    for w in pts.windows(2) {
        along.push(along.last().copied().unwrap_or(0.0) + (t.pos[w[1]] - t.pos[w[0]]).norm());
    }
    let half = along.last().copied().unwrap_or(0.0) / 2.0;
    (1..pts.len().saturating_sub(1))
        .filter(|&i| !named_like(&t.skel.names[pts[i]], &["twist", "roll"]))
        .min_by(|&i, &j| (along[i] - half).abs().total_cmp(&(along[j] - half).abs()))
        .map(|i| pts[i])
}

fn upper_body(
    t: &Tree<'_>,
    hips: usize,
    upper: usize,
    right: Vector3<f64>,
    d: &mut MapDraft,
) -> Result<(), String> {
    let leaves = t.leaves(upper);
    let top = leaves
        .iter()
        .copied()
        .max_by(|&a, &b| t.pos[a].z.total_cmp(&t.pos[b].z))
        .unwrap_or(upper);
    let head_path = t.path(hips, top);
    let height = t.pos[top].z - t.pos[hips].z;
    let lateral = |p: usize| (t.pos[p] - t.pos[hips]).dot(&right);
    let tips = [
        leaves
            .iter()
            .copied()
            .min_by(|&a, &b| lateral(a).total_cmp(&lateral(b))),
        leaves
            .iter()
            .copied()
            .max_by(|&a, &b| lateral(a).total_cmp(&lateral(b))),
    ];
    let mut chest_at = head_path.len();
    let mut arms = Vec::new();
    for (tip, sign) in tips.iter().zip([-1.0, 1.0]) {
        let tip = tip.ok_or("no arm tips")?;
        if sign * lateral(tip) < ARM_SIDEWAYS * height {
            return Err(format!(
                "no arm reaching out to the {} side (farthest tip `{}`)",
                if sign < 0.0 { "left" } else { "right" },
                t.name(tip)
            ));
        }
        // Where the arm leaves the head path.
        let mut path = t.path(hips, tip);
        let shared = path
            .iter()
            .zip(&head_path)
            .take_while(|(a, b)| a == b)
            .count();
        if shared == 0 {
            return Err(format!(
                "the arm to `{}` does not join the spine",
                t.name(tip)
            ));
        }
        chest_at = chest_at.min(shared);
        let branch = path[shared - 1];
        path.drain(..shared);
        let pts: Vec<usize> = t
            .distinct(branch, &path)
            .into_iter()
            .filter(|&p| !named_like(&t.skel.names[p], &["twist", "roll"]))
            .collect();
        let text = t.chain_text("arm", &pts);
        d.chains.push(text.clone());
        // The hand: where the fingers branch, else a joint named hand or wrist, else the last joint.
        let hand = pts
            .iter()
            .position(|&p| t.children[p].len() >= 2)
            .or_else(|| {
                pts.iter().position(|&p| {
                    named_like(&t.skel.names[p], &["hand", "wrist"]) && !is_end(t, p)
                })
            })
            .or_else(|| pts.iter().rposition(|&p| !is_end(t, p)))
            .ok_or_else(|| format!("no hand on {text}"))?;
        if hand < 2 {
            return Err(format!("no shoulder and elbow before the hand on {text}"));
        }
        arms.push((pts[hand - 2], pts[hand - 1], pts[hand]));
    }
    let spine: Vec<usize> = head_path[..chest_at].to_vec();
    d.chains.push(t.chain_text("spine", &spine));
    let neck_path = &head_path[chest_at..];
    d.chains.push(t.chain_text("neck and head", neck_path));
    let neck = *neck_path
        .first()
        .ok_or("nothing above the chest: no neck and head")?;
    d.neck = Some(t.name(neck));
    let joints: Vec<usize> = neck_path
        .iter()
        .copied()
        .filter(|&p| !is_end(t, p))
        .collect();
    let head = joints
        .iter()
        .copied()
        .find(|&p| {
            named_like(&t.skel.names[p], &["head"])
                && !named_like(&t.skel.names[p], &["end", "top", "nub", "site"])
        })
        .or_else(|| {
            joints
                .iter()
                .copied()
                .rev()
                .find(|&p| t.children[p].len() >= 2)
        })
        .or_else(|| joints.iter().copied().skip(1).last())
        .ok_or("no head joint above the neck")?;
    d.head = Some(t.name(head));
    for (s, (sh, el, ha)) in [&mut d.left, &mut d.right].into_iter().zip(arms) {
        s.shoulder = Some(t.name(sh));
        s.elbow = Some(t.name(el));
        s.hand = Some(t.name(ha));
    }
    Ok(())
}

/// Whether a point is an End Site (no channels of its own).
fn is_end(t: &Tree<'_>, p: usize) -> bool {
    t.skel.joint[p].is_none()
}
