//! Trainer commands (§6.2): what a monitor or trainer sends to the server on port 3200 to
//! steer the game (set the play mode, place the ball, move or remove robots, ...).
//!
//! [`parse_commands`] reads every top-level predicate of a message and gives one `Result`
//! per predicate, so one bad command does not lose the others. A command the server does not
//! know is kept as [`TrainerCommand::Unknown`] so it can be logged and ignored, as SimSpark
//! does. Sub-parameters (`(team Left)`, `(pos X Y Z)`, ...) are found by name in any order,
//! as SimSpark's parser does; they are written back in the order of the tables in §6.2.
//!
//! Unlike SimSpark (C `atof`), numbers are read strictly: `nan`, `inf` and garbage are errors
//! that name the field, so a trainer can never teleport a robot to NaN.
//!
//! # Spark-RS extensions
//!
//! Three commands SimSpark does not have, for training (spark-server's README has the details):
//!
//! - `(setJoints (team T) (unum N) (NAME DEG)... [(standing 0|1)])`: [`JointAngles`], set joint
//!   angles (degrees, by perceptor or effector name) with zero joint velocities in one cycle;
//!   `standing` (default 1) re-seats the robot on the ground afterwards; `(torso W X Y Z)`
//!   also sets the torso's world orientation (a quaternion, normalised) before that.
//! - `(groundTruth [(team T)] [(unum N)] [(enable 0|1)])`: [`TrainerCommand::GroundTruth`],
//!   add the torso's exact pose to the perceptions of the robots named (all robots when
//!   neither team nor number is given; `enable` defaults to 1).
//! - `(ack ID)`: [`TrainerCommand::Ack`], a request the server answers on the same connection
//!   with [`crate::monitor::MonitorMessage::ack`] once every command sent before it has been
//!   taken in for the next physics step: the trainer's commands then have a defined order
//!   against an agent's `(syn)` sent after the answer. `ID` is one bare atom (at most
//!   [`ACK_ID_MAX`] bytes), echoed back. SimSpark ignores the command and never answers.
//!
//! # Replay
//!
//! [`replay`] has the commands `spark-server replay` takes on the same port (pause, play,
//! speed, step, seek).
//!
//! # Extending
//!
//! [`TrainerCommand`] is `#[non_exhaustive]`. A project extension (say, setting a robot's
//! joint angles) is one new variant, one arm in `parse::command` (keyed by the predicate
//! name) and one arm in `write::command`.

mod parse;
pub mod replay;
mod write;

#[cfg(test)]
mod tests;

pub use parse::{commands_of, parse_commands};
pub use replay::{ReplayCommand, parse_replay_commands};

use std::fmt;

use smol_str::SmolStr;

use crate::error::ParseError;
use crate::play_mode::PlayMode;
use crate::sexp::{Document, Expr, Sexp};

/// Longest `ID` of an `(ack ID)`, bytes.
pub const ACK_ID_MAX: usize = 32;

/// A team token: `Left`, `Right` or `None`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Team {
    /// `None`: no team (for `kickOff`, let the server choose).
    None,
    /// `Left`.
    Left,
    /// `Right`.
    Right,
}

impl Team {
    /// The token.
    pub fn name(self) -> &'static str {
        match self {
            Team::None => "None",
            Team::Left => "Left",
            Team::Right => "Right",
        }
    }

    /// Looks a token up (case-sensitive, as SimSpark does).
    pub fn from_name(name: &str) -> Option<Team> {
        match name {
            "None" => Some(Team::None),
            "Left" => Some(Team::Left),
            "Right" => Some(Team::Right),
            _ => None,
        }
    }

    /// SimSpark's team index: 0 none, 1 left, 2 right (as in the monitor's `foul`).
    pub fn code(self) -> u8 {
        match self {
            Team::None => 0,
            Team::Left => 1,
            Team::Right => 2,
        }
    }

    /// The team for a team index.
    pub fn from_code(code: u8) -> Option<Team> {
        match code {
            0 => Some(Team::None),
            1 => Some(Team::Left),
            2 => Some(Team::Right),
            _ => None,
        }
    }
}

impl fmt::Display for Team {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which robot a command is about: `(team T) (unum N)`. Either part may be missing; the
/// server then falls back to the selected robot (see [`Target::player`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct Target {
    /// `(team T)`.
    pub team: Option<Team>,
    /// `(unum N)`.
    pub unum: Option<i64>,
}

impl Target {
    /// No team and no number: the selected robot.
    pub const SELECTED: Target = Target {
        team: None,
        unum: None,
    };

    /// A specific robot.
    pub fn player(team: Team, unum: i64) -> Target {
        Target {
            team: Some(team),
            unum: Some(unum),
        }
    }

    /// The robot named, if both team and number are given (otherwise the command is about
    /// the selected robot).
    pub fn both(&self) -> Option<(Team, i64)> {
        Some((self.team?, self.unum?))
    }
}

/// The three forms of `select`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Selection {
    /// `(select (team T) (unum N))`: select that robot.
    Player {
        /// Its team.
        team: Team,
        /// Its uniform number.
        unum: i64,
    },
    /// `(select)`: select the next robot.
    Next,
    /// `(select (unum -1))`: clear the selection.
    Clear,
}

