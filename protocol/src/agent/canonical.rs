//! The fast path for perceptions: one pass over a message laid out exactly as SimSpark writes
//! it (single spaces, fields in SimSpark's order, plain decimals), straight into typed
//! percepts without building the s-expression tape first.
//!
//! Every agent parses one perception per cycle, so this is the hottest parser in the project.
//! Anything that deviates from the canonical layout makes it give up (`None`), and
//! [`Perception::parse`](super::Perception::parse) falls back to the general decoder, which
//! accepts any whitespace and field order and reports errors with offsets. Both must agree on
//! every canonical message; a property test checks that.

use nom::bytes::complete::take_till1;
use nom::{IResult, Parser};
use smol_str::SmolStr;

use crate::PlayMode;
use crate::number::{parse_decimal_prefix, parse_f64};

use super::perception::{
    ForceResistance, GameState, Hear, HingeJoint, Percept, Side, Speaker, UniversalJoint,
    Vector3Sensor,
};
use super::vision::{Polar, Seen, SeenPlayer, Vision};

/// The parser gives up with `None` at the first deviation; no error detail is needed here.
type Step<'a, T> = Option<(&'a str, T)>;

/// A fixed piece of SimSpark's layout, such as `") (ax "`.
#[inline(always)]
fn lit<'a>(input: &'a str, text: &'static str) -> Option<&'a str> {
    input.strip_prefix(text)
}

/// An atom: bytes up to a space, a parenthesis or a quote. The scan runs over bytes; every
/// delimiter is ASCII, so the split always falls on a character boundary of the `str`.
#[inline(always)]
fn word(input: &str) -> Step<'_, &str> {
    let parsed: IResult<&[u8], &[u8]> =
        take_till1(|b: u8| matches!(b, b' ' | b'(' | b')' | b'"' | b'\t' | b'\n' | b'\r' | 0))
            .parse(input.as_bytes());
    let (_, bytes) = parsed.ok()?;
    let (word, rest) = input.split_at_checked(bytes.len())?;
    Some((rest, word))
}

/// A number ended by a delimiter. SimSpark's own `%.2f` numbers (`[-]digits.dd`, nearly every
/// number a perception holds) are read in one tight pass; anything else (an exponent, more
/// decimals) is cut out as an atom and fully parsed.
fn number(input: &str) -> Step<'_, f64> {
    let bytes = input.as_bytes();
    let negative = bytes.first() == Some(&b'-');
    let start = usize::from(negative);
    let mut i = start;
    let mut whole: u64 = 0;
    while let Some(&b) = bytes.get(i) {
        let digit = b.wrapping_sub(b'0');
        if digit > 9 {
            break;
        }
        whole = whole * 10 + u64::from(digit);
        i += 1;
        if i - start > 13 {
            return number_slow(input);
        }
    }
    if i > start {
        if let (Some(b'.'), Some(&d1), Some(&d2)) =
            (bytes.get(i), bytes.get(i + 1), bytes.get(i + 2))
        {
            let (d1, d2) = (d1.wrapping_sub(b'0'), d2.wrapping_sub(b'0'));
            if d1 <= 9 && d2 <= 9 && matches!(bytes.get(i + 3), Some(b' ' | b')') | None) {
                // Exact integers over an exact power of ten: the correctly rounded value, as
                // `parse_f64` computes it.
                let cents = whole * 100 + u64::from(d1) * 10 + u64::from(d2);
                let value = cents as f64 / 100.0;
                let rest = input.get(i + 3..)?;
                return Some((rest, if negative { -value } else { value }));
            }
        }
    }
    number_slow(input)
}

fn number_slow(input: &str) -> Step<'_, f64> {
    if let Some((value, len)) = parse_decimal_prefix(input.as_bytes()) {
        if matches!(input.as_bytes().get(len), Some(b' ' | b')') | None) {
            return Some((input.get(len..)?, value));
        }
    }
    let (rest, text) = word(input)?;
    Some((rest, parse_f64(text)?))
}

fn integer(input: &str) -> Step<'_, i64> {
    let (rest, value) = number(input)?;
    (value.fract() == 0.0 && value.abs() <= 9.0e15).then_some((rest, value as i64))
}

