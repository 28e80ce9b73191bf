//! The fast path for perceptions: one pass over a message laid out exactly as SimSpark writes
//! it (single spaces, fields in SimSpark's order, plain decimals), straight into typed
//! percepts without building the s-expression tape first.
//!
//! Every agent parses one perception per cycle, so this is the hottest parser in the project.
//! Anything that deviates from the canonical layout makes it give up (`None`), and
//! [`Perception::parse`](super::Perception::parse) falls back to the general decoder, which
//! accepts any whitespace and field order and reports errors with offsets. Both must agree on
//! every canonical message; a property test checks that.
//!
//! The parser is a byte cursor rather than a chain of `&str` slices: each step checks one
//! expected piece and moves an index, so the fixed parts of the layout cost a compare each.

use smol_str::SmolStr;

use crate::PlayMode;
use crate::number::{parse_decimal_prefix, parse_f64};
use crate::sexp::is_atom_byte;

use super::perception::{
    ForceResistance, GameState, Hear, HingeJoint, Percept, Side, Speaker, UniversalJoint,
    Vector3Sensor,
};
use super::vision::{Polar, Seen, SeenPlayer, Vision};

/// A position in the message. Every method returns `None` at the first deviation from the
/// canonical layout; no error detail is needed, the general decoder reports it.
struct Cursor<'a> {
    src: &'a str,
    pos: usize,
}

impl<'a> Cursor<'a> {
    #[inline(always)]
    fn rest(&self) -> &'a [u8] {
        self.src.as_bytes().get(self.pos..).unwrap_or_default()
    }

    #[inline(always)]
    fn at_end(&self) -> bool {
        self.pos >= self.src.len()
    }

    /// Whether the next byte is `b` (without taking it).
    #[inline(always)]
    fn peek_is(&self, b: u8) -> bool {
        self.src.as_bytes().get(self.pos) == Some(&b)
    }

    /// Takes the byte `b`.
    #[inline(always)]
    fn byte(&mut self, b: u8) -> Option<()> {
        if self.peek_is(b) {
            self.pos += 1;
            Some(())
        } else {
            None
        }
    }

    /// Takes a fixed piece of SimSpark's layout, such as `") (ax "`.
    #[inline(always)]
    fn lit(&mut self, text: &'static [u8]) -> Option<()> {
        if self.rest().starts_with(text) {
            self.pos += text.len();
            Some(())
        } else {
            None
        }
    }

    /// Takes `text` if it comes next and says whether it did.
    #[inline(always)]
    fn eat(&mut self, text: &'static [u8]) -> bool {
        self.lit(text).is_some()
    }

    /// An atom: the bytes up to a separator or delimiter, by the s-expression parser's rule.
    /// Delimiters are ASCII, so both ends fall on character boundaries of the `str`.
    #[inline(always)]
    fn word(&mut self) -> Option<&'a str> {
        let bytes = self.src.as_bytes();
        let start = self.pos;
        let mut end = start;
        while let Some(&b) = bytes.get(end) {
            if !is_atom_byte(b) {
                break;
            }
            end += 1;
        }
        if end == start {
            return None;
        }
        self.pos = end;
        self.src.get(start..end)
    }

    /// A name kept in the percept.
    #[inline(always)]
    fn name(&mut self) -> Option<SmolStr> {
        self.word().map(SmolStr::new)
    }

    /// A number followed by a space or `)` (not taken). SimSpark's own `%.2f` numbers
    /// (`[-]digits.dd`, nearly every number a perception holds) are read from one 8-byte word
    /// without a loop or a data-dependent branch; anything else (an exponent, more decimals,
    /// the last few bytes of the message) takes the byte-by-byte path.
    #[inline(always)]
    fn number(&mut self) -> Option<f64> {
        let bytes = self.src.as_bytes();
        let negative = self.peek_is(b'-');
        let start = self.pos + usize::from(negative);
        let mut i = start;
        let mut whole: u64 = 0;
        while let Some(&b) = bytes.get(i) {
            let digit = b.wrapping_sub(b'0');
            if digit > 9 {
                break;
            }
            // Wrapping: a run too long to be exact is refused below, never overflows.
            whole = whole.wrapping_mul(10).wrapping_add(u64::from(digit));
            i += 1;
        }
        let int_digits = i - start;
        if let Some(&[b'.', d1, d2, b' ' | b')']) = bytes.get(i..i + 4) {
            let (d1, d2) = (d1.wrapping_sub(b'0'), d2.wrapping_sub(b'0'));
            if (1..=13).contains(&int_digits) && d1 <= 9 && d2 <= 9 {
                // At most 15 digits over an exact power of ten: the correctly rounded value,
                // as `parse_f64` computes it.
                let cents = whole * 100 + u64::from(d1) * 10 + u64::from(d2);
                let value = cents as f64 / 100.0;
                self.pos = i + 3;
                return Some(if negative { -value } else { value });
            }
        }
        self.number_slow()
    }

    #[cold]
    fn number_slow(&mut self) -> Option<f64> {
        let rest = self.rest();
        if let Some((value, len)) = parse_decimal_prefix(rest) {
            if matches!(rest.get(len), Some(b' ' | b')')) {
                self.pos += len;
                return Some(value);
            }
        }
        parse_f64(self.word()?)
    }

    fn integer(&mut self) -> Option<i64> {
        let value = self.number()?;
        (value.fract() == 0.0 && value.abs() <= 9.0e15).then_some(value as i64)
    }

    /// `X Y Z` separated by single spaces.
    #[inline(always)]
    fn vector3(&mut self) -> Option<[f64; 3]> {
        let x = self.number()?;
        self.byte(b' ')?;
        let y = self.number()?;
        self.byte(b' ')?;
        let z = self.number()?;
        Some([x, y, z])
    }

    /// `(pol D H V)`.
    #[inline(always)]
    fn polar(&mut self) -> Option<Polar> {
        self.lit(b"(pol ")?;
        let [distance, horizontal, vertical] = self.vector3()?;
        self.byte(b')')?;
        Some(Polar {
            distance,
            horizontal,
            vertical,
        })
    }

    /// `(n NAME)`.
    #[inline(always)]
    fn sensor_name(&mut self) -> Option<SmolStr> {
        self.lit(b"(n ")?;
        let name = self.name()?;
        self.byte(b')')?;
        Some(name)
    }
}

