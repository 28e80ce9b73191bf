//! Ground truth from a monitor stream: each message taken in as a monitor would (full
//! states, then positional partial updates), giving the players' torsos and the ball.

use spark_protocol::monitor::{GameStateItem, MonitorMessage, NodeKind, SceneState, visit_world};
use spark_protocol::trainer::Team;

/// The mesh SimSpark (and Spark-RS) show the ball with.
const BALL_MESH: &str = "soccerball.obj";

/// What one monitor message shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MonitorSample {
    /// The message's game time, when it carries one.
    pub time: Option<f64>,
    /// Each player's torso centre: team, uniform number, world position.
    pub torsos: Vec<(Team, i64, [f64; 3])>,
    /// The ball's centre.
    pub ball: Option<[f64; 3]>,
}

impl MonitorSample {
    /// The torso of player `unum` of `team`.
    pub fn torso(&self, team: Team, unum: i64) -> Option<[f64; 3]> {
        self.torsos
            .iter()
            .find(|(t, u, _)| *t == team && *u == unum)
            .map(|(_, _, p)| *p)
    }

    /// The first player's torso (the recordings have one robot).
    pub fn first_torso(&self) -> Option<[f64; 3]> {
        self.torsos.first().map(|(_, _, p)| *p)
    }
}

/// What a monitor message turned out to be.
#[derive(Debug, Clone, PartialEq)]
pub enum Taken {
    /// A scene update.
    Sample(MonitorSample),
    /// Spark-RS's answer to `(ack ID)`.
    Ack(String),
}

/// Takes in a monitor stream message by message.
#[derive(Debug, Default)]
pub struct MonitorReader {
    state: SceneState,
}

impl MonitorReader {
    /// A reader that has seen nothing.
    pub fn new() -> MonitorReader {
        MonitorReader::default()
    }

    /// Takes in the next message.
    pub fn take(&mut self, text: &[u8]) -> Result<Taken, String> {
        let message = MonitorMessage::parse_bytes(text).map_err(|e| e.to_string())?;
        if let Some(id) = message.ack_id() {
            return Ok(Taken::Ack(id.to_owned()));
        }
        let time = message.game_state.iter().find_map(|g| match g {
            GameStateItem::Time(t) => Some(*t),
            _ => None,
        });
        self.state.update(message).map_err(|e| e.to_string())?;
        let torsos = self
            .state
            .torsos()
            .into_iter()
            .map(|(r, p)| (r.team, r.unum, p))
            .collect();
        Ok(Taken::Sample(MonitorSample {
            time,
            torsos,
            ball: self.ball(),
        }))
    }

    fn ball(&self) -> Option<[f64; 3]> {
        let mut ball = None;
        visit_world(
            self.state.scene.as_deref().unwrap_or(&[]),
            |_, node, world| {
                if ball.is_none()
                    && let NodeKind::StaticMesh(m) = &node.kind
                    && m.mesh.load.name().ends_with(BALL_MESH)
                {
                    ball = Some(world.position());
                }
            },
        );
        ball
    }
}
