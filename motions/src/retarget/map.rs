//! Joint maps from a source skeleton to the Nao: found from the skeleton's structure
//! ([`super::structure`]), named after a built-in convention where the points are the shared clips'
//! (which also knows their units), or loaded from TOML.
//!
//! TOML form (every field is a source joint or `<joint>_end` point name):
//! ```toml
//! convention = "my-rig"
//! hips = "pelvis"
//! neck = "neck"
//! head = "head"
//! unit_scale = 0.01      # optional: file units to metres
//! up = "y"               # optional: "y" or "z"
//! [left]
//! shoulder = "l_upperarm"
//! elbow = "l_forearm"
//! hand = "l_hand"
//! hip = "l_thigh"
//! knee = "l_calf"
//! ankle = "l_foot"
//! toe = "l_toe"
//! [right]
//! # same keys
//! ```

use serde::{Deserialize, Serialize};

use crate::error::MotionError;
use crate::skeleton::{Skeleton, UpAxis};

/// Source points of one side.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SideMap {
    /// Upper-arm joint (the shoulder ball joint, not the clavicle).
    pub shoulder: String,
    /// Forearm joint (elbow).
    pub elbow: String,
    /// Hand joint (wrist).
    pub hand: String,
    /// Thigh joint (hip ball joint).
    pub hip: String,
    /// Shin joint (knee).
    pub knee: String,
    /// Foot joint (ankle).
    pub ankle: String,
    /// Toe point (a toe joint or the foot's end site).
    pub toe: String,
}

/// A joint map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JointMap {
    /// Convention name.
    pub convention: String,
    /// Pelvis/root joint.
    pub hips: String,
    /// Base of the neck.
    pub neck: String,
    /// Head joint (its rotation drives the Nao's head).
    pub head: String,
    /// File units to metres, when known.
    #[serde(default)]
    pub unit_scale: Option<f64>,
    /// Up axis, when known.
    #[serde(default)]
    pub up: Option<UpAxis>,
    /// Left side.
    pub left: SideMap,
    /// Right side.
    pub right: SideMap,
}

/// Resolved point indices of a map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SideIdx {
    /// Shoulder.
    pub shoulder: usize,
    /// Elbow.
    pub elbow: usize,
    /// Hand.
    pub hand: usize,
    /// Hip.
    pub hip: usize,
    /// Knee.
    pub knee: usize,
    /// Ankle.
    pub ankle: usize,
    /// Toe.
    pub toe: usize,
}

/// Resolved indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MapIdx {
    /// Hips.
    pub hips: usize,
    /// Neck.
    pub neck: usize,
    /// Head.
    pub head: usize,
    /// Left side.
    pub left: SideIdx,
    /// Right side.
    pub right: SideIdx,
}

fn side(p: &str, l: [&str; 7]) -> SideMap {
    let f = |s: &str| format!("{p}{s}");
    SideMap {
        shoulder: f(l[0]),
        elbow: f(l[1]),
        hand: f(l[2]),
        hip: f(l[3]),
        knee: f(l[4]),
        ankle: f(l[5]),
        toe: f(l[6]),
    }
}

impl JointMap {
    /// cgspeed MotionBuilder-friendly CMU (convention A/A′), ASF units.
    pub fn cmu_motionbuilder() -> JointMap {
        let parts = [
            "Arm",
            "ForeArm",
            "Hand",
            "UpLeg",
            "Leg",
            "Foot",
            "ToeBase_end",
        ];
        JointMap {
            convention: "cmu-motionbuilder".into(),
            hips: "Hips".into(),
            neck: "Neck".into(),
            head: "Head".into(),
            unit_scale: Some(0.056444),
            up: Some(UpAxis::Y),
            left: side("Left", parts),
            right: side("Right", parts),
        }
    }

    /// CMU in Daz/Poser naming (convention B), centimetres.
    pub fn cmu_daz() -> JointMap {
        let parts = [
            "Shldr", "ForeArm", "Hand", "Thigh", "Shin", "Foot", "Foot_end",
        ];
        JointMap {
            convention: "cmu-daz".into(),
            hips: "hip".into(),
            neck: "neck".into(),
            head: "head".into(),
            unit_scale: Some(0.01),
            up: Some(UpAxis::Y),
            left: side("l", parts),
            right: side("r", parts),
        }
    }

    /// Meta AnimatedDrawings (convention C): Z up, units undocumented (scaled by height).
    pub fn animated_drawings() -> JointMap {
        let parts = [
            "Arm",
            "ForeArm",
            "Hand",
            "UpLeg",
            "Leg",
            "Foot",
            "ToeBase_end",
        ];
        JointMap {
            convention: "animated-drawings".into(),
            hips: "Hips".into(),
            neck: "Neck".into(),
            head: "Head".into(),
            unit_scale: None,
            up: Some(UpAxis::Z),
            left: side("Left", parts),
            right: side("Right", parts),
        }
    }

