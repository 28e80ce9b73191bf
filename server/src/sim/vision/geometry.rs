//! Camera-frame geometry of the restricted vision perceptor (facts §2.4): polar coordinates,
//! the view test and the clipping of line segments against the view pyramid.
//!
//! The camera frame is the head's body frame: x right, y forward (the optical axis), z up.

use nalgebra::Vector3;
use spark_protocol::agent::Polar;

/// Half of each 120° view cone, degrees (SimSpark uses integer halves).
pub const HALF_CONE_DEG: f64 = 60.0;

/// Focal length of the pinhole model the line clipping uses, m. Only its near plane depends
/// on it; the side planes of the pyramid do not.
pub const FOCAL_LENGTH: f64 = 0.1;

/// Objects this close to the camera or closer are not reported (the own head).
pub const MIN_DISTANCE: f64 = 0.1;

/// Slack for the visibility test of clipped line ends, degrees: a clipped end lies on a side
/// plane of the pyramid, where rounding alone would put it outside half the time.
const CLIP_SLACK_DEG: f64 = 1e-6;

/// An angle in degrees normalised to (−180, 180].
pub fn normalize_deg(a: f64) -> f64 {
    let r = a.rem_euclid(360.0);
    if r > 180.0 { r - 360.0 } else { r }
}

/// Spherical coordinates of a camera-frame vector: distance, H = atan2(y, x) − 90°
/// (0 ahead, positive left), V = atan2(z, √(x² + y²)) (positive up).
pub fn polar(v: &Vector3<f64>) -> Polar {
    Polar {
        distance: v.norm(),
        horizontal: normalize_deg(v.y.atan2(v.x).to_degrees() - 90.0),
        vertical: v.z.atan2(v.x.hypot(v.y)).to_degrees(),
    }
}

/// Whether a point at these angles is inside both view cones.
pub fn in_view(p: &Polar) -> bool {
    p.horizontal.abs() <= HALF_CONE_DEG && p.vertical.abs() <= HALF_CONE_DEG
}

fn in_view_with_slack(p: &Polar) -> bool {
    p.horizontal.abs() <= HALF_CONE_DEG + CLIP_SLACK_DEG
        && p.vertical.abs() <= HALF_CONE_DEG + CLIP_SLACK_DEG
}

/// The camera-frame segment `a`–`b` as the camera reports it: unchanged if both ends are in
/// view; otherwise clipped against the view pyramid (side planes |x| ≤ y·tan 60°,
/// |z| ≤ y·tan 60°, near plane y ≥ focal length) and kept only if both clipped ends are in
/// view. `None` if nothing of it is visible.
pub fn clip_line(a: Vector3<f64>, b: Vector3<f64>) -> Option<(Vector3<f64>, Vector3<f64>)> {
    if in_view(&polar(&a)) && in_view(&polar(&b)) {
        return Some((a, b));
    }
    let (ca, cb) = clip_to_pyramid(a, b)?;
    (in_view_with_slack(&polar(&ca)) && in_view_with_slack(&polar(&cb))).then_some((ca, cb))
}

