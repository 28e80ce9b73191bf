//! SimSpark's 4x4 transforms as the monitor stream sends them.

use std::ops::Mul;

/// A 4x4 homogeneous transform in SimSpark's `SLT` layout: **column-major**, so elements
/// 12, 13, 14 are the translation and 0–2, 4–6, 8–10 the local x, y and z axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Matrix4(pub [f64; 16]);

impl Matrix4 {
    /// The identity transform.
    pub const IDENTITY: Matrix4 = Matrix4([
        1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);

    /// A pure translation.
    pub fn translation(x: f64, y: f64, z: f64) -> Matrix4 {
        let mut m = Self::IDENTITY;
        m.0[12] = x;
        m.0[13] = y;
        m.0[14] = z;
        m
    }

    /// The element at `row`, `col` (both 0..4; out-of-range indices wrap into range).
    pub fn get(&self, row: usize, col: usize) -> f64 {
        self.0[(col % 4) * 4 + row % 4]
    }

    /// The translation part (elements 12, 13, 14).
    pub fn position(&self) -> [f64; 3] {
        [self.0[12], self.0[13], self.0[14]]
    }

    /// Applies the transform to a point (w = 1).
    pub fn transform_point(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.0;
        [
            m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
            m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
            m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14],
        ]
    }
}

impl Default for Matrix4 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Mul for Matrix4 {
    type Output = Matrix4;

    /// `parent * local`: the world transform of a child whose local transform is `local`.
    fn mul(self, rhs: Matrix4) -> Matrix4 {
        let (a, b) = (&self.0, &rhs.0);
        let mut out = [0.0; 16];
        for col in 0..4 {
            for row in 0..4 {
                out[col * 4 + row] = (0..4).map(|k| a[k * 4 + row] * b[col * 4 + k]).sum();
            }
        }
        Matrix4(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translations_compose_and_rotation_applies() {
        let a = Matrix4::translation(1.0, 2.0, 3.0);
        let b = Matrix4::translation(10.0, 20.0, 30.0);
        assert_eq!((a * b).position(), [11.0, 22.0, 33.0]);
        // 90 degrees about z: local x -> world y.
        let rot = Matrix4([
            0.0, 1.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let world = a * rot * Matrix4::translation(1.0, 0.0, 0.0);
        assert_eq!(world.position(), [1.0, 3.0, 3.0]);
        assert_eq!(rot.transform_point([1.0, 0.0, 0.0]), [0.0, 1.0, 0.0]);
        assert_eq!(rot.get(1, 0), 1.0);
    }
}