/// Parses a whole canonical perception, or gives up.
pub(super) fn parse(src: &str) -> Option<Vec<Percept>> {
    let mut c = Cursor { src, pos: 0 };
    let mut percepts = Vec::with_capacity(32);
    while !c.at_end() {
        percepts.push(percept(&mut c)?);
    }
    Some(percepts)
}

fn percept(c: &mut Cursor<'_>) -> Option<Percept> {
    // Hinge joints are most of a Nao's percepts: tried first, by their whole opening.
    if c.eat(b"(HJ (n ") {
        let name = c.name()?;
        c.lit(b") (ax ")?;
        let angle = c.number()?;
        c.lit(b"))")?;
        return Some(Percept::HingeJoint(HingeJoint { name, angle }));
    }
    c.byte(b'(')?;
    let head = c.word()?;
    c.byte(b' ')?;
    let percept = match head {
        "time" => {
            c.lit(b"(now ")?;
            Percept::Time(c.number()?)
        }
        // `game_state`, `vision` and `hear` take the percept's closing parenthesis themselves.
        "GS" => return game_state(c).map(Percept::GameState),
        "See" => return vision(c).map(Percept::Vision),
        "hear" => return hear(c).map(Percept::Hear),
        "GYR" => {
            let name = c.sensor_name()?;
            c.lit(b" (rt ")?;
            let value = c.vector3()?;
            Percept::Gyro(Vector3Sensor { name, value })
        }
        "ACC" => {
            let name = c.sensor_name()?;
            c.lit(b" (a ")?;
            let value = c.vector3()?;
            Percept::Accelerometer(Vector3Sensor { name, value })
        }
        "FRP" => {
            let name = c.sensor_name()?;
            c.lit(b" (c ")?;
            let point = c.vector3()?;
            c.lit(b") (f ")?;
            let force = c.vector3()?;
            Percept::ForceResistance(ForceResistance { name, point, force })
        }
        "UJ" => {
            let name = c.sensor_name()?;
            c.lit(b" (ax1 ")?;
            let angle1 = c.number()?;
            c.lit(b") (ax2 ")?;
            let angle2 = c.number()?;
            Percept::UniversalJoint(UniversalJoint {
                name,
                angle1,
                angle2,
            })
        }
        _ => return None,
    };
    c.lit(b"))")?;
    Some(percept)
}