    /// The built-in maps.
    pub fn builtins() -> Vec<JointMap> {
        vec![
            Self::cmu_motionbuilder(),
            Self::cmu_daz(),
            Self::animated_drawings(),
        ]
    }

    /// Parses a TOML map.
    pub fn from_toml(s: &str) -> Result<JointMap, MotionError> {
        Ok(toml::from_str(s)?)
    }

    /// Resolves names to point indices.
    pub fn resolve(&self, skel: &Skeleton) -> Result<MapIdx, MotionError> {
        let f = |n: &str| {
            skel.index(n).ok_or_else(|| {
                MotionError::JointMap(format!(
                    "no joint `{n}` in the skeleton ({})",
                    self.convention
                ))
            })
        };
        let s = |m: &SideMap| -> Result<SideIdx, MotionError> {
            Ok(SideIdx {
                shoulder: f(&m.shoulder)?,
                elbow: f(&m.elbow)?,
                hand: f(&m.hand)?,
                hip: f(&m.hip)?,
                knee: f(&m.knee)?,
                ankle: f(&m.ankle)?,
                toe: f(&m.toe)?,
            })
        };
        Ok(MapIdx {
            hips: f(&self.hips)?,
            neck: f(&self.neck)?,
            head: f(&self.head)?,
            left: s(&self.left)?,
            right: s(&self.right)?,
        })
    }

    /// Finds the map from the skeleton's structure (see [`super::structure`]). Where the points
    /// found are those of a built-in convention, that convention is returned, with its units.
    pub fn detect(skel: &Skeleton) -> Result<JointMap, MotionError> {
        let found = super::structure::analyse(skel).into_map()?;
        let want = found.resolve(skel)?;
        let rest = skel.rest_positions();
        for m in Self::builtins() {
            if m.resolve(skel)
                .is_ok_and(|idx| same_points(&idx, &want, &rest))
                && m.up.is_none_or(|u| Some(u) == found.up)
            {
                return Ok(m);
            }
        }
        Ok(found)
    }
}

/// Whether two resolved maps put every role at the same rest position (a zero-offset helper and
/// its child are the same point).
fn same_points(a: &MapIdx, b: &MapIdx, rest: &[nalgebra::Point3<f64>]) -> bool {
    let side = |s: &SideIdx| [s.shoulder, s.elbow, s.hand, s.hip, s.knee, s.ankle, s.toe];
    let pa = [a.hips, a.neck, a.head]
        .into_iter()
        .chain(side(&a.left))
        .chain(side(&a.right));
    let pb = [b.hips, b.neck, b.head]
        .into_iter()
        .chain(side(&b.left))
        .chain(side(&b.right));
    pa.zip(pb).all(|(i, j)| (rest[i] - rest[j]).norm() < 1e-9)
}

/// Splits a name into side (`'l'`/`'r'`) and base: `LeftUpLeg` → (l, `UpLeg`), `lShin` → (l, `Shin`),
/// `thigh_R` → (r, `thigh`), `mixamorig:LeftArm` → (l, `Arm`) (a namespace before `:` or `|` is
/// dropped).
pub fn side_of(name: &str) -> (Option<char>, &str) {
    let name = name.rsplit([':', '|']).next().unwrap_or(name);
    let lower = name.to_ascii_lowercase();
    for (p, s) in [("left", 'l'), ("right", 'r')] {
        if lower.starts_with(p) {
            return (Some(s), name[p.len()..].trim_start_matches(['_', '.', ' ']));
        }
        if lower.ends_with(p) {
            return (
                Some(s),
                name[..name.len() - p.len()].trim_end_matches(['_', '.', ' ']),
            );
        }
    }
    let b = name.as_bytes();
    if b.len() > 2
        && matches!(b[0], b'l' | b'r' | b'L' | b'R')
        && (b[1].is_ascii_uppercase() || b[1] == b'_' || b[1] == b'.')
    {
        return (
            Some(b[0].to_ascii_lowercase() as char),
            name[1..].trim_start_matches(['_', '.']),
        );
    }
    if b.len() > 2
        && matches!(b[b.len() - 1], b'l' | b'r' | b'L' | b'R')
        && matches!(b[b.len() - 2], b'_' | b'.')
    {
        return (
            Some(b[b.len() - 1].to_ascii_lowercase() as char),
            &name[..name.len() - 2],
        );
    }
    (None, name)
}
