//! Reading trainer commands.

use crate::decode;
use crate::error::{ErrorKind, Found, ParseError};
use crate::monitor::util::{bare, flag, integer, no_args, number, single};
use crate::play_mode::PlayMode;
use crate::sexp::{Document, Expr};

use smol_str::SmolStr;

use super::{AgentCommand, AgentMove, JointAngles, Selection, Target, Team, TrainerCommand};

/// Parses every top-level predicate of a message: one `Result` each, in order.
///
/// The outer error is for text that is not s-expressions at all (unbalanced parentheses,
/// invalid UTF-8); then nothing can be read.
pub fn parse_commands(text: &str) -> Result<Vec<Result<TrainerCommand, ParseError>>, ParseError> {
    let doc = Document::parse(text)?;
    Ok(commands_of(&doc))
}

/// Reads every top-level predicate of a parsed document as a command.
pub fn commands_of(doc: &Document<'_>) -> Vec<Result<TrainerCommand, ParseError>> {
    doc.roots().map(command).collect()
}

/// The bare-atom name of a command `(name ...)` (trainer and replay commands alike).
pub(super) fn command_name<'a>(e: Expr<'_, 'a>) -> Result<&'a str, ParseError> {
    e.head()
        .filter(|_| e.items().next().is_some_and(|h| !h.is_quoted()))
        .ok_or_else(|| e.expected("a command (name ...)"))
}

/// The one place commands are told apart by name.
pub(super) fn command(e: Expr<'_, '_>) -> Result<TrainerCommand, ParseError> {
    let name = command_name(e)?;
    Ok(match name {
        "kickOff" => TrainerCommand::KickOff(team(single(e, "team Left, Right or None")?)?),
        "playMode" => {
            let mode = single(e, "play mode name")?;
            let text = bare(mode, "play mode name")?;
            TrainerCommand::PlayMode(PlayMode::from_name(text).ok_or_else(|| {
                mode.error(ErrorKind::Unknown {
                    what: "play mode",
                    name: Found::new(text),
                })
            })?)
        }
        "dropBall" => bare_command(e, TrainerCommand::DropBall)?,
        "ball" => {
            let [pos, vel] = fields(e, ["pos", "vel"])?;
            TrainerCommand::Ball {
                pos: pos.map(|p| vec3(p, BALL_POS)).transpose()?,
                vel: vel.map(|v| vec3(v, BALL_VEL)).transpose()?,
            }
        }
        "agent" => TrainerCommand::Agent(agent(e)?),
        "select" => TrainerCommand::Select(selection(e)?),
        "kill" => TrainerCommand::Kill(target_only(e)?),
        "repos" => TrainerCommand::Repos(target_only(e)?),
        "time" => {
            let value = single(e, "time")?;
            let t = number(value, "time (a finite number)")?;
            if t < 0.0 {
                return Err(out_of_range(value, "time"));
            }
            TrainerCommand::Time(t)
        }
        "score" => {
            let [left, right] = fields(e, ["left", "right"])?;
            TrainerCommand::Score {
                left: left.map(|l| score(l, "left score")).transpose()?,
                right: right.map(|r| score(r, "right score")).transpose()?,
            }
        }
        "reqfullstate" => bare_command(e, TrainerCommand::RequestFullState)?,
        "killsim" => bare_command(e, TrainerCommand::KillSim)?,
        "getAck" => bare_command(e, TrainerCommand::GetAck)?,
        "ack" => TrainerCommand::Ack(ack_id(e)?),
        "init" => bare_command(e, TrainerCommand::Init)?,
        "setJoints" => TrainerCommand::SetJoints(joint_angles(e)?),
        "groundTruth" => {
            let [team, unum, enable] = fields(e, ["team", "unum", "enable"])?;
            TrainerCommand::GroundTruth {
                target: target(team, unum)?,
                enable: enable
                    .map(|v| single(v, "enable 0 or 1").and_then(|v| flag(v, "enable 0 or 1")))
                    .transpose()?
                    .unwrap_or(true),
            }
        }
        _ => TrainerCommand::Unknown(e.to_sexp()),
    })
}

