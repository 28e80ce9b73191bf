//! The monitor stream against messages recorded from rcssserver3d 0.7.3: every message parses
//! and writes back byte for byte, and the parsed model says what the scene really holds.

use std::path::PathBuf;

use spark_protocol::PlayMode;
use spark_protocol::monitor::{
    FieldParam, GameStateItem, MeshLoad, MonitorMessage, NodeKind, PartialKind, PartialNode, Scene,
    SceneState, find_robots, log, visit_world,
};
use spark_protocol::trainer::Team;

fn transcript_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/reference/transcripts")
}

/// The `M` lines of a transcript, in order.
fn messages(name: &str) -> Vec<String> {
    let path = transcript_dir().join(name);
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .filter_map(|l| l.split_once('\t'))
        .filter(|(kind, _)| *kind == "M")
        .map(|(_, m)| m.to_owned())
        .collect()
}

const TRANSCRIPTS: [&str; 3] = [
    "monitor_first3_1ag_rt.txt",
    "monitor_first3_1ag_sync.txt",
    "monitor_first3_22ag_rt.txt",
];

fn first_difference(a: &str, b: &str) -> String {
    let i = a
        .bytes()
        .zip(b.bytes())
        .position(|(x, y)| x != y)
        .unwrap_or(a.len().min(b.len()));
    let from = i.saturating_sub(60);
    format!(
        "at byte {i}:\n  recorded: {}\n  written:  {}",
        a.get(from..(i + 60).min(a.len())).unwrap_or(""),
        b.get(from..(i + 60).min(b.len())).unwrap_or("")
    )
}

/// How many nodes fell back to the generic form (none should, or the round trip proves
/// little).
fn generic_nodes(m: &MonitorMessage) -> usize {
    fn partial(nodes: &[PartialNode]) -> usize {
        nodes
            .iter()
            .map(|n| usize::from(matches!(n.kind, PartialKind::Other(_))) + partial(&n.children))
            .sum()
    }
    match &m.scene {
        Scene::Full(nodes) => {
            let mut count = 0;
            visit_world(nodes, |_, n, _| {
                count += usize::from(matches!(n.kind, NodeKind::Other(_)))
            });
            count
        }
        Scene::Partial(nodes) => partial(nodes),
    }
}

#[test]
fn every_recorded_message_round_trips_byte_for_byte() {
    let mut out = String::new();
    let mut count = 0;
    for name in TRANSCRIPTS {
        let recorded = messages(name);
        assert_eq!(recorded.len(), 3, "{name}");
        for (i, m) in recorded.iter().enumerate() {
            let parsed = MonitorMessage::parse(m).unwrap_or_else(|e| panic!("{name} #{i}: {e}"));
            assert_eq!(
                parsed.is_full(),
                i == 0,
                "{name} #{i}: first is full, then partial"
            );
            assert_eq!(
                generic_nodes(&parsed),
                0,
                "{name} #{i}: every node is typed"
            );
            out.clear();
            parsed.write(&mut out);
            assert!(out == *m, "{name} #{i}: {}", first_difference(m, &out));
            count += 1;
        }
    }
    assert_eq!(count, 9);
}

#[test]
fn full_state_game_predicates() {
    let m = MonitorMessage::parse(&messages("monitor_first3_22ag_rt.txt")[0]).unwrap();
    let gs = &m.game_state;
    assert_eq!(
        gs[0],
        GameStateItem::Param(FieldParam::FieldLength, 30.0),
        "parameters come first, in order"
    );
    for (item, param) in gs.iter().zip(FieldParam::ALL) {
        assert!(matches!(item, GameStateItem::Param(p, _) if *p == param));
    }
    assert!(gs.contains(&GameStateItem::Param(FieldParam::BallRadius, 0.042)));
    assert_eq!(gs[17], GameStateItem::standard_play_modes());
    assert!(gs.contains(&GameStateItem::TeamLeft("RefA".into())));
    assert!(gs.contains(&GameStateItem::TeamRight("RefB".into())));
    let mode = gs.iter().find_map(GameStateItem::play_mode);
    assert_eq!(mode, Some(PlayMode::BeforeKickOff));

    // The single-agent game has no right team yet.
    let one = MonitorMessage::parse(&messages("monitor_first3_1ag_rt.txt")[0]).unwrap();
    assert!(
        !one.game_state
            .iter()
            .any(|i| matches!(i, GameStateItem::TeamRight(_)))
    );
}

