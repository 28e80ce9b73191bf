//! Keeping the current scene: partial updates applied positionally onto the last full state,
//! as RoboViz and SimSpark's own log player do, plus the world-transform and player
//! helpers a monitor needs.

use crate::trainer::Team;

use super::game_state::{FieldParam, Foul, GameStateItem};
use super::matrix::Matrix4;
use super::node::{Node, NodeKind};
use super::partial::{PartialKind, PartialNode};
use super::{MonitorMessage, Scene};

/// Why a partial update does not fit the last full state.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ApplyError {
    /// A partial update came before any full state.
    #[error("partial update before any full state")]
    NoFullState,
    /// The partial tree does not have the full tree's shape or kinds. `path` is the index of
    /// the node at each level, from the scene list down.
    #[error("partial update does not match the full state at {path:?}: {reason}")]
    Mismatch {
        /// Child indices from the top of the scene to the offending node.
        path: Vec<usize>,
        /// What does not match.
        reason: &'static str,
    },
}

/// Applies a partial update to a full scene, node by node by position.
///
/// The whole update is checked first, so on error the scene is left untouched.
pub fn apply_partial(full: &mut [Node], partial: &[PartialNode]) -> Result<(), ApplyError> {
    let mut path = Vec::new();
    check_level(full, partial, &mut path)?;
    apply_level(full, partial);
    Ok(())
}

fn check_level(
    full: &[Node],
    partial: &[PartialNode],
    path: &mut Vec<usize>,
) -> Result<(), ApplyError> {
    if full.len() != partial.len() {
        return Err(ApplyError::Mismatch {
            path: path.clone(),
            reason: "different number of child nodes",
        });
    }
    for (i, (f, p)) in full.iter().zip(partial).enumerate() {
        path.push(i);
        let fits = match (&p.kind, &f.kind) {
            (PartialKind::Transform(Some(_)), NodeKind::Transform(_)) => true,
            (PartialKind::Transform(Some(_)), _) => false,
            // A bare `(nd ...)` is how transforms and lights say "unchanged".
            (PartialKind::Transform(None), NodeKind::Transform(_) | NodeKind::Light(_)) => true,
            (PartialKind::StaticMesh { .. }, NodeKind::StaticMesh(_)) => true,
            (PartialKind::Shape { .. }, NodeKind::Shape(_)) => true,
            (PartialKind::Other(_), NodeKind::Other(_)) => true,
            (PartialKind::Transform(None), NodeKind::Other(_)) => true,
            _ => false,
        };
        if !fits {
            return Err(ApplyError::Mismatch {
                path: path.clone(),
                reason: "node kinds differ",
            });
        }
        check_level(&f.children, &p.children, path)?;
        path.pop();
    }
    Ok(())
}

fn apply_level(full: &mut [Node], partial: &[PartialNode]) {
    for (f, p) in full.iter_mut().zip(partial) {
        match (&p.kind, &mut f.kind) {
            (PartialKind::Transform(Some(m)), NodeKind::Transform(local)) => *local = *m,
            (PartialKind::StaticMesh { visible: Some(v) }, NodeKind::StaticMesh(mesh)) => {
                mesh.mesh.visible = *v;
            }
            (PartialKind::Shape { visible: Some(v) }, NodeKind::Shape(shape)) => {
                shape.mesh.visible = *v;
            }
            _ => {}
        }
        apply_level(&mut f.children, &p.children);
    }
}

/// Calls `f` for every node, depth first, with its index path from the scene list, the node,
/// and its world transform (the product of every transform from the top down to and
/// including it; a non-transform node has its parent's).
pub fn visit_world(nodes: &[Node], mut f: impl FnMut(&[usize], &Node, &Matrix4)) {
    let mut path = Vec::new();
    visit_level(nodes, &Matrix4::IDENTITY, &mut path, &mut f);
}

fn visit_level(
    nodes: &[Node],
    parent: &Matrix4,
    path: &mut Vec<usize>,
    f: &mut impl FnMut(&[usize], &Node, &Matrix4),
) {
    for (i, node) in nodes.iter().enumerate() {
        path.push(i);
        let world = match &node.kind {
            NodeKind::Transform(local) => *parent * *local,
            _ => *parent,
        };
        f(path, node, &world);
        visit_level(&node.children, &world, path, f);
        path.pop();
    }
}

