//! What the structure analysis found ([`super::structure`]): the roles filled, the chains seen and
//! the first problem; the complete map, an error naming the chains, or a map template to fill in.

use super::map::{JointMap, SideMap};
use crate::error::MotionError;
use crate::skeleton::{Skeleton, UpAxis};

/// The roles of one side, as far as they were found.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SideDraft {
    /// Shoulder (upper-arm) joint.
    pub shoulder: Option<String>,
    /// Elbow (forearm) joint.
    pub elbow: Option<String>,
    /// Hand (wrist) joint.
    pub hand: Option<String>,
    /// Hip (thigh) joint.
    pub hip: Option<String>,
    /// Knee (shin) joint.
    pub knee: Option<String>,
    /// Ankle (foot) joint.
    pub ankle: Option<String>,
    /// Toe point.
    pub toe: Option<String>,
}

/// What the structure analysis found: every role it could fill, the chains it saw and the first
/// problem that stopped it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapDraft {
    /// Hips (pelvis) point.
    pub hips: Option<String>,
    /// Neck base.
    pub neck: Option<String>,
    /// Head joint.
    pub head: Option<String>,
    /// Up axis of the file.
    pub up: Option<UpAxis>,
    /// Left side.
    pub left: SideDraft,
    /// Right side.
    pub right: SideDraft,
    /// The chains found, one line each (`leg: LeftUpLeg > LeftLeg > ...`).
    pub chains: Vec<String>,
    /// Why the map is incomplete, if it is.
    pub problem: Option<String>,
}

impl MapDraft {
    /// The complete map, or an error naming the chains that were found.
    pub fn into_map(self) -> Result<JointMap, MotionError> {
        let complete = |s: &SideDraft| -> Option<SideMap> {
            Some(SideMap {
                shoulder: s.shoulder.clone()?,
                elbow: s.elbow.clone()?,
                hand: s.hand.clone()?,
                hip: s.hip.clone()?,
                knee: s.knee.clone()?,
                ankle: s.ankle.clone()?,
                toe: s.toe.clone()?,
            })
        };
        let map = (|| {
            Some(JointMap {
                convention: "structure".into(),
                hips: self.hips.clone()?,
                neck: self.neck.clone()?,
                head: self.head.clone()?,
                unit_scale: None,
                up: Some(self.up?),
                left: complete(&self.left)?,
                right: complete(&self.right)?,
            })
        })();
        match (map, &self.problem) {
            (Some(m), None) => Ok(m),
            _ => Err(MotionError::Unmappable {
                problem: self
                    .problem
                    .clone()
                    .unwrap_or_else(|| "some joints were not found".into()),
                chains: if self.chains.is_empty() {
                    "none".into()
                } else {
                    self.chains.join("; ")
                },
            }),
        }
    }

    /// A TOML map with every role found filled in and the others left as `""` to fill, with the
    /// chains found as comments (the form [`JointMap::from_toml`] reads).
    pub fn template(&self, skel: &Skeleton) -> String {
        let q = |v: &Option<String>| format!("\"{}\"", v.as_deref().unwrap_or(""));
        let mut s = String::new();
        s.push_str("# Joint map for spark-agent retarget --map FILE.\n");
        s.push_str(
            "# Fill in every \"\" with a point name of the skeleton (a joint, or <joint>_end\n",
        );
        s.push_str("# for an End Site), and correct what was guessed wrong.\n");
        if let Some(p) = &self.problem {
            s.push_str(&format!("# Not found automatically: {p}\n"));
        }
        s.push_str("# Chains found:\n");
        for c in &self.chains {
            s.push_str(&format!("#   {c}\n"));
        }
        s.push_str(&format!("# Points: {}\n", skel.names.join(" ")));
        s.push_str("convention = \"my-rig\"\n");
        s.push_str(&format!(
            "hips = {}\nneck = {}\nhead = {}\n",
            q(&self.hips),
            q(&self.neck),
            q(&self.head)
        ));
        s.push_str(
            "# unit_scale = 0.01   # file units to metres (default: from the body's height)\n",
        );
        match self.up {
            Some(UpAxis::Y) => s.push_str("up = \"y\"\n"),
            Some(UpAxis::Z) => s.push_str("up = \"z\"\n"),
            None => s.push_str("# up = \"y\"   # or \"z\"\n"),
        }
        for (name, side) in [("left", &self.left), ("right", &self.right)] {
            s.push_str(&format!(
                "[{name}]\nshoulder = {}\nelbow = {}\nhand = {}\nhip = {}\nknee = {}\nankle = {}\ntoe = {}\n",
                q(&side.shoulder),
                q(&side.elbow),
                q(&side.hand),
                q(&side.hip),
                q(&side.knee),
                q(&side.ankle),
                q(&side.toe)
            ));
        }
        s
    }
}
