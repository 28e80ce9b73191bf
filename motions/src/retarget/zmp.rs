//! A walk's centre of mass planned so that its zero-moment point stays on the standing feet.
//!
//! A retargeted walk keeps the human's timing on a body a quarter of the size, so the Nao's
//! pendulum (ω = √(g/z) ≈ 6 rad/s at its 0.26 m CoM height) swings about as fast as the steps
//! change sides (5.5 rad/s for 02_01's 0.57 s steps): neither the human's CoM path scaled down
//! (over the support in 54 % of 02_01's frames; open loop the robot fell after 1.0 s) nor a static
//! CoM over the stance foot fits. The linear inverted pendulum does: with the ZMP reference `p` on
//! the standing sole and moving across in double support, the CoM `x` obeys
//! `p = x − (z/g)·ẍ`. Written with central differences over the whole clip, that is one
//! tridiagonal system per axis, solved with the CoM at rest over the ZMP at both ends (a
//! boundary-value form of Kajita's preview control: the whole future is known).

use nalgebra::{Isometry3, Point3, Vector3};

use super::legs::LegTargets;
use crate::clip::DT;
use crate::nao::NaoModel;

/// Standard gravity (m/s²).
const G: f64 = 9.81;

/// Share of the pendulum plan a walk's CoM follows along the direction of travel (across it, the
/// whole plan). A robot put at a walk's first pose stands still where the person was moving, so
/// along the walk neither extreme works. Measured on 02_01 played open loop on the ODE physics,
/// cycle repeated for 10 s after a 1.5 s lead-in: with none of the plan the robot fell backwards
/// over its front foot as the rear one lifted (after 0.5 s of walking), with all of it the torso
/// ran ahead of the rear foot and dragged it 9.5 cm; 0.3 walked the whole 10 s at 1.2 times the
/// source's speed (2.9 m), 0.5 and 0.7 fell within 1 s there (at the source's speed 0.5 and 0.7
/// walked 8-10 s, 0.3 fell after 4 s).
const SAGITTAL_ZMP: f64 = 0.3;

/// The pendulum CoM path (xy per frame) of a walk whose feet go where `leg_t` puts them, standing
/// where `stance` says; `soles` are each foot's sole corners relative to its ankle, and the CoM
/// height is the model's with straight legs at the clip's median torso height.
pub(super) fn plan(
    model: &NaoModel,
    leg_t: &[[LegTargets; 2]],
    stance: &[Vec<bool>],
    soles: &[Vec<Vector3<f64>>; 2],
    torso_pos: &[Point3<f64>],
) -> Vec<[f64; 2]> {
    let centre = soles
        .each_ref()
        .map(|o| o.iter().fold(Vector3::zeros(), |a, c| a + c) / o.len().max(1) as f64);
    let sole: Vec<[[f64; 2]; 2]> = leg_t
        .iter()
        .map(|t| {
            [0, 1].map(|s| {
                let c = t[s].ankle + t[s].foot * centre[s];
                [c.x, c.y]
            })
        })
        .collect();
    let zmp = zmp_reference(&[stance[0].clone(), stance[1].clone()], &sole);
    let mut tz: Vec<f64> = torso_pos.iter().map(|p| p.z).collect();
    tz.sort_by(f64::total_cmp);
    let stand = Isometry3::translation(0.0, 0.0, tz.get(tz.len() / 2).copied().unwrap_or(0.0));
    let zero = vec![0.0; model.joints.len()];
    let height = model.com(&model.deltas(&stand, &zero)).z;
    com_path(&zmp, height, DT)
}

/// Where a walk's CoM is to be in a frame whose unplanned solve put it at `com`, with the
/// pendulum plan at `planned` and the walk going `along`: the whole plan across the walk,
/// [`SAGITTAL_ZMP`] of it along. Also returns the shift from `com` (xy, z = 0).
pub(super) fn com_target(
    planned: [f64; 2],
    com: &Point3<f64>,
    along: &Vector3<f64>,
) -> ([f64; 2], Vector3<f64>) {
    let across = Vector3::new(-along.y, along.x, 0.0);
    let d = Vector3::new(planned[0] - com.x, planned[1] - com.y, 0.0);
    let shift = across * d.dot(&across) + along * (SAGITTAL_ZMP * d.dot(along));
    ([com.x + shift.x, com.y + shift.y], shift)
}

