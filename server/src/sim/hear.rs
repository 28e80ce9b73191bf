//! `say` and `hear` (facts §2.5, §3.5): message rules, delivery within 50 m, SimSpark's
//! per-listener capacity per source team, the `self` echo, and directions in the listener's
//! team frame.
//!
//! A message said in a cycle is broadcast at the end of that cycle's apply phase, from the
//! positions before the step (SimSpark broadcasts while parsing, before physics), and is heard
//! in the perception made at the end of the same cycle.

use nalgebra::Vector3;
use smol_str::SmolStr;
use spark_protocol::agent::{Hear, Side, Speaker};

use super::Sim;
use super::vision::normalize_deg;

/// Longest message, characters; longer ones are dropped.
pub const MAX_LEN: usize = 20;
/// Hearing range between the speaker's and the listener's torso, m.
pub const RANGE: f64 = 50.0;
/// Listener capacity per source kind (SimSpark's `mHearMax`).
const CAPACITY_MAX: u32 = 2;
/// Capacity an accepted message costs (`mHearDecay`); each perception gives back 1.
const CAPACITY_COST: u32 = 2;

/// Why a `say` is refused.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SayError {
    /// A character outside printable ASCII, a space or a parenthesis.
    #[error("illegal character {0:?} (printable ASCII without space and parentheses only)")]
    IllegalCharacter(char),
    /// Over [`MAX_LEN`] characters.
    #[error("{0} characters (at most 20)")]
    TooLong(usize),
    /// Nothing to say.
    #[error("empty message")]
    Empty,
}

/// Checks a message against SimSpark's rules (§3.5).
pub fn check_message(msg: &str) -> Result<(), SayError> {
    if let Some(c) = msg
        .chars()
        .find(|&c| !c.is_ascii_graphic() || c == '(' || c == ')')
    {
        return Err(SayError::IllegalCharacter(c));
    }
    match msg.len() {
        0 => Err(SayError::Empty),
        n if n > MAX_LEN => Err(SayError::TooLong(n)),
        _ => Ok(()),
    }
}

/// Bearing of `speaker` from `listener` in degrees in the listener's team frame (right team:
/// x and y negated), independent of where the listener looks (SimSpark's code, not the manual).
pub fn direction(listener: &Vector3<f64>, speaker: &Vector3<f64>, side: Option<Side>) -> f64 {
    let d = speaker - listener;
    let (x, y) = match side {
        Some(Side::Right) => (-d.x, -d.y),
        _ => (d.x, d.y),
    };
    // Normalised so that straight behind is +180 whatever the sign of a zero.
    normalize_deg(y.atan2(x).to_degrees())
}

#[derive(Debug, Clone, PartialEq)]
struct Heard {
    team: SmolStr,
    direction: f64,
    message: SmolStr,
}

/// One source kind's slot: capacity and the pending message.
#[derive(Debug, Clone, PartialEq)]
struct Channel {
    capacity: u32,
    pending: Option<Heard>,
}

impl Channel {
    fn new() -> Self {
        Channel {
            capacity: CAPACITY_MAX,
            pending: None,
        }
    }

    fn offer(&mut self, heard: Heard) -> bool {
        if self.capacity < CAPACITY_COST {
            return false;
        }
        self.capacity -= CAPACITY_COST;
        self.pending = Some(heard);
        true
    }

    fn take(&mut self) -> Option<Heard> {
        self.capacity = (self.capacity + 1).min(CAPACITY_MAX);
        self.pending.take()
    }
}

/// A listener's ears: its own echo and one pending message each from teammates and opponents.
#[derive(Debug, Clone, PartialEq)]
pub struct Ears {
    own: Option<SmolStr>,
    mates: Channel,
    opponents: Channel,
}

impl Default for Ears {
    fn default() -> Self {
        Ears {
            own: None,
            mates: Channel::new(),
            opponents: Channel::new(),
        }
    }
}

impl Ears {
    /// Offers a message from another robot; false if the capacity for that kind is used up.
    pub fn offer(
        &mut self,
        teammate: bool,
        team: SmolStr,
        direction: f64,
        message: SmolStr,
    ) -> bool {
        let heard = Heard {
            team,
            direction,
            message,
        };
        if teammate {
            self.mates.offer(heard)
        } else {
            self.opponents.offer(heard)
        }
    }

    /// The speaker's own message, always delivered.
    pub fn echo(&mut self, message: SmolStr) {
        self.own = Some(message);
    }

    /// The `hear` percepts of one perception (own echo, teammate, opponent) labelled with the
    /// speakers' teams; `own_team` labels the echo. Each call gives back capacity.
    pub fn take(&mut self, game_time: f64, own_team: Option<&SmolStr>) -> Vec<Hear> {
        let mut out = Vec::new();
        if let Some(message) = self.own.take() {
            out.push(Hear {
                team: own_team.cloned(),
                time: game_time,
                speaker: Speaker::Myself,
                message,
            });
        }
        for heard in [self.mates.take(), self.opponents.take()]
            .into_iter()
            .flatten()
        {
            out.push(Hear {
                team: Some(heard.team),
                time: game_time,
                speaker: Speaker::Direction(heard.direction),
                message: heard.message,
            });
        }
        out
    }
}

