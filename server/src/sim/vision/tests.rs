//! Vision on the real world and the real field scene, noise off unless said otherwise.

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use smol_str::SmolStr;

use super::*;
use crate::world::{World, WorldConfig};

fn nao() -> PhysicsView {
    spark_rsg::load_robot(&SearchPath::new(), spark_rsg::NAO, &[]).expect("nao loads")
}

/// A camera at `pos` looking along world direction `yaw_deg` (0 = +y), level.
fn camera(pos: [f64; 3], yaw_deg: f64) -> Isometry3<f64> {
    Isometry3::from_parts(
        Translation3::new(pos[0], pos[1], pos[2]),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians()),
    )
}

fn exact() -> VisionConfig {
    VisionConfig {
        noise: false,
        seed: 0,
    }
}

#[test]
fn field_has_the_facts_landmarks_and_lines_but_not_the_ball() {
    let f = Field::soccer();
    let names: Vec<&str> = f.landmarks.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names.len(), 8, "{names:?}");
    for n in ["F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R"] {
        assert!(names.contains(&n), "{n}");
    }
    assert_eq!(f.lines.len(), 21);
}

#[test]
fn landmarks_at_their_polar_coordinates_and_nothing_behind() {
    let field = Field::soccer();
    let mut eye = Eye::new(&exact(), RobotId(0));
    // At the centre looking at the right goal (world yaw -90: forward = +x).
    let cam = camera([0.0, 0.0, 0.5], -90.0);
    let v = eye.see(&cam, &field, &Snapshot::default());
    let objects: Vec<_> = v.objects().map(|(n, p)| (n.to_string(), *p)).collect();
    let names: Vec<&str> = objects.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names.len(), 4, "{names:?}");
    for (name, p) in &objects {
        let (_, w) = field.landmarks.iter().find(|(n, _)| n == name).unwrap();
        assert!(w.x > 0.0, "{name} is behind");
        let rel = Vector3::new(w.x, w.y, w.z - 0.5);
        // Forward is +x, left is +y.
        let h = rel.y.atan2(rel.x).to_degrees();
        let vv = rel.z.atan2(rel.x.hypot(rel.y)).to_degrees();
        assert!((p.distance - rel.norm()).abs() < 1e-9, "{name}");
        assert!(
            (p.horizontal - h).abs() < 1e-9 && (p.vertical - vv).abs() < 1e-9,
            "{name}"
        );
    }
    // Lines: the right half's lines, none of the left goal line.
    for (a, b) in v.lines() {
        for p in [a, b] {
            assert!(p.horizontal.abs() <= 60.0 + 1e-6 && p.vertical.abs() <= 60.0 + 1e-6);
        }
    }
    assert!(v.lines().count() >= 5, "{:?}", v.lines().count());
}

#[test]
fn robots_are_seen_with_their_parts_and_own_limbs_without_own_head() {
    let model = nao();
    let mut world = World::new(WorldConfig::default());
    let me = world.spawn_robot(&model, 0.0, 0.0, 0.0).unwrap();
    let other = world.spawn_robot(&model, 0.0, 3.0, 180.0).unwrap();
    let (a, b) = (SmolStr::new("A"), SmolStr::new("B"));
    let snap = Snapshot::take(&world, [(me, &a, 1), (other, &b, 4)], None);
    assert_eq!(snap.targets.len(), 2);
    assert_eq!(snap.targets[1].parts.len(), 5);
    let field = Field::default();
    let mut eye = Eye::new(&exact(), me);
    let head = world.body_pose(me, CAMERA_PART).unwrap();
    let v = eye.see(&head, &field, &snap);
    let players: Vec<_> = v.players().collect();
    let seen_other = players.iter().find(|p| p.team == "B").expect("other robot");
    assert_eq!(seen_other.id, 4);
    let names: Vec<&str> = seen_other.parts.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, VISIBLE_PARTS.to_vec());
    let (_, head_pol) = &seen_other.parts[0];
    let other_head = world.body_pose(other, "head").unwrap().translation.vector;
    assert!((head_pol.distance - (other_head - head.translation.vector).norm()).abs() < 1e-9);
    // Looking straight ahead the own feet are below the 60° cone; tilted down they show.
    if let Some(own) = players.iter().find(|p| p.team == "A") {
        assert!(own.parts.iter().all(|(n, _)| n != "head"));
    }
    let down = head * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -50f64.to_radians());
    let v = eye.see(&down, &field, &snap);
    let own = v.players().find(|p| p.team == "A").expect("own limbs");
    assert_eq!(own.id, 1);
    assert!(own.parts.iter().any(|(n, _)| n == "rfoot"));
    assert!(own.parts.iter().all(|(n, _)| n != "head"));
}

