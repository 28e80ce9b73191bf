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

use super::interned;
use super::perception::{
    ForceResistance, GameState, Hear, HingeJoint, Percept, Side, Speaker, UniversalJoint,
    Vector3Sensor,
};
use super::vision::{Polar, Seen, SeenPlayer, Vision};

/// A position in the message. Every method returns `None` at the first deviation from the
/// canonical layout; no error detail is needed, the general decoder reports it.
///
/// The message is not checked as UTF-8 as a whole: every byte is either compared with ASCII
/// (the layout, digits, interned names) or part of a name that is checked on its own.
struct Cursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    #[inline(always)]
    fn rest(&self) -> &'a [u8] {
        self.bytes.get(self.pos..).unwrap_or_default()
    }

    #[inline(always)]
    fn at_end(&self) -> bool {
        self.pos >= self.bytes.len()
    }

    /// Whether the next byte is `b` (without taking it).
    #[inline(always)]
    fn peek_is(&self, b: u8) -> bool {
        self.bytes.get(self.pos) == Some(&b)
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
    fn lit<const N: usize>(&mut self, text: &'static [u8; N]) -> Option<()> {
        if self.rest().first_chunk::<N>() == Some(text) {
            self.pos += N;
            Some(())
        } else {
            None
        }
    }

    /// Takes `text` if it comes next and says whether it did.
    #[inline(always)]
    fn eat<const N: usize>(&mut self, text: &'static [u8; N]) -> bool {
        self.lit(text).is_some()
    }

    /// An atom: the bytes up to a separator or delimiter, by the s-expression parser's rule.
    #[inline(always)]
    fn word(&mut self) -> Option<&'a [u8]> {
        let start = self.pos;
        let mut end = start;
        while let Some(&b) = self.bytes.get(end) {
            if !is_atom_byte(b) {
                break;
            }
            end += 1;
        }
        if end == start {
            return None;
        }
        self.pos = end;
        self.bytes.get(start..end)
    }

    /// An atom as text (`None` if it is not UTF-8: the general decoder reports that).
    #[inline(always)]
    fn text(&mut self) -> Option<&'a str> {
        std::str::from_utf8(self.word()?).ok()
    }

    /// A name kept in the percept (one of the names every perception repeats, or a copy)
    /// and the byte `end` after it.
    #[inline(always)]
    fn name_then(&mut self, end: u8) -> Option<SmolStr> {
        if let Some(name) = self.interned_then(end) {
            return Some(name);
        }
        let name = smol(self.text()?);
        self.byte(end)?;
        Some(name)
    }

    /// One of the names every perception repeats and the byte `end` after it, if they come
    /// next.
    #[inline(always)]
    fn interned_then(&mut self, end: u8) -> Option<SmolStr> {
        let &window = self.rest().first_chunk::<8>()?;
        let (name, len) = interned::lookup(u64::from_le_bytes(window), end)?;
        self.pos += len + 1;
        Some(SmolStr::new_static(name))
    }

    /// A number and the byte `end` after it. SimSpark's own `%.2f` numbers below 1000 in
    /// magnitude (`[-]D.DD` to `[-]DDD.DD`, nearly every number a perception holds) are read
    /// from a fixed 8-byte window: constant offsets, no loop, no bounds checks; anything else
    /// (more digits, an exponent, more decimals) takes the full parser.
    #[inline(always)]
    fn number_then(&mut self, end: u8) -> Option<f64> {
        let negative = self.peek_is(b'-');
        let start = self.pos + usize::from(negative);
        if let Some(w) = self.bytes.get(start..).and_then(|r| r.first_chunk::<8>()) {
            let digit = |i: usize| w[i].wrapping_sub(b'0');
            let (whole, dot) = if digit(1) > 9 {
                (u32::from(digit(0)), 1)
            } else if digit(2) > 9 {
                (u32::from(digit(0)) * 10 + u32::from(digit(1)), 2)
            } else {
                let hundreds = u32::from(digit(0)) * 100 + u32::from(digit(1)) * 10;
                (hundreds + u32::from(digit(2)), 3)
            };
            if digit(0) <= 9
                && w[dot] == b'.'
                && digit(dot + 1) <= 9
                && digit(dot + 2) <= 9
                && w[dot + 3] == end
            {
                let cents =
                    whole * 100 + u32::from(digit(dot + 1)) * 10 + u32::from(digit(dot + 2));
                // Both exact: the quotient is the correctly rounded value, as `parse_f64`
                // computes it.
                let value = f64::from(cents) / 100.0;
                self.pos = start + dot + 4;
                // The sign by its bit: half the numbers are negative, in no predictable order.
                return Some(f64::from_bits(
                    value.to_bits() | (u64::from(negative) << 63),
                ));
            }
        }
        let value = self.number()?;
        self.byte(end)?;
        Some(value)
    }

    /// Any number followed by a space or `)` (not taken).
    #[inline(always)]
    fn number(&mut self) -> Option<f64> {
        let (value, len) = number_at(self.rest())?;
        self.pos += len;
        Some(value)
    }

    /// An integral number and the byte `end` after it.
    #[inline(always)]
    fn integer_then(&mut self, end: u8) -> Option<i64> {
        let value = self.number_then(end)?;
        (value.fract() == 0.0 && value.abs() <= 9.0e15).then_some(value as i64)
    }

    /// `X Y Z)`: three numbers separated by single spaces, and the closing parenthesis.
    #[inline(always)]
    fn vector3(&mut self) -> Option<[f64; 3]> {
        let x = self.number_then(b' ')?;
        let y = self.number_then(b' ')?;
        let z = self.number_then(b')')?;
        Some([x, y, z])
    }

    /// `(pol D H V)`.
    #[inline(always)]
    fn polar(&mut self) -> Option<Polar> {
        self.lit(b"(pol ")?;
        let [distance, horizontal, vertical] = self.vector3()?;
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
        self.name_then(b')')
    }
}

