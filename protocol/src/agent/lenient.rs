//! Agent commands read as SimSpark reads them (facts sheet §1.3, §3; SimSpark's effectors'
//! `GetActionObject` over zeitgeist's `ParameterList`): a command SimSpark acts on reads to
//! the same [`Command`] here, with a [`Forgiven`] note for each liberty taken, so the server
//! can log it; a command SimSpark drops is an error.
//!
//! What SimSpark's reading does, and this module with it:
//!
//! * An effector reads the values it needs from the front of its arguments and ignores the
//!   rest: `(say Hello World!)` says `Hello`, `(beam 1 2 3 4)` beams to (1, 2, 3), `(syn 1)` is
//!   `(syn)`. A joint command keeps every leading number ([`Command::Joint`] beyond two); the
//!   server's hinge effector takes the first, a universal one the first two.
//! * A number is read with C's `atof` ([`crate::number::atof`]): `abc` is 0, `1.5x` is 1.5,
//!   `nan` and `inf` pass; then stored as a C `float`, so beyond ±3.4e38 it is infinite. A
//!   uniform number is that value truncated toward zero (`3.7` is 3).
//! * A double-quoted string where a word or number belongs is read as its content.
//! * `init` looks up the first `(unum ...)` and `(teamname ...)` sub-list among its arguments;
//!   one without a plain value counts as missing, and everything else is ignored.
//! * A list where a value belongs is not a value: the command is dropped (an error here).

use std::fmt;

use smol_str::SmolStr;

use super::Command;
use crate::decode::next;
use crate::error::{ErrorKind, Found, ParseError};
use crate::number::{atof, parse_f64};
use crate::sexp::{Document, Expr, is_plain_atom};

/// A liberty SimSpark's reading takes with a command it acts on.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum Forgiven {
    /// A number that is not a plain decimal (or beyond a C `float`), read as `atof` reads it.
    Number {
        /// Which value.
        what: &'static str,
        /// As written.
        text: Found,
        /// As read.
        read: f64,
    },
    /// Arguments after those the command reads, ignored.
    Extra {
        /// What they follow.
        after: &'static str,
        /// How many.
        count: usize,
        /// The first of them.
        first: Found,
    },
    /// A uniform number that is not a plain integer, truncated toward zero.
    Truncated {
        /// As written.
        text: Found,
        /// As read.
        read: i64,
    },
    /// A double-quoted string where a word belongs, read as its content.
    Quoted {
        /// Which value.
        what: &'static str,
    },
    /// An `init` part without a plain value (`(unum)`, `(teamname (A))`): missing.
    NoValue {
        /// Which part.
        what: &'static str,
    },
}

impl fmt::Display for Forgiven {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Forgiven::Number { what, text, read } => {
                write!(f, "{what} {text} read as {read} (C's atof)")
            }
            Forgiven::Extra {
                after,
                count,
                first,
            } => {
                let s = if *count == 1 { "" } else { "s" };
                write!(f, "{count} argument{s} after {after} ignored ({first}...)")
            }
            Forgiven::Truncated { text, read } => {
                write!(f, "uniform number {text} read as {read}")
            }
            Forgiven::Quoted { what } => write!(f, "{what} in quotes read as its content"),
            Forgiven::NoValue { what } => write!(f, "{what} without a plain value: missing"),
        }
    }
}

/// One command as SimSpark reads it, with what was forgiven (usually nothing).
#[derive(Debug, Clone, PartialEq)]
pub struct Read {
    /// The command.
    pub command: Command,
    /// The liberties taken, in the order met.
    pub forgiven: Vec<Forgiven>,
}

impl Read {
    /// What was forgiven, as one phrase (`1 argument after the message ignored (...); ...`),
    /// written only when displayed.
    pub fn notes(&self) -> Notes<'_> {
        Notes(&self.forgiven)
    }
}

/// [`Read::notes`]: the notes separated by `; `.
#[derive(Debug, Clone, Copy)]
pub struct Notes<'a>(&'a [Forgiven]);

impl fmt::Display for Notes<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, n) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str("; ")?;
            }
            write!(f, "{n}")?;
        }
        Ok(())
    }
}