/// `(move X Y Z ROT)` of an `agent` command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AgentMove {
    /// Where the torso centre goes.
    pub pos: [f64; 3],
    /// Torso yaw in degrees in the world frame (0 faces world +y; §10 item 29).
    pub rot: f64,
}

/// `(agent (team T) (unum N) (pos X Y Z) (move X Y Z ROT) (battery B) (temperature C))`,
/// every part optional.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentCommand {
    /// Which robot; without both parts the server moves the selected robots instead and
    /// ignores `pos`/`move` (§6.2).
    pub target: Target,
    /// `(pos X Y Z)`: translate, keeping orientation.
    pub pos: Option<[f64; 3]>,
    /// `(move X Y Z ROT)`: place upright with a yaw.
    pub move_to: Option<AgentMove>,
    /// `(battery B)`.
    pub battery: Option<f64>,
    /// `(temperature C)` (SimSpark sets the battery with it: §10 item 28).
    pub temperature: Option<f64>,
}

/// `(setJoints ...)`: the Spark-RS joint-pose extension (see the module doc).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JointAngles {
    /// Which robot(s): every robot matching the parts given.
    pub target: Target,
    /// Joint name (perceptor like `rlj3` or effector like `rle3`) and angle in degrees, in
    /// the order given; each name at most once.
    pub angles: Vec<(SmolStr, f64)>,
    /// Re-seat the robot on the ground afterwards (`(standing 1)`, the default).
    pub standing: bool,
    /// `(torso W X Y Z)`: the torso's world orientation as a unit quaternion, set before the
    /// re-seating (kept when absent), so a pose with tilted feet can stand flat.
    pub torso: Option<[f64; 4]>,
}

/// One trainer command.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum TrainerCommand {
    /// `(kickOff Left|Right|None)`.
    KickOff(Team),
    /// `(playMode MODE)`, by the mode's name.
    PlayMode(PlayMode),
    /// `(dropBall)`.
    DropBall,
    /// `(ball (pos X Y Z) (vel VX VY VZ))`, either part optional.
    Ball {
        /// Teleport the ball here (velocity kept).
        pos: Option<[f64; 3]>,
        /// Set the linear velocity (and zero the spin).
        vel: Option<[f64; 3]>,
    },
    /// `(agent ...)`.
    Agent(AgentCommand),
    /// `(select ...)`.
    Select(Selection),
    /// `(kill (team T) (unum N))` or `(kill)` (the selected robot).
    Kill(Target),
    /// `(repos (team T) (unum N))` or `(repos)`.
    Repos(Target),
    /// `(time T)`: set the game time (T ≥ 0).
    Time(f64),
    /// `(score (left L) (right R))`, either part optional.
    Score {
        /// New left score.
        left: Option<i64>,
        /// New right score.
        right: Option<i64>,
    },
    /// `(reqfullstate)`: the next monitor update is a full state.
    RequestFullState,
    /// `(killsim)`: shut the server down.
    KillSim,
    /// `(getAck)`: sets a flag; SimSpark never answers.
    GetAck,
    /// Spark-RS extension `(ack ID)`: answer with [`crate::monitor::MonitorMessage::ack`]
    /// once every command before it is taken in (see the module doc).
    Ack(SmolStr),
    /// `(init)`: RoboViz sends it on connecting; the server ignores it.
    Init,
    /// Spark-RS extension `(setJoints ...)`: set joint angles with zero velocities.
    SetJoints(JointAngles),
    /// Spark-RS extension `(groundTruth [(team T)] [(unum N)] [(enable 0|1)])`: turn the
    /// ground-truth predicates (`mypos`, `myorien`, `myquat`) on or off for the robots named.
    GroundTruth {
        /// Which robots (neither part: all, including later ones).
        target: Target,
        /// On or off.
        enable: bool,
    },
    /// A command this crate does not know, kept whole so it can be logged and ignored.
    Unknown(Sexp),
}

impl TrainerCommand {
    /// Parses a message holding exactly one command.
    pub fn parse(text: &str) -> Result<TrainerCommand, ParseError> {
        let doc = Document::parse(text)?;
        let mut roots = doc.roots();
        let first = roots.next().ok_or(ParseError::new(
            0,
            crate::error::ErrorKind::Missing("trainer command"),
        ))?;
        let command = TrainerCommand::from_expr(first)?;
        crate::decode::finish(&mut roots, "end of message")?;
        Ok(command)
    }

    /// Reads one command from a top-level predicate.
    pub fn from_expr(e: Expr<'_, '_>) -> Result<TrainerCommand, ParseError> {
        parse::command(e)
    }

    /// Appends the command in SimSpark's layout (single spaces, numbers in the shortest
    /// form that reads back exactly).
    pub fn write(&self, out: &mut String) {
        write::command(out, self);
    }
}

impl fmt::Display for TrainerCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = String::new();
        self.write(&mut out);
        f.write_str(&out)
    }
}

/// Writes commands back to back, as one message.
pub fn write_commands(out: &mut String, commands: &[TrainerCommand]) {
    for command in commands {
        command.write(out);
    }
}
