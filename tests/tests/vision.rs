//! Vision through the real binary: a robot moved to a known pose by the trainer, its exact head
//! pose from the ground-truth extension, and every landmark's polar coordinates computed here
//! from the facts sheet (§2.4, §4.1, §5.2, §5.3).

use std::time::Duration;

use nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use spark_e2e::{Client, Server, handshake, joint, mypos, myquat};
use spark_protocol::agent::{Perception, Polar, Vision};

/// Facts §5.2.
const LANDMARKS: [(&str, [f64; 3]); 8] = [
    ("F1L", [-15.0, 10.0, 0.0]),
    ("F2L", [-15.0, -10.0, 0.0]),
    ("F1R", [15.0, 10.0, 0.0]),
    ("F2R", [15.0, -10.0, 0.0]),
    ("G1L", [-15.0, 1.05, 0.8]),
    ("G2L", [-15.0, -1.05, 0.8]),
    ("G1R", [15.0, 1.05, 0.8]),
    ("G2R", [15.0, -1.05, 0.8]),
];

/// Facts §5.3: the 21 field lines.
fn field_lines() -> Vec<([f64; 2], [f64; 2])> {
    let mut l = vec![
        ([0.0, -10.0], [0.0, 10.0]),
        ([15.0, -10.0], [15.0, 10.0]),
        ([-15.0, -10.0], [-15.0, 10.0]),
        ([15.0, 10.0], [-15.0, 10.0]),
        ([15.0, -10.0], [-15.0, -10.0]),
        ([13.2, 3.0], [13.2, -3.0]),
        ([13.2, 3.0], [15.0, 3.0]),
        ([13.2, -3.0], [15.0, -3.0]),
        ([-13.2, 3.0], [-13.2, -3.0]),
        ([-13.2, 3.0], [-15.0, 3.0]),
        ([-13.2, -3.0], [-15.0, -3.0]),
    ];
    for i in 0..10 {
        let a = (36.0 * i as f64).to_radians();
        let b = (36.0 * (i + 1) as f64).to_radians();
        l.push((
            [2.0 * a.cos(), 2.0 * a.sin()],
            [2.0 * b.cos(), 2.0 * b.sin()],
        ));
    }
    l
}

/// The camera pose (head centre, head frame) from the torso's ground truth and the neck
/// angles (§4.1, §4.3: neck at (0, 0, 0.09), hj1 about z there, hj2 about x 0.005 m below
/// the head centre at (0, 0, 0.155)).
fn head_pose(p: &Perception) -> Isometry3<f64> {
    let pos = mypos(p).expect("ground truth mypos");
    let q = myquat(p).expect("ground truth myquat");
    let torso = Isometry3::from_parts(
        Translation3::new(pos[0], pos[1], pos[2]),
        UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])),
    );
    let yaw = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), joint(p, "hj1").to_radians());
    let pitch = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), joint(p, "hj2").to_radians());
    let neck = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.09), yaw);
    let hinge2 = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.06), pitch);
    let centre = Isometry3::translation(0.0, 0.0, 0.005);
    torso * neck * hinge2 * centre
}

fn polar_of(camera: &Isometry3<f64>, world: [f64; 3]) -> Polar {
    let v = camera.inverse() * Point3::from(world);
    Polar {
        distance: v.coords.norm(),
        horizontal: (v.y.atan2(v.x).to_degrees() - 90.0 + 540.0) % 360.0 - 180.0,
        vertical: v.z.atan2(v.x.hypot(v.y)).to_degrees(),
    }
}

/// Camera-frame polar back to world coordinates.
fn world_of(camera: &Isometry3<f64>, p: &Polar) -> Point3<f64> {
    let (h, v) = ((p.horizontal + 90.0).to_radians(), p.vertical.to_radians());
    let c = Point3::new(v.cos() * h.cos(), v.cos() * h.sin(), v.sin()) * p.distance;
    camera * c
}