/// A whole agent message as SimSpark reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// One result per top-level expression, in order. A stray atom is an error of its own
    /// (SimSpark skips it silently).
    pub commands: Vec<Result<Read, ParseError>>,
    /// Where the message stops being s-expressions (an unclosed `(`, a stray `)`, ...): the
    /// complete commands before it are in `commands`, the rest is dropped, as SimSpark's
    /// incremental parser stops there.
    pub broken: Option<ParseError>,
}

impl Command {
    /// Reads one message as SimSpark does (see the module doc).
    pub fn read_message(bytes: &[u8]) -> Message {
        let (doc, broken) = Document::parse_leading(bytes);
        Message {
            commands: doc.roots().map(Command::read).collect(),
            broken,
        }
    }

    /// Reads one top-level expression as SimSpark does.
    pub fn read(e: Expr<'_, '_>) -> Result<Read, ParseError> {
        if !e.is_list() {
            return Err(e.expected("a command such as (syn)"));
        }
        let mut notes = Vec::new();
        let Some(name) = e.head() else {
            return Ok(read(Command::Unknown(e.to_sexp()), notes));
        };
        let mut args = e.args();
        let command = match name {
            "scene" => {
                let path = word(next(&mut args, e, "scene file")?, "scene file", &mut notes)?;
                let params = args
                    .by_ref()
                    .map(|p| word(p, "scene parameter", &mut notes))
                    .collect::<Result<_, _>>()?;
                Command::Scene { path, params }
            }
            "init" => read_init(e, &mut notes)?,
            "beam" => {
                let x = number(next(&mut args, e, "beam x")?, "beam x", &mut notes)?;
                let y = number(next(&mut args, e, "beam y")?, "beam y", &mut notes)?;
                let rot = number(next(&mut args, e, "beam angle")?, "beam angle", &mut notes)?;
                extra(&mut args, "the beam angle", &mut notes);
                Command::Beam { x, y, rot }
            }
            "say" => {
                let message = word(next(&mut args, e, "message")?, "message", &mut notes)?;
                extra(&mut args, "the message", &mut notes);
                Command::Say(message)
            }
            "syn" => {
                extra(&mut args, "syn", &mut notes);
                Command::Syn
            }
            "pass" => {
                extra(&mut args, "pass", &mut notes);
                Command::Pass
            }
            _ => read_joint(e, name, &mut notes)?,
        };
        Ok(read(command, notes))
    }
}

fn read(command: Command, forgiven: Vec<Forgiven>) -> Read {
    Read { command, forgiven }
}

/// Notes the arguments left in `args`, if any.
fn extra<'d, 'a: 'd>(
    args: &mut impl Iterator<Item = Expr<'d, 'a>>,
    after: &'static str,
    notes: &mut Vec<Forgiven>,
) {
    if let Some(first) = args.next() {
        notes.push(Forgiven::Extra {
            after,
            count: 1 + args.count(),
            first: Found::new(first.text()),
        });
    }
}

/// A word: a bare atom, or a quoted string's content.
fn word(
    e: Expr<'_, '_>,
    what: &'static str,
    notes: &mut Vec<Forgiven>,
) -> Result<SmolStr, ParseError> {
    if let Some(a) = e.atom() {
        return Ok(SmolStr::new(a));
    }
    match e.string() {
        Some(s) => {
            notes.push(Forgiven::Quoted { what });
            Ok(SmolStr::new(s))
        }
        None => Err(e.expected(what)),
    }
}

/// A number as SimSpark reads it: `atof` of an atom or a quoted string, then a C `float`'s
/// range. A list is not a number.
fn number(
    e: Expr<'_, '_>,
    what: &'static str,
    notes: &mut Vec<Forgiven>,
) -> Result<f64, ParseError> {
    let (text, quoted) = match (e.atom(), e.string()) {
        (Some(a), _) => (a, false),
        (None, Some(s)) => (s, true),
        (None, None) => return Err(e.expected(what)),
    };
    let plain = if quoted { None } else { parse_f64(text) };
    let value = plain.unwrap_or_else(|| atof(text));
    // SimSpark keeps the value in a float: what overflows one is infinite there.
    let value = if value.is_finite() && (value as f32).is_infinite() {
        f64::from(value as f32)
    } else {
        value
    };
    if plain != Some(value) {
        notes.push(Forgiven::Number {
            what,
            text: Found::new(e.text()),
            read: value,
        });
    }
    Ok(value)
}