/// A player found in a scene the way RoboViz finds them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Robot {
    /// Index of the robot's top-level node in the scene list.
    pub index: usize,
    /// Its team, from `matLeft` / `matRight`.
    pub team: Team,
    /// Its uniform number, from `matNum<N>`.
    pub unum: i64,
}

/// Finds the players: a mesh whose materials include `matNum<N>` and `matLeft` or
/// `matRight` marks the top-level node it is under as a robot (RoboViz's rule; §6.1). Each
/// top-level node counts once, by the first such mesh in depth-first order.
pub fn find_robots(nodes: &[Node]) -> Vec<Robot> {
    let mut robots = Vec::new();
    for (index, top) in nodes.iter().enumerate() {
        if let Some((team, unum)) = first_marked(top) {
            robots.push(Robot { index, team, unum });
        }
    }
    robots
}

fn first_marked(node: &Node) -> Option<(Team, i64)> {
    let mut team = None;
    let mut unum = None;
    for m in node.materials() {
        match m {
            "matLeft" => team = Some(Team::Left),
            "matRight" => team = Some(Team::Right),
            _ => {
                if let Some(n) = m.strip_prefix("matNum").and_then(crate::number::parse_i64) {
                    unum = Some(n);
                }
            }
        }
    }
    if let (Some(team), Some(unum)) = (team, unum) {
        return Some((team, unum));
    }
    node.children.iter().find_map(first_marked)
}

/// The game state as known so far, accumulated from messages (partial updates only carry
/// what changed).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GameState {
    /// Soccer parameters, in [`FieldParam::ALL`] order; `None` until a full state gives them.
    pub params: [Option<f64>; 17],
    /// Names of the play-mode codes.
    pub play_modes: Vec<String>,
    /// Game time.
    pub time: Option<f64>,
    /// Left team's name.
    pub team_left: Option<String>,
    /// Right team's name.
    pub team_right: Option<String>,
    /// Half (1 or 2).
    pub half: Option<i64>,
    /// Left score.
    pub score_left: Option<i64>,
    /// Right score.
    pub score_right: Option<i64>,
    /// Play-mode code.
    pub play_mode: Option<i64>,
    /// Pass-mode score wait for the left team, present only while active (so only as long as
    /// the last message carried it).
    pub pass_mode_score_wait_left: Option<f64>,
    /// Same for the right team.
    pub pass_mode_score_wait_right: Option<f64>,
    /// Fouls seen, one per index (SimSpark repeats a record while the foul is held).
    pub fouls: Vec<Foul>,
}

impl GameState {
    /// The value of a soccer parameter, once known.
    pub fn param(&self, param: FieldParam) -> Option<f64> {
        let i = FieldParam::ALL.iter().position(|p| *p == param)?;
        self.params.get(i).copied().flatten()
    }

    /// Every predicate known, in the order of a full state: the parameters, the play-mode
    /// names, time, team names, half, scores, play mode, and the pass-mode waits while
    /// active. Fouls are events and are left out. Writing a scene's full state from this
    /// after a seek gives a monitor what it would have accumulated from the stream.
    pub fn full_items(&self) -> Vec<GameStateItem> {
        let mut items: Vec<GameStateItem> = FieldParam::ALL
            .iter()
            .zip(&self.params)
            .filter_map(|(p, v)| v.map(|v| GameStateItem::Param(*p, v)))
            .collect();
        if !self.play_modes.is_empty() {
            items.push(GameStateItem::PlayModes(self.play_modes.clone()));
        }
        items.extend(self.time.map(GameStateItem::Time));
        items.extend(self.team_left.clone().map(GameStateItem::TeamLeft));
        items.extend(self.team_right.clone().map(GameStateItem::TeamRight));
        items.extend(self.half.map(GameStateItem::Half));
        items.extend(self.score_left.map(GameStateItem::ScoreLeft));
        items.extend(self.score_right.map(GameStateItem::ScoreRight));
        items.extend(self.play_mode.map(GameStateItem::PlayMode));
        items.extend(
            self.pass_mode_score_wait_left
                .map(GameStateItem::PassModeScoreWaitLeft),
        );
        items.extend(
            self.pass_mode_score_wait_right
                .map(GameStateItem::PassModeScoreWaitRight),
        );
        items
    }

