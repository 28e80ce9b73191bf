//! The monitor stream (port 3200, §6.1): what SimSpark sends to monitors and writes to its
//! log, as a typed model that parses and writes byte for byte.
//!
//! A message is three lists with nothing between them:
//!
//! ```text
//! ((FieldLength 30)...(time 0)(play_mode 0))(RSG 0 1)((nd TRF (SLT ...)(nd Light ...))...)
//! ```
//!
//! the game-state predicates ([`GameStateItem`]), a header saying whether the scene is a full
//! state (`RSG`, [`Node`]s) or a partial update (`RDS`, [`PartialNode`]s), and the scene.
//! [`MonitorMessage::write`] reproduces SimSpark's output exactly (checked against recorded
//! transcripts), including its irregular spacing and `%g` numbers.
//!
//! Partial updates are positional; [`SceneState`] applies them to the last full state the
//! way RoboViz does and computes world transforms. [`log`] reads and writes SimSpark's
//! one-message-per-line log files.
//!
//! Parsing takes the text through the borrowed [`Document`] tape once and builds the owned
//! model; nesting, and so the recursion here, is bounded by [`crate::sexp::MAX_DEPTH`].

mod game_state;
pub mod log;
mod matrix;
mod node;
mod partial;
mod state;
pub(crate) mod util;

#[cfg(test)]
mod tests;

pub use game_state::{FieldParam, Foul, FoulType, GameStateItem};
pub use matrix::Matrix4;
pub use node::{Light, Mesh, MeshLoad, Node, NodeKind, Shape, StaticMesh};
pub use partial::{PartialKind, PartialNode};
pub use state::{ApplyError, GameState, Robot, SceneState, find_robots, visit_world};

use crate::error::{ErrorKind, ParseError};
use crate::sexp::{Document, Expr};

use util::integer;

/// Head of the acknowledgement predicate `(ack ID)` ([`MonitorMessage::ack`]).
pub const ACK: &str = "ack";

/// The scene part of a message.
#[derive(Debug, Clone, PartialEq)]
pub enum Scene {
    /// `(RSG 0 1)`: the whole scene graph.
    Full(Vec<Node>),
    /// `(RDS 0 1)`: changes since the last full state, by position.
    Partial(Vec<PartialNode>),
}

/// One monitor message (one frame on port 3200, one line of a log file).
#[derive(Debug, Clone, PartialEq)]
pub struct MonitorMessage {
    /// The game-state predicates, in the order they were sent.
    pub game_state: Vec<GameStateItem>,
    /// The scene, full or partial.
    pub scene: Scene,
}

impl MonitorMessage {
    /// Parses a message (the payload of a frame, without the length prefix).
    pub fn parse(text: &str) -> Result<MonitorMessage, ParseError> {
        let doc = Document::parse(text)?;
        Self::from_document(&doc)
    }

    /// Parses a message from bytes (non-UTF-8 input is an error at the first bad byte).
    pub fn parse_bytes(bytes: &[u8]) -> Result<MonitorMessage, ParseError> {
        let doc = Document::parse_bytes(bytes)?;
        Self::from_document(&doc)
    }

    /// Reads a message from an already parsed document.
    pub fn from_document(doc: &Document<'_>) -> Result<MonitorMessage, ParseError> {
        let mut roots = doc.roots();
        let end = doc.source().len();
        let missing = |what| ParseError::new(end, ErrorKind::Missing(what));
        let custom = roots.next().ok_or_else(|| missing("game-state list"))?;
        let game_state = game_state::parse_list(custom)?;
        let header = roots.next().ok_or_else(|| missing("scene header"))?;
        let full = parse_header(header)?;
        let list = roots.next().ok_or_else(|| missing("scene list"))?;
        let scene = if full {
            Scene::Full(node::parse_scene(list)?)
        } else {
            Scene::Partial(partial::parse_scene(list)?)
        };
        crate::decode::finish(&mut roots, "end of message")?;
        Ok(MonitorMessage { game_state, scene })
    }

    /// Whether the scene is a full state.
    pub fn is_full(&self) -> bool {
        matches!(self.scene, Scene::Full(_))
    }

    /// Appends the message in SimSpark's exact layout.
    pub fn write(&self, out: &mut String) {
        game_state::write_list(out, &self.game_state);
        match &self.scene {
            Scene::Full(nodes) => {
                out.push_str("(RSG 0 1)");
                node::write_scene(out, nodes);
            }
            Scene::Partial(nodes) => {
                out.push_str("(RDS 0 1)");
                partial::write_scene(out, nodes);
            }
        }
    }

    /// Spark-RS's answer to a trainer's `(ack ID)` ([`crate::trainer::TrainerCommand::Ack`]):
    /// `((ack ID))(RDS 0 1)()`, a partial update with no nodes whose only game-state predicate
    /// is `(ack ID)`. A monitor that does not know it sees nothing change (RoboViz skips
    /// game-state predicates it does not know and applies an empty partial update as no
    /// change; [`SceneState::update`] does the same once it has a full state), and only a
    /// client that sent `(ack ID)` is ever sent one.
    pub fn ack(id: &str) -> MonitorMessage {
        MonitorMessage {
            game_state: vec![GameStateItem::Other(crate::sexp::Sexp::List(vec![
                crate::sexp::Sexp::Atom(ACK.to_owned()),
                crate::sexp::Sexp::Atom(id.to_owned()),
            ]))],
            scene: Scene::Partial(Vec::new()),
        }
    }

    /// The `ID` when this message is an acknowledgement ([`MonitorMessage::ack`]).
    pub fn ack_id(&self) -> Option<&str> {
        use crate::sexp::Sexp;
        if !matches!(&self.scene, Scene::Partial(nodes) if nodes.is_empty()) {
            return None;
        }
        self.game_state.iter().find_map(|item| match item {
            GameStateItem::Other(Sexp::List(items)) => match items.as_slice() {
                [Sexp::Atom(head), Sexp::Atom(id)] if head == ACK => Some(id.as_str()),
                _ => None,
            },
            _ => None,
        })
    }

    /// The message as a new string (prefer [`MonitorMessage::write`] into a reused buffer).
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        self.write(&mut out);
        out
    }
}

/// `(RSG 0 1)` → full, `(RDS 0 1)` → partial. Version `0 1` is the only one SimSpark has
/// ever sent; another version is refused rather than misread.
fn parse_header(e: Expr<'_, '_>) -> Result<bool, ParseError> {
    let full = match e.head() {
        Some("RSG") => true,
        Some("RDS") => false,
        _ => return Err(e.expected("(RSG 0 1) or (RDS 0 1)")),
    };
    let mut args = e.args();
    for expected in [0, 1] {
        let v = crate::decode::next(&mut args, e, "scene version")?;
        if integer(v, "scene version")? != expected {
            return Err(v.expected("scene version 0 1"));
        }
    }
    crate::decode::finish(&mut args, "end of list")?;
    Ok(full)
}