/// `(init (unum N) (teamname NAME))` as SimSpark's InitEffector reads it.
fn read_init(e: Expr<'_, '_>, notes: &mut Vec<Forgiven>) -> Result<Command, ParseError> {
    let unum_part = field(e, "unum");
    let team_part = field(e, "teamname");
    let unum = match unum_part.and_then(|p| value(p, "uniform number", notes)) {
        Some(v) => Some(uniform_number(v, notes)?),
        None => None,
    };
    let team = match team_part.and_then(|p| value(p, "team name", notes)) {
        // A quoted name with spaces or parentheses would break every message that names the
        // team (SimSpark writes it as it is): refused.
        Some(v) => match word(v, "team name", notes)? {
            w if is_plain_atom(&w) => Some(w),
            _ => return Err(v.expected("a team name without spaces, parentheses or quotes")),
        },
        None => None,
    };
    let offsets: Vec<usize> = [unum_part, team_part]
        .into_iter()
        .flatten()
        .map(|p| p.offset())
        .collect();
    let mut others = e.args().filter(|a| !offsets.contains(&a.offset()));
    extra(&mut others, "init's (unum ..) and (teamname ..)", notes);
    Ok(Command::Init { unum, team })
}

/// The first argument of `list` that is a list headed `name` (SimSpark's `FindParameter`).
fn field<'d, 'a>(list: Expr<'d, 'a>, name: &str) -> Option<Expr<'d, 'a>> {
    list.args().find(|a| a.head() == Some(name))
}

/// The value of an `init` part: its first item after the name (a list is no value), the rest
/// noted as ignored.
fn value<'d, 'a>(
    part: Expr<'d, 'a>,
    what: &'static str,
    notes: &mut Vec<Forgiven>,
) -> Option<Expr<'d, 'a>> {
    let mut items = part.args();
    let v = items.next();
    extra(&mut items, what, notes);
    match v {
        Some(v) if !v.is_list() => Some(v),
        _ => {
            notes.push(Forgiven::NoValue { what });
            None
        }
    }
}

/// A uniform number: `atof` truncated toward zero as C's int conversion does. NaN and values
/// beyond an `int` are undefined in C: refused.
fn uniform_number(e: Expr<'_, '_>, notes: &mut Vec<Forgiven>) -> Result<i64, ParseError> {
    let mut scratch = Vec::new();
    let v = number(e, "uniform number", &mut scratch)?;
    if !(v.is_finite() && v.trunc() >= f64::from(i32::MIN) && v.trunc() <= f64::from(i32::MAX)) {
        return Err(e.error(ErrorKind::OutOfRange {
            what: "uniform number",
            value: Found::new(e.text()),
        }));
    }
    let read = v.trunc() as i64;
    if !scratch.is_empty() || v.fract() != 0.0 {
        notes.push(Forgiven::Truncated {
            text: Found::new(e.text()),
            read,
        });
    }
    Ok(read)
}

/// Any other name is a joint effector's command: its leading numbers (none: not a joint
/// command, kept whole), the rest noted as ignored. The server decides whether the robot has
/// such a joint and how many of the numbers it reads.
fn read_joint(
    e: Expr<'_, '_>,
    name: &str,
    notes: &mut Vec<Forgiven>,
) -> Result<Command, ParseError> {
    let mut args = e.args();
    // The first two numbers in place (every Nao command has one), more only if they come.
    let mut first = [0.0; 2];
    let mut more: Vec<f64> = Vec::new();
    let mut count = 0;
    let mut rest = args.clone();
    while let Some(a) = args.next() {
        if a.is_list() {
            break;
        }
        let v = number(a, "joint velocity", notes)?;
        match first.get_mut(count) {
            Some(slot) => *slot = v,
            None => {
                if more.is_empty() {
                    more.extend_from_slice(&first);
                }
                more.push(v);
            }
        }
        count += 1;
        rest = args.clone();
    }
    let name = SmolStr::new(name);
    let after = if count == 1 {
        "the joint velocity"
    } else {
        "the joint velocities"
    };
    if count > 0 {
        extra(&mut rest, after, notes);
    }
    Ok(match count {
        0 => Command::Unknown(e.to_sexp()),
        1 => Command::Hinge {
            name,
            velocity: first[0],
        },
        2 => Command::Universal {
            name,
            velocities: first,
        },
        _ => Command::Joint { name, values: more },
    })
}
