//! Perceptions: what the server sends an agent each cycle (facts sheet §2).

use std::fmt;

use smol_str::SmolStr;

use crate::PlayMode;
use crate::decode::{atom, field, field_value, integer, next, number, numbers};
use crate::error::{ErrorKind, Found, ParseError};
use crate::sexp::{Document, Expr, Sexp};

use super::vision::Vision;

/// Which side a team plays on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The left team (first to `init`), attacking +x.
    Left,
    /// The right team.
    Right,
}

impl Side {
    /// `left` or `right`, as in GS.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
        }
    }
}

/// The game state percept `(GS [(unum N) (team left|right)] (sl L) (sr R) (t T) (pm MODE))`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GameState {
    /// The agent's uniform number; sent once, in the first GS after `init`.
    pub unum: Option<i64>,
    /// The agent's side; sent together with `unum`.
    pub team: Option<Side>,
    /// Left team's score.
    pub score_left: Option<i64>,
    /// Right team's score.
    pub score_right: Option<i64>,
    /// Game time, s.
    pub time: Option<f64>,
    /// Play mode.
    pub play_mode: Option<PlayMode>,
}

/// Where a heard message came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Speaker {
    /// The listener itself (`self`).
    Myself,
    /// Another player, at this bearing in degrees in the listener's team frame.
    Direction(f64),
}

/// A heard message `(hear [TEAM] T self|DIR MSG)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Hear {
    /// The speaker's team (absent in SimSpark's old unlabelled format).
    pub team: Option<SmolStr>,
    /// Game time when heard, s.
    pub time: f64,
    /// Who spoke.
    pub speaker: Speaker,
    /// The message.
    pub message: SmolStr,
}

/// A hinge joint angle `(HJ (n NAME) (ax DEG))`.
#[derive(Debug, Clone, PartialEq)]
pub struct HingeJoint {
    /// Perceptor name, e.g. `hj1`, `rlj3`.
    pub name: SmolStr,
    /// Angle in degrees.
    pub angle: f64,
}

/// A universal joint's angles `(UJ (n NAME) (ax1 DEG) (ax2 DEG))`.
#[derive(Debug, Clone, PartialEq)]
pub struct UniversalJoint {
    /// Perceptor name.
    pub name: SmolStr,
    /// First axis angle, degrees.
    pub angle1: f64,
    /// Second axis angle, degrees.
    pub angle2: f64,
}

/// A foot's force resistance percept `(FRP (n NAME) (c X Y Z) (f X Y Z))`.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceResistance {
    /// `lf`, `rf`, or the toes `lf1`, `rf1`.
    pub name: SmolStr,
    /// Contact point in the foot frame, m.
    pub point: [f64; 3],
    /// Contact force in the foot frame, N.
    pub force: [f64; 3],
}

/// A three-axis sensor reading: `(GYR (n torso) (rt X Y Z))` or `(ACC (n torso) (a X Y Z))`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vector3Sensor {
    /// Sensor name (`torso` on the Nao).
    pub name: SmolStr,
    /// The reading: deg/s for the gyro, m/s² for the accelerometer.
    pub value: [f64; 3],
}

/// `(AgentState (pan_tilt P T) (battery B) (temp C))` (not installed on the Nao upstream).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AgentState {
    /// Camera pan and tilt.
    pub pan_tilt: Option<[f64; 2]>,
    /// Battery level.
    pub battery: Option<f64>,
    /// Temperature.
    pub temperature: Option<f64>,
}

/// One predicate of a perception.
#[derive(Debug, Clone, PartialEq)]
pub enum Percept {
    /// `(time (now T))`: simulation time, s.
    Time(f64),
    /// `(GS ...)`.
    GameState(GameState),
    /// `(hear ...)`.
    Hear(Hear),
    /// `(GYR ...)`: torso angular velocity, deg/s.
    Gyro(Vector3Sensor),
    /// `(ACC ...)`: torso acceleration minus gravity, m/s².
    Accelerometer(Vector3Sensor),
    /// `(HJ ...)`.
    HingeJoint(HingeJoint),
    /// `(UJ ...)`.
    UniversalJoint(UniversalJoint),
    /// `(FRP ...)`.
    ForceResistance(ForceResistance),
    /// `(See ...)`.
    Vision(Vision),
    /// `(AgentState ...)`.
    AgentState(AgentState),
    /// A predicate this crate does not type, kept as it was.
    Other(Sexp),
}

