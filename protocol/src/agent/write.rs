//! Writing percepts in SimSpark's exact layout (facts sheet §1.3, §2): `%.2f` floats, one
//! space after each name, sub-lists separated by single spaces.

use crate::number::{write_f2, write_i64};

use super::perception::{GameState, Percept, Speaker, Vector3Sensor};
use super::write_sexp;

fn write_vec(out: &mut String, v: &[f64]) {
    for x in v {
        out.push(' ');
        write_f2(out, *x);
    }
}

fn write_sensor(out: &mut String, tag: &str, key: &str, s: &Vector3Sensor) {
    out.push('(');
    out.push_str(tag);
    out.push_str(" (n ");
    out.push_str(&s.name);
    out.push_str(") (");
    out.push_str(key);
    write_vec(out, &s.value);
    out.push_str("))");
}

/// Appends one percept.
pub(super) fn write_percept(out: &mut String, p: &Percept) {
    match p {
        Percept::Time(t) => {
            out.push_str("(time (now ");
            write_f2(out, *t);
            out.push_str("))");
        }
        Percept::GameState(gs) => write_game_state(out, gs),
        Percept::Hear(h) => {
            out.push_str("(hear ");
            if let Some(team) = &h.team {
                out.push_str(team);
                out.push(' ');
            }
            write_f2(out, h.time);
            out.push(' ');
            match h.speaker {
                Speaker::Myself => out.push_str("self"),
                Speaker::Direction(d) => write_f2(out, d),
            }
            out.push(' ');
            out.push_str(&h.message);
            out.push(')');
        }
        Percept::Gyro(s) => write_sensor(out, "GYR", "rt", s),
        Percept::Accelerometer(s) => write_sensor(out, "ACC", "a", s),
        Percept::HingeJoint(j) => {
            out.push_str("(HJ (n ");
            out.push_str(&j.name);
            out.push_str(") (ax ");
            write_f2(out, j.angle);
            out.push_str("))");
        }
        Percept::UniversalJoint(j) => {
            out.push_str("(UJ (n ");
            out.push_str(&j.name);
            out.push_str(") (ax1 ");
            write_f2(out, j.angle1);
            out.push_str(") (ax2 ");
            write_f2(out, j.angle2);
            out.push_str("))");
        }
        Percept::ForceResistance(f) => {
            out.push_str("(FRP (n ");
            out.push_str(&f.name);
            out.push_str(") (c");
            write_vec(out, &f.point);
            out.push_str(") (f");
            write_vec(out, &f.force);
            out.push_str("))");
        }
        Percept::Vision(v) => v.write(out),
        Percept::AgentState(s) => {
            out.push_str("(AgentState ");
            let mut first = true;
            let mut sep = |out: &mut String| {
                if !first {
                    out.push(' ');
                }
                first = false;
            };
            if let Some(pt) = &s.pan_tilt {
                sep(out);
                out.push_str("(pan_tilt");
                write_vec(out, pt);
                out.push(')');
            }
            if let Some(b) = s.battery {
                sep(out);
                out.push_str("(battery ");
                write_f2(out, b);
                out.push(')');
            }
            if let Some(t) = s.temperature {
                sep(out);
                out.push_str("(temp ");
                write_f2(out, t);
                out.push(')');
            }
            out.push(')');
        }
        Percept::Other(sexp) => write_sexp(out, sexp),
    }
}

fn write_game_state(out: &mut String, gs: &GameState) {
    out.push_str("(GS ");
    let mut first = true;
    let mut item = |out: &mut String, key: &str| {
        if !first {
            out.push(' ');
        }
        first = false;
        out.push('(');
        out.push_str(key);
        out.push(' ');
    };
    if let Some(unum) = gs.unum {
        item(out, "unum");
        write_i64(out, unum);
        out.push(')');
    }
    if let Some(team) = gs.team {
        item(out, "team");
        out.push_str(team.name());
        out.push(')');
    }
    if let Some(sl) = gs.score_left {
        item(out, "sl");
        write_i64(out, sl);
        out.push(')');
    }
    if let Some(sr) = gs.score_right {
        item(out, "sr");
        write_i64(out, sr);
        out.push(')');
    }
    if let Some(t) = gs.time {
        item(out, "t");
        write_f2(out, t);
        out.push(')');
    }
    if let Some(pm) = gs.play_mode {
        item(out, "pm");
        out.push_str(pm.name());
        out.push(')');
    }
    out.push(')');
}
