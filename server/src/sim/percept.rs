//! Assembling one agent's perception: `time`, `GS`, the ground-truth extension when enabled,
//! error reports, then the robot's own percepts in SimSpark's order (§2.1).

use std::fmt::Write as _;

use bytes::Bytes;
use nalgebra::{Isometry3, Vector3};
use spark_protocol::PlayMode;
use spark_protocol::agent::{GameState, Hear, Percept, Perception, Side};

use crate::world::RobotSense;

/// What GS says this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GsInfo {
    /// `(unum N) (team S)`: only in the first GS after a successful `init` (§2.3).
    pub announce: Option<(i64, Side)>,
    /// Game time (stays 0 before kick-off).
    pub game_time: f64,
    /// Play mode.
    pub play_mode: PlayMode,
    /// (left, right) scores.
    pub scores: (i64, i64),
}

/// Project extensions to a perception, written right after GS and hear.
#[derive(Debug, Clone, Copy, Default)]
pub struct Extensions<'a> {
    /// The torso pose, written as `(mypos X Y Z)(myorien DEG)(myquat W X Y Z)` (world frame,
    /// metres, 4 decimals; `myorien` is the heading of the robot's forward axis, local +y,
    /// measured counter-clockwise from world +x, as SimSpark's `myorien`).
    pub ground_truth: Option<&'a Isometry3<f64>>,
    /// Commands of this agent the server refused since its last perception, each written as
    /// `(error (EFFECTOR) (message "WHY"))`. SimSpark refuses silently; an agent that does
    /// not know the predicate skips it like any other unknown one.
    pub errors: &'a [(&'static str, String)],
}

/// Writes one perception message. `hear` goes right after GS (§2.1), then `extensions`.
pub fn build(
    time: f64,
    gs: GsInfo,
    hear: Vec<Hear>,
    extensions: Extensions<'_>,
    sense: RobotSense,
) -> Bytes {
    let mut out = String::with_capacity(1024);
    let mut head = Perception {
        percepts: vec![
            Percept::Time(time),
            Percept::GameState(GameState {
                unum: gs.announce.map(|(u, _)| u),
                team: gs.announce.map(|(_, s)| s),
                score_left: Some(gs.scores.0),
                score_right: Some(gs.scores.1),
                time: Some(gs.game_time),
                play_mode: Some(gs.play_mode),
            }),
        ],
    };
    head.percepts.extend(hear.into_iter().map(Percept::Hear));
    head.write(&mut out);
    if let Some(torso) = extensions.ground_truth {
        write_ground_truth(&mut out, torso);
    }
    for (effector, why) in extensions.errors {
        write_error(&mut out, effector, why);
    }
    Perception {
        percepts: sense.percepts,
    }
    .write(&mut out);
    Bytes::from(out)
}

fn write_ground_truth(out: &mut String, torso: &Isometry3<f64>) {
    let p = torso.translation.vector;
    let forward = torso.rotation * Vector3::y();
    let heading = forward.y.atan2(forward.x).to_degrees();
    let q = torso.rotation.quaternion();
    let _ = write!(
        out,
        "(mypos {:.4} {:.4} {:.4})(myorien {:.4})(myquat {:.4} {:.4} {:.4} {:.4})",
        p.x, p.y, p.z, heading, q.w, q.i, q.j, q.k
    );
}

/// `(error (EFFECTOR) (message "WHY"))`, the message reduced to printable ASCII without
/// parentheses, quotes or backslashes, so even an agent splitting on parentheses reads it whole.
fn write_error(out: &mut String, effector: &str, why: &str) {
    let clean: String = why
        .chars()
        .map(|c| match c {
            '(' | ')' | '"' | '\\' => ' ',
            c if c.is_ascii_graphic() || c == ' ' => c,
            _ => '?',
        })
        .collect();
    let _ = write!(out, "(error ({effector}) (message \"{}\"))", clean.trim());
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn layout_with_and_without_ground_truth() {
        let gs = GsInfo {
            announce: Some((7, Side::Right)),
            game_time: 0.0,
            play_mode: PlayMode::BeforeKickOff,
            scores: (0, 0),
        };
        let sense = RobotSense {
            percepts: vec![],
            vision_slot: 0,
            torso: Isometry3::identity(),
        };
        let m = build(1.5, gs, Vec::new(), Extensions::default(), sense.clone());
        assert_eq!(
            &m[..],
            b"(time (now 1.50))(GS (unum 7) (team right) (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))"
        );
        let torso = Isometry3::from_parts(
            Translation3::new(1.0, -2.0, 0.385),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -90f64.to_radians()),
        );
        let gs = GsInfo {
            announce: None,
            ..gs
        };
        let ext = Extensions {
            ground_truth: Some(&torso),
            ..Extensions::default()
        };
        let m = build(0.02, gs, Vec::new(), ext, sense.clone());
        let text = std::str::from_utf8(&m).unwrap();
        assert!(
            text.ends_with(
                "(mypos 1.0000 -2.0000 0.3850)(myorien 0.0000)(myquat 0.7071 -0.0000 -0.0000 -0.7071)"
            ),
            "{text}"
        );
        // The extension parses as ordinary predicates.
        assert_eq!(Perception::parse(&m).unwrap().percepts.len(), 5);
        let errors = [("init", "unum 12 (outside 1-11) \"x\"".to_string())];
        let ext = Extensions {
            errors: &errors,
            ..Extensions::default()
        };
        let m = build(0.02, gs, Vec::new(), ext, sense);
        assert_eq!(
            std::str::from_utf8(&m).unwrap(),
            "(time (now 0.02))(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))\
             (error (init) (message \"unum 12  outside 1-11   x\"))"
        );
        assert_eq!(Perception::parse(&m).unwrap().percepts.len(), 3);
    }
}