/// Everything an agent receives in one cycle, in message order (SimSpark's order is a
/// pre-order walk of the robot's scene graph, §2.1; keeping it makes formatting exact).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Perception {
    /// The percepts in order.
    pub percepts: Vec<Percept>,
}

impl Perception {
    /// Parses one perception message (a frame's payload).
    ///
    /// Messages in SimSpark's exact layout take a single-pass fast path; anything else (other
    /// whitespace, other field order, unknown predicates, errors) goes through
    /// [`Perception::from_document`], which gives the same result for every message both accept.
    pub fn parse(bytes: &[u8]) -> Result<Perception, ParseError> {
        if let Some(percepts) = super::canonical::parse(bytes) {
            return Ok(Perception { percepts });
        }
        Self::from_document(&Document::parse_bytes(bytes)?)
    }

    /// Decodes a perception from an already parsed message, accepting any layout.
    pub fn from_document(doc: &Document<'_>) -> Result<Perception, ParseError> {
        let mut percepts = Vec::with_capacity(32);
        // SimSpark ignores top-level items that are not lists; so does Spark-RS.
        for root in doc.roots().filter(|r| r.is_list()) {
            percepts.push(parse_percept(root)?);
        }
        Ok(Perception { percepts })
    }

    /// Appends the message in SimSpark's exact layout.
    pub fn write(&self, out: &mut String) {
        let mut bytes = std::mem::take(out).into_bytes();
        self.write_bytes(&mut bytes);
        // Everything written is either ASCII or copied from `str`s, so this never fails.
        *out = String::from_utf8(bytes)
            .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned());
    }

    /// Appends the message in SimSpark's exact layout to a byte buffer (what goes on the wire;
    /// faster than [`Perception::write`], which checks the text it built).
    pub fn write_bytes(&self, out: &mut Vec<u8>) {
        // A Nao's percepts are 20 to 70 bytes (vision reserves for its items itself): one
        // allocation for a fresh buffer instead of a series of doublings.
        out.reserve(64 * self.percepts.len());
        for p in &self.percepts {
            super::write::write_percept(out, p);
        }
    }

    /// `(time (now T))`.
    pub fn time(&self) -> Option<f64> {
        self.percepts.iter().find_map(|p| match p {
            Percept::Time(t) => Some(*t),
            _ => None,
        })
    }

    /// The GS percept.
    pub fn game_state(&self) -> Option<&GameState> {
        self.percepts.iter().find_map(|p| match p {
            Percept::GameState(gs) => Some(gs),
            _ => None,
        })
    }

    /// All hinge joints in message order.
    pub fn hinge_joints(&self) -> impl Iterator<Item = &HingeJoint> {
        self.percepts.iter().filter_map(|p| match p {
            Percept::HingeJoint(j) => Some(j),
            _ => None,
        })
    }

    /// The angle of the hinge joint perceptor `name`, degrees.
    pub fn joint_angle(&self, name: &str) -> Option<f64> {
        self.hinge_joints()
            .find(|j| j.name == name)
            .map(|j| j.angle)
    }

    /// The gyro reading, deg/s.
    pub fn gyro(&self) -> Option<&Vector3Sensor> {
        self.percepts.iter().find_map(|p| match p {
            Percept::Gyro(g) => Some(g),
            _ => None,
        })
    }

    /// The accelerometer reading, m/s².
    pub fn accelerometer(&self) -> Option<&Vector3Sensor> {
        self.percepts.iter().find_map(|p| match p {
            Percept::Accelerometer(a) => Some(a),
            _ => None,
        })
    }

    /// The force resistance percepts (only feet in contact are reported).
    pub fn force_resistances(&self) -> impl Iterator<Item = &ForceResistance> {
        self.percepts.iter().filter_map(|p| match p {
            Percept::ForceResistance(f) => Some(f),
            _ => None,
        })
    }

    /// The vision percept, on cycles that have one.
    pub fn vision(&self) -> Option<&Vision> {
        self.percepts.iter().find_map(|p| match p {
            Percept::Vision(v) => Some(v),
            _ => None,
        })
    }

    /// Heard messages.
    pub fn hear(&self) -> impl Iterator<Item = &Hear> {
        self.percepts.iter().filter_map(|p| match p {
            Percept::Hear(h) => Some(h),
            _ => None,
        })
    }
}

