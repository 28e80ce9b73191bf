use super::*;
use crate::error::ErrorKind;
use crate::sexp::Sexp;
use crate::trainer::Team;

fn round_trip(text: &str) -> MonitorMessage {
    let m = MonitorMessage::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"));
    assert_eq!(m.to_text(), text);
    m
}

#[test]
fn partial_transform_with_matrix_and_toggles() {
    let text = "((time 12.34)(play_mode 3)(foul 1 4 2 7)(pass_mode_score_wait_left 2.5))(RDS 0 1)\
                ((nd(nd))(nd (SLT 1 0 0 0 0 1 0 0 0 0 1 0 3.52 -1.07 0.04 1)(nd StaticMesh))\
                (nd(nd SMN (setVisible 0))))";
    let m = round_trip(text);
    assert_eq!(
        m.game_state[2],
        GameStateItem::Foul(Foul {
            index: 1,
            kind: FoulType::Incapable,
            team: Team::Right,
            unum: 7
        })
    );
    let Scene::Partial(nodes) = &m.scene else {
        panic!()
    };
    let PartialKind::Transform(Some(slt)) = nodes[1].kind else {
        panic!()
    };
    assert_eq!(slt.position(), [3.52, -1.07, 0.04]);
    assert_eq!(
        nodes[2].children[0].kind,
        PartialKind::Shape {
            visible: Some(false)
        }
    );
}

#[test]
fn unknown_nodes_and_predicates_are_kept() {
    let text = "((time 1)(referee_note a b))(RSG 0 1)((nd Camera (fov 60)(nd TRF (SLT \
                1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)))(nd))";
    let m = round_trip(text);
    assert_eq!(
        m.game_state[1],
        GameStateItem::Other(Sexp::predicate(
            "referee_note",
            [Sexp::atom("a"), Sexp::atom("b")]
        ))
    );
    let Scene::Full(nodes) = &m.scene else {
        panic!()
    };
    assert!(matches!(&nodes[0].kind, NodeKind::Other(attrs) if attrs.len() == 2));
    assert!(matches!(nodes[0].children[0].kind, NodeKind::Transform(_)));
    assert_eq!(nodes[1].kind, NodeKind::Other(Vec::new()));
}

#[test]
fn meshes_without_materials_and_with_parameters() {
    let text = "((time 0))(RSG 0 1)((nd StaticMesh (setVisible 0) (setTransparent) (load \
                models/x.obj a 2) (sSc 1 2 3))(nd SMN (setVisible 1) (load StdUnitCylinder 1 \
                1) (sSc 0.2 0.2 0.02)))";
    let m = round_trip(text);
    let Scene::Full(nodes) = &m.scene else {
        panic!()
    };
    let NodeKind::StaticMesh(mesh) = &nodes[0].kind else {
        panic!()
    };
    assert!(!mesh.mesh.visible && mesh.mesh.transparent && mesh.materials.is_empty());
    assert_eq!(
        mesh.mesh.load,
        MeshLoad::Named {
            name: "models/x.obj".into(),
            params: vec!["a".into(), "2".into()]
        }
    );
    let NodeKind::Shape(shape) = &nodes[1].kind else {
        panic!()
    };
    assert_eq!(shape.material, None);
    assert_eq!(
        shape.mesh.load,
        MeshLoad::Cylinder {
            radius: 1.0,
            length: 1.0
        }
    );
}

#[test]
fn errors_are_located() {
    let cases: [(&str, usize); 9] = [
        ("", 0),
        ("((time 0))", 10),
        ("((time 0))(XYZ 0 1)()", 10),
        ("((time 0))(RSG 0 2)()", 17),
        ("((time x))(RSG 0 1)()", 7),
        ("((time 0))(RSG 0 1)((nd TRF (SLT 1 2)))", 36),
        (
            "((time 0))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 nan 1)))",
            61,
        ),
        ("((time 0))(RSG 0 1)((nd SMN (setVisible 2)))", 40),
        ("((time 0))(RSG 0 1)()(extra)", 21),
    ];
    for (text, offset) in cases {
        let err = MonitorMessage::parse(text).unwrap_err();
        assert_eq!(err.offset, offset, "{text}: {err}");
    }
    let err = MonitorMessage::parse("((half 1.5))(RSG 0 1)()").unwrap_err();
    assert!(matches!(
        err.kind,
        ErrorKind::OutOfRange { what: "half", .. }
    ));
    let err = MonitorMessage::parse("((time 0))(RSG 0 1)((nd TRF (SLT nan)))").unwrap_err();
    assert!(err.to_string().contains("SLT matrix element"), "{err}");
}