/// `X Y Z` separated by single spaces.
#[inline(always)]
fn vector3(input: &str) -> Step<'_, [f64; 3]> {
    let (input, x) = number(input)?;
    let (input, y) = number(lit(input, " ")?)?;
    let (input, z) = number(lit(input, " ")?)?;
    Some((input, [x, y, z]))
}

/// `(pol D H V)`.
#[inline(always)]
fn polar(input: &str) -> Step<'_, Polar> {
    let (input, [distance, horizontal, vertical]) = vector3(lit(input, "(pol ")?)?;
    Some((
        lit(input, ")")?,
        Polar {
            distance,
            horizontal,
            vertical,
        },
    ))
}

/// `(n NAME)`.
#[inline(always)]
fn sensor_name(input: &str) -> Step<'_, SmolStr> {
    let (input, name) = word(lit(input, "(n ")?)?;
    Some((lit(input, ")")?, SmolStr::new(name)))
}

/// Parses a whole canonical perception, or gives up.
pub(super) fn parse(src: &str) -> Option<Vec<Percept>> {
    let mut input = src;
    let mut percepts = Vec::with_capacity(32);
    while !input.is_empty() {
        let (rest, percept) = percept(input)?;
        percepts.push(percept);
        input = rest;
    }
    Some(percepts)
}

fn percept(input: &str) -> Step<'_, Percept> {
    let (input, head) = word(lit(input, "(")?)?;
    let input = lit(input, " ")?;
    let (input, percept) = match head {
        "HJ" => {
            let (input, name) = sensor_name(input)?;
            let (input, angle) = number(lit(input, " (ax ")?)?;
            (
                lit(input, ")")?,
                Percept::HingeJoint(HingeJoint { name, angle }),
            )
        }
        "time" => {
            let (input, t) = number(lit(input, "(now ")?)?;
            (lit(input, ")")?, Percept::Time(t))
        }
        "GS" => {
            let (input, gs) = game_state(input)?;
            // `game_state` consumed the closing parenthesis of `GS` itself.
            return Some((input, Percept::GameState(gs)));
        }
        "GYR" | "ACC" => {
            let (input, name) = sensor_name(input)?;
            let key: &str = if head == "GYR" { " (rt " } else { " (a " };
            let (input, value) = vector3(lit(input, key)?)?;
            let sensor = Vector3Sensor { name, value };
            let percept = if head == "GYR" {
                Percept::Gyro(sensor)
            } else {
                Percept::Accelerometer(sensor)
            };
            (lit(input, ")")?, percept)
        }
        "FRP" => {
            let (input, name) = sensor_name(input)?;
            let (input, point) = vector3(lit(input, " (c ")?)?;
            let (input, force) = vector3(lit(input, ") (f ")?)?;
            let frp = ForceResistance { name, point, force };
            (lit(input, ")")?, Percept::ForceResistance(frp))
        }
        "See" => {
            let (input, vision) = vision(input)?;
            // `vision` consumed the closing parenthesis of `See` itself.
            return Some((input, Percept::Vision(vision)));
        }
        "hear" => {
            let (input, hear) = hear(input)?;
            return Some((input, Percept::Hear(hear)));
        }
        "UJ" => {
            let (input, name) = sensor_name(input)?;
            let (input, angle1) = number(lit(input, " (ax1 ")?)?;
            let (input, angle2) = number(lit(input, ") (ax2 ")?)?;
            let uj = UniversalJoint {
                name,
                angle1,
                angle2,
            };
            (lit(input, ")")?, Percept::UniversalJoint(uj))
        }
        _ => return None,
    };
    Some((lit(input, ")")?, percept))
}

fn game_state(mut input: &str) -> Step<'_, GameState> {
    let mut gs = GameState::default();
    let mut first = true;
    loop {
        if let Some(rest) = lit(input, ")") {
            return Some((rest, gs));
        }
        if !first {
            input = lit(input, " ")?;
        }
        first = false;
        let (rest, key) = word(lit(input, "(")?)?;
        let rest = lit(rest, " ")?;
        let (rest, ()) = match key {
            "unum" => integer(rest).map(|(r, v)| (r, gs.unum = Some(v)))?,
            "sl" => integer(rest).map(|(r, v)| (r, gs.score_left = Some(v)))?,
            "sr" => integer(rest).map(|(r, v)| (r, gs.score_right = Some(v)))?,
            "t" => number(rest).map(|(r, v)| (r, gs.time = Some(v)))?,
            "team" => {
                let (r, side) = word(rest)?;
                gs.team = Some(match side {
                    "left" => Side::Left,
                    "right" => Side::Right,
                    _ => return None,
                });
                (r, ())
            }
            "pm" => {
                let (r, mode) = word(rest)?;
                gs.play_mode = Some(PlayMode::from_name(mode)?);
                (r, ())
            }
            _ => return None,
        };
        input = lit(rest, ")")?;
    }
}

