//! The LU factorization with partial pivoting of band matrices ([`BandMatrix`], undertow-core's),
//! in LAPACK's `gbtrf` storage.
//!
//! A band matrix with `kl` sub- and `ku` super-diagonals is stored column by column,
//! `kl + ku + 1` entries per column. Its LU factors need `kl` more rows: row interchanges (partial
//! pivoting within the band) widen U to `kl + ku` super-diagonals. Entry (i, j) of the factor
//! storage lives at row `kv + i - j` of column j, with `kv = kl + ku` (as `AB(KL+KU+1+i-j, j)`
//! in LAPACK's 1-based `dgbtrf`). Without pivoting a band LU can fail or lose all accuracy on
//! matrices that are perfectly regular (a zero or tiny diagonal entry), hence the pivoting.

use undertow_core::BandMatrix;

/// The matrix was singular to working precision (a zero pivot in column `column`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Singular {
    /// Column of the zero pivot.
    pub column: usize,
}

/// LU factors of a band matrix with row interchanges (`P A = L U`).
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// `2 kl + ku + 1` rows per column.
    ab: Vec<f64>,
    ipiv: Vec<usize>,
    /// Reciprocals of U's diagonal: the back substitution is a chain of dependent operations,
    /// and a multiply is several times shorter than a divide.
    inv_diag: Vec<f64>,
}

