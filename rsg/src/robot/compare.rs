//! Comparing two robots: bodies matched by part name, joints by perceptor name.

use nalgebra::Vector3;

use super::PhysicsView;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

fn opt(what: &str, a: Option<f64>, b: Option<f64>, tol: f64, out: &mut Vec<String>) {
    match (a, b) {
        (Some(x), Some(y)) if close(x, y, tol) => {}
        (None, None) => {}
        _ => out.push(format!("{what}: {a:?} != {b:?}")),
    }
}

fn vec3(
    what: &str,
    a: Option<Vector3<f64>>,
    b: Option<Vector3<f64>>,
    tol: f64,
    out: &mut Vec<String>,
) {
    match (a, b) {
        (Some(x), Some(y)) if (0..3).all(|i| close(x[i], y[i], tol)) => {}
        (None, None) => {}
        _ => out.push(format!("{what}: {a:?} != {b:?}")),
    }
}

/// Lists every difference larger than `tol` between two robots: the sets of
/// body and joint names, each body's mass, shape size and world position,
/// and each joint's kind, attached parts, world anchor, axes, stops and max speeds.
/// An empty list means the robots agree.
pub fn robot_differences(a: &PhysicsView, b: &PhysicsView, tol: f64) -> Vec<String> {
    let mut out = Vec::new();
    let names = |v: &PhysicsView| {
        let mut n: Vec<String> = v.bodies.iter().map(|b| b.name.clone()).collect();
        n.sort();
        n
    };
    if names(a) != names(b) {
        out.push(format!(
            "body sets differ: {:?} vs {:?}",
            names(a),
            names(b)
        ));
    }
    for ba in &a.bodies {
        let Some(bb) = b.body(&ba.name) else { continue };
        let w = |f: &str| format!("body {} {f}", ba.name);
        opt(&w("mass"), ba.mass, bb.mass, tol, &mut out);
        match (ba.shape, bb.shape) {
            (Some(sa), Some(sb)) => {
                let (za, zb) = (sa.size(), sb.size());
                if sa.kind() != sb.kind()
                    || za.len() != zb.len()
                    || za.iter().zip(&zb).any(|(x, y)| !close(*x, *y, tol))
                {
                    out.push(format!("{}: {sa:?} != {sb:?}", w("shape")));
                }
            }
            (None, None) => {}
            (x, y) => out.push(format!("{}: {x:?} != {y:?}", w("shape"))),
        }
        vec3(
            &w("position"),
            Some(ba.pose.translation.vector),
            Some(bb.pose.translation.vector),
            tol,
            &mut out,
        );
    }
    let perceptors = |v: &PhysicsView| {
        let mut n: Vec<Option<String>> = v.joints.iter().map(|j| j.perceptor.clone()).collect();
        n.sort();
        n
    };
    if perceptors(a) != perceptors(b) {
        out.push(format!(
            "joint sets differ: {:?} vs {:?}",
            perceptors(a),
            perceptors(b)
        ));
    }
    let part =
        |v: &PhysicsView, i: Option<usize>| i.and_then(|i| v.bodies.get(i)).map(|b| b.name.clone());
    for ja in &a.joints {
        let Some(p) = ja.perceptor.as_deref() else {
            continue;
        };
        let Some(jb) = b.joint(p) else { continue };
        let w = |f: &str| format!("joint {p} {f}");
        if ja.kind != jb.kind {
            out.push(format!("{}: {:?} != {:?}", w("kind"), ja.kind, jb.kind));
        }
        if ja.effector != jb.effector {
            out.push(format!(
                "{}: {:?} != {:?}",
                w("effector"),
                ja.effector,
                jb.effector
            ));
        }
        if part(a, ja.child) != part(b, jb.child) || part(a, ja.parent) != part(b, jb.parent) {
            out.push(format!("{}: attached parts differ", w("attach")));
        }
        vec3(
            &w("anchor"),
            ja.anchor.map(|p| p.coords),
            jb.anchor.map(|p| p.coords),
            tol,
            &mut out,
        );
        if ja.axes.len() != jb.axes.len() {
            out.push(format!("{}: axis counts differ", w("axes")));
        }
        for (i, (xa, xb)) in ja.axes.iter().zip(&jb.axes).enumerate() {
            vec3(
                &w(&format!("axis{i}")),
                xa.direction,
                xb.direction,
                tol,
                &mut out,
            );
            opt(
                &w(&format!("low{i}")),
                xa.low_stop_deg,
                xb.low_stop_deg,
                tol,
                &mut out,
            );
            opt(
                &w(&format!("high{i}")),
                xa.high_stop_deg,
                xb.high_stop_deg,
                tol,
                &mut out,
            );
            opt(
                &w(&format!("speed{i}")),
                xa.max_speed,
                xb.max_speed,
                tol,
                &mut out,
            );
            opt(
                &w(&format!("fmax{i}")),
                xa.max_motor_force,
                xb.max_motor_force,
                tol,
                &mut out,
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{SearchPath, load_robot};

    #[test]
    fn detects_a_single_perturbed_value() {
        let a = load_robot(&SearchPath::new(), crate::NAO_HETERO, &["0".into()]).unwrap();
        assert!(robot_differences(&a, &a, 1e-6).is_empty());

        let mut b = a.clone();
        b.bodies[5].mass = b.bodies[5].mass.map(|m| m + 2e-6);
        assert_eq!(robot_differences(&a, &b, 1e-6).len(), 1);

        let mut b = a.clone();
        b.joints[3].axes[0].max_speed = b.joints[3].axes[0].max_speed.map(|s| s + 1e-5);
        assert_eq!(robot_differences(&a, &b, 1e-6).len(), 1);

        let mut b = a.clone();
        if let Some(p) = b.joints[10].anchor.as_mut() {
            p.z += 1e-5;
        }
        assert_eq!(robot_differences(&a, &b, 1e-6).len(), 1);

        let mut b = a.clone();
        b.joints.pop();
        assert!(!robot_differences(&a, &b, 1e-6).is_empty());
    }
}
