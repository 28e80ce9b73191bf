//! The project's soccer field against SimSpark's and against §5.

mod common;

use common::reference_only;
use nalgebra::Point3;
use spark_rsg::robot::Shape;
use spark_rsg::{PhysicsView, Scene, SearchPath, load_scene};

fn own() -> Scene {
    load_scene(&SearchPath::new(), spark_rsg::SOCCER_FIELD, &[]).unwrap()
}

fn reference() -> Scene {
    load_scene(&reference_only(), spark_rsg::SOCCER_FIELD, &[]).unwrap()
}

fn near(a: &Point3<f64>, b: &Point3<f64>) -> bool {
    (a - b).norm() < 1e-6
}

#[test]
fn landmarks_match_facts_and_simspark() {
    let expected = [
        ("F1L", [-15.0, 10.0, 0.0]),
        ("F2L", [-15.0, -10.0, 0.0]),
        ("F1R", [15.0, 10.0, 0.0]),
        ("F2R", [15.0, -10.0, 0.0]),
        ("G1L", [-15.0, 1.05, 0.8]),
        ("G2L", [-15.0, -1.05, 0.8]),
        ("G1R", [15.0, 1.05, 0.8]),
        ("G2R", [15.0, -1.05, 0.8]),
        ("B", [0.0, 0.0, 0.042]),
    ];
    for scene in [own(), reference()] {
        let view = PhysicsView::from_scene(&scene);
        let marks: Vec<_> = view.landmarks().collect();
        assert_eq!(marks.len(), expected.len());
        for (name, p) in expected {
            let m = marks
                .iter()
                .find(|m| m.percept_name.as_deref() == Some(name))
                .unwrap_or_else(|| panic!("{name}"));
            assert!(
                near(&m.position, &Point3::from(p)),
                "{name}: {:?}",
                m.position
            );
        }
    }
}

#[test]
fn lines_in_scene_order() {
    let a = PhysicsView::from_scene(&own());
    let b = PhysicsView::from_scene(&reference());
    assert_eq!(a.lines.len(), 21);
    assert_eq!(b.lines.len(), 21);
    for (i, (x, y)) in a.lines.iter().zip(&b.lines).enumerate() {
        assert!(
            near(&x.begin, &y.begin) && near(&x.end, &y.end),
            "line {i}: {x:?} vs {y:?}"
        );
    }
    assert!(near(&a.lines[0].begin, &Point3::new(0.0, -10.0, 0.0)));
    assert!(near(&a.lines[11].begin, &Point3::new(2.0, 0.0, 0.0)));
}

#[test]
fn colliders_meshes_lights_and_ball_match() {
    let (sa, sb) = (own(), reference());
    let (a, b) = (PhysicsView::from_scene(&sa), PhysicsView::from_scene(&sb));
    assert_eq!(a.colliders.len(), b.colliders.len());
    for (x, y) in a.colliders.iter().zip(&b.colliders) {
        assert_eq!(x.class, y.class);
        assert_eq!(x.name, y.name);
        assert_eq!(x.recorder, y.recorder);
        let (px, py) = (x.pose.translation.vector, y.pose.translation.vector);
        assert!((px - py).norm() < 1e-6, "{:?} {px:?} vs {py:?}", x.name);
        let (zx, zy) = (x.shape.unwrap().size(), y.shape.unwrap().size());
        assert!(
            zx.iter().zip(&zy).all(|(p, q)| (p - q).abs() < 1e-6),
            "{zx:?} vs {zy:?}"
        );
    }
    // Goal sensor box of §5.2.
    let goal = a
        .colliders
        .iter()
        .find(|c| c.name.as_deref() == Some("BoxCollider"))
        .unwrap();
    let Some(Shape::Box { size }) = goal.shape else {
        panic!()
    };
    assert!((size - nalgebra::Vector3::new(0.516, 2.016, 0.8)).norm() < 1e-9);

    let (ma, mb) = (sa.meshes(), sb.meshes());
    assert_eq!(ma.len(), mb.len());
    for (x, y) in ma.iter().zip(&mb) {
        assert_eq!(x.path, y.path);
        assert!((x.scale - y.scale).norm() < 1e-6, "{:?}", x.path);
        assert_eq!(x.transparent, y.transparent);
    }
    assert_eq!(sa.lights(), sb.lights());
    assert_eq!(sa.lights().len(), 2);

    let (ba, bb) = (a.body("Ball").unwrap(), b.body("Ball").unwrap());
    assert_eq!((ba.mass, ba.shape), (bb.mass, bb.shape));
    assert_eq!(ba.drag, bb.drag);
}

#[test]
fn field_plane_surface_reproduces_simspark_effective_values() {
    let b = PhysicsView::from_scene(&reference());
    // SimSpark's two faulty calls are reported and ignored.
    assert_eq!(b.warnings.len(), 2, "{:?}", b.warnings);
    let plane = |v: &PhysicsView| {
        v.colliders
            .iter()
            .find(|c| c.class == "PlaneCollider")
            .map(|c| c.surfaces[0].clone())
            .unwrap()
    };
    let (sa, sb) = (plane(&PhysicsView::from_scene(&own())), plane(&b));
    assert_eq!(sa.soft_erp, Some(0.2));
    assert_eq!(sb.soft_erp, Some(0.2));
    assert_ne!(sa.soft_cfm_mode, Some(true));
    assert_ne!(sb.soft_cfm_mode, Some(true));
    assert_eq!(sb.slip, None);
    assert_eq!(sa.slip, Some(5e-3));
}
