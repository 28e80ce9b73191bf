//! Per-monitor delta state: what each monitor was last sent, so its partial updates stay
//! right whatever it missed (SimSpark shares one cache between all consumers, §10 item 26).

use spark_protocol::monitor::{
    Matrix4, MonitorMessage, Node, NodeKind, PartialKind, PartialNode, Scene,
};

use super::game::GameView;

/// An element must change by more than this for a transform to be sent again (§6.1).
pub const SLT_EPSILON: f64 = 0.005;

/// Whether `now` differs from `sent` enough to be sent.
pub fn moved(sent: &Matrix4, now: &Matrix4) -> bool {
    sent.0
        .iter()
        .zip(&now.0)
        .any(|(a, b)| (a - b).abs() > SLT_EPSILON)
}

/// The current scene, shared by every monitor for one update.
#[derive(Debug)]
pub struct Frame<'a> {
    /// Changes whenever the tree's shape changes (robots added, removed, inited).
    pub structure: u64,
    /// The game state.
    pub game: &'a GameView,
    /// The whole scene with current transforms.
    pub scene: &'a [Node],
}

/// What one monitor has been sent.
#[derive(Debug, Clone, Default)]
pub struct MonitorStream {
    /// Structure version of the last full state it was sent; `None` before the first.
    structure: Option<u64>,
    /// Transforms it has, in depth-first order of the scene's transform nodes.
    sent: Vec<Matrix4>,
    /// Game state it has.
    game: Option<GameView>,
    /// `(reqfullstate)` arrived.
    want_full: bool,
}

/// A message built for a monitor, and the state the monitor has once it is delivered.
#[derive(Debug)]
pub struct Pending {
    /// The message.
    pub message: MonitorMessage,
    structure: u64,
    sent: Vec<Matrix4>,
    game: GameView,
}

impl MonitorStream {
    /// A monitor that has been sent nothing (its first message is a full state).
    pub fn new() -> MonitorStream {
        MonitorStream::default()
    }

    /// The next message is a full state.
    pub fn request_full(&mut self) {
        self.want_full = true;
    }

    /// Whether this update must be a full state for this monitor: it has none of the
    /// current structure, or asked for one.
    pub fn wants_full(&self, frame: &Frame<'_>) -> bool {
        self.want_full || self.game.is_none() || self.structure != Some(frame.structure)
    }

    /// The full state of `frame`: the same for every monitor, so one update formats it once.
    pub fn full_message(frame: &Frame<'_>) -> MonitorMessage {
        MonitorMessage {
            game_state: frame.game.full_items(),
            scene: Scene::Full(frame.scene.to_vec()),
        }
    }

    /// The monitor got the full state of `frame` (see [`MonitorStream::full_message`]).
    pub fn full_delivered(&mut self, frame: &Frame<'_>) {
        let mut sent = Vec::new();
        collect_transforms(frame.scene, &mut sent);
        self.want_full = false;
        self.structure = Some(frame.structure);
        self.sent = sent;
        self.game = Some(frame.game.clone());
    }

    /// The message for this update: a full state if [`MonitorStream::wants_full`], else a
    /// partial update against what the monitor was last sent. Nothing changes until
    /// [`MonitorStream::delivered`], so a dropped message leaves the deltas right for the
    /// next one.
    pub fn next(&self, frame: &Frame<'_>) -> Pending {
        match self.game.as_ref() {
            Some(last) if !self.wants_full(frame) => {
                let mut sent = Vec::with_capacity(self.sent.len());
                let mut cursor = 0;
                let scene = partial_level(frame.scene, &self.sent, &mut cursor, &mut sent);
                Pending {
                    message: MonitorMessage {
                        game_state: frame.game.partial_items(last),
                        scene: Scene::Partial(scene),
                    },
                    structure: frame.structure,
                    sent,
                    game: frame.game.clone(),
                }
            }
            _ => {
                let mut sent = Vec::new();
                collect_transforms(frame.scene, &mut sent);
                Pending {
                    message: Self::full_message(frame),
                    structure: frame.structure,
                    sent,
                    game: frame.game.clone(),
                }
            }
        }
    }

    /// The monitor got `pending`.
    pub fn delivered(&mut self, pending: Pending) {
        if pending.message.is_full() {
            self.want_full = false;
        }
        self.structure = Some(pending.structure);
        self.sent = pending.sent;
        self.game = Some(pending.game);
    }
}

/// Every transform of a tree, depth first.
fn collect_transforms(nodes: &[Node], out: &mut Vec<Matrix4>) {
    for n in nodes {
        if let NodeKind::Transform(m) = &n.kind {
            out.push(*m);
        }
        collect_transforms(&n.children, out);
    }
}