impl Sim {
    /// Delivers this cycle's `say`s to every robot within [`RANGE`] (see the module doc).
    pub(super) fn broadcast_says(&mut self) {
        let mut speakers = Vec::new();
        for a in self.agents.values_mut() {
            let Some(message) = a.say.take() else {
                continue;
            };
            let Some(robot) = a.robot.filter(|_| !a.closed) else {
                continue;
            };
            let Some((side, _)) = a.registration else {
                a.warn(
                    crate::warnings::kind::SAY,
                    format_args!("say {message} before a successful init dropped (no team)"),
                );
                continue;
            };
            let Some(team) = self.teams.name(side).cloned() else {
                continue;
            };
            let pos = self.world.torso_pose(robot).translation.vector;
            a.ears.echo(message.clone());
            speakers.push((a.id, side, team, pos, message));
        }
        if speakers.is_empty() {
            return;
        }
        for a in self.agents.values_mut() {
            let Some(robot) = a.robot.filter(|_| !a.closed) else {
                continue;
            };
            let here = self.world.torso_pose(robot).translation.vector;
            let side = a.registration.map(|(s, _)| s);
            for (id, speaker_side, team, pos, message) in &speakers {
                if *id == a.id || (pos - here).norm() > RANGE {
                    continue;
                }
                let dir = direction(&here, pos, side);
                a.ears.offer(
                    side == Some(*speaker_side),
                    team.clone(),
                    dir,
                    message.clone(),
                );
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn message_rules() {
        assert_eq!(check_message("go5"), Ok(()));
        assert_eq!(check_message("!~#\"'abc.,;:{}[]"), Ok(()));
        assert_eq!(check_message("12345678901234567890"), Ok(()));
        assert_eq!(
            check_message("123456789012345678901"),
            Err(SayError::TooLong(21))
        );
        assert_eq!(check_message("a b"), Err(SayError::IllegalCharacter(' ')));
        assert_eq!(check_message("a(b"), Err(SayError::IllegalCharacter('(')));
        assert_eq!(check_message("a)"), Err(SayError::IllegalCharacter(')')));
        assert_eq!(check_message("é"), Err(SayError::IllegalCharacter('é')));
        assert_eq!(check_message("a\tb"), Err(SayError::IllegalCharacter('\t')));
        assert_eq!(check_message(""), Err(SayError::Empty));
    }

    #[test]
    fn directions_in_team_frames() {
        let l = Vector3::new(1.0, 1.0, 0.4);
        let s = Vector3::new(1.0, 3.0, 0.4);
        assert!((direction(&l, &s, Some(Side::Left)) - 90.0).abs() < 1e-12);
        assert!((direction(&l, &s, None) - 90.0).abs() < 1e-12);
        assert!((direction(&l, &s, Some(Side::Right)) + 90.0).abs() < 1e-12);
        let s = Vector3::new(3.0, 1.0, 0.4);
        assert!(direction(&l, &s, Some(Side::Left)).abs() < 1e-12);
        assert!((direction(&l, &s, Some(Side::Right)) - 180.0).abs() < 1e-12);
    }

    #[test]
    fn one_message_per_kind_every_two_cycles() {
        let mut e = Ears::default();
        let t = SmolStr::new("A");
        let mut heard = Vec::new();
        for cycle in 0..6 {
            // Two teammates and an opponent speak every cycle; the first accepted one wins.
            let a = e.offer(true, t.clone(), 0.0, format!("m{cycle}").into());
            let b = e.offer(true, t.clone(), 0.0, format!("x{cycle}").into());
            let c = e.offer(false, "B".into(), 0.0, format!("o{cycle}").into());
            assert!(!b, "second teammate message in the same cycle");
            assert_eq!(a, c);
            let got: Vec<_> = e.take(0.0, None).into_iter().map(|h| h.message).collect();
            heard.push(got);
        }
        let want: Vec<Vec<SmolStr>> = vec![
            vec!["m0".into(), "o0".into()],
            vec![],
            vec!["m2".into(), "o2".into()],
            vec![],
            vec!["m4".into(), "o4".into()],
            vec![],
        ];
        assert_eq!(heard, want);
    }

    #[test]
    fn echo_is_not_limited_and_comes_first() {
        let mut e = Ears::default();
        e.offer(false, "B".into(), 12.5, "hi".into());
        e.echo("me".into());
        let team = SmolStr::new("A");
        let h = e.take(3.0, Some(&team));
        assert_eq!(h.len(), 2);
        assert_eq!(
            (h[0].speaker, h[0].team.as_deref()),
            (Speaker::Myself, Some("A"))
        );
        assert_eq!(h[1].speaker, Speaker::Direction(12.5));
        assert_eq!(h[1].team.as_deref(), Some("B"));
        for _ in 0..3 {
            e.echo("again".into());
            assert_eq!(e.take(3.0, Some(&team)).len(), 1);
        }
    }
}