/// `TEAM T self|DIR MSG)` (the labelled form; the old unlabelled one takes the general path).
fn hear(input: &str) -> Step<'_, Hear> {
    let (input, team) = word(input)?;
    let (input, time) = number(lit(input, " ")?)?;
    let (input, who) = word(lit(input, " ")?)?;
    let speaker = match who {
        "self" => Speaker::Myself,
        _ => Speaker::Direction(parse_f64(who)?),
    };
    let (input, message) = word(lit(input, " ")?)?;
    Some((
        lit(input, ")")?,
        Hear {
            team: Some(SmolStr::new(team)),
            time,
            speaker,
            message: SmolStr::new(message),
        },
    ))
}

/// The items of `See` up to and including its closing parenthesis.
fn vision(mut input: &str) -> Step<'_, Vision> {
    let mut items = Vec::with_capacity(24);
    let mut first = true;
    loop {
        if let Some(rest) = lit(input, ")") {
            return Some((rest, Vision { items }));
        }
        if !first {
            input = lit(input, " ")?;
        }
        first = false;
        let (rest, name) = word(lit(input, "(")?)?;
        let rest = lit(rest, " ")?;
        let (rest, item) = match name {
            "P" => player(rest)?,
            "L" => {
                let (rest, a) = polar(rest)?;
                let (rest, b) = polar(lit(rest, " ")?)?;
                (rest, Seen::Line(a, b))
            }
            "mypos" | "ballpos" | "myorien" | "myorn" => return None,
            _ => {
                let (rest, pol) = polar(rest)?;
                let name = SmolStr::new(name);
                (rest, Seen::Object { name, pol })
            }
        };
        items.push(item);
        input = lit(rest, ")")?;
    }
}

/// `(team T) (id N) (PART (pol ..))...` up to, not including, the player's `)`.
fn player(input: &str) -> Step<'_, Seen> {
    let (input, team) = word(lit(input, "(team ")?)?;
    let (mut input, id) = integer(lit(input, ") (id ")?)?;
    input = lit(input, ")")?;
    let mut parts = Vec::new();
    while let Some(rest) = lit(input, " (") {
        let (rest, part) = word(rest)?;
        let (rest, pol) = polar(lit(rest, " ")?)?;
        parts.push((SmolStr::new(part), pol));
        input = lit(rest, ")")?;
    }
    Some((
        input,
        Seen::Player(SeenPlayer {
            team: SmolStr::new(team),
            id,
            parts,
        }),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_messages_take_the_fast_path() {
        let samples = [
            "(time (now 48.94))",
            "(GS (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))",
            "(GS (unum 1) (team left) (sl 0) (sr 0) (t 0.00) (pm BeforeKickOff))",
            "(GYR (n torso) (rt 0.00 -0.00 0.00))(ACC (n torso) (a 0.00 0.00 0.00))",
            "(HJ (n hj1) (ax -0.00))",
            "(See (F1L (pol 18.67 53.63 -5.01)) (L (pol 1.89 0.33 -60.09) (pol 11.14 -0.01 -8.45)))",
            "(See (P (team RefRight) (id 2) (head (pol 2.11 -26.40 -20.86)) (lfoot (pol 2.29 -21.31 -33.69))))",
            "(hear RefLeft 0.04 -16.75 hello1)(hear RefLeft 0.04 self hello1)",
            "(FRP (n rf) (c 0.04 0.08 -0.01) (f -4.49 -8.34 18.55))",
            "(UJ (n u) (ax1 1.00) (ax2 2.00))",
            "(See )",
        ];
        for s in samples {
            assert!(parse(s).is_some(), "{s}");
        }
        for s in [
            "(HJ (ax 1.00) (n hj1))",
            "(HJ  (n hj1) (ax 1.00))",
            "(X)",
            "(hear 0.04 self a)",
        ] {
            assert!(parse(s).is_none(), "{s}");
        }
    }
}