const BALL_POS: [&str; 3] = [
    "ball pos x (a finite number)",
    "ball pos y (a finite number)",
    "ball pos z (a finite number)",
];
const BALL_VEL: [&str; 3] = [
    "ball vel x (a finite number)",
    "ball vel y (a finite number)",
    "ball vel z (a finite number)",
];
const AGENT_POS: [&str; 3] = [
    "agent pos x (a finite number)",
    "agent pos y (a finite number)",
    "agent pos z (a finite number)",
];
const AGENT_MOVE: [&str; 4] = [
    "agent move x (a finite number)",
    "agent move y (a finite number)",
    "agent move z (a finite number)",
    "agent move rotation (a finite number)",
];

/// The `ID` of `(ack ID)`: one bare atom of at most [`super::ACK_ID_MAX`] bytes.
fn ack_id(e: Expr<'_, '_>) -> Result<SmolStr, ParseError> {
    let value = single(e, "ack id (one atom)")?;
    let id = bare(value, "ack id (one atom)")?;
    if id.len() > super::ACK_ID_MAX {
        return Err(out_of_range(value, "ack id length"));
    }
    Ok(SmolStr::new(id))
}

fn bare_command(e: Expr<'_, '_>, command: TrainerCommand) -> Result<TrainerCommand, ParseError> {
    no_args(e)?;
    Ok(command)
}

/// An out-of-range error naming the value (shared with the replay commands).
pub(super) fn out_of_range(e: Expr<'_, '_>, what: &'static str) -> ParseError {
    e.error(ErrorKind::OutOfRange {
        what,
        value: Found::new(e.text()),
    })
}

fn team(e: Expr<'_, '_>) -> Result<Team, ParseError> {
    let text = bare(e, "team Left, Right or None")?;
    Team::from_name(text).ok_or_else(|| {
        e.error(ErrorKind::Unknown {
            what: "team",
            name: Found::new(text),
        })
    })
}

fn score(list: Expr<'_, '_>, what: &'static str) -> Result<i64, ParseError> {
    let value = single(list, what)?;
    let n = integer(value, what)?;
    if n < 0 {
        return Err(out_of_range(value, what));
    }
    Ok(n)
}

