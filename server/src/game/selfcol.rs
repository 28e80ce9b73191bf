//! The self-collision rule (§5.5): a robot whose own boxes overlap beyond the tolerance has
//! the joints listed on both boxes frozen (held at zero velocity) for 1 s; a joint cannot be
//! frozen again until 2 s after its thaw. Each new freeze is a foul record for monitors.

use std::collections::BTreeMap;

use spark_protocol::monitor::FoulType;
use tracing::debug;

use super::{Game, Player, index};
use crate::world::World;

/// Frozen joints per player: effector → (thaw time, refreeze allowed from), referee clock.
#[derive(Debug, Clone, Default)]
pub struct Frozen {
    joints: BTreeMap<(u8, i64), BTreeMap<String, (f64, f64)>>,
}

impl Game {
    /// Thaws joints whose time is up; while the game is not paused, freezes the joints of
    /// new self-collisions.
    pub(crate) fn self_collision_rule(&mut self, world: &mut World, players: &[Player]) {
        let now = self.clock;
        let live: Vec<(u8, i64)> = players
            .iter()
            .map(|p| (index(p.side) as u8, p.unum))
            .collect();
        self.frozen.joints.retain(|k, _| live.contains(k));
        if self.paused() {
            // SimSpark re-enables every frozen effector and forgets the timers while the game
            // is paused (`UpdateSelfCollisions(reset)`).
            for p in players {
                let key = (index(p.side) as u8, p.unum);
                if let Some(joints) = self.frozen.joints.remove(&key) {
                    let names: Vec<String> = joints.into_keys().collect();
                    world.freeze_joints(p.robot, &names, false);
                }
            }
            return;
        }
        for p in players {
            let key = (index(p.side) as u8, p.unum);
            let Some(joints) = self.frozen.joints.get_mut(&key) else {
                continue;
            };
            let thaw: Vec<String> = joints
                .iter()
                .filter(|(_, (until, _))| *until > 0.0 && now >= *until)
                .map(|(n, _)| n.clone())
                .collect();
            if !thaw.is_empty() {
                world.freeze_joints(p.robot, &thaw, false);
                for n in &thaw {
                    if let Some(j) = joints.get_mut(n) {
                        j.0 = 0.0;
                    }
                }
            }
            joints.retain(|_, (until, again)| *until > 0.0 || now < *again);
        }
        if !self.rules.foul_on_self_collisions {
            return;
        }
        let (frozen_for, thaw_for) = (
            self.rules.self_collision_joint_frozen_time,
            self.rules.self_collision_joint_thaw_time,
        );
        for p in players {
            let collisions = world.self_collisions(p.robot, self.rules.self_collisions_tolerance);
            if collisions.is_empty() {
                continue;
            }
            let key = (index(p.side) as u8, p.unum);
            let joints = self.frozen.joints.entry(key).or_default();
            let mut newly = Vec::new();
            for name in collisions.into_iter().flatten() {
                if joints.contains_key(&name) || newly.contains(&name) {
                    continue;
                }
                newly.push(name);
            }
            if newly.is_empty() {
                continue;
            }
            for n in &newly {
                joints.insert(n.clone(), (now + frozen_for, now + frozen_for + thaw_for));
            }
            debug!(
                "self-collision of {:?} {}: freezing {newly:?}",
                p.side, p.unum
            );
            world.freeze_joints(p.robot, &newly, true);
            self.fouls.record(FoulType::SelfCollision, p, now);
        }
    }
}
