//! The vision percept `See` (facts sheet §2.4).

use smol_str::SmolStr;

use crate::decode::{atom, field_value, finish, integer, next, numbers};
use crate::error::{ErrorKind, ParseError};
use crate::number::{short_f2_then, write_f2, write_f2_then, write_i64};
use crate::sexp::{Expr, Sexp};

use super::chunk::Chunk;
use super::write::push_name_then;
use super::write_sexp;

/// A point in the camera's spherical coordinates: distance in metres, horizontal and vertical
/// angles in degrees (0 straight ahead, positive to the left and up).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Polar {
    /// Distance from the camera, m.
    pub distance: f64,
    /// Horizontal angle, degrees, positive to the left.
    pub horizontal: f64,
    /// Vertical angle, degrees, positive above the horizon.
    pub vertical: f64,
}

/// One thing in a `See` percept.
#[derive(Debug, Clone, PartialEq)]
pub enum Seen {
    /// A flag, goal post or the ball: `(F1L (pol D H V))`, `(B (pol D H V))`.
    Object {
        /// Landmark name: `B`, `F1L`, `F2L`, `F1R`, `F2R`, `G1L`, `G2L`, `G1R`, `G2R`.
        name: SmolStr,
        /// Where it is.
        pol: Polar,
    },
    /// A robot's visible body parts: `(P (team T) (id N) (head (pol ..)) ...)`.
    Player(SeenPlayer),
    /// A field line segment clipped to the view: `(L (pol ..) (pol ..))`.
    Line(Polar, Polar),
    /// The observer's own head position in its team frame: `(mypos X Y Z)`.
    MyPos([f64; 3]),
    /// The observer's own heading in its team frame, degrees: `(myorien DEG)`.
    /// `myorn` is read as the same thing.
    MyOrien(f64),
    /// The ball's position in the team frame: `(ballpos X Y Z)`.
    BallPos([f64; 3]),
    /// Anything else, kept as it was.
    Other(Sexp),
}

/// A robot seen by the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct SeenPlayer {
    /// Its team name.
    pub team: SmolStr,
    /// Its uniform number.
    pub id: i64,
    /// Its visible parts (`head`, `rlowerarm`, `llowerarm`, `rfoot`, `lfoot`) in order.
    pub parts: Vec<(SmolStr, Polar)>,
}

/// A `See` percept: everything the camera reports this cycle, in message order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Vision {
    /// The reported items.
    pub items: Vec<Seen>,
}

impl Vision {
    /// The landmarks and the ball.
    pub fn objects(&self) -> impl Iterator<Item = (&str, &Polar)> {
        self.items.iter().filter_map(|s| match s {
            Seen::Object { name, pol } => Some((name.as_str(), pol)),
            _ => None,
        })
    }

    /// The seen robots.
    pub fn players(&self) -> impl Iterator<Item = &SeenPlayer> {
        self.items.iter().filter_map(|s| match s {
            Seen::Player(p) => Some(p),
            _ => None,
        })
    }

    /// The seen line segments.
    pub fn lines(&self) -> impl Iterator<Item = (&Polar, &Polar)> {
        self.items.iter().filter_map(|s| match s {
            Seen::Line(a, b) => Some((a, b)),
            _ => None,
        })
    }

    /// The object called `name` (for example `B` for the ball), if seen.
    pub fn object(&self, name: &str) -> Option<&Polar> {
        self.objects().find(|(n, _)| *n == name).map(|(_, p)| p)
    }

    pub(super) fn parse(list: Expr<'_, '_>) -> Result<Vision, ParseError> {
        let mut items = Vec::new();
        for item in list.args() {
            items.push(parse_seen(item)?);
        }
        Ok(Vision { items })
    }

    pub(super) fn write(&self, out: &mut Vec<u8>) {
        // A landmark is about 30 bytes, a line 45, a robot up to 170.
        out.reserve(8 + 48 * self.items.len());
        out.extend_from_slice(b"(See ");
        // One chunk for every piece: zeroed once, not per piece.
        let mut chunk = Chunk::new();
        for (i, item) in self.items.iter().enumerate() {
            let space = (u64::from(b' '), usize::from(i > 0));
            if write_short(out, &mut chunk, item, space).is_some() {
                continue;
            }
            if i > 0 {
                out.push(b' ');
            }
            match item {
                Seen::Object { name, pol } => {
                    out.push(b'(');
                    push_name_then(out, name, b' ');
                    write_pol(out, pol);
                    out.push(b')');
                }
                Seen::Player(p) => {
                    out.extend_from_slice(b"(P (team ");
                    push_name_then(out, &p.team, b')');
                    out.extend_from_slice(b" (id ");
                    write_i64(out, p.id);
                    out.push(b')');
                    for (part, pol) in &p.parts {
                        if write_short_part(out, &mut chunk, part, pol).is_some() {
                            continue;
                        }
                        out.extend_from_slice(b" (");
                        push_name_then(out, part, b' ');
                        write_pol(out, pol);
                        out.push(b')');
                    }
                    out.push(b')');
                }
                Seen::Line(a, b) => {
                    out.extend_from_slice(b"(L ");
                    write_pol(out, a);
                    out.push(b' ');
                    write_pol(out, b);
                    out.push(b')');
                }
                Seen::MyPos(p) => write_vec3(out, "mypos", p),
                Seen::BallPos(p) => write_vec3(out, "ballpos", p),
                Seen::MyOrien(deg) => {
                    out.extend_from_slice(b"(myorien ");
                    write_f2(out, *deg);
                    out.push(b')');
                }
                Seen::Other(sexp) => write_sexp(out, sexp),
            }
        }
        out.push(b')');
    }
}

