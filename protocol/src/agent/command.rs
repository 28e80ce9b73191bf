//! Effector commands: what an agent sends the server (facts sheet §3).

use std::fmt::{self, Write as _};

use smol_str::SmolStr;

use crate::error::ParseError;
use crate::sexp::{Expr, Sexp};

/// One effector command.
///
/// The enum is open: later protocol extensions become new variants, and anything this crate
/// does not know is kept whole in [`Command::Unknown`] so the server can name it in its log.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Command {
    /// `(scene FILE [PARAMS...])`: build the robot, e.g. `(scene rsg/agent/nao/nao_hetero.rsg 4)`.
    Scene {
        /// The scene file, as the server's search path names it.
        path: SmolStr,
        /// Template parameters (for `nao_hetero.rsg`, the robot type).
        params: Vec<SmolStr>,
    },
    /// `(init (unum N) (teamname NAME))`; either part may be missing.
    Init {
        /// Requested uniform number (0 = the server picks).
        unum: Option<i64>,
        /// Team name.
        team: Option<SmolStr>,
    },
    /// `(beam X Y ROT)`: place the robot, in the team's frame, ROT degrees.
    Beam {
        /// x, m.
        x: f64,
        /// y, m.
        y: f64,
        /// Heading, degrees counter-clockwise, 0 facing the opponent goal.
        rot: f64,
    },
    /// `(NAME V)`: a hinge joint's target velocity, rad/s (e.g. `he1`, `lle4`).
    Hinge {
        /// Effector name.
        name: SmolStr,
        /// Target angular velocity, rad/s.
        velocity: f64,
    },
    /// `(NAME V1 V2)`: a universal joint's target velocities, rad/s (SimSpark's hinge
    /// effector takes the first of them).
    Universal {
        /// Effector name.
        name: SmolStr,
        /// Target angular velocities about the two axes, rad/s.
        velocities: [f64; 2],
    },
    /// `(NAME V1 V2 V3 ...)`: a joint command with more values than a joint takes, such as a
    /// newer server's position, speed, gains and torque; SimSpark's hinge effector reads the
    /// first as the velocity, its universal effector the first two.
    Joint {
        /// Effector name.
        name: SmolStr,
        /// The numbers, three or more.
        values: Vec<f64>,
    },
    /// `(say MESSAGE)`.
    Say(SmolStr),
    /// `(syn)`: done for this cycle (sync mode).
    Syn,
    /// `(pass)`: request pass mode.
    Pass,
    /// A predicate that is none of the above, kept as it was.
    Unknown(Sexp),
}

impl Command {
    /// Reads every command of a well-formed message as SimSpark does ([`Command::read_message`]
    /// without the notes); a message that is not s-expressions throughout is an error.
    pub fn parse_message(bytes: &[u8]) -> Result<Vec<Result<Command, ParseError>>, ParseError> {
        let m = Command::read_message(bytes);
        if let Some(e) = m.broken {
            return Err(e);
        }
        Ok(m.commands
            .into_iter()
            .map(|r| r.map(|r| r.command))
            .collect())
    }

    /// Reads one predicate as SimSpark does ([`Command::read`] without the notes).
    pub fn parse(e: Expr<'_, '_>) -> Result<Command, ParseError> {
        Command::read(e).map(|r| r.command)
    }

    /// The predicate's name (`say`, `he1`, ...; empty for a list without one).
    pub fn name(&self) -> &str {
        match self {
            Command::Scene { .. } => "scene",
            Command::Init { .. } => "init",
            Command::Beam { .. } => "beam",
            Command::Hinge { name, .. }
            | Command::Universal { name, .. }
            | Command::Joint { name, .. } => name,
            Command::Say(_) => "say",
            Command::Syn => "syn",
            Command::Pass => "pass",
            Command::Unknown(sexp) => sexp
                .as_list()
                .and_then(|items| items.first())
                .and_then(Sexp::as_atom)
                .unwrap_or(""),
        }
    }

    /// Appends the command. Numbers are written in the shortest form that reads back to the
    /// same `f64`, so a command survives a round trip exactly.
    pub fn write(&self, out: &mut String) {
        match self {
            Command::Scene { path, params } => {
                out.push_str("(scene ");
                write_word(out, path);
                for p in params {
                    out.push(' ');
                    write_word(out, p);
                }
                out.push(')');
            }
            Command::Init { unum, team } => {
                out.push_str("(init");
                if let Some(unum) = unum {
                    let _ = write!(out, " (unum {unum})");
                }
                if let Some(team) = team {
                    out.push_str(if unum.is_some() {
                        "(teamname "
                    } else {
                        " (teamname "
                    });
                    write_word(out, team);
                    out.push(')');
                }
                out.push(')');
            }
            Command::Beam { x, y, rot } => {
                let _ = write!(out, "(beam {x} {y} {rot})");
            }
            Command::Hinge { name, velocity } => {
                let _ = write!(out, "({name} {velocity})");
            }
            Command::Universal { name, velocities } => {
                let _ = write!(out, "({name} {} {})", velocities[0], velocities[1]);
            }
            Command::Joint { name, values } => {
                out.push('(');
                out.push_str(name);
                for v in values {
                    let _ = write!(out, " {v}");
                }
                out.push(')');
            }
            Command::Say(message) => {
                out.push_str("(say ");
                write_word(out, message);
                out.push(')');
            }
            Command::Syn => out.push_str("(syn)"),
            Command::Pass => out.push_str("(pass)"),
            Command::Unknown(sexp) => {
                let _ = write!(out, "{sexp}");
            }
        }
    }

    /// Appends several commands as one message.
    pub fn write_message(commands: &[Command], out: &mut String) {
        for c in commands {
            c.write(out);
        }
    }

    /// The robot type a `scene` command asks for: its first parameter, or 0 without one.
    /// `None` if the command is not `scene` or the parameter is not an integer.
    pub fn robot_type(&self) -> Option<i64> {
        match self {
            Command::Scene { params, .. } => match params.first() {
                None => Some(0),
                Some(p) => crate::number::parse_i64(p),
            },
            _ => None,
        }
    }
}

impl fmt::Display for Command {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut out = String::new();
        self.write(&mut out);
        f.write_str(&out)
    }
}

/// A word as a bare atom, or in double quotes if it cannot be one (a quoted word read from an
/// agent, kept as its raw content), so it reads back the same.
fn write_word(out: &mut String, word: &str) {
    if crate::sexp::is_plain_atom(word) {
        out.push_str(word);
    } else {
        out.push('"');
        out.push_str(word);
        out.push('"');
    }
}
