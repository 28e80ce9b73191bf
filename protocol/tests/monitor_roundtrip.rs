//! Generated monitor messages survive a write/parse round trip, and damaged recorded messages
//! never make the parser panic.

use proptest::prelude::*;
use spark_protocol::Sexp;
use spark_protocol::monitor::{
    FieldParam, Foul, FoulType, GameStateItem, Light, Matrix4, Mesh, MeshLoad, MonitorMessage,
    Node, NodeKind, PartialKind, PartialNode, Scene, Shape, StaticMesh,
};
use spark_protocol::number::{parse_f64, write_g6};
use spark_protocol::trainer::Team;

/// A number as the monitor stream can carry it: what `%g` prints, read back.
fn g6() -> BoxedStrategy<f64> {
    prop_oneof![
        -50.0..50.0f64,
        -1e-6..1e-6f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
        Just(-0.0),
        Just(0.0),
        Just(1.0),
    ]
    .prop_map(|v| {
        let mut s = String::new();
        write_g6(&mut s, v);
        parse_f64(&s).unwrap_or(0.0)
    })
    .boxed()
}

fn name() -> BoxedStrategy<String> {
    "[a-zA-Z_][a-zA-Z0-9_./-]{0,12}"
        .prop_filter("not a primitive", |n| !n.starts_with("Std"))
        .boxed()
}

fn matrix() -> BoxedStrategy<Matrix4> {
    proptest::array::uniform16(g6()).prop_map(Matrix4).boxed()
}

fn mesh() -> BoxedStrategy<Mesh> {
    let load = prop_oneof![
        Just(MeshLoad::UnitBox),
        Just(MeshLoad::UnitSphere),
        (g6(), g6()).prop_map(|(radius, length)| MeshLoad::Capsule { radius, length }),
        (g6(), g6()).prop_map(|(radius, length)| MeshLoad::Cylinder { radius, length }),
        (name(), proptest::collection::vec(name(), 0..3))
            .prop_map(|(name, params)| MeshLoad::Named { name, params }),
    ];
    (
        any::<bool>(),
        any::<bool>(),
        load,
        proptest::array::uniform3(g6()),
    )
        .prop_map(|(visible, transparent, load, scale)| Mesh {
            visible,
            transparent,
            load,
            scale,
        })
        .boxed()
}

fn node_kind() -> BoxedStrategy<NodeKind> {
    prop_oneof![
        4 => matrix().prop_map(NodeKind::Transform),
        1 => proptest::array::uniform3(proptest::array::uniform4(g6())).prop_map(|[diffuse, ambient, specular]| {
            NodeKind::Light(Light { diffuse, ambient, specular })
        }),
        2 => (mesh(), proptest::collection::vec(name(), 0..4))
            .prop_map(|(mesh, materials)| NodeKind::StaticMesh(StaticMesh { mesh, materials })),
        2 => (mesh(), proptest::option::of(name()))
            .prop_map(|(mesh, material)| NodeKind::Shape(Shape { mesh, material })),
        1 => (0usize..3).prop_map(|n| {
            let mut attrs = vec![Sexp::atom("Camera")];
            attrs.extend((0..n).map(|i| Sexp::predicate("fov", [Sexp::atom(i.to_string())])));
            NodeKind::Other(attrs)
        }),
    ]
    .boxed()
}

fn full_node() -> BoxedStrategy<Node> {
    node_kind()
        .prop_map(Node::new)
        .prop_recursive(4, 40, 5, |inner| {
            (node_kind(), proptest::collection::vec(inner, 0..5))
                .prop_map(|(kind, children)| Node { kind, children })
        })
        .boxed()
}