/// A landmark or a line whose name and numbers are all short, with the space before it
/// (`space` is that space and its length, 0 or 1), as one [`Chunk`]; `None`, having written
/// nothing, for anything else.
#[inline(always)]
fn write_short(out: &mut Vec<u8>, c: &mut Chunk, item: &Seen, space: (u64, usize)) -> Option<()> {
    c.clear();
    c.put(space);
    match item {
        Seen::Object { name, pol } => {
            let pol = pol_words(pol)?;
            // At most 1 + 1 + 16 + 29 + 1 bytes.
            c.lit(b"(");
            c.put_name(name, b' ')?;
            put_pol(c, pol);
            c.lit(b")");
        }
        Seen::Line(a, b) => {
            let (a, b) = (pol_words(a)?, pol_words(b)?);
            // At most 1 + 3 + 29 + 1 + 29 + 1 = 64 bytes, the chunk's capacity.
            c.lit(b"(L ");
            put_pol(c, a);
            c.lit(b" ");
            put_pol(c, b);
            c.lit(b")");
        }
        _ => return None,
    }
    c.append_to(out);
    Some(())
}

/// ` (PART (pol D H V))` of a robot with a name of up to 15 bytes and short numbers, as one
/// [`Chunk`]; `None`, having written nothing, otherwise.
#[inline(always)]
fn write_short_part(out: &mut Vec<u8>, c: &mut Chunk, part: &str, pol: &Polar) -> Option<()> {
    let pol = pol_words(pol)?;
    // At most 2 + 16 + 29 + 1 bytes.
    c.clear();
    c.lit(b" (");
    c.put_name(part, b' ')?;
    put_pol(c, pol);
    c.lit(b")");
    c.append_to(out);
    Some(())
}

/// The three numbers of a `pol` with the space or parenthesis after each, if all are short.
#[inline(always)]
fn pol_words(pol: &Polar) -> Option<[(u64, usize); 3]> {
    Some([
        short_f2_then(pol.distance, b' ')?,
        short_f2_then(pol.horizontal, b' ')?,
        short_f2_then(pol.vertical, b')')?,
    ])
}

/// `(pol D H V)`: at most 5 + 3 * 8 bytes.
#[inline(always)]
fn put_pol(c: &mut Chunk, [d, h, v]: [(u64, usize); 3]) {
    c.lit(b"(pol ");
    c.put(d);
    c.put(h);
    c.put(v);
}

fn write_pol(out: &mut Vec<u8>, pol: &Polar) {
    out.extend_from_slice(b"(pol ");
    write_f2_then(out, pol.distance, b' ');
    write_f2_then(out, pol.horizontal, b' ');
    write_f2_then(out, pol.vertical, b')');
}

fn write_vec3(out: &mut Vec<u8>, name: &str, v: &[f64; 3]) {
    out.push(b'(');
    out.extend_from_slice(name.as_bytes());
    for x in v {
        out.push(b' ');
        write_f2(out, *x);
    }
    out.push(b')');
}

fn parse_pol(e: Expr<'_, '_>) -> Result<Polar, ParseError> {
    if e.head() != Some("pol") {
        return Err(e.expected("(pol D H V)"));
    }
    let [distance, horizontal, vertical] = numbers::<3>(e, "polar coordinate")?;
    Ok(Polar {
        distance,
        horizontal,
        vertical,
    })
}

/// `(NAME (pol D H V))`: exactly one `pol`.
fn parse_single_pol(e: Expr<'_, '_>) -> Result<Polar, ParseError> {
    let mut args = e.args();
    let pol = parse_pol(next(&mut args, e, "(pol D H V)")?)?;
    finish(&mut args, "end of list")?;
    Ok(pol)
}

fn parse_seen(e: Expr<'_, '_>) -> Result<Seen, ParseError> {
    let Some(name) = e.head() else {
        return Ok(Seen::Other(e.to_sexp()));
    };
    Ok(match name {
        "P" => Seen::Player(parse_player(e)?),
        "L" => {
            let mut args = e.args();
            let a = parse_pol(next(&mut args, e, "(pol D H V)")?)?;
            let b = parse_pol(next(&mut args, e, "(pol D H V)")?)?;
            finish(&mut args, "end of line")?;
            Seen::Line(a, b)
        }
        "mypos" => Seen::MyPos(numbers::<3>(e, "position")?),
        "ballpos" => Seen::BallPos(numbers::<3>(e, "position")?),
        "myorien" | "myorn" => Seen::MyOrien(numbers::<1>(e, "angle")?[0]),
        _ if e.args().next().is_some_and(|a| a.head() == Some("pol")) => Seen::Object {
            name: SmolStr::new(name),
            pol: parse_single_pol(e)?,
        },
        _ => Seen::Other(e.to_sexp()),
    })
}

fn parse_player(e: Expr<'_, '_>) -> Result<SeenPlayer, ParseError> {
    // SimSpark reports a robot only once it has a team, always with both fields.
    let team = match field_value(e, "team", "team name")? {
        Some(v) => SmolStr::new(atom(v, "team name")?),
        None => return Err(e.error(ErrorKind::Missing("(team NAME)"))),
    };
    let id = match field_value(e, "id", "uniform number")? {
        Some(v) => integer(v, "uniform number")?,
        None => return Err(e.error(ErrorKind::Missing("(id N)"))),
    };
    let mut parts = Vec::new();
    for item in e.args() {
        match item.head() {
            Some("team" | "id") => {}
            Some(part) => parts.push((SmolStr::new(part), parse_single_pol(item)?)),
            None => return Err(item.expected("(PART (pol D H V))")),
        }
    }
    Ok(SeenPlayer { team, id, parts })
}
