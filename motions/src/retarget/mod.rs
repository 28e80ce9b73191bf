//! Retargeting motion capture onto the Nao's hinges, done automatically.
//!
//! The source's limbs are found from its skeleton's structure ([`structure`]). Per 0.02 s frame: the source torso frame (from hips, shoulders and neck) becomes the Nao's torso
//! orientation; hands and elbows relative to the shoulders, and knees and ankles relative to the
//! hips, are scaled segment by segment to the Nao's bone lengths (GMR's limb scaling); the root path is
//! scaled by the leg ratio. Stance feet (source ankle low and slow) are planted flat at the mean of
//! their targets, blended in and out over a few frames (Gleicher's constraint keeping). A
//! damped-least-squares IK over the Nao's hinge axes (joints at a limit held there, an active
//! set), warm-started from the previous frame and pulled towards it (continuity: what the targets
//! leave free stays where it was, and a limb keeps its branch), solves each limb; the head copies the yaw and pitch of the source head
//! relative to the torso (the components its two hinges can express). Where both feet stand, the
//! torso is shifted until the centre of mass is over the support polygon; where the source stands
//! still on one foot, over that foot, shifted there gradually before and back after; where it walks,
//! along a path whose pendulum ZMP stays on the standing soles (`zmp`). A walk can be
//! repeated cycle by cycle beyond its capture ([`gait`]) and played faster than the source. Last, each
//! joint's step is capped at the motor speed limit: the solves themselves are not held to it, as
//! a solve held to the speed window swung between two poses on alternate frames (chatter); a
//! joint that turns straight back at the cap is rounded off there.

mod arms;
mod balance;
mod draft;
pub mod gait;
mod legs;
pub mod map;
mod solve;
pub mod source;
mod speed;
pub mod structure;
mod zmp;

pub use gait::{GaitCycle, loop_gait};
pub use map::{JointMap, SideMap, side_of};
pub use solve::{RetargetOptions, retarget, retarget_bvh, source_track};
pub use source::SourceTrack;
pub use structure::{MapDraft, SideDraft, analyse};