/// Reads a list of `N` numbers, each with its own name for errors.
fn numbers_named<const N: usize>(
    list: Expr<'_, '_>,
    names: [&'static str; N],
) -> Result<[f64; N], ParseError> {
    let mut out = [0.0; N];
    let mut args = list.args();
    for (slot, what) in out.iter_mut().zip(names) {
        *slot = number(decode::next(&mut args, list, what)?, what)?;
    }
    decode::finish(&mut args, "end of list")?;
    Ok(out)
}

fn vec3(list: Expr<'_, '_>, names: [&'static str; 3]) -> Result<[f64; 3], ParseError> {
    numbers_named(list, names)
}

/// Finds the named sub-lists of a command, in any order; anything else, or a name given
/// twice, is an error.
fn fields<'d, 'a, const N: usize>(
    e: Expr<'d, 'a>,
    names: [&'static str; N],
) -> Result<[Option<Expr<'d, 'a>>; N], ParseError> {
    let mut found: [Option<Expr<'d, 'a>>; N] = [None; N];
    for arg in e.args() {
        let head = arg
            .head()
            .ok_or_else(|| arg.expected("a (name value) parameter"))?;
        let Some(i) = names.iter().position(|n| *n == head) else {
            return Err(arg.error(ErrorKind::Unknown {
                what: "parameter",
                name: Found::new(head),
            }));
        };
        let slot = found
            .get_mut(i)
            .ok_or_else(|| arg.expected("a parameter"))?;
        if slot.is_some() {
            return Err(arg.error(ErrorKind::Expected {
                expected: "each parameter at most once",
                found: Found::new(arg.text()),
            }));
        }
        *slot = Some(arg);
    }
    Ok(found)
}

fn target(
    team_list: Option<Expr<'_, '_>>,
    unum: Option<Expr<'_, '_>>,
) -> Result<Target, ParseError> {
    Ok(Target {
        team: team_list
            .map(|t| single(t, "team Left, Right or None").and_then(team))
            .transpose()?,
        unum: unum
            .map(|u| single(u, "uniform number").and_then(|v| integer(v, "uniform number")))
            .transpose()?,
    })
}

fn target_only(e: Expr<'_, '_>) -> Result<Target, ParseError> {
    let [team, unum] = fields(e, ["team", "unum"])?;
    target(team, unum)
}

fn agent(e: Expr<'_, '_>) -> Result<AgentCommand, ParseError> {
    let [team, unum, pos, move_to, battery, temperature] =
        fields(e, ["team", "unum", "pos", "move", "battery", "temperature"])?;
    let one = |list: Expr<'_, '_>, what| single(list, what).and_then(|v| number(v, what));
    Ok(AgentCommand {
        target: target(team, unum)?,
        pos: pos.map(|p| vec3(p, AGENT_POS)).transpose()?,
        move_to: move_to
            .map(|m| {
                numbers_named(m, AGENT_MOVE).map(|[x, y, z, rot]| AgentMove {
                    pos: [x, y, z],
                    rot,
                })
            })
            .transpose()?,
        battery: battery
            .map(|b| one(b, "battery (a finite number)"))
            .transpose()?,
        temperature: temperature
            .map(|t| one(t, "temperature (a finite number)"))
            .transpose()?,
    })
}

fn selection(e: Expr<'_, '_>) -> Result<Selection, ParseError> {
    let [team, unum] = fields(e, ["team", "unum"])?;
    let t = target(team, unum)?;
    match t {
        Target {
            team: None,
            unum: None,
        } => Ok(Selection::Next),
        Target {
            team: None,
            unum: Some(-1),
        } => Ok(Selection::Clear),
        Target {
            team: Some(team),
            unum: Some(unum),
        } => Ok(Selection::Player { team, unum }),
        Target { team: None, .. } => Err(ParseError::new(
            e.offset(),
            ErrorKind::Missing("(team T) for (select (unum N))"),
        )),
        Target { unum: None, .. } => Err(ParseError::new(
            e.offset(),
            ErrorKind::Missing("(unum N) for (select (team T))"),
        )),
    }
}

/// `(setJoints (team T) (unum N) (NAME DEG)... (standing 0|1) (torso W X Y Z))`: `team`,
/// `unum`, `standing` and `torso` are reserved; every other sub-list is one joint with one finite angle.
fn joint_angles(e: Expr<'_, '_>) -> Result<JointAngles, ParseError> {
    let (mut team, mut unum, mut standing, mut torso) = (None, None, None, None);
    let mut angles: Vec<(SmolStr, f64)> = Vec::new();
    for arg in e.args() {
        let head = arg
            .head()
            .ok_or_else(|| arg.expected("a (name value) parameter"))?;
        let slot = match head {
            "team" => &mut team,
            "unum" => &mut unum,
            "standing" => &mut standing,
            "torso" => &mut torso,
            joint => {
                if angles.iter().any(|(n, _)| n == joint) {
                    return Err(arg.error(ErrorKind::Expected {
                        expected: "each joint at most once",
                        found: Found::new(arg.text()),
                    }));
                }
                let angle = number(
                    single(arg, "joint angle")?,
                    "joint angle (a finite number of degrees)",
                )?;
                angles.push((SmolStr::new(joint), angle));
                continue;
            }
        };
        if slot.is_some() {
            return Err(arg.error(ErrorKind::Expected {
                expected: "each parameter at most once",
                found: Found::new(arg.text()),
            }));
        }
        *slot = Some(arg);
    }
    Ok(JointAngles {
        target: target(team, unum)?,
        angles,
        standing: standing
            .map(|s| single(s, "standing 0 or 1").and_then(|v| flag(v, "standing 0 or 1")))
            .transpose()?
            .unwrap_or(true),
        torso: torso.map(unit_quaternion).transpose()?,
    })
}

/// `(torso W X Y Z)`: four finite numbers, not all zero, normalised.
fn unit_quaternion(e: Expr<'_, '_>) -> Result<[f64; 4], ParseError> {
    let q = numbers_named(e, ["w", "x", "y", "z"])?;
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    if !(norm.is_finite() && norm > 1e-9) {
        return Err(e.expected("a torso quaternion W X Y Z that is not zero"));
    }
    Ok(q.map(|v| v / norm))
}