#[test]
fn twenty_two_robots_identified_the_roboviz_way() {
    let m = MonitorMessage::parse(&messages("monitor_first3_22ag_rt.txt")[0]).unwrap();
    let Scene::Full(nodes) = &m.scene else {
        panic!("first message is a full state")
    };
    let robots = find_robots(nodes);
    assert_eq!(robots.len(), 22);
    for team in [Team::Left, Team::Right] {
        let mut unums: Vec<i64> = robots
            .iter()
            .filter(|r| r.team == team)
            .map(|r| r.unum)
            .collect();
        unums.sort_unstable();
        assert_eq!(unums, (1..=11).collect::<Vec<_>>(), "{team:?}");
    }
    // Each robot's top-level node is distinct.
    let mut indices: Vec<usize> = robots.iter().map(|r| r.index).collect();
    indices.dedup();
    assert_eq!(indices.len(), 22);

    let one = MonitorMessage::parse(&messages("monitor_first3_1ag_rt.txt")[0]).unwrap();
    let Scene::Full(nodes) = &one.scene else {
        panic!()
    };
    let robots = find_robots(nodes);
    assert_eq!(robots.len(), 1);
    assert_eq!((robots[0].team, robots[0].unum), (Team::Left, 1));
}

#[test]
fn scene_contents_and_world_transforms() {
    let m = MonitorMessage::parse(&messages("monitor_first3_1ag_rt.txt")[0]).unwrap();
    let Scene::Full(nodes) = &m.scene else {
        panic!()
    };
    // Two lights under transforms at the top.
    assert!(matches!(nodes[0].children[0].kind, NodeKind::Light(_)));
    let NodeKind::Transform(light_pos) = nodes[0].kind else {
        panic!()
    };
    assert_eq!(light_pos.position(), [-10.0, 10.0, 10.0]);
    // Byte-exact numbers survive: -8.74228e-08 and -0 in the field's matrix.
    let NodeKind::Transform(field) = nodes[2].kind else {
        panic!()
    };
    assert_eq!(field.0[1], -8.74228e-08);
    assert!(field.0[11] == 0.0 && field.0[11].is_sign_negative());

    let mut ball = None;
    let mut shapes = 0;
    visit_world(nodes, |_, node, world| {
        if let NodeKind::StaticMesh(mesh) = &node.kind {
            if mesh.mesh.load.name() == "models/soccerball.obj" {
                ball = Some(world.position());
            }
        }
        if let NodeKind::Shape(shape) = &node.kind {
            shapes += 1;
            if let MeshLoad::Capsule { radius, length } = shape.mesh.load {
                assert_eq!((radius, length), (0.015, 0.08));
            }
        }
    });
    assert_eq!(ball, Some([0.0, 0.0, 0.0417605]));
    assert!(shapes > 10);
}

#[test]
fn partial_updates_apply_positionally() {
    for name in TRANSCRIPTS {
        let mut state = SceneState::new();
        let recorded = messages(name);
        for m in &recorded {
            state.update(MonitorMessage::parse(m).unwrap()).unwrap();
        }
        // The partial updates toggle nothing in these recordings, so the scene is the full
        // state's; and nothing moved by more than 0.005, so no SLT at all.
        let full = MonitorMessage::parse(&recorded[0]).unwrap();
        let Scene::Full(nodes) = full.scene else {
            panic!()
        };
        assert_eq!(state.scene.as_ref(), Some(&nodes), "{name}");
        assert_eq!(state.game.time, Some(0.0));
        assert_eq!(state.game.param(FieldParam::FieldWidth), Some(20.0));
        let partial = MonitorMessage::parse(&recorded[1]).unwrap();
        let Scene::Partial(p) = partial.scene else {
            panic!()
        };
        assert!(matches!(
            p[2].children[0].kind,
            PartialKind::StaticMesh {
                visible: Some(true)
            }
        ));
    }
}

#[test]
fn log_lines_read_back() {
    let mut text = String::new();
    for name in TRANSCRIPTS {
        for m in messages(name) {
            log::write_line(&mut text, &MonitorMessage::parse(&m).unwrap());
        }
    }
    let reader = log::LogReader::new(text.as_bytes());
    let read: Vec<MonitorMessage> = reader.map(|m| m.unwrap()).collect();
    assert_eq!(read.len(), 9);
    let mut again = String::new();
    for m in &read {
        log::write_line(&mut again, m);
    }
    assert_eq!(again, text);
}
