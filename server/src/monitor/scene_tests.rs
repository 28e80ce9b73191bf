//! The scene against what SimSpark 0.7.3 really sends (the recorded transcripts), and the
//! transform-chain handling of robot templates.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use spark_protocol::monitor::{MonitorMessage, Node, NodeKind, Scene as MonitorScene, visit_world};
use spark_rsg::{PhysicsView, SearchPath};

use super::*;

const TRANSCRIPT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../shared/reference/transcripts/monitor_first3_1ag_sync.txt"
);

fn reference() -> Option<Vec<Node>> {
    let text = std::fs::read_to_string(TRANSCRIPT).ok()?;
    let line = text.lines().find(|l| l.starts_with("M\t"))?;
    match MonitorMessage::parse(&line[2..]).ok()?.scene {
        MonitorScene::Full(nodes) => Some(nodes),
        MonitorScene::Partial(_) => None,
    }
}

/// Kind names and mesh loads, depth first: the shape a positional partial update relies on.
fn shape(nodes: &[Node], out: &mut Vec<String>) {
    for n in nodes {
        out.push(match &n.kind {
            NodeKind::Transform(_) => "TRF".to_owned(),
            NodeKind::Light(_) => "Light".to_owned(),
            NodeKind::StaticMesh(m) => format!("{} {:?}", m.mesh.load.name(), m.materials),
            NodeKind::Shape(s) => format!("SMN {} {:?}", s.mesh.load.name(), s.material),
            _ => "other".to_owned(),
        });
        shape(&n.children, out);
        out.push(")".to_owned());
    }
}

fn world_positions(nodes: &[Node]) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    visit_world(nodes, |_, n, w| {
        if n.transform().is_some() {
            out.push(w.position());
        }
    });
    out
}

#[test]
fn field_matches_simspark() {
    let scene = spark_rsg::load_scene(&SearchPath::new(), spark_rsg::SOCCER_FIELD, &[]).unwrap();
    let ours = field(&scene);
    let Some(theirs) = reference() else {
        eprintln!("transcript not found, skipping");
        return;
    };
    // The robot is the last top-level node of the transcript.
    let theirs = &theirs[..theirs.len() - 1];
    let (mut a, mut b) = (Vec::new(), Vec::new());
    shape(&ours, &mut a);
    shape(theirs, &mut b);
    assert_eq!(a, b);
    for (p, q) in world_positions(&ours).iter().zip(world_positions(theirs)) {
        let d = (0..3).map(|i| (p[i] - q[i]).abs()).fold(0.0, f64::max);
        // SimSpark's ball has settled 0.24 mm into the ground; ours sits on it.
        assert!(d < 5e-4, "{p:?} vs {q:?}");
    }
}

#[test]
fn robot_after_init_matches_simspark() {
    let scene =
        spark_rsg::load_scene(&SearchPath::new(), spark_rsg::NAO_HETERO, &["0".into()]).unwrap();
    let view = PhysicsView::from_scene(&scene);
    let t = RobotTemplate::new(&scene, &view);
    // Model poses: the robot as built.
    let locals = t.locals_with(|part| view.bodies.iter().find(|b| b.name == part).map(|b| b.pose));
    let ours = t.node(&locals, Some((Side::Left, 1)));
    let Some(theirs) = reference() else {
        return;
    };
    let (mut a, mut b) = (Vec::new(), Vec::new());
    shape(std::slice::from_ref(&ours), &mut a);
    shape(&theirs[theirs.len() - 1..], &mut b);
    assert_eq!(a, b);
    let robots = spark_protocol::monitor::find_robots(std::slice::from_ref(&ours));
    assert_eq!(robots.len(), 1);
    assert_eq!(robots[0].unum, 1);
}

#[test]
fn part_transforms_are_local_to_their_emitted_parent() {
    let scene =
        spark_rsg::load_scene(&SearchPath::new(), spark_rsg::NAO_HETERO, &["0".into()]).unwrap();
    let view = PhysicsView::from_scene(&scene);
    let t = RobotTemplate::new(&scene, &view);
    // Move every body by the same rigid motion: the part transforms follow it, and the mesh
    // rotation under each part keeps its model offset (SimSpark's -90 0 180).
    let motion = Isometry3::from_parts(
        Translation3::new(3.0, -2.0, 0.1),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
    );
    let locals = t.locals_with(|part| {
        view.bodies
            .iter()
            .find(|b| b.name == part)
            .map(|b| motion * b.pose)
    });
    let node = t.node(&locals, None);
    let torso = &node.children[0];
    let torso_body = view.bodies.iter().find(|b| b.name == "body").unwrap();
    let expect = matrix(&(motion * torso_body.pose));
    let got = torso.transform().unwrap();
    for i in 0..16 {
        assert!((got.0[i] - expect.0[i]).abs() < 1e-9);
    }
    let mesh_rot = torso.children[0].transform().unwrap();
    let rot = matrix(&Isometry3::from_parts(
        Translation3::identity(),
        spark_rsg::scene::rotation_from_degrees(-90.0, 0.0, 180.0),
    ));
    for i in 0..16 {
        assert!((mesh_rot.0[i] - rot.0[i]).abs() < 1e-9, "{mesh_rot:?}");
    }
    // Every part's world position is its body's, moved.
    let mut worlds = Vec::new();
    visit_world(std::slice::from_ref(&node), |path, n, w| {
        if path.len() == 2 && n.transform().is_some() {
            worlds.push(w.position());
        }
    });
    assert!(worlds.len() >= view.bodies.len());
    let head = view.bodies.iter().find(|b| b.name == "head").unwrap();
    let p = (motion * head.pose).translation.vector;
    assert!(worlds.iter().any(|w| (w[0] - p.x).abs() < 1e-9
        && (w[1] - p.y).abs() < 1e-9
        && (w[2] - p.z).abs() < 1e-9));
}

#[test]
fn nested_driven_transforms_get_local_slts() {
    // Parent body transform at x = 1, child body transform under it at x = 1.5 (world).
    let src = "(RSG 0 1)((nd Transform (setName a) (setLocalPos 1 0 0) (nd RigidBody (setName boxBody) (setBoxTotal 1 1 1 1)) (nd Transform (setName b) (setLocalPos 0.5 0 0) (nd RigidBody (setName boxBody) (setBoxTotal 1 1 1 1)) (nd Box (setExtents 1 1 1) (setMaterial matGrey)))))";
    let scene = spark_rsg::eval_source(&SearchPath::new(), "t.rsg", src, &[]).unwrap();
    let view = PhysicsView::from_scene(&scene);
    let t = RobotTemplate::new(&scene, &view);
    let up = Isometry3::translation(0.0, 0.0, 2.0);
    let locals = t.locals_with(|part| {
        view.bodies
            .iter()
            .find(|b| b.name == part)
            .map(|b| up * b.pose)
    });
    assert_eq!(locals[0].position(), [1.0, 0.0, 2.0]);
    assert_eq!(locals[1].position(), [0.5, 0.0, 0.0]);
}