/// Any number at the start of `rest` followed by a space or `)`, and its length. Out of line
/// and given the bytes rather than the cursor, so that the cursor never has its address
/// taken and stays in registers.
#[cold]
#[inline(never)]
fn number_at(rest: &[u8]) -> Option<(f64, usize)> {
    if let Some((value, len)) = parse_decimal_prefix(rest) {
        if matches!(rest.get(len), Some(b' ' | b')')) {
            return Some((value, len));
        }
    }
    let len = rest.iter().take_while(|&&b| is_atom_byte(b)).count();
    let value = parse_f64(std::str::from_utf8(rest.get(..len)?).ok()?)?;
    Some((value, len))
}

/// A name as a `SmolStr`. Every name SimSpark sends fits inline; `new_inline` is inlined here,
/// where `SmolStr::new` is an out-of-line call that first tests for its shared whitespace
/// strings.
#[inline(always)]
fn smol(name: &str) -> SmolStr {
    if name.len() <= 23 {
        SmolStr::new_inline(name)
    } else {
        SmolStr::new(name)
    }
}

/// Parses a whole canonical perception, or gives up.
pub(super) fn parse(bytes: &[u8]) -> Option<Vec<Percept>> {
    let mut c = Cursor { bytes, pos: 0 };
    let mut percepts = Vec::with_capacity(32);
    while !c.at_end() {
        percept(&mut c, &mut percepts)?;
    }
    Some(percepts)
}

/// Reads one percept into `out`. Hinge joints are pushed where they are read: building the
/// common case in place saves assembling a whole `Percept` and copying it once more.
#[inline(always)]
fn percept(c: &mut Cursor<'_>, out: &mut Vec<Percept>) -> Option<()> {
    // Hinge joints are most of a Nao's percepts: tried first, by their whole opening.
    if c.eat(b"(HJ (n ") {
        let name = c.name_then(b')')?;
        c.lit(b" (ax ")?;
        let angle = c.number_then(b')')?;
        c.byte(b')')?;
        out.push(Percept::HingeJoint(HingeJoint { name, angle }));
        return Some(());
    }
    out.push(other_percept(c)?);
    Some(())
}

/// Every percept but a hinge joint.
fn other_percept(c: &mut Cursor<'_>) -> Option<Percept> {
    c.byte(b'(')?;
    let head = c.word()?;
    c.byte(b' ')?;
    // Each arm reads up to its last inner `)`; the percept's own is taken below.
    let percept = match head {
        b"time" => {
            c.lit(b"(now ")?;
            Percept::Time(c.number_then(b')')?)
        }
        // `game_state`, `vision` and `hear` take the percept's closing parenthesis themselves.
        b"GS" => return game_state(c).map(Percept::GameState),
        b"See" => return vision(c).map(Percept::Vision),
        b"hear" => return hear(c).map(Percept::Hear),
        b"GYR" => {
            let name = c.sensor_name()?;
            c.lit(b" (rt ")?;
            let value = c.vector3()?;
            Percept::Gyro(Vector3Sensor { name, value })
        }
        b"ACC" => {
            let name = c.sensor_name()?;
            c.lit(b" (a ")?;
            let value = c.vector3()?;
            Percept::Accelerometer(Vector3Sensor { name, value })
        }
        b"FRP" => {
            let name = c.sensor_name()?;
            c.lit(b" (c ")?;
            let point = c.vector3()?;
            c.lit(b" (f ")?;
            let force = c.vector3()?;
            Percept::ForceResistance(ForceResistance { name, point, force })
        }
        b"UJ" => {
            let name = c.sensor_name()?;
            c.lit(b" (ax1 ")?;
            let angle1 = c.number_then(b')')?;
            c.lit(b" (ax2 ")?;
            let angle2 = c.number_then(b')')?;
            Percept::UniversalJoint(UniversalJoint {
                name,
                angle1,
                angle2,
            })
        }
        _ => return None,
    };
    c.byte(b')')?;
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
        // Each arm takes the field's value and its `)`.
        match key {
            b"unum" => gs.unum = Some(c.integer_then(b')')?),
            b"sl" => gs.score_left = Some(c.integer_then(b')')?),
            b"sr" => gs.score_right = Some(c.integer_then(b')')?),
            b"t" => gs.time = Some(c.number_then(b')')?),
            b"team" => {
                gs.team = Some(match c.word()? {
                    b"left" => Side::Left,
                    b"right" => Side::Right,
                    _ => return None,
                });
                c.byte(b')')?;
            }
            b"pm" => {
                gs.play_mode = Some(PlayMode::from_name(c.text()?)?);
                c.byte(b')')?;
            }
            _ => return None,
        }
    }
}