impl BandLu {
    /// Storage for the factors of an `n x n` matrix with the given band.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            ab: vec![0.0; (2 * kl + ku + 1) * n],
            ipiv: vec![0; n],
            inv_diag: vec![0.0; n],
        }
    }

    #[inline]
    fn ld(&self) -> usize {
        2 * self.kl + self.ku + 1
    }

    /// Factorizes `a` itself (a static Newton solve's Jacobian).
    pub fn factor(&mut self, a: &BandMatrix) -> Result<(), Singular> {
        self.load(a, 0.0, -1.0);
        self.factor_in_place()
    }

    /// Factorizes `I - scale * a` (the Newton iteration matrix of an implicit stage).
    pub fn factor_shifted(&mut self, a: &BandMatrix, scale: f64) -> Result<(), Singular> {
        self.load(a, 1.0, scale);
        self.factor_in_place()
    }

    /// Factorizes the matrix whose rows i with `shifted[i]` are those of `I - scale * a` and
    /// whose other rows are a's own (an augmented Newton matrix: the state rows of an implicit
    /// stage beside the algebraic rows of its constraints), loaded in one pass.
    pub fn factor_rows_shifted(
        &mut self,
        a: &BandMatrix,
        scale: f64,
        shifted: &[bool],
    ) -> Result<(), Singular> {
        debug_assert!(a.n() == self.n && a.kl() == self.kl && a.ku() == self.ku);
        debug_assert_eq!(shifted.len(), self.n);
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld());
        let (kv, la) = (kl + ku, kl + ku + 1);
        for j in 0..n {
            let col = &mut self.ab[j * ld..(j + 1) * ld];
            col.fill(0.0);
            let (r0, r1) = a.rows(j);
            let src = &a.data()[j * la + ku + r0 - j..=j * la + ku + r1 - j];
            let dst = &mut col[kv + r0 - j..=kv + r1 - j];
            for ((d, &v), &s) in dst.iter_mut().zip(src).zip(&shifted[r0..=r1]) {
                *d = if s { -scale * v } else { v };
            }
            if shifted[j] {
                col[kv] += 1.0;
            }
        }
        self.factor_in_place()
    }

    /// Puts `diag * I - scale * a` into the factor storage.
    fn load(&mut self, a: &BandMatrix, diag: f64, scale: f64) {
        debug_assert!(a.n() == self.n && a.kl() == self.kl && a.ku() == self.ku);
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld());
        let kv = kl + ku;
        for j in 0..n {
            let col = &mut self.ab[j * ld..(j + 1) * ld];
            // The top kl rows receive fill-in during the factorization: start from zero.
            col.fill(0.0);
            let (r0, r1) = a.rows(j);
            for i in r0..=r1 {
                let d = if i == j { diag } else { 0.0 };
                col[kv + i - j] = d - scale * a.get(i, j);
            }
        }
    }

    /// Factorizes the matrix held in `ab` (LAPACK `dgbtf2`: column-wise, unblocked).
    fn factor_in_place(&mut self) -> Result<(), Singular> {
        let (n, kl, ku, ld) = (self.n, self.kl, self.ku, self.ld());
        let kv = kl + ku;
        let ab = &mut self.ab;
        // Last column reached by the U factor so far (grows with the pivots chosen).
        let mut ju = 0usize;
        for j in 0..n {
            let km = kl.min(n - 1 - j);
            // Pivot: largest magnitude among rows j..=j+km of column j.
            let base = j * ld + kv;
            let mut jp = 0;
            let mut best = ab[base].abs();
            for p in 1..=km {
                let v = ab[base + p].abs();
                if v > best {
                    best = v;
                    jp = p;
                }
            }
            self.ipiv[j] = j + jp;
            // A NaN pivot is as useless as a zero one.
            if best == 0.0 || best.is_nan() {
                return Err(Singular { column: j });
            }
            ju = ju.max((j + ku + jp).min(n - 1));
            if jp != 0 {
                // Swap rows j and j + jp over columns j..=ju. Row i of column c sits at
                // c * ld + kv + i - c.
                for c in j..=ju {
                    let a = c * ld + kv + j - c;
                    ab.swap(a, a + jp);
                }
            }
            let inv = 1.0 / ab[base];
            self.inv_diag[j] = inv;
            if km > 0 {
                // Slices rather than indices: no bounds checks in the inner loops, which then
                // vectorize.
                let (left, right) = ab.split_at_mut((j + 1) * ld);
                let mult = &mut left[base + 1..=base + km];
                for m in mult.iter_mut() {
                    *m *= inv;
                }
                let mult: &[f64] = mult;
                // Rank-one update of rows j+1..=j+km, columns j+1..=ju. Row j of column c sits
                // at offset kv + j - c of that column, which starts at (c - j - 1) ld in
                // `right`.
                for c in j + 1..=ju {
                    let top = (c - j - 1) * ld + kv + j - c;
                    let u = right[top];
                    if u != 0.0 {
                        let col = &mut right[top + 1..=top + km];
                        for (x, m) in col.iter_mut().zip(mult) {
                            *x -= m * u;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves `A x = b` in place with the factors (LAPACK `dgbtrs`, no transpose).
    pub fn solve(&self, b: &mut [f64]) {
        let (n, kl, ld) = (self.n, self.kl, self.ld());
        let kv = kl + self.ku;
        let ab = &self.ab;
        // L: the interchanges are applied in the order they were made, interleaved with the
        // elimination, as the factorization stored them.
        if kl > 0 {
            for j in 0..n.saturating_sub(1) {
                let km = kl.min(n - 1 - j);
                let l = self.ipiv[j];
                if l != j {
                    b.swap(l, j);
                }
                let bj = b[j];
                if bj != 0.0 {
                    let base = j * ld + kv;
                    let mult = &ab[base + 1..=base + km];
                    for (x, m) in b[j + 1..=j + km].iter_mut().zip(mult) {
                        *x -= m * bj;
                    }
                }
            }
        }
        // U: upper triangular with kl + ku super-diagonals, column-oriented back substitution.
        for j in (0..n).rev() {
            let base = j * ld + kv;
            b[j] *= self.inv_diag[j];
            let bj = b[j];
            if bj != 0.0 {
                let top = j.saturating_sub(kv);
                let col = &ab[base - (j - top)..base];
                for (x, u) in b[top..j].iter_mut().zip(col) {
                    *x -= u * bj;
                }
            }
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index notation mirrors the matrix algebra
mod tests {
    use super::*;

    /// `out = A x`.
    fn mul_vec(a: &BandMatrix, x: &[f64], out: &mut [f64]) {
        out.iter_mut().for_each(|v| *v = 0.0);
        for j in 0..a.n() {
            let (r0, r1) = a.rows(j);
            for (i, o) in out.iter_mut().enumerate().take(r1 + 1).skip(r0) {
                *o += a.get(i, j) * x[j];
            }
        }
    }

    // a deterministic generator (numbers in [-1, 1) by `signed`)
    use undertow_core::test_rng::Lcg;

    fn random_band(n: usize, kl: usize, ku: usize, rng: &mut Lcg, diag: f64) -> BandMatrix {
        let mut a = BandMatrix::zeros(n, kl, ku);
        for j in 0..n {
            let (r0, r1) = a.rows(j);
            for i in r0..=r1 {
                a.set(i, j, rng.signed() + if i == j { diag } else { 0.0 });
            }
        }
        a
    }

    /// Solves (I - s A) x = b with the band LU; returns the max residual and the number of
    /// row interchanges.
    fn residual(a: &BandMatrix, s: f64, rng: &mut Lcg) -> (f64, usize) {
        let n = a.n();
        let mut lu = BandLu::new(n, a.kl(), a.ku());
        lu.factor_shifted(a, s).unwrap();
        let swaps = lu
            .ipiv
            .iter()
            .enumerate()
            .filter(|(j, p)| *j != **p)
            .count();
        let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
        let mut x = b.clone();
        lu.solve(&mut x);
        let mut ax = vec![0.0; n];
        mul_vec(a, &x, &mut ax);
        let r = (0..n)
            .map(|i| (x[i] - s * ax[i] - b[i]).abs())
            .fold(0.0, f64::max);
        (r, swaps)
    }

    #[test]
    fn band_lu_solves_random_band_systems_to_round_off() {
        let mut rng = Lcg(7);
        let mut swaps = 0;
        for &(n, kl, ku) in &[
            (1, 0, 0),
            (5, 1, 1),
            (40, 2, 3),
            (40, 3, 0),
            (40, 0, 2),
            (7, 6, 6),
        ] {
            // s = -1: the matrix is I + A with A random and O(1): pivoting is needed often.
            let a = random_band(n, kl, ku, &mut rng, 0.0);
            let (r, sw) = residual(&a, -1.0, &mut rng);
            assert!(r < 1e-11, "n {n} kl {kl} ku {ku}: residual {r}");
            swaps += sw;
        }
        // The cases exercised the row interchanges (and the fill-in they cause).
        assert!(swaps > 20, "{swaps} interchanges");
    }

    #[test]
    fn band_lu_pivots_past_a_zero_diagonal() {
        // [[0, 1], [1, 0]] (I - 1 * (I - P)): singular without pivoting, a permutation with it.
        let mut a = BandMatrix::zeros(3, 1, 1);
        // I - A = [[0,1,0],[1,0,0],[0,0,2]]  =>  A = I - that.
        let m = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 2.0]];
        for j in 0..3 {
            let (r0, r1) = a.rows(j);
            for i in r0..=r1 {
                let d = if i == j { 1.0 } else { 0.0 };
                a.set(i, j, d - m[i][j]);
            }
        }
        let mut lu = BandLu::new(3, 1, 1);
        lu.factor_shifted(&a, 1.0).unwrap();
        let mut x = vec![2.0, 3.0, 4.0];
        lu.solve(&mut x);
        assert_eq!(x, vec![3.0, 2.0, 2.0]);
    }

    #[test]
    fn band_lu_reports_a_singular_matrix() {
        // I - A with A = I: the zero matrix.
        let mut a = BandMatrix::zeros(4, 1, 1);
        for j in 0..4 {
            a.set(j, j, 1.0);
        }
        let mut lu = BandLu::new(4, 1, 1);
        assert_eq!(lu.factor_shifted(&a, 1.0), Err(Singular { column: 0 }));
    }
}