#[test]
fn ball_is_reported_when_there_is_one() {
    let mut eye = Eye::new(&exact(), RobotId(0));
    let snap = Snapshot {
        targets: vec![],
        ball: Some(Point3::new(2.0, 0.0, 0.042)),
    };
    let v = eye.see(&camera([0.0, 0.0, 0.5], -90.0), &Field::default(), &snap);
    let b = v.object("B").expect("ball");
    assert!((b.distance - (4.0 + 0.458f64.powi(2)).sqrt()).abs() < 1e-9);
    let v = eye.see(&camera([0.0, 0.0, 0.5], 90.0), &Field::default(), &snap);
    assert!(v.object("B").is_none(), "ball behind");
}

#[test]
fn every_third_perception_from_the_first() {
    let mut eye = Eye::new(&exact(), RobotId(3));
    let frames: Vec<bool> = (0..9)
        .map(|_| {
            let next = eye.next_sees();
            let t = eye.tick();
            assert_eq!(next, t);
            t
        })
        .collect();
    assert_eq!(
        frames,
        [false, false, true, false, false, true, false, false, true]
    );
}

#[test]
fn noise_is_seeded_and_bounded() {
    let field = Field::soccer();
    let cam = camera([-5.0, 0.0, 0.5], -90.0);
    let cfg = VisionConfig {
        noise: true,
        seed: 9,
    };
    let see = |seed: u64| {
        let mut eye = Eye::new(&VisionConfig { seed, ..cfg }, RobotId(1));
        (0..3)
            .map(|_| eye.see(&cam, &field, &Snapshot::default()))
            .collect::<Vec<_>>()
    };
    assert_eq!(see(9), see(9));
    assert_ne!(see(9), see(10));
    let exact_view = Eye::new(&exact(), RobotId(1)).see(&cam, &field, &Snapshot::default());
    let noisy = &see(9)[0];
    for ((n, p), (m, q)) in exact_view.objects().zip(noisy.objects()) {
        assert_eq!(n, m);
        // Far below 6 σ plus the calibration's effect at these distances.
        assert!((p.distance - q.distance).abs() < 0.01 + 0.006 * p.distance / 100.0 * 100.0);
        assert!(
            (p.horizontal - q.horizontal).abs() < 1.0,
            "{n}: {p:?} {q:?}"
        );
        assert!((p.vertical - q.vertical).abs() < 1.0, "{n}: {p:?} {q:?}");
    }
}

/// Timing, not a check: `cargo test -p spark-server cost_per_agent_frame -- --ignored
/// --nocapture`. 22 robots on the field, a snapshot and 22 camera frames per round.
#[test]
#[ignore]
fn cost_per_agent_frame() {
    let model = nao();
    let mut world = World::new(WorldConfig::default());
    let mut robots = Vec::new();
    for i in 0..22 {
        let x = -12.0 + 24.0 * (i % 11) as f64 / 10.0;
        let y = if i < 11 { -3.0 } else { 3.0 };
        robots.push(world.spawn_robot(&model, x, y, 90.0 * i as f64).unwrap());
    }
    let (a, b) = (SmolStr::new("A"), SmolStr::new("B"));
    let field = Field::soccer();
    let noise = std::env::var_os("SPARK_VISION_EXACT").is_none();
    let cfg = VisionConfig { noise, seed: 0 };
    let mut eyes: Vec<Eye> = robots.iter().map(|&r| Eye::new(&cfg, r)).collect();
    let rounds = 200;
    let mut items = 0;
    let mut snap_time = std::time::Duration::ZERO;
    let start = std::time::Instant::now();
    for _ in 0..rounds {
        let t = std::time::Instant::now();
        let who = robots
            .iter()
            .enumerate()
            .map(|(i, &r)| (r, if i < 11 { &a } else { &b }, (i % 11 + 1) as i64));
        let snap = Snapshot::take(&world, who, Some(Point3::new(0.0, 0.0, 0.042)));
        snap_time += t.elapsed();
        for (eye, &r) in eyes.iter_mut().zip(&robots) {
            let cam = world.body_pose(r, CAMERA_PART).unwrap();
            items += eye.see(&cam, &field, &snap).items.len();
        }
    }
    let per = start.elapsed().as_secs_f64() / (rounds * robots.len()) as f64;
    eprintln!(
        "vision: {:.1} µs per agent frame (snapshot {:.1} µs of it), {:.1} items per frame",
        per * 1e6,
        snap_time.as_secs_f64() / (rounds * robots.len()) as f64 * 1e6,
        items as f64 / (rounds * robots.len()) as f64
    );
}