/// The partial form of `nodes`: a transform carries its `SLT` if it moved by more than
/// [`SLT_EPSILON`] since the monitor's copy `sent[cursor]`; `next` gets what the monitor
/// has afterwards.
fn partial_level(
    nodes: &[Node],
    sent: &[Matrix4],
    cursor: &mut usize,
    next: &mut Vec<Matrix4>,
) -> Vec<PartialNode> {
    nodes
        .iter()
        .map(|n| {
            let kind = match &n.kind {
                NodeKind::Transform(now) => {
                    let had = sent.get(*cursor);
                    *cursor += 1;
                    match had {
                        Some(had) if !moved(had, now) => {
                            next.push(*had);
                            PartialKind::Transform(None)
                        }
                        _ => {
                            next.push(*now);
                            PartialKind::Transform(Some(*now))
                        }
                    }
                }
                NodeKind::StaticMesh(_) => PartialKind::StaticMesh { visible: None },
                NodeKind::Shape(_) => PartialKind::Shape { visible: None },
                _ => PartialKind::Transform(None),
            };
            PartialNode {
                kind,
                children: partial_level(&n.children, sent, cursor, next),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use spark_protocol::PlayMode;
    use spark_protocol::monitor::SceneState;

    use super::*;

    fn game(time: f64) -> GameView {
        GameView {
            time,
            team_left: Some("A".into()),
            team_right: None,
            half: 1,
            score_left: 0,
            score_right: 0,
            play_mode: PlayMode::BeforeKickOff,
            ..GameView::default()
        }
    }

    fn scene(x: f64) -> Vec<Node> {
        let mut top = Node::new(NodeKind::Transform(Matrix4::translation(x, 0.0, 0.0)));
        top.children
            .push(Node::new(NodeKind::Transform(Matrix4::translation(
                0.0, x, 0.0,
            ))));
        vec![top]
    }

    fn roundtrip(p: &Pending, state: &mut SceneState) {
        let text = p.message.to_text();
        state
            .update(MonitorMessage::parse(&text).expect("parses"))
            .expect("applies");
    }

    #[test]
    fn deltas_follow_the_threshold_and_survive_drops() {
        let mut m = MonitorStream::new();
        let mut client = SceneState::new();
        let g = game(0.0);
        let s = scene(1.0);
        let first = m.next(&Frame {
            structure: 1,
            game: &g,
            scene: &s,
        });
        assert!(first.message.is_full());
        roundtrip(&first, &mut client);
        m.delivered(first);

        // 0.004 is not more than 0.005: nothing sent.
        let s = scene(1.004);
        let p = m.next(&Frame {
            structure: 1,
            game: &g,
            scene: &s,
        });
        assert_eq!(p.message.to_text(), "((time 0))(RDS 0 1)((nd(nd)))");
        m.delivered(p);
        // 1.006 is 0.006 from what the monitor has (1.0), not from the last frame.
        let s = scene(1.006);
        let p = m.next(&Frame {
            structure: 1,
            game: &g,
            scene: &s,
        });
        assert!(
            p.message
                .to_text()
                .contains("(SLT 1 0 0 0 0 1 0 0 0 0 1 0 1.006 0 0 1)")
        );
        // Dropped: not delivered. The next one is still relative to 1.0.
        drop(p);
        let s = scene(1.008);
        let p = m.next(&Frame {
            structure: 1,
            game: &g,
            scene: &s,
        });
        assert!(p.message.to_text().contains("1.008 0 0 1)"));
        roundtrip(&p, &mut client);
        m.delivered(p);
        let node = &client.scene.as_ref().expect("scene")[0];
        assert_eq!(node.transform().map(|t| t.0[12]), Some(1.008));

        // A new structure or a request gives a full state.
        let p = m.next(&Frame {
            structure: 2,
            game: &g,
            scene: &s,
        });
        assert!(p.message.is_full());
        m.delivered(p);
        m.request_full();
        let p = m.next(&Frame {
            structure: 2,
            game: &g,
            scene: &s,
        });
        assert!(p.message.is_full());
        m.delivered(p);
        assert!(
            !m.next(&Frame {
                structure: 2,
                game: &g,
                scene: &s
            })
            .message
            .is_full()
        );
    }

    #[test]
    fn a_shared_full_state_leaves_each_monitor_where_its_own_would() {
        let g = game(0.0);
        let s = scene(1.0);
        let frame = Frame {
            structure: 1,
            game: &g,
            scene: &s,
        };
        let (mut own, mut shared) = (MonitorStream::new(), MonitorStream::new());
        assert!(own.wants_full(&frame) && shared.wants_full(&frame));
        let p = own.next(&frame);
        assert_eq!(p.message, MonitorStream::full_message(&frame));
        own.delivered(p);
        shared.full_delivered(&frame);
        assert!(!shared.wants_full(&frame));
        let s2 = scene(1.5);
        let next = Frame {
            structure: 1,
            game: &g,
            scene: &s2,
        };
        assert_eq!(own.next(&next).message, shared.next(&next).message);
        shared.request_full();
        assert!(shared.wants_full(&next));
    }

    #[test]
    fn game_predicates_are_sent_on_change() {
        let a = game(1.0);
        let mut b = game(1.04);
        b.team_right = Some("B".into());
        b.play_mode = PlayMode::PlayOn;
        let mut text = String::new();
        spark_protocol::monitor::MonitorMessage {
            game_state: b.partial_items(&a),
            scene: Scene::Partial(Vec::new()),
        }
        .write(&mut text);
        assert_eq!(text, "((time 1.04)(team_right B)(play_mode 3))(RDS 0 1)()");
        assert!(moved(
            &Matrix4::IDENTITY,
            &Matrix4::translation(0.0051, 0.0, 0.0)
        ));
        assert!(!moved(
            &Matrix4::IDENTITY,
            &Matrix4::translation(0.005, 0.0, 0.0)
        ));
    }
}
