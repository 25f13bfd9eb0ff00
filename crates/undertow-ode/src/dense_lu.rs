//! Dense square matrices and their LU factorization with partial pivoting: the Newton matrix
//! of systems that declare no Jacobian band, and any small dense system (the scene graph's
//! coupling of tether ends through a body).

use crate::band_lu::Singular;

/// A dense `n x n` matrix, column-major.
#[derive(Debug, Clone)]
pub struct DenseMatrix {
    n: usize,
    data: Vec<f64>,
}

impl DenseMatrix {
    /// A zero matrix.
    pub fn zeros(n: usize) -> Self {
        Self {
            n,
            data: vec![0.0; n * n],
        }
    }

    /// The dimension.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Entry (i, j).
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[j * self.n + i]
    }

    /// Sets entry (i, j).
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[j * self.n + i] = v;
    }

    /// Column j.
    pub fn col_mut(&mut self, j: usize) -> &mut [f64] {
        &mut self.data[j * self.n..(j + 1) * self.n]
    }
}

/// LU factors `P A = L U`, unit lower L below the diagonal, U on and above it.
#[derive(Debug, Clone)]
pub struct DenseLu {
    n: usize,
    lu: Vec<f64>,
    ipiv: Vec<usize>,
}

impl DenseLu {
    /// Storage for the factors of an `n x n` matrix.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            lu: vec![0.0; n * n],
            ipiv: vec![0; n],
        }
    }

    /// Factorizes `a` itself.
    pub fn factor(&mut self, a: &DenseMatrix) -> Result<(), Singular> {
        debug_assert_eq!(a.n, self.n);
        self.lu.copy_from_slice(&a.data);
        self.factor_in_place()
    }

    /// Factorizes `I - scale * a` (the Newton iteration matrix of an implicit stage).
    pub fn factor_shifted(&mut self, a: &DenseMatrix, scale: f64) -> Result<(), Singular> {
        debug_assert_eq!(a.n, self.n);
        let n = self.n;
        for (m, &v) in self.lu.iter_mut().zip(&a.data) {
            *m = -scale * v;
        }
        for j in 0..n {
            self.lu[j * n + j] += 1.0;
        }
        self.factor_in_place()
    }

    /// Factorizes the matrix held in `lu` (column-wise, unblocked).
    fn factor_in_place(&mut self) -> Result<(), Singular> {
        lu_in_place(&mut self.lu, self.n, &mut self.ipiv).map_err(|column| Singular { column })
    }

    /// Solves `A x = b` in place with the last factorization (`b` of length `n`).
    pub fn solve(&self, b: &mut [f64]) {
        lu_solve(&self.lu, self.n, &self.ipiv, b);
    }
}

/// LU with partial pivoting of the `n x n` column-major `a` in place (column-wise,
/// unblocked); `Err(j)` for a zero pivot in column j.
pub(crate) fn lu_in_place(a: &mut [f64], n: usize, ipiv: &mut [usize]) -> Result<(), usize> {
    for j in 0..n {
        let col = j * n;
        let (mut p, mut best) = (j, a[col + j].abs());
        for i in j + 1..n {
            let v = a[col + i].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        ipiv[j] = p;
        if best == 0.0 || best.is_nan() {
            return Err(j);
        }
        if p != j {
            for c in 0..n {
                a.swap(c * n + j, c * n + p);
            }
        }
        let inv = 1.0 / a[col + j];
        for i in j + 1..n {
            a[col + i] *= inv;
        }
        for c in j + 1..n {
            let u = a[c * n + j];
            if u != 0.0 {
                for i in j + 1..n {
                    a[c * n + i] -= a[col + i] * u;
                }
            }
        }
    }
    Ok(())
}

/// Solves with [`lu_in_place`]'s factors, `b` of length n in place.
pub(crate) fn lu_solve(lu: &[f64], n: usize, ipiv: &[usize], b: &mut [f64]) {
    for (j, &p) in ipiv.iter().enumerate().take(n) {
        b.swap(j, p);
    }
    for j in 0..n {
        let bj = b[j];
        for i in j + 1..n {
            b[i] -= lu[j * n + i] * bj;
        }
    }
    for j in (0..n).rev() {
        b[j] /= lu[j * n + j];
        let bj = b[j];
        for i in 0..j {
            b[i] -= lu[j * n + i] * bj;
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index notation mirrors the matrix algebra
mod tests {
    use super::*;

    #[test]
    fn dense_lu_solves_a_system_that_needs_pivoting() {
        // I - A = [[0, 2, 1], [1, 1, 0], [3, 0, 1]] (zero leading entry).
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let mut a = DenseMatrix::zeros(3);
        for j in 0..3 {
            for i in 0..3 {
                a.col_mut(j)[i] = if i == j { 1.0 } else { 0.0 } - m[i][j];
            }
        }
        let mut lu = DenseLu::new(3);
        lu.factor_shifted(&a, 1.0).unwrap();
        let x_true = [1.0, -2.0, 3.0];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| m[i][j] * x_true[j]).sum())
            .collect();
        lu.solve(&mut b);
        for i in 0..3 {
            assert!((b[i] - x_true[i]).abs() < 1e-14, "{b:?}");
        }
    }

    #[test]
    fn dense_lu_factors_a_matrix_itself() {
        // [[0, 2, 1], [1, 1, 0], [3, 0, 1]] x = [5, 3, 6] -> x = (1.4, 1.6, 1.8): the zero
        // leading entry needs a row interchange.
        let m = [[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [3.0, 0.0, 1.0]];
        let mut a = DenseMatrix::zeros(3);
        for i in 0..3 {
            for j in 0..3 {
                a.set(i, j, m[i][j]);
            }
        }
        let mut lu = DenseLu::new(3);
        lu.factor(&a).unwrap();
        let mut x = [5.0, 3.0, 6.0];
        lu.solve(&mut x);
        for (got, want) in x.iter().zip([1.4, 1.6, 1.8]) {
            assert!((got - want).abs() < 1e-12, "{x:?}");
        }
        let mut singular = DenseMatrix::zeros(2);
        for (i, j, v) in [(0, 0, 1.0), (0, 1, 2.0), (1, 0, 2.0), (1, 1, 4.0)] {
            singular.set(i, j, v);
        }
        assert_eq!(lu_of(&singular), Err(Singular { column: 1 }));
    }

    fn lu_of(a: &DenseMatrix) -> Result<(), Singular> {
        DenseLu::new(a.n()).factor(a)
    }

    #[test]
    fn dense_lu_reports_a_singular_matrix() {
        let mut a = DenseMatrix::zeros(2);
        a.col_mut(0)[0] = 1.0;
        a.col_mut(1)[1] = 1.0;
        let mut lu = DenseLu::new(2);
        assert!(lu.factor_shifted(&a, 1.0).is_err());
    }
}