fn game_state(c: &mut Cursor<'_>) -> Option<GameState> {
    let mut gs = GameState::default();
    let mut first = true;
    loop {
        if c.byte(b')').is_some() {
            return Some(gs);
        }
        if !first {
            c.byte(b' ')?;
        }
        first = false;
        c.byte(b'(')?;
        let key = c.word()?;
        c.byte(b' ')?;
        match key {
            "unum" => gs.unum = Some(c.integer()?),
            "sl" => gs.score_left = Some(c.integer()?),
            "sr" => gs.score_right = Some(c.integer()?),
            "t" => gs.time = Some(c.number()?),
            "team" => {
                gs.team = Some(match c.word()? {
                    "left" => Side::Left,
                    "right" => Side::Right,
                    _ => return None,
                })
            }
            "pm" => gs.play_mode = Some(PlayMode::from_name(c.word()?)?),
            _ => return None,
        }
        c.byte(b')')?;
    }
}

/// `TEAM T self|DIR MSG)` (the labelled form; the old unlabelled one takes the general path).
fn hear(c: &mut Cursor<'_>) -> Option<Hear> {
    let team = c.name()?;
    c.byte(b' ')?;
    let time = c.number()?;
    c.byte(b' ')?;
    let speaker = match c.word()? {
        "self" => Speaker::Myself,
        who => Speaker::Direction(parse_f64(who)?),
    };
    c.byte(b' ')?;
    let message = c.name()?;
    c.byte(b')')?;
    Some(Hear {
        team: Some(team),
        time,
        speaker,
        message,
    })
}

/// The items of `See` up to and including its closing parenthesis.
fn vision(c: &mut Cursor<'_>) -> Option<Vision> {
    let mut items = Vec::with_capacity(24);
    let mut first = true;
    loop {
        if c.byte(b')').is_some() {
            return Some(Vision { items });
        }
        if !first {
            c.byte(b' ')?;
        }
        first = false;
        let item = if c.eat(b"(L ") {
            let a = c.polar()?;
            c.byte(b' ')?;
            let b = c.polar()?;
            Seen::Line(a, b)
        } else if c.eat(b"(P ") {
            player(c)?
        } else {
            c.byte(b'(')?;
            let name = c.word()?;
            if matches!(name, "P" | "L" | "mypos" | "ballpos" | "myorien" | "myorn") {
                return None;
            }
            c.byte(b' ')?;
            let pol = c.polar()?;
            Seen::Object {
                name: SmolStr::new(name),
                pol,
            }
        };
        items.push(item);
        c.byte(b')')?;
    }
}

/// `(team T) (id N) (PART (pol ..))...` up to, not including, the player's `)`.
fn player(c: &mut Cursor<'_>) -> Option<Seen> {
    c.lit(b"(team ")?;
    let team = c.name()?;
    c.lit(b") (id ")?;
    let id = c.integer()?;
    c.byte(b')')?;
    // A Nao shows at most five parts: one allocation.
    let mut parts = Vec::with_capacity(5);
    while c.eat(b" (") {
        let part = c.name()?;
        c.byte(b' ')?;
        parts.push((part, c.polar()?));
        c.byte(b')')?;
    }
    Some(Seen::Player(SeenPlayer { team, id, parts }))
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
            // A vertical tab separates atoms for the s-expression parser; the fast path must
            // not read it into a name.
            "(HJ (n a\x0bb) (ax 1.00))",
        ] {
            assert!(parse(s).is_none(), "{s}");
        }
    }
}
