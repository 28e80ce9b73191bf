//! Writing trainer commands.

use std::fmt::Write as _;

use super::{Selection, Target, TrainerCommand};

/// The one place commands are written.
pub(super) fn command(out: &mut String, command: &TrainerCommand) {
    match command {
        TrainerCommand::KickOff(team) => named_atom(out, "kickOff", team.name()),
        TrainerCommand::PlayMode(mode) => named_atom(out, "playMode", mode.name()),
        TrainerCommand::DropBall => out.push_str("(dropBall)"),
        TrainerCommand::Ball { pos, vel } => {
            out.push_str("(ball");
            if let Some(p) = pos {
                sub_numbers(out, "pos", p);
            }
            if let Some(v) = vel {
                sub_numbers(out, "vel", v);
            }
            out.push(')');
        }
        TrainerCommand::Agent(agent) => {
            out.push_str("(agent");
            target(out, &agent.target);
            if let Some(p) = &agent.pos {
                sub_numbers(out, "pos", p);
            }
            if let Some(m) = &agent.move_to {
                let [x, y, z] = m.pos;
                sub_numbers(out, "move", &[x, y, z, m.rot]);
            }
            if let Some(b) = agent.battery {
                sub_numbers(out, "battery", &[b]);
            }
            if let Some(t) = agent.temperature {
                sub_numbers(out, "temperature", &[t]);
            }
            out.push(')');
        }
        TrainerCommand::Select(selection) => {
            out.push_str("(select");
            match selection {
                Selection::Player { team, unum } => target(out, &Target::player(*team, *unum)),
                Selection::Next => {}
                Selection::Clear => out.push_str(" (unum -1)"),
            }
            out.push(')');
        }
        TrainerCommand::Kill(t) => {
            out.push_str("(kill");
            target(out, t);
            out.push(')');
        }
        TrainerCommand::Repos(t) => {
            out.push_str("(repos");
            target(out, t);
            out.push(')');
        }
        TrainerCommand::Time(t) => {
            out.push_str("(time ");
            number(out, *t);
            out.push(')');
        }
        TrainerCommand::Score { left, right } => {
            out.push_str("(score");
            if let Some(l) = left {
                let _ = write!(out, " (left {l})");
            }
            if let Some(r) = right {
                let _ = write!(out, " (right {r})");
            }
            out.push(')');
        }
        TrainerCommand::RequestFullState => out.push_str("(reqfullstate)"),
        TrainerCommand::KillSim => out.push_str("(killsim)"),
        TrainerCommand::GetAck => out.push_str("(getAck)"),
        TrainerCommand::Ack(id) => named_atom(out, "ack", id),
        TrainerCommand::Init => out.push_str("(init)"),
        TrainerCommand::SetJoints(j) => {
            out.push_str("(setJoints");
            target(out, &j.target);
            for (name, angle) in &j.angles {
                sub_numbers(out, name, &[*angle]);
            }
            if !j.standing {
                out.push_str(" (standing 0)");
            }
            if let Some(q) = &j.torso {
                sub_numbers(out, "torso", q);
            }
            out.push(')');
        }
        TrainerCommand::GroundTruth { target: t, enable } => {
            out.push_str("(groundTruth");
            target(out, t);
            out.push_str(if *enable {
                " (enable 1))"
            } else {
                " (enable 0))"
            });
        }
        TrainerCommand::Unknown(sexp) => {
            let _ = write!(out, "{sexp}");
        }
    }
}

/// Shortest text that reads back to the same `f64` (a trainer wants its positions exact,
/// unlike the server's `%g` output); never uses an exponent, which SimSpark's `atof` would
/// also accept.
fn number(out: &mut String, value: f64) {
    let _ = write!(out, "{value}");
}

fn named_atom(out: &mut String, name: &str, value: &str) {
    out.push('(');
    out.push_str(name);
    out.push(' ');
    out.push_str(value);
    out.push(')');
}

fn sub_numbers(out: &mut String, name: &str, values: &[f64]) {
    out.push_str(" (");
    out.push_str(name);
    for v in values {
        out.push(' ');
        number(out, *v);
    }
    out.push(')');
}

fn target(out: &mut String, target: &Target) {
    if let Some(team) = target.team {
        named_atom_spaced(out, "team", team.name());
    }
    if let Some(unum) = target.unum {
        let _ = write!(out, " (unum {unum})");
    }
}

fn named_atom_spaced(out: &mut String, name: &str, value: &str) {
    out.push(' ');
    named_atom(out, name, value);
}