/// Liang–Barsky clipping of a segment against the view pyramid (each plane as n·p + c ≥ 0).
pub fn clip_to_pyramid(a: Vector3<f64>, b: Vector3<f64>) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let t = HALF_CONE_DEG.to_radians().tan();
    let planes = [
        (Vector3::new(-1.0, t, 0.0), 0.0),
        (Vector3::new(1.0, t, 0.0), 0.0),
        (Vector3::new(0.0, t, -1.0), 0.0),
        (Vector3::new(0.0, t, 1.0), 0.0),
        (Vector3::new(0.0, 1.0, 0.0), -FOCAL_LENGTH),
    ];
    let (mut enter, mut exit) = (0.0f64, 1.0f64);
    for (n, c) in planes {
        let da = n.dot(&a) + c;
        let db = n.dot(&b) + c;
        match (da < 0.0, db < 0.0) {
            (true, true) => return None,
            (false, false) => {}
            (true, false) => enter = enter.max(da / (da - db)),
            (false, true) => exit = exit.min(da / (da - db)),
        }
        if enter > exit {
            return None;
        }
    }
    let d = b - a;
    Some((a + d * enter, a + d * exit))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    #[test]
    fn polar_conventions() {
        let p = polar(&v(0.0, 2.0, 0.0));
        assert!((p.distance - 2.0).abs() < 1e-12 && p.horizontal.abs() < 1e-12);
        // Positive H to the left (−x), positive V up.
        assert!((polar(&v(-1.0, 1.0, 0.0)).horizontal - 45.0).abs() < 1e-9);
        assert!((polar(&v(1.0, 1.0, 0.0)).horizontal + 45.0).abs() < 1e-9);
        assert!((polar(&v(0.0, 1.0, 1.0)).vertical - 45.0).abs() < 1e-9);
        // Straight behind is +180, not -180.
        assert!((polar(&v(0.0, -1.0, 0.0)).horizontal - 180.0).abs() < 1e-9);
        assert_eq!(normalize_deg(-180.0), 180.0);
        assert_eq!(normalize_deg(540.0), 180.0);
        assert!((normalize_deg(-190.0) - 170.0).abs() < 1e-12);
    }

    #[test]
    fn visible_segment_is_unchanged() {
        let (a, b) = (v(-1.0, 5.0, -0.5), v(2.0, 8.0, -0.5));
        assert_eq!(clip_line(a, b), Some((a, b)));
    }

    #[test]
    fn segment_behind_is_dropped() {
        assert_eq!(clip_line(v(-3.0, -1.0, -0.5), v(3.0, -1.0, -0.5)), None);
        // Beside the camera, left of the left plane all along.
        assert_eq!(clip_line(v(-5.0, 1.0, -0.5), v(-9.0, 4.0, -0.5)), None);
    }

    #[test]
    fn crossing_segment_is_clipped_to_both_side_planes() {
        // A line 4 m ahead running from far right to far left: clipped where |x| = y·tan 60.
        let (a, b) = clip_line(v(50.0, 4.0, -0.5), v(-50.0, 4.0, -0.5)).expect("visible");
        let (pa, pb) = (polar(&a), polar(&b));
        assert!((pa.horizontal + 60.0).abs() < 1e-6, "{pa:?}");
        assert!((pb.horizontal - 60.0).abs() < 1e-6, "{pb:?}");
        let x = 4.0 * 60f64.to_radians().tan();
        assert!((a.x - x).abs() < 1e-9 && (b.x + x).abs() < 1e-9);
        assert!((a.y - 4.0).abs() < 1e-12 && (a.z + 0.5).abs() < 1e-12);
    }

    #[test]
    fn segment_from_behind_is_cut_where_it_enters_the_view() {
        // From behind the camera to a point ahead: the kept part starts on a plane.
        let (a, b) = clip_line(v(0.0, -5.0, -0.5), v(0.0, 5.0, -0.5)).expect("visible");
        assert_eq!(b, v(0.0, 5.0, -0.5));
        let pa = polar(&a);
        // The ground line enters the view through the bottom plane z = −y·tan 60.
        assert!((a.y - 0.5 / 60f64.to_radians().tan()).abs() < 1e-9, "{a:?}");
        assert!((pa.vertical + 60.0).abs() < 1e-6 && pa.horizontal.abs() < 1e-9);
    }

    #[test]
    fn clipped_ends_stay_within_both_cones() {
        // A fan of ground segments through the camera's neighbourhood in every direction.
        for i in 0..72 {
            let ang = (i as f64 * 5.0).to_radians();
            let c = v(3.0 * ang.cos(), 3.0 * ang.sin(), -0.5);
            let d = v(-ang.sin(), ang.cos(), 0.0) * 20.0;
            if let Some((a, b)) = clip_line(c - d, c + d) {
                for p in [polar(&a), polar(&b)] {
                    assert!(
                        p.horizontal.abs() <= 60.0 + 1e-6 && p.vertical.abs() <= 60.0 + 1e-6,
                        "{i}: {p:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn degenerate_inputs_do_not_panic() {
        let z = v(0.0, 0.0, 0.0);
        assert_eq!(clip_line(z, z), None);
        let n = v(f64::NAN, 1.0, 0.0);
        let _ = clip_line(n, v(0.0, 1.0, 0.0));
    }
}
