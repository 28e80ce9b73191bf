//! Support polygons: convex hull of sole corners and the point-in-polygon test.

use nalgebra::Point3;

/// Convex hull (counter-clockwise, Andrew's monotone chain) of points projected on the ground.
pub fn convex_hull(pts: &[Point3<f64>]) -> Vec<[f64; 2]> {
    let mut p: Vec<[f64; 2]> = pts.iter().map(|q| [q.x, q.y]).collect();
    p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    p.dedup();
    if p.len() < 3 {
        return p;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut h: Vec<[f64; 2]> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in it {
            while h.len() >= start + 2 && cross(h[h.len() - 2], h[h.len() - 1], q) <= 0.0 {
                h.pop();
            }
            h.push(q);
        }
        h.pop();
    }
    h
}

/// Signed distance of `p` inside a counter-clockwise convex polygon (positive inside).
pub fn inside_distance(hull: &[[f64; 2]], p: [f64; 2]) -> f64 {
    if hull.len() < 3 {
        return f64::NEG_INFINITY;
    }
    let mut d = f64::INFINITY;
    for i in 0..hull.len() {
        let a = hull[i];
        let b = hull[(i + 1) % hull.len()];
        let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
        let len = (ex * ex + ey * ey).sqrt().max(1e-12);
        d = d.min((ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len);
    }
    d
}

/// `None` when `p` is at least `margin` inside; otherwise a nearby point that is (found by moving
/// towards the centroid, which is exact enough for small corrections iterated by the caller).
pub fn inside_or_project(hull: &[[f64; 2]], p: [f64; 2], margin: f64) -> Option<[f64; 2]> {
    if hull.len() < 3 || inside_distance(hull, p) >= margin {
        return None;
    }
    let c = hull
        .iter()
        .fold([0.0, 0.0], |a, q| [a[0] + q[0], a[1] + q[1]]);
    let c = [c[0] / hull.len() as f64, c[1] / hull.len() as f64];
    if inside_distance(hull, c) < margin {
        return Some(c);
    }
    // Bisection along p → c for the point at exactly the margin.
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..30 {
        let m = 0.5 * (lo + hi);
        let q = [p[0] + (c[0] - p[0]) * m, p[1] + (c[1] - p[1]) * m];
        if inside_distance(hull, q) >= margin {
            hi = m
        } else {
            lo = m
        }
    }
    let m = hi + 0.02 * (1.0 - hi);
    Some([p[0] + (c[0] - p[0]) * m, p[1] + (c[1] - p[1]) * m])
}