/// The CoM path (xy per frame) whose pendulum ZMP is `zmp`, at CoM height `height` (m), frames
/// `dt` seconds apart.
pub(super) fn com_path(zmp: &[[f64; 2]], height: f64, dt: f64) -> Vec<[f64; 2]> {
    let n = zmp.len();
    let mut out = vec![[0.0; 2]; n];
    if n < 3 {
        out.copy_from_slice(zmp);
        return out;
    }
    let a = height / (G * dt * dt);
    for axis in 0..2 {
        let p: Vec<f64> = zmp.iter().map(|z| z[axis]).collect();
        let x = solve_tridiagonal(&p, a);
        for (o, v) in out.iter_mut().zip(x) {
            o[axis] = v;
        }
    }
    out
}

/// Solves `-a·x[k-1] + (1+2a)·x[k] - a·x[k+1] = p[k]` inside, `x = p` at both ends (Thomas
/// algorithm; the matrix is strictly diagonally dominant, so it is stable without pivoting).
fn solve_tridiagonal(p: &[f64], a: f64) -> Vec<f64> {
    let n = p.len();
    let (lower, diag, upper) = (-a, 1.0 + 2.0 * a, -a);
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    // Row 0: x0 = p0.
    c[0] = 0.0;
    d[0] = p[0];
    for k in 1..n {
        let (l, m, u) = if k + 1 == n {
            (0.0, 1.0, 0.0)
        } else {
            (lower, diag, upper)
        };
        let denom = m - l * c[k - 1];
        c[k] = u / denom;
        d[k] = (p[k] - l * d[k - 1]) / denom;
    }
    let mut x = vec![0.0; n];
    x[n - 1] = d[n - 1];
    for k in (0..n - 1).rev() {
        x[k] = d[k] - c[k] * x[k + 1];
    }
    x
}

/// The ZMP reference per frame from which feet stand (`stance[side][k]`) and where each stands
/// (`sole[k][side]`, the sole's centre): on the standing sole in single support, moving linearly
/// from the last single-support foot to the next across a double support (from or to the two
/// feet's midpoint where there is none), and held where neither stands.
pub(super) fn zmp_reference(stance: &[Vec<bool>; 2], sole: &[[[f64; 2]; 2]]) -> Vec<[f64; 2]> {
    let n = sole.len();
    let single = |k: usize| match (stance[0][k], stance[1][k]) {
        (true, false) => Some(0),
        (false, true) => Some(1),
        _ => None,
    };
    let mid = |k: usize| {
        let [l, r] = sole[k];
        [(l[0] + r[0]) / 2.0, (l[1] + r[1]) / 2.0]
    };
    let mut out = vec![[0.0; 2]; n];
    let mut k = 0;
    let mut held = mid(0);
    while k < n {
        if let Some(s) = single(k) {
            out[k] = sole[k][s];
            held = out[k];
            k += 1;
            continue;
        }
        let e = (k..n).find(|&j| single(j).is_some()).unwrap_or(n);
        let both = (k..e).all(|j| stance[0][j] && stance[1][j]);
        let from = if k > 0 { held } else { mid(k) };
        let to = if e < n {
            single(e).map_or(mid(e), |s| sole[e][s])
        } else {
            mid(n - 1)
        };
        for (j, o) in out.iter_mut().enumerate().take(e).skip(k) {
            *o = if both || k == 0 {
                let w = (j + 1 - k) as f64 / (e - k + 1) as f64;
                [
                    from[0] + (to[0] - from[0]) * w,
                    from[1] + (to[1] - from[1]) * w,
                ]
            } else {
                from
            };
        }
        k = e;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_constant_zmp_keeps_the_com_over_it() {
        let x = com_path(&vec![[0.1, -0.2]; 40], 0.26, 0.02);
        assert!(
            x.iter()
                .all(|p| (p[0] - 0.1).abs() < 1e-12 && (p[1] + 0.2).abs() < 1e-12)
        );
    }

    #[test]
    fn the_planned_com_has_the_asked_zmp() {
        // ZMP alternating between two feet 10 cm apart every 0.5 s.
        let zmp: Vec<[f64; 2]> = (0..200)
            .map(|k| [if (k / 25) % 2 == 0 { 0.05 } else { -0.05 }, 0.0])
            .collect();
        let (h, dt) = (0.26, 0.02);
        let x = com_path(&zmp, h, dt);
        for k in 1..199 {
            let acc = (x[k + 1][0] - 2.0 * x[k][0] + x[k - 1][0]) / (dt * dt);
            let p = x[k][0] - h / G * acc;
            assert!(
                (p - zmp[k][0]).abs() < 1e-9,
                "frame {k}: {p} vs {}",
                zmp[k][0]
            );
        }
        // Away from the ends (where it stands over the ZMP) the CoM sways less than the feet
        // are apart.
        let peak = x[50..150].iter().map(|p| p[0].abs()).fold(0.0, f64::max);
        assert!(peak > 0.005 && peak < 0.05, "sway {peak}");
    }
}