fn dist_to_segment(p: &Point3<f64>, a: [f64; 2], b: [f64; 2]) -> f64 {
    let (a, b) = (Vector3::new(a[0], a[1], 0.0), Vector3::new(b[0], b[1], 0.0));
    let d = b - a;
    let t = ((p.coords - a).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
    (p.coords - (a + d * t)).norm()
}

/// Steps until a perception with `See`, returning it.
fn next_vision(a: &mut Client) -> Perception {
    for _ in 0..6 {
        a.send("(syn)");
        let p = a.recv();
        if p.vision().is_some() {
            return p;
        }
    }
    panic!("no See within 6 perceptions");
}

fn vision(p: &Perception) -> &Vision {
    p.vision().expect("See")
}

/// One robot moved to `(x, y)` facing world yaw `rot` (0 = +y), waited until it stands still.
fn robot_at(flags: &[&str], x: f64, y: f64, rot: f64) -> (Server, Client) {
    let server = Server::start(flags);
    let (mut a, _) = handshake(&server, "rsg/agent/nao/nao.rsg", 1, "Eye");
    a.recv();
    let mut m = server.monitor();
    m.send(&format!(
        "(agent (team Left) (unum 1) (move {x} {y} 0.385 {rot}))"
    ));
    std::thread::sleep(Duration::from_millis(200));
    // Let the placement settle (a placed robot rings for about a second).
    for _ in 0..75 {
        a.send("(syn)");
        a.recv();
    }
    (server, a)
}

#[test]
fn landmarks_and_lines_without_noise() {
    for (x, y, rot) in [(-5.0, 0.0, -90.0), (3.0, -2.0, -60.0), (10.0, 4.0, 150.0)] {
        let (_server, mut a) = robot_at(
            &["--train", "--ground-truth", "--vision-noise", "off"],
            x,
            y,
            rot,
        );
        let p = next_vision(&mut a);
        let cam = head_pose(&p);
        let seen = vision(&p);
        let mut expected_visible = 0;
        for (name, pos) in LANDMARKS {
            let want = polar_of(&cam, pos);
            let inside = want.horizontal.abs() <= 60.0 && want.vertical.abs() <= 60.0;
            let near_edge = (want.horizontal.abs() - 60.0).abs() < 0.5;
            match seen.object(name) {
                Some(got) => {
                    assert!(
                        inside || near_edge,
                        "{name} seen outside the view: {want:?}"
                    );
                    assert!(
                        (got.distance - want.distance).abs() <= 0.01
                            && (got.horizontal - want.horizontal).abs() <= 0.1
                            && (got.vertical - want.vertical).abs() <= 0.1,
                        "pose ({x}, {y}, {rot}): {name} seen {got:?}, computed {want:?}"
                    );
                    expected_visible += 1;
                }
                None => assert!(!inside || near_edge, "{name} not seen: {want:?}"),
            }
        }
        assert!(
            expected_visible >= 2,
            "pose ({x}, {y}, {rot}): too few landmarks"
        );
        // Nothing behind, nothing outside the cones.
        for (_, p) in seen.objects() {
            assert!(
                p.horizontal.abs() <= 60.0 && p.vertical.abs() <= 60.0,
                "{p:?}"
            );
        }
        let lines = field_lines();
        let mut n = 0;
        for (pa, pb) in seen.lines() {
            n += 1;
            for e in [pa, pb] {
                assert!(
                    e.horizontal.abs() <= 60.01 && e.vertical.abs() <= 60.01,
                    "line end outside the view: {e:?}"
                );
                // Every reported end lies on a field line (2 decimals of D, H, V: ~1 cm at
                // 5 m, so a tolerance that grows with distance).
                let w = world_of(&cam, e);
                let tol = 0.01 + e.distance * 0.1f64.to_radians();
                let off = lines
                    .iter()
                    .map(|(a, b)| dist_to_segment(&w, *a, *b))
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    off < tol,
                    "line end {e:?} at {w:?} is {off} m off every line"
                );
            }
        }
        assert!(n >= 3, "pose ({x}, {y}, {rot}): {n} lines");
    }
}

