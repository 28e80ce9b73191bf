//! Writing percepts in SimSpark's exact layout (facts sheet §1.3, §2): `%.2f` floats, one
//! space after each name, sub-lists separated by single spaces.

use crate::number::{Sink, short_f2_then, write_f2, write_f2_then, write_i64};

use super::chunk::{Chunk, name_then};

use super::perception::{GameState, Percept, Speaker, Vector3Sensor};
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
        Percept::Gyro(s) => write_sensor(out, "GYR", "rt", s),
        Percept::Accelerometer(s) => write_sensor(out, "ACC", "a", s),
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
