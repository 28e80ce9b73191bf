//! Cholesky factorisation and solve on row-major slices (the dense solver and the Schur
//! complement of loop rows) and a fixed-size 6×6 inverse (the tree solver's blocks).

/// In-place Cholesky factorisation `A = L Lᵀ` of the symmetric positive definite `n×n` matrix
/// in `a` (row-major; only the lower triangle is read, L is written there). `false` if a pivot
/// is not positive (the matrix is not positive definite to working precision).
pub(crate) fn cholesky(a: &mut [f64], n: usize) -> bool {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        let inv = 1.0 / d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s * inv;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place (`x` holds `b` on entry) with the factor from [`cholesky`].
pub(crate) fn cholesky_solve(l: &[f64], n: usize, x: &mut [f64]) {
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[i * n + k] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
}

/// The inverse of a symmetric positive definite 6×6 matrix (only its lower triangle is read),
/// by Cholesky `A = L Lᵀ`, `M = L⁻¹`, `A⁻¹ = Mᵀ M`: the tree solver inverts one such block
/// per node and round. Every loop runs over all six indices (the entries a triangular loop
/// would skip are zero at that point, so the sums are the same) so that the compiler unrolls
/// and vectorises them. `None` if a pivot is not positive.
pub(crate) fn spd_inverse6(a: &nalgebra::Matrix6<f64>) -> Option<nalgebra::Matrix6<f64>> {
    let mut l = [[0.0f64; 6]; 6];
    for j in 0..6 {
        let lj = l[j];
        let d = a[(j, j)] - dot(&lj, &lj);
        if !(d > 0.0 && d.is_finite()) {
            return None;
        }
        let dj = d.sqrt();
        l[j][j] = dj;
        let inv = 1.0 / dj;
        let lj = l[j];
        for i in j + 1..6 {
            l[i][j] = (a[(i, j)] - dot(&l[i], &lj)) * inv;
        }
    }
    // M = L⁻¹, lower triangular; column by column below the diagonal.
    let mut m = [[0.0f64; 6]; 6];
    for i in 0..6 {
        m[i][i] = 1.0 / l[i][i];
    }
    for i in 1..6 {
        let inv = m[i][i];
        let li = l[i];
        let row: [f64; 6] = std::array::from_fn(|j| {
            if j < i {
                let col: [f64; 6] = std::array::from_fn(|k| m[k][j]);
                -dot(&li, &col) * inv
            } else {
                m[i][j]
            }
        });
        m[i] = row;
    }
    let mut out = nalgebra::Matrix6::zeros();
    for i in 0..6 {
        let ci: [f64; 6] = std::array::from_fn(|k| m[k][i]);
        for j in 0..=i {
            let cj: [f64; 6] = std::array::from_fn(|k| m[k][j]);
            let s = dot(&ci, &cj);
            out[(i, j)] = s;
            out[(j, i)] = s;
        }
    }
    Some(out)
}

#[inline(always)]
fn dot(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverts_a_symmetric_positive_definite_6x6() {
        let b = nalgebra::Matrix6::from_fn(|i, j| ((i * 5 + j * 3) % 7) as f64 - 3.0);
        let a = b.transpose() * b + nalgebra::Matrix6::identity();
        let inv = spd_inverse6(&a).unwrap();
        assert!((a * inv - nalgebra::Matrix6::identity()).norm() < 1e-10);
        assert!(spd_inverse6(&-a).is_none());
    }

    #[test]
    fn solves_a_positive_definite_system() {
        // A = Bᵀ B + I for a fixed B.
        let n = 5;
        let b: Vec<f64> = (0..n * n)
            .map(|i| ((i * 7 % 11) as f64 - 5.0) / 3.0)
            .collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| b[k * n + i] * b[k * n + j]).sum::<f64>()
                    + if i == j { 1.0 } else { 0.0 };
            }
        }
        let rhs: Vec<f64> = (0..n).map(|i| i as f64 - 2.0).collect();
        let mut l = a.clone();
        assert!(cholesky(&mut l, n));
        let mut x = rhs.clone();
        cholesky_solve(&l, n, &mut x);
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| a[i * n + j] * x[j]).sum();
            assert!((ax - rhs[i]).abs() < 1e-10);
        }
        let mut bad = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky(&mut bad, 2));
    }
}
