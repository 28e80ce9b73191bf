//! Effector commands: what an agent sends the server (facts sheet §3).

use std::fmt::{self, Write as _};

use smol_str::SmolStr;

use crate::decode::{atom, field_value, finish, integer, next, number};
use crate::error::ParseError;
use crate::sexp::{Document, Expr, Sexp};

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
    /// `(NAME V1 V2)`: a universal joint's target velocities, rad/s.
    Universal {
        /// Effector name.
        name: SmolStr,
        /// Target angular velocities about the two axes, rad/s.
        velocities: [f64; 2],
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
    /// Parses one message. A malformed s-expression fails the whole message; otherwise each
    /// top-level predicate gets its own result, so one bad command does not lose the others.
    /// A top-level item that is not a list is an error of its own (SimSpark ignores it).
    pub fn parse_message(bytes: &[u8]) -> Result<Vec<Result<Command, ParseError>>, ParseError> {
        let doc = Document::parse_bytes(bytes)?;
        Ok(doc.roots().map(Command::parse).collect())
    }

    /// Parses one predicate.
    pub fn parse(e: Expr<'_, '_>) -> Result<Command, ParseError> {
        if !e.is_list() {
            return Err(e.expected("a command such as (syn)"));
        }
        let Some(name) = e.head() else {
            return Ok(Command::Unknown(e.to_sexp()));
        };
        let mut args = e.args();
        let command = match name {
            "scene" => {
                let path = SmolStr::new(atom(next(&mut args, e, "scene file")?, "scene file")?);
                let params = args
                    .by_ref()
                    .map(|p| atom(p, "scene parameter").map(SmolStr::new))
                    .collect::<Result<_, _>>()?;
                Command::Scene { path, params }
            }
            "init" => Command::Init {
                unum: field_value(e, "unum", "uniform number")?
                    .map(|v| integer(v, "uniform number"))
                    .transpose()?,
                team: field_value(e, "teamname", "team name")?
                    .map(|v| atom(v, "team name").map(SmolStr::new))
                    .transpose()?,
            },
            "beam" => {
                let x = number(next(&mut args, e, "beam x")?, "beam x")?;
                let y = number(next(&mut args, e, "beam y")?, "beam y")?;
                let rot = number(next(&mut args, e, "beam angle")?, "beam angle")?;
                finish(&mut args, "end of beam")?;
                Command::Beam { x, y, rot }
            }
            "say" => {
                let message = SmolStr::new(atom(next(&mut args, e, "message")?, "message")?);
                finish(&mut args, "end of say")?;
                Command::Say(message)
            }
            "syn" => Command::Syn,
            "pass" => Command::Pass,
            _ => return parse_joint(e, name),
        };
        if matches!(command, Command::Syn | Command::Pass) {
            finish(&mut args, "end of list")?;
        }
        Ok(command)
    }

    /// Appends the command. Numbers are written in the shortest form that reads back to the
    /// same `f64`, so a command survives a round trip exactly.
    pub fn write(&self, out: &mut String) {
        match self {
            Command::Scene { path, params } => {
                out.push_str("(scene ");
                out.push_str(path);
                for p in params {
                    out.push(' ');
                    out.push_str(p);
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
                    out.push_str(team);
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
            Command::Say(message) => {
                out.push_str("(say ");
                out.push_str(message);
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

/// Any other name with one or two atom arguments is a joint effector, whose arguments must be
/// finite numbers; the server decides whether the robot has such a joint. Other shapes are
/// unknown commands.
fn parse_joint(e: Expr<'_, '_>, name: &str) -> Result<Command, ParseError> {
    let mut it = e.args();
    let args = [it.next(), it.next(), it.next()];
    let atom_arg = |a: &Option<Expr<'_, '_>>| a.is_some_and(|a| a.atom().is_some());
    Ok(match args {
        [Some(v), None, None] if atom_arg(&args[0]) => Command::Hinge {
            name: SmolStr::new(name),
            velocity: number(v, "joint velocity")?,
        },
        [Some(a), Some(b), None] if atom_arg(&args[0]) && atom_arg(&args[1]) => {
            Command::Universal {
                name: SmolStr::new(name),
                velocities: [number(a, "joint velocity")?, number(b, "joint velocity")?],
            }
        }
        _ => Command::Unknown(e.to_sexp()),
    })
}