    /// Takes in one message's game-state predicates.
    pub fn update(&mut self, items: &[GameStateItem]) {
        self.pass_mode_score_wait_left = None;
        self.pass_mode_score_wait_right = None;
        for item in items {
            match item {
                GameStateItem::Param(param, v) => {
                    let i = FieldParam::ALL.iter().position(|p| p == param);
                    if let Some(slot) = i.and_then(|i| self.params.get_mut(i)) {
                        *slot = Some(*v);
                    }
                }
                GameStateItem::PlayModes(names) => self.play_modes.clone_from(names),
                GameStateItem::Time(t) => self.time = Some(*t),
                GameStateItem::TeamLeft(n) => self.team_left = Some(n.clone()),
                GameStateItem::TeamRight(n) => self.team_right = Some(n.clone()),
                GameStateItem::Half(h) => self.half = Some(*h),
                GameStateItem::ScoreLeft(s) => self.score_left = Some(*s),
                GameStateItem::ScoreRight(s) => self.score_right = Some(*s),
                GameStateItem::PlayMode(c) => self.play_mode = Some(*c),
                GameStateItem::PassModeScoreWaitLeft(s) => {
                    self.pass_mode_score_wait_left = Some(*s);
                }
                GameStateItem::PassModeScoreWaitRight(s) => {
                    self.pass_mode_score_wait_right = Some(*s);
                }
                GameStateItem::Foul(foul) => match self.fouls.last_mut() {
                    Some(last) if last.index == foul.index => *last = *foul,
                    _ => self.fouls.push(*foul),
                },
                GameStateItem::Other(_) => {}
            }
        }
    }
}

/// What a monitor knows after a sequence of messages: the game state and the current full
/// scene.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SceneState {
    /// Accumulated game state.
    pub game: GameState,
    /// The current scene (the last full state with every later partial update applied);
    /// `None` before the first full state.
    pub scene: Option<Vec<Node>>,
}

impl SceneState {
    /// An empty state, waiting for a full state.
    pub fn new() -> SceneState {
        SceneState::default()
    }

    /// Takes in the next message. A partial update that does not fit leaves the scene as it
    /// was (the game state is still updated) and returns the error. After a full state, a
    /// partial update with no nodes at all changes nothing, the game state included
    /// (Spark-RS's acknowledgement, [`MonitorMessage::ack`]; a scene is never empty, so it
    /// cannot be a real update).
    pub fn update(&mut self, message: MonitorMessage) -> Result<(), ApplyError> {
        if self.scene.is_some()
            && matches!(&message.scene, Scene::Partial(nodes) if nodes.is_empty())
        {
            return Ok(());
        }
        self.game.update(&message.game_state);
        match message.scene {
            Scene::Full(nodes) => {
                self.scene = Some(nodes);
                Ok(())
            }
            Scene::Partial(partial) => match &mut self.scene {
                Some(full) => apply_partial(full, &partial),
                None => Err(ApplyError::NoFullState),
            },
        }
    }

    /// The current moment as one full-state message (game state from
    /// [`GameState::full_items`]); `None` before the first full state.
    pub fn full_message(&self) -> Option<MonitorMessage> {
        Some(MonitorMessage {
            game_state: self.game.full_items(),
            scene: Scene::Full(self.scene.clone()?),
        })
    }

    /// Each player with its torso's world position: the first transform under its top-level
    /// node (SimSpark's robot layout: the container, then the torso body).
    pub fn torsos(&self) -> Vec<(Robot, [f64; 3])> {
        let scene = self.scene.as_deref().unwrap_or(&[]);
        self.robots()
            .into_iter()
            .filter_map(|r| {
                let top = scene.get(r.index)?;
                let torso = top.children.first()?.transform()?;
                Some((r, (*top.transform()? * *torso).position()))
            })
            .collect()
    }

    /// The players in the current scene ([`find_robots`]).
    pub fn robots(&self) -> Vec<Robot> {
        self.scene.as_deref().map(find_robots).unwrap_or_default()
    }
}
