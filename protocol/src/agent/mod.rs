//! Agent messages on port 3100: [`Perception`]s from the server and [`Command`]s to it.
//!
//! Perceptions are written exactly as SimSpark writes them (2-decimal floats, one space after
//! each name, predicates back to back) and keep their order, so `write(parse(m)) == m` for every
//! message the real server sent. Commands are written in the shortest exact form.

mod canonical;
mod chunk;
mod command;
mod ground_truth;
mod interned;
mod lenient;
mod perception;
mod vision;
mod write;

pub use command::Command;
pub use ground_truth::GroundTruth;
pub use lenient::{Forgiven, Message, Notes, Read};
pub use perception::{
    AgentState, ForceResistance, GameState, Hear, HingeJoint, Percept, Perception, Side, Speaker,
    UniversalJoint, Vector3Sensor,
};
pub use vision::{Polar, Seen, SeenPlayer, Vision};

use crate::sexp::Sexp;

/// Writes a generic expression kept from a message back out.
fn write_sexp(out: &mut Vec<u8>, sexp: &Sexp) {
    out.extend_from_slice(sexp.to_string().as_bytes());
}