fn partial_kind() -> BoxedStrategy<PartialKind> {
    prop_oneof![
        3 => Just(PartialKind::Transform(None)),
        2 => matrix().prop_map(|m| PartialKind::Transform(Some(m))),
        2 => proptest::option::of(any::<bool>()).prop_map(|visible| PartialKind::StaticMesh { visible }),
        2 => proptest::option::of(any::<bool>()).prop_map(|visible| PartialKind::Shape { visible }),
        1 => Just(PartialKind::Other(vec![Sexp::atom("Camera"), Sexp::predicate("zoom", [Sexp::atom("2")])])),
    ]
    .boxed()
}

fn partial_node() -> BoxedStrategy<PartialNode> {
    partial_kind()
        .prop_map(|kind| PartialNode {
            kind,
            children: Vec::new(),
        })
        .prop_recursive(4, 40, 5, |inner| {
            (partial_kind(), proptest::collection::vec(inner, 0..5))
                .prop_map(|(kind, children)| PartialNode { kind, children })
        })
        .boxed()
}

fn game_item() -> BoxedStrategy<GameStateItem> {
    use GameStateItem as G;
    prop_oneof![
        (proptest::sample::select(FieldParam::ALL.to_vec()), g6())
            .prop_map(|(p, v)| G::Param(p, v)),
        Just(G::standard_play_modes()),
        proptest::collection::vec(name(), 0..4).prop_map(G::PlayModes),
        g6().prop_map(G::Time),
        name().prop_map(G::TeamLeft),
        name().prop_map(G::TeamRight),
        (1i64..3).prop_map(G::Half),
        (0i64..20).prop_map(G::ScoreLeft),
        (0i64..20).prop_map(G::ScoreRight),
        (0i64..25).prop_map(G::PlayMode),
        g6().prop_map(G::PassModeScoreWaitLeft),
        g6().prop_map(G::PassModeScoreWaitRight),
        (1i64..1000, 0i64..10, 0u8..3, 0i64..12).prop_map(|(index, kind, team, unum)| {
            G::Foul(Foul {
                index,
                kind: FoulType::from_code(kind),
                team: Team::from_code(team).unwrap_or(Team::None),
                unum,
            })
        }),
        proptest::collection::vec(name(), 0..3).prop_map(|args| {
            G::Other(Sexp::predicate("x_extra", args.into_iter().map(Sexp::atom)))
        }),
    ]
    .boxed()
}

fn message() -> BoxedStrategy<MonitorMessage> {
    let scene = prop_oneof![
        proptest::collection::vec(full_node(), 0..6).prop_map(Scene::Full),
        proptest::collection::vec(partial_node(), 0..6).prop_map(Scene::Partial),
    ];
    (proptest::collection::vec(game_item(), 0..8), scene)
        .prop_map(|(game_state, scene)| MonitorMessage { game_state, scene })
        .boxed()
}

fn recorded_full_state() -> String {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/reference/transcripts/monitor_first3_1ag_rt.txt");
    let text = std::fs::read_to_string(path).expect("transcript");
    text.lines()
        .find_map(|l| l.strip_prefix("M\t"))
        .expect("an M line")
        .to_owned()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1_000))]

    #[test]
    fn generated_messages_round_trip(m in message()) {
        let text = m.to_text();
        let parsed = MonitorMessage::parse(&text);
        prop_assert!(parsed.is_ok(), "{}: {:?}", text, parsed);
        let parsed = parsed.unwrap();
        prop_assert_eq!(&parsed, &m);
        prop_assert_eq!(parsed.to_text(), text);
    }

    #[test]
    fn damaged_messages_never_panic(
        cut in 0usize..10_500,
        at in 0usize..10_500,
        byte in proptest::sample::select(b"() 0.-9aenx\"".to_vec()),
    ) {
        let mut bytes = recorded_full_state().into_bytes();
        if let Some(b) = bytes.get_mut(at) {
            *b = byte;
        }
        bytes.truncate(cut);
        if let Ok(m) = MonitorMessage::parse_bytes(&bytes) {
            let text = m.to_text();
            prop_assert_eq!(MonitorMessage::parse(&text).ok(), Some(m));
        }
    }
}