#[test]
fn halfway_line_is_clipped_at_both_cones() {
    // 5 m before the halfway line, facing it: its ends (±10 m to the side) are at ±63°, so
    // both ends are clipped onto the ±60° planes.
    let (_server, mut a) = robot_at(
        &["--train", "--ground-truth", "--vision-noise", "off"],
        -5.0,
        0.0,
        -90.0,
    );
    let p = next_vision(&mut a);
    let cam = head_pose(&p);
    let halfway = vision(&p)
        .lines()
        .find(|(a, b)| {
            let (wa, wb) = (world_of(&cam, a), world_of(&cam, b));
            wa.x.abs() < 0.05 && wb.x.abs() < 0.05
        })
        .expect("halfway line seen");
    let (left, right) = if halfway.0.horizontal > 0.0 {
        halfway
    } else {
        (halfway.1, halfway.0)
    };
    assert!((left.horizontal - 60.0).abs() < 0.1, "{left:?}");
    assert!((right.horizontal + 60.0).abs() < 0.1, "{right:?}");
}

#[test]
fn noise_matches_simspark_sigmas() {
    let (_server, mut a) = robot_at(
        &[
            "--train",
            "--ground-truth",
            "--vision-noise",
            "on",
            "--seed",
            "5",
        ],
        -8.0,
        0.0,
        -90.0,
    );
    // Per landmark: errors (seen − computed) of D in % of D, H and V in degrees.
    let mut errors: Vec<(&str, [f64; 3], f64)> = Vec::new();
    let frames = 150;
    for _ in 0..frames {
        let p = next_vision(&mut a);
        let cam = head_pose(&p);
        for (name, pos) in LANDMARKS {
            let Some(got) = vision(&p).object(name) else {
                continue;
            };
            let want = polar_of(&cam, pos);
            errors.push((
                name,
                [
                    (got.distance - want.distance) / want.distance * 100.0,
                    got.horizontal - want.horizontal,
                    got.vertical - want.vertical,
                ],
                want.distance,
            ));
        }
    }
    let names: std::collections::BTreeSet<&str> = errors.iter().map(|e| e.0).collect();
    assert_eq!(names.len(), 4, "{names:?}");
    let n = errors.len() as f64;
    let mean_d = errors.iter().map(|e| e.2).sum::<f64>() / n;
    // Rounding to 2 decimals adds a uniform error of variance 0.01²/12.
    let q = 0.01 / 12f64.sqrt();
    let sigma = [
        (0.0965f64.powi(2) + (q / mean_d * 100.0).powi(2)).sqrt(),
        (0.1480f64.powi(2) + q * q).sqrt(),
        (0.1225f64.powi(2) + q * q).sqrt(),
    ];
    // The fixed calibration error (±5 mm per axis) biases each landmark by at most this much
    // (the distance in %, the angles in degrees), at the nearest landmark distance used.
    let c = 0.005 * 3f64.sqrt();
    let nearest = errors.iter().map(|e| e.2).fold(f64::INFINITY, f64::min);
    let bias = [
        c / nearest * 100.0,
        (c / nearest).to_degrees(),
        (c / nearest).to_degrees(),
    ];
    for k in 0..3 {
        let mean = errors.iter().map(|e| e.1[k]).sum::<f64>() / n;
        // σ about each landmark's own mean: the calibration bias is constant per landmark.
        let mut ss = 0.0;
        for name in &names {
            let xs: Vec<f64> = errors
                .iter()
                .filter(|e| e.0 == *name)
                .map(|e| e.1[k])
                .collect();
            let m = xs.iter().sum::<f64>() / xs.len() as f64;
            ss += xs.iter().map(|x| (x - m).powi(2)).sum::<f64>();
        }
        let sd = (ss / (n - names.len() as f64)).sqrt();
        let se = sigma[k] / n.sqrt();
        assert!(
            mean.abs() <= bias[k] + 4.0 * se,
            "value {k}: mean error {mean} (bias bound {}, se {se})",
            bias[k]
        );
        assert!(
            (sd / sigma[k] - 1.0).abs() < 0.15,
            "value {k}: σ {sd} vs {} over {n} samples",
            sigma[k]
        );
        eprintln!(
            "value {k}: mean {mean:.4} σ {sd:.4} (expected {:.4}), n {n}",
            sigma[k]
        );
    }
}

#[test]
fn the_same_seed_gives_the_same_vision() {
    let run = |seed: &str| {
        let (_server, mut a) = robot_at(&["--train", "--seed", seed], -5.0, 0.0, -90.0);
        (0..3)
            .map(|_| vision(&next_vision(&mut a)).clone())
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (run("3"), run("3"), run("4"));
    assert_eq!(a, b);
    assert_ne!(a, c);
}
