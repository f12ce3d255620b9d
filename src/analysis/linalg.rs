//! The little linear algebra the MANOVA needs: means, the sample covariance matrix and a
//! Cholesky solve that says when the matrix is singular.

/// The column means of `rows` (each row one observation of `p` variables).
pub fn column_means(rows: &[Vec<f64>], p: usize) -> Vec<f64> {
    let mut mean = vec![0.0; p];
    for r in rows {
        for (m, x) in mean.iter_mut().zip(r) {
            *m += x;
        }
    }
    let n = rows.len().max(1) as f64;
    mean.iter_mut().for_each(|m| *m /= n);
    mean
}

/// The sample covariance matrix (divisor n − 1) of `rows` around `mean`, row-major p × p.
// Index loops: the formulas read as written.
#[allow(clippy::needless_range_loop)]
pub fn covariance(rows: &[Vec<f64>], mean: &[f64]) -> Vec<Vec<f64>> {
    let p = mean.len();
    let mut s = vec![vec![0.0; p]; p];
    for r in rows {
        for i in 0..p {
            let di = r[i] - mean[i];
            for j in 0..=i {
                s[i][j] += di * (r[j] - mean[j]);
            }
        }
    }
    let denom = (rows.len().max(2) - 1) as f64;
    for i in 0..p {
        for j in 0..=i {
            s[i][j] /= denom;
            s[j][i] = s[i][j];
        }
    }
    s
}

/// The matrix is singular (to working precision): `pivot` is the first variable that is
/// constant or a linear combination of the ones before it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Singular {
    pub pivot: usize,
}

/// Solves `a x = b` for a symmetric positive definite `a` by Cholesky (a = L Lᵀ). A pivot
/// at or below 1e-10 of its diagonal entry (or of the largest diagonal entry, for a zero
/// one) is taken as singular.
#[allow(clippy::needless_range_loop)]
pub fn cholesky_solve(a: &[Vec<f64>], b: &[f64]) -> Result<Vec<f64>, Singular> {
    let p = b.len();
    let scale = (0..p).map(|i| a[i][i].abs()).fold(0.0f64, f64::max);
    let mut l = vec![vec![0.0; p]; p];
    for j in 0..p {
        let mut d = a[j][j];
        for k in 0..j {
            d -= l[j][k] * l[j][k];
        }
        let floor = 1e-10 * a[j][j].abs().max(1e-6 * scale);
        if d.is_nan() || d <= floor || !d.is_finite() || scale == 0.0 {
            return Err(Singular { pivot: j });
        }
        let d = d.sqrt();
        l[j][j] = d;
        for i in j + 1..p {
            let mut s = a[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            l[i][j] = s / d;
        }
    }
    // L y = b, then Lᵀ x = y.
    let mut y = vec![0.0; p];
    for i in 0..p {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = vec![0.0; p];
    for i in (0..p).rev() {
        let mut s = y[i];
        for k in i + 1..p {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    Ok(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn covariance_and_solve_match_a_hand_computation() {
        let rows = vec![
            vec![1.0, 2.0],
            vec![2.0, 1.0],
            vec![3.0, 4.0],
            vec![6.0, 5.0],
        ];
        let m = column_means(&rows, 2);
        assert_eq!(m, vec![3.0, 3.0]);
        let s = covariance(&rows, &m);
        // Σ(dx²) = 4+1+0+9 = 14, Σ(dy²) = 1+4+1+4 = 10, Σ(dx dy) = 2+2+0+6 = 10; / 3.
        assert!((s[0][0] - 14.0 / 3.0).abs() < 1e-15);
        assert!((s[1][1] - 10.0 / 3.0).abs() < 1e-15);
        assert!((s[0][1] - 10.0 / 3.0).abs() < 1e-15 && s[0][1] == s[1][0]);
        let x = cholesky_solve(&[vec![4.0, 2.0], vec![2.0, 3.0]], &[2.0, 5.0]).expect("spd");
        // [4 2; 2 3]⁻¹ [2 5] = [−0.5, 2].
        assert!(
            (x[0] + 0.5).abs() < 1e-14 && (x[1] - 2.0).abs() < 1e-14,
            "{x:?}"
        );
    }

    #[test]
    fn a_singular_matrix_is_named_by_its_pivot() {
        let a = vec![
            vec![1.0, 2.0, 0.0],
            vec![2.0, 4.0, 0.0],
            vec![0.0, 0.0, 1.0],
        ];
        assert_eq!(
            cholesky_solve(&a, &[1.0, 1.0, 1.0]),
            Err(Singular { pivot: 1 })
        );
        let zero = vec![vec![0.0; 2]; 2];
        assert!(cholesky_solve(&zero, &[0.0, 0.0]).is_err());
    }
}