impl fmt::Display for Perception {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = String::with_capacity(1024);
        self.write(&mut out);
        f.write_str(&out)
    }
}

/// Walks the sub-lists `(KEY ...)` of a percept once, handing each to `f` with its key.
fn for_each_field<'d, 'a>(
    e: Expr<'d, 'a>,
    mut f: impl FnMut(&'a str, Expr<'d, 'a>) -> Result<(), ParseError>,
) -> Result<(), ParseError> {
    for item in e.args() {
        match item.head() {
            Some(key) => f(key, item)?,
            None => return Err(item.expected("(KEY VALUE...)")),
        }
    }
    Ok(())
}

/// `(n NAME)`.
fn name_of(item: Expr<'_, '_>) -> Result<SmolStr, ParseError> {
    let mut args = item.args();
    let name = atom(next(&mut args, item, "sensor name")?, "sensor name")?;
    crate::decode::finish(&mut args, "end of list")?;
    Ok(SmolStr::new(name))
}

fn missing<T>(e: Expr<'_, '_>, value: Option<T>, what: &'static str) -> Result<T, ParseError> {
    value.ok_or_else(|| e.error(ErrorKind::Missing(what)))
}

/// A named three-axis sensor such as `(GYR (n torso) (rt X Y Z))`.
fn parse_vector3(
    e: Expr<'_, '_>,
    key: &str,
    what: &'static str,
) -> Result<Vector3Sensor, ParseError> {
    let (mut name, mut value) = (None, None);
    for_each_field(e, |k, item| {
        if k == "n" {
            name = Some(name_of(item)?);
        } else if k == key {
            value = Some(numbers::<3>(item, what)?);
        }
        Ok(())
    })?;
    Ok(Vector3Sensor {
        name: missing(e, name, "(n NAME)")?,
        value: missing(e, value, what)?,
    })
}

fn parse_hinge(e: Expr<'_, '_>) -> Result<HingeJoint, ParseError> {
    let (mut name, mut angle) = (None, None);
    for_each_field(e, |k, item| {
        match k {
            "n" => name = Some(name_of(item)?),
            "ax" => angle = Some(numbers::<1>(item, "joint angle")?[0]),
            _ => {}
        }
        Ok(())
    })?;
    Ok(HingeJoint {
        name: missing(e, name, "(n NAME)")?,
        angle: missing(e, angle, "(ax A)")?,
    })
}

fn parse_universal(e: Expr<'_, '_>) -> Result<UniversalJoint, ParseError> {
    let (mut name, mut angle1, mut angle2) = (None, None, None);
    for_each_field(e, |k, item| {
        match k {
            "n" => name = Some(name_of(item)?),
            "ax1" => angle1 = Some(numbers::<1>(item, "joint angle")?[0]),
            "ax2" => angle2 = Some(numbers::<1>(item, "joint angle")?[0]),
            _ => {}
        }
        Ok(())
    })?;
    Ok(UniversalJoint {
        name: missing(e, name, "(n NAME)")?,
        angle1: missing(e, angle1, "(ax1 A)")?,
        angle2: missing(e, angle2, "(ax2 A)")?,
    })
}

fn parse_force(e: Expr<'_, '_>) -> Result<ForceResistance, ParseError> {
    let (mut name, mut point, mut force) = (None, None, None);
    for_each_field(e, |k, item| {
        match k {
            "n" => name = Some(name_of(item)?),
            "c" => point = Some(numbers::<3>(item, "contact point")?),
            "f" => force = Some(numbers::<3>(item, "force")?),
            _ => {}
        }
        Ok(())
    })?;
    Ok(ForceResistance {
        name: missing(e, name, "(n NAME)")?,
        point: missing(e, point, "(c X Y Z)")?,
        force: missing(e, force, "(f X Y Z)")?,
    })
}

fn parse_percept(e: Expr<'_, '_>) -> Result<Percept, ParseError> {
    let Some(name) = e.head() else {
        return Ok(Percept::Other(e.to_sexp()));
    };
    Ok(match name {
        "HJ" => Percept::HingeJoint(parse_hinge(e)?),
        "time" => {
            let now = field(e, "now").ok_or_else(|| e.error(ErrorKind::Missing("(now T)")))?;
            Percept::Time(numbers::<1>(now, "time")?[0])
        }
        "GS" => Percept::GameState(parse_game_state(e)?),
        "hear" => Percept::Hear(parse_hear(e)?),
        "GYR" => Percept::Gyro(parse_vector3(e, "rt", "(rt X Y Z)")?),
        "ACC" => Percept::Accelerometer(parse_vector3(e, "a", "(a X Y Z)")?),
        "UJ" => Percept::UniversalJoint(parse_universal(e)?),
        "FRP" => Percept::ForceResistance(parse_force(e)?),
        "See" => Percept::Vision(Vision::parse(e)?),
        "AgentState" => Percept::AgentState(AgentState {
            pan_tilt: field(e, "pan_tilt")
                .map(|p| numbers::<2>(p, "pan and tilt"))
                .transpose()?,
            battery: optional_number(e, "battery")?,
            temperature: optional_number(e, "temp")?,
        }),
        _ => Percept::Other(e.to_sexp()),
    })
}

fn optional_number(e: Expr<'_, '_>, name: &str) -> Result<Option<f64>, ParseError> {
    field_value(e, name, "number")?
        .map(|v| number(v, "number"))
        .transpose()
}

fn parse_game_state(e: Expr<'_, '_>) -> Result<GameState, ParseError> {
    let mut gs = GameState::default();
    for item in e.args() {
        let Some(key) = item.head() else {
            return Err(item.expected("(KEY VALUE)"));
        };
        let mut args = item.args();
        let value = next(&mut args, item, "value")?;
        match key {
            "unum" => gs.unum = Some(integer(value, "uniform number")?),
            "team" => {
                gs.team = Some(match atom(value, "left or right")? {
                    "left" => Side::Left,
                    "right" => Side::Right,
                    _ => return Err(value.expected("left or right")),
                })
            }
            "sl" => gs.score_left = Some(integer(value, "score")?),
            "sr" => gs.score_right = Some(integer(value, "score")?),
            "t" => gs.time = Some(number(value, "game time")?),
            "pm" => {
                let text = atom(value, "play mode")?;
                gs.play_mode = Some(PlayMode::from_name(text).ok_or_else(|| {
                    value.error(ErrorKind::Unknown {
                        what: "play mode",
                        name: Found::new(text),
                    })
                })?)
            }
            // Fork-only fields (k, ti) and anything newer are skipped, not refused.
            _ => {}
        }
    }
    Ok(gs)
}

fn parse_hear(e: Expr<'_, '_>) -> Result<Hear, ParseError> {
    let args: Vec<Expr<'_, '_>> = e.args().collect();
    let (team, rest) = match args.len() {
        4 => (Some(SmolStr::new(atom(args[0], "team name")?)), &args[1..]),
        3 => (None, &args[..]),
        _ => return Err(e.expected("(hear [TEAM] TIME self|DIRECTION MESSAGE)")),
    };
    let time = number(rest[0], "hear time")?;
    let speaker = match rest[1].atom() {
        Some("self") => Speaker::Myself,
        _ => Speaker::Direction(number(rest[1], "self or direction")?),
    };
    let message = SmolStr::new(atom(rest[2], "message")?);
    Ok(Hear {
        team,
        time,
        speaker,
        message,
    })
}
