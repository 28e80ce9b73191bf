//! Writing percepts in SimSpark's exact layout (facts sheet §1.3, §2): `%.2f` floats, one
//! space after each name, sub-lists separated by single spaces.

use crate::number::{Sink, short_f2_then, write_f2, write_f2_then, write_i64};

use super::chunk::{Chunk, name_then};

use super::perception::{ForceResistance, GameState, Percept, Speaker, Vector3Sensor};
use super::write_sexp;

fn write_vec(out: &mut Vec<u8>, v: &[f64]) {
    for x in v {
        out.push(b' ');
        write_f2(out, *x);
    }
}

/// Appends `name` and the ASCII byte `then`; a short name goes out as one word.
#[inline(always)]
pub(super) fn push_name_then(out: &mut Vec<u8>, name: &str, then: u8) {
    match name_then(name, then) {
        Some((word, len)) => out.push_word(word, len),
        None => {
            out.extend_from_slice(name.as_bytes());
            out.push(then);
        }
    }
}

/// `X Y Z)`.
pub(super) fn write_vec3_close(out: &mut Vec<u8>, v: &[f64; 3]) {
    write_f2_then(out, v[0], b' ');
    write_f2_then(out, v[1], b' ');
    write_f2_then(out, v[2], b')');
}

/// Three short numbers and their separators (`X Y Z)`), if all are short.
#[inline(always)]
fn vec3_words(v: &[f64; 3]) -> Option<[(u64, usize); 3]> {
    Some([
        short_f2_then(v[0], b' ')?,
        short_f2_then(v[1], b' ')?,
        short_f2_then(v[2], b')')?,
    ])
}

/// `HEAD NAME) KEY X Y Z))` as one [`Chunk`] (`HEAD` like `(GYR (n `, `KEY` like ` (rt `)
/// when the name and numbers are short; `None`, having written nothing, otherwise.
#[inline(always)]
fn write_short_sensor<const H: usize, const K: usize>(
    out: &mut Vec<u8>,
    head: &[u8; H],
    key: &[u8; K],
    s: &Vector3Sensor,
) -> Option<()> {
    let (name, value) = (name_then(&s.name, b')')?, vec3_words(&s.value)?);
    // At most 8 + 8 + 5 + 24 + 1 bytes.
    let mut c = Chunk::new();
    c.lit(head);
    c.put(name);
    c.lit(key);
    value.into_iter().for_each(|w| c.put(w));
    c.lit(b")");
    c.append_to(out);
    Some(())
}

/// `(FRP (n NAME) (c X Y Z) (f X Y Z))` as two [`Chunk`]s when the name and numbers are
/// short; `None`, having written nothing, otherwise.
#[inline(always)]
fn write_short_force(out: &mut Vec<u8>, f: &ForceResistance) -> Option<()> {
    let name = name_then(&f.name, b')')?;
    let (point, force) = (vec3_words(&f.point)?, vec3_words(&f.force)?);
    // At most 8 + 8 + 4 + 24 bytes, then 4 + 24 + 1.
    let mut c = Chunk::new();
    c.lit(b"(FRP (n ");
    c.put(name);
    c.lit(b" (c ");
    point.into_iter().for_each(|w| c.put(w));
    c.append_to(out);
    let mut c = Chunk::new();
    c.lit(b" (f ");
    force.into_iter().for_each(|w| c.put(w));
    c.lit(b")");
    c.append_to(out);
    Some(())
}

fn write_sensor(out: &mut Vec<u8>, tag: &str, key: &str, s: &Vector3Sensor) {
    out.push(b'(');
    out.extend_from_slice(tag.as_bytes());
    out.extend_from_slice(b" (n ");
    push_name_then(out, &s.name, b')');
    out.extend_from_slice(b" (");
    out.extend_from_slice(key.as_bytes());
    out.push(b' ');
    write_vec3_close(out, &s.value);
    out.push(b')');
}