/// `TEAM T self|DIR MSG)` (the labelled form; the old unlabelled one takes the general path).
fn hear(c: &mut Cursor<'_>) -> Option<Hear> {
    let team = c.name_then(b' ')?;
    let time = c.number_then(b' ')?;
    let speaker = match c.word()? {
        b"self" => Speaker::Myself,
        who => Speaker::Direction(parse_f64(std::str::from_utf8(who).ok()?)?),
    };
    c.byte(b' ')?;
    let message = c.name_then(b')')?;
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
    let mut last_team = None;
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
            player(c, &mut last_team)?
        } else {
            c.byte(b'(')?;
            let name = match c.interned_then(b' ') {
                Some(name) => name,
                // The reserved names are not interned, so only a copied name needs the test.
                None => {
                    let name = match c.word()? {
                        b"P" | b"L" | b"mypos" | b"ballpos" | b"myorien" | b"myorn" => return None,
                        word => smol(std::str::from_utf8(word).ok()?),
                    };
                    c.byte(b' ')?;
                    name
                }
            };
            let pol = c.polar()?;
            Seen::Object { name, pol }
        };
        items.push(item);
        c.byte(b')')?;
    }
}

/// `(team T) (id N) (PART (pol ..))...` up to, not including, the player's `)`.
///
/// `last_team` is the team of the robot before this one in the same `See`: robots come in
/// teams, and reusing the name saves checking and copying it again.
fn player(c: &mut Cursor<'_>, last_team: &mut Option<SmolStr>) -> Option<Seen> {
    c.lit(b"(team ")?;
    let team = match last_team {
        Some(t)
            if c.rest()
                .strip_prefix(t.as_bytes())
                .is_some_and(|r| r.first() == Some(&b')')) =>
        {
            c.pos += t.len() + 1;
            t.clone()
        }
        _ => {
            let t = c.name_then(b')')?;
            *last_team = Some(t.clone());
            t
        }
    };
    c.lit(b" (id ")?;
    let id = c.integer_then(b')')?;
    // A Nao shows at most five parts: one allocation.
    let mut parts = Vec::with_capacity(5);
    while c.eat(b" (") {
        // The arms' names are too long to be interned; they are known all the same.
        let part = if c.eat(b"rlowerarm ") {
            SmolStr::new_static("rlowerarm")
        } else if c.eat(b"llowerarm ") {
            SmolStr::new_static("llowerarm")
        } else {
            c.name_then(b' ')?
        };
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
            assert!(parse(s.as_bytes()).is_some(), "{s}");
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
            assert!(parse(s.as_bytes()).is_none(), "{s}");
        }
    }

    #[test]
    fn shortcuts_read_what_the_general_decoder_reads() {
        use crate::sexp::Document;

        use super::super::Perception;

        let samples = [
            // Interned names, a copied one (`hj1x`), names that only start like interned ones.
            "(HJ (n hj1) (ax 1.00))(HJ (n hj1x) (ax 2.00))(HJ (n raj) (ax 3.00))(HJ (n llj6) (ax -4.00))",
            "(FRP (n lf1) (c 0.04 0.08 -0.01) (f -4.49 -8.34 18.55))(GYR (n torso1) (rt 1.00 2.00 3.00))",
            // The team of the previous robot is reused only when it is the whole name.
            "(See (P (team Ref) (id 1) (rlowerarm (pol 1.00 2.00 3.00))) (P (team RefRight) (id 2) \
             (llowerarm (pol 1.00 2.00 3.00)) (rlowerarmx (pol 1.00 2.00 3.00))) (P (team Ref) (id 3)) \
             (P (team Ref) (id 4) (head (pol 1.00 2.00 3.00))))",
            "(See (G1L (pol 1.00 2.00 3.00)) (B1 (pol 1.00 2.00 3.00)) (Ball (pol 1.00 2.00 3.00)))",
        ];
        let numbers = [
            "-0.00", "0.00", "999.99", "-999.99", "1000.00", "12345.67", "1.5", "1.505", "+1.00",
            "1e2", "01.50", "-.50", "5.", "0.10",
        ];
        let angles: Vec<String> = numbers
            .iter()
            .map(|n| format!("(HJ (n hj1) (ax {n}))(See (B (pol {n} {n} {n})))"))
            .collect();
        for s in samples
            .iter()
            .copied()
            .chain(angles.iter().map(String::as_str))
        {
            let general = Perception::from_document(&Document::parse(s).unwrap()).unwrap();
            // Debug output tells -0.0 from 0.0, which `==` does not.
            let fast = format!("{:?}", parse(s.as_bytes()));
            assert_eq!(fast, format!("{:?}", Some(general.percepts)), "{s}");
        }
    }
}