#[test]
fn apply_checks_shape_before_touching_the_scene() {
    let full = MonitorMessage::parse(
        "((time 0))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)(nd StaticMesh \
         (setVisible 1) (load a) (sSc 1 1 1)))(nd Light (setDiffuse 1 1 1 1) (setAmbient 0 0 0 \
         1) (setSpecular 0 0 0 1)))",
    )
    .unwrap();
    let mut state = SceneState::new();
    let early = MonitorMessage::parse("((time 0))(RDS 0 1)()").unwrap();
    assert_eq!(state.update(early), Err(ApplyError::NoFullState));
    state.update(full).unwrap();
    let bad = MonitorMessage::parse(
        "((time 1))(RDS 0 1)((nd (SLT 1 0 0 0 0 1 0 0 0 0 1 0 5 0 0 1)(nd StaticMesh \
         (setVisible 0)))(nd (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)))",
    )
    .unwrap();
    let before = state.scene.clone();
    assert_eq!(
        state.update(bad),
        Err(ApplyError::Mismatch {
            path: vec![1],
            reason: "node kinds differ"
        })
    );
    assert_eq!(state.scene, before, "nothing applied");
    let good = MonitorMessage::parse(
        "((time 1))(RDS 0 1)((nd (SLT 1 0 0 0 0 1 0 0 0 0 1 0 5 0 0 1)(nd StaticMesh \
         (setVisible 0)))(nd))",
    )
    .unwrap();
    state.update(good).unwrap();
    let scene = state.scene.as_deref().unwrap();
    let mut seen = Vec::new();
    visit_world(scene, |path, node, world| {
        seen.push((path.to_vec(), world.position()));
        if let NodeKind::StaticMesh(m) = &node.kind {
            assert!(!m.mesh.visible);
        }
    });
    assert_eq!(
        seen,
        [
            (vec![0], [5.0, 0.0, 0.0]),
            (vec![0, 0], [5.0, 0.0, 0.0]),
            (vec![1], [0.0, 0.0, 0.0])
        ]
    );
    assert_eq!(state.game.time, Some(1.0));
    let short = MonitorMessage::parse("((time 2))(RDS 0 1)((nd))").unwrap();
    assert!(matches!(
        state.update(short),
        Err(ApplyError::Mismatch { path, .. }) if path.is_empty()
    ));
}

#[test]
fn game_state_accumulates() {
    let mut gs = GameState::default();
    let m = MonitorMessage::parse(
        "((time 3)(score_left 1)(foul 1 0 1 3)(foul 1 0 1 3)(foul 2 7 2 4))(RDS 0 1)()",
    )
    .unwrap();
    gs.update(&m.game_state);
    assert_eq!(gs.score_left, Some(1));
    assert_eq!(gs.fouls.len(), 2);
    assert_eq!(gs.fouls[1].kind, FoulType::SelfCollision);
    assert_eq!(FoulType::from_code(9), FoulType::Other(9));
    assert_eq!(FoulType::Other(9).code(), 9);
}

#[test]
fn deepest_nesting_the_parser_allows() {
    // The scene list, the nodes, and (in the full state) the innermost SLT list.
    let depth = crate::sexp::MAX_DEPTH - 2;
    let partial = format!(
        "((time 0))(RDS 0 1)({}{})",
        "(nd".repeat(depth),
        ")".repeat(depth)
    );
    let full = format!(
        "((time 0))(RSG 0 1)({}{})",
        "(nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 1 1)".repeat(depth),
        ")".repeat(depth)
    );
    let mut state = SceneState::new();
    state.update(round_trip(&full)).unwrap();
    state.update(round_trip(&partial)).unwrap();
    let mut deepest = [0.0; 3];
    visit_world(state.scene.as_deref().unwrap(), |_, _, w| {
        deepest = w.position()
    });
    assert_eq!(deepest, [0.0, 0.0, depth as f64]);
    let too_deep = format!(
        "((time 0))(RDS 0 1)({}{})",
        "(nd".repeat(depth + 2),
        ")".repeat(depth + 2)
    );
    assert!(matches!(
        MonitorMessage::parse(&too_deep).unwrap_err().kind,
        ErrorKind::TooDeep(_)
    ));
}

/// The messages (`M` lines) of a reference transcript.
fn transcript(name: &str) -> Vec<String> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/reference/transcripts")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
    text.lines()
        .filter_map(|l| l.strip_prefix("M\t"))
        .map(str::to_owned)
        .collect()
}

#[test]
fn a_scene_state_writes_back_the_full_state_it_was_given() {
    let messages = transcript("monitor_first3_1ag_sync.txt");
    let mut state = SceneState::new();
    assert!(state.full_message().is_none());
    state
        .update(MonitorMessage::parse(&messages[0]).unwrap())
        .unwrap();
    assert_eq!(state.full_message().unwrap().to_text(), messages[0]);
    for m in &messages[1..] {
        state.update(MonitorMessage::parse(m).unwrap()).unwrap();
    }
    // After the partial updates: the same tree with their transforms and time.
    let full = state.full_message().unwrap();
    let mut again = SceneState::new();
    again.update(full.clone()).unwrap();
    assert_eq!(again.scene, state.scene);
    assert_eq!(again.game.time, state.game.time);
    assert_eq!(full.game_state.len(), 24);
    // The one robot, its torso above the ground.
    let torsos = state.torsos();
    assert_eq!(torsos.len(), 1);
    assert_eq!((torsos[0].0.team, torsos[0].0.unum), (Team::Left, 1));
    assert!(torsos[0].1[2] > 0.1, "{:?}", torsos[0].1);
}

#[test]
fn acknowledgements_are_empty_partial_updates_that_change_nothing() {
    let ack = round_trip("((ack 42))(RDS 0 1)()");
    assert_eq!(ack, MonitorMessage::ack("42"));
    assert_eq!(ack.ack_id(), Some("42"));
    // A real update is never an acknowledgement, whatever its game state says.
    let update = MonitorMessage::parse("((time 1)(ack 42))(RDS 0 1)((nd))").unwrap();
    assert_eq!(update.ack_id(), None);
    let full = MonitorMessage::parse(
        "((time 2))(RSG 0 1)((nd TRF (SLT 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1)))",
    )
    .unwrap();
    let mut state = SceneState::new();
    state.update(full).unwrap();
    let before = state.clone();
    state.update(ack).unwrap();
    assert_eq!(state, before);
}