/// Appends one percept.
pub(super) fn write_percept(out: &mut Vec<u8>, p: &Percept) {
    match p {
        Percept::Time(t) => {
            if let Some(t) = short_f2_then(*t, b')') {
                let mut c = Chunk::new();
                c.lit(b"(time (now ");
                c.put(t);
                c.lit(b")");
                c.append_to(out);
                return;
            }
            out.extend_from_slice(b"(time (now ");
            write_f2_then(out, *t, b')');
            out.push(b')');
        }
        Percept::GameState(gs) => write_game_state(out, gs),
        Percept::Hear(h) => {
            out.extend_from_slice(b"(hear ");
            if let Some(team) = &h.team {
                out.extend_from_slice(team.as_bytes());
                out.push(b' ');
            }
            write_f2(out, h.time);
            out.push(b' ');
            match h.speaker {
                Speaker::Myself => out.extend_from_slice(b"self"),
                Speaker::Direction(d) => write_f2(out, d),
            }
            out.push(b' ');
            out.extend_from_slice(h.message.as_bytes());
            out.push(b')');
        }
        Percept::Gyro(s) => {
            if write_short_sensor(out, b"(GYR (n ", b" (rt ", s).is_none() {
                write_sensor(out, "GYR", "rt", s);
            }
        }
        Percept::Accelerometer(s) => {
            if write_short_sensor(out, b"(ACC (n ", b" (a ", s).is_none() {
                write_sensor(out, "ACC", "a", s);
            }
        }
        Percept::HingeJoint(j) => {
            if let (Some(name), Some(angle)) =
                (name_then(&j.name, b')'), short_f2_then(j.angle, b')'))
            {
                // At most 7 + 8 + 5 + 8 + 1 bytes.
                let mut c = Chunk::new();
                c.lit(b"(HJ (n ");
                c.put(name);
                c.lit(b" (ax ");
                c.put(angle);
                c.lit(b")");
                c.append_to(out);
                return;
            }
            out.extend_from_slice(b"(HJ (n ");
            push_name_then(out, &j.name, b')');
            out.extend_from_slice(b" (ax ");
            write_f2_then(out, j.angle, b')');
            out.push(b')');
        }
        Percept::UniversalJoint(j) => {
            out.extend_from_slice(b"(UJ (n ");
            push_name_then(out, &j.name, b')');
            out.extend_from_slice(b" (ax1 ");
            write_f2_then(out, j.angle1, b')');
            out.extend_from_slice(b" (ax2 ");
            write_f2_then(out, j.angle2, b')');
            out.push(b')');
        }
        Percept::ForceResistance(f) => {
            if write_short_force(out, f).is_some() {
                return;
            }
            out.extend_from_slice(b"(FRP (n ");
            push_name_then(out, &f.name, b')');
            out.extend_from_slice(b" (c ");
            write_vec3_close(out, &f.point);
            out.extend_from_slice(b" (f ");
            write_vec3_close(out, &f.force);
            out.push(b')');
        }
        Percept::Vision(v) => v.write(out),
        Percept::AgentState(s) => {
            out.extend_from_slice(b"(AgentState ");
            let mut first = true;
            let mut sep = |out: &mut Vec<u8>| {
                if !first {
                    out.push(b' ');
                }
                first = false;
            };
            if let Some(pt) = &s.pan_tilt {
                sep(out);
                out.extend_from_slice(b"(pan_tilt");
                write_vec(out, pt);
                out.push(b')');
            }
            if let Some(b) = s.battery {
                sep(out);
                out.extend_from_slice(b"(battery ");
                write_f2(out, b);
                out.push(b')');
            }
            if let Some(t) = s.temperature {
                sep(out);
                out.extend_from_slice(b"(temp ");
                write_f2(out, t);
                out.push(b')');
            }
            out.push(b')');
        }
        Percept::Other(sexp) => write_sexp(out, sexp),
    }
}

fn write_game_state(out: &mut Vec<u8>, gs: &GameState) {
    out.extend_from_slice(b"(GS ");
    let mut first = true;
    let mut item = |out: &mut Vec<u8>, key: &str| {
        if !first {
            out.push(b' ');
        }
        first = false;
        out.push(b'(');
        out.extend_from_slice(key.as_bytes());
        out.push(b' ');
    };
    if let Some(unum) = gs.unum {
        item(out, "unum");
        write_i64(out, unum);
        out.push(b')');
    }
    if let Some(team) = gs.team {
        item(out, "team");
        out.extend_from_slice(team.name().as_bytes());
        out.push(b')');
    }
    if let Some(sl) = gs.score_left {
        item(out, "sl");
        write_i64(out, sl);
        out.push(b')');
    }
    if let Some(sr) = gs.score_right {
        item(out, "sr");
        write_i64(out, sr);
        out.push(b')');
    }
    if let Some(t) = gs.time {
        item(out, "t");
        write_f2(out, t);
        out.push(b')');
    }
    if let Some(pm) = gs.play_mode {
        item(out, "pm");
        out.extend_from_slice(pm.name().as_bytes());
        out.push(b')');
    }
    out.push(b')');
}
