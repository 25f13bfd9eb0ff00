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
///
/// The factorization streams through the matrix once: a column is loaded (from the caller's
/// matrix) into a window of a few columns just before the elimination reaches it, and leaves
/// the window for the packed factors as soon as it is final. Only the window (a few KB, in the
/// cache) holds the `2 kl + ku + 1` rows of LAPACK's storage; the memory the factorization
/// reads and writes is the matrix once and the factors once (issue 15, docs/performance.md
/// "The linear algebra per step").
#[derive(Debug, Clone)]
pub struct BandLu {
    n: usize,
    kl: usize,
    ku: usize,
    /// The columns being eliminated, `2 kl + ku + 1` rows each (LAPACK's storage, entry (i, j)
    /// at row `kl + ku + i − j` of column j), [`WINDOW_COLUMNS`] times `kl + ku + 1` columns
    /// (at most n): column j at `(j − base) (2 kl + ku + 1)` with `base` the window's first.
    window: Vec<f64>,
    ipiv: Vec<usize>,
    /// Reciprocals of U's diagonal: the back substitution is a chain of dependent operations,
    /// and a multiply is several times shorter than a divide.
    inv_diag: Vec<f64>,
    /// Super-diagonals U actually has after the last factorization: `ku` without row
    /// interchanges, at most `kl + ku` with them (entries above are zero and not visited).
    uw: usize,
    /// The factors as the solves read them: L's multipliers of column j at
    /// `j kl..(j + 1) kl`, then (from `kl n` on) U's entries above the diagonal of column j,
    /// rows `j − kl − ku..j`, at `(kl + ku) j..(kl + ku) (j + 1)` (the solves read the last
    /// `uw` of them). Contiguous, so that a solve reads only the values it uses (a large
    /// system's factors do not fit in the cache, and the solves are bound by the memory they
    /// read).
    packed: Vec<f64>,
}

/// The factorization's window holds this many times `kl + ku + 1` columns (the columns one
/// elimination step reads); when it is full the last `kl + ku` move to its front.
const WINDOW_COLUMNS: usize = 8;

/// Calls `$f::<W>($args)` for the `W` equal to `$w` if 1 <= `$w` <= 24, `$general` otherwise:
/// the widths (`kl`, and U's super-diagonals) with kernels of their own, inner loops of a
/// length known at compile time, unrolled and without bounds checks. Wider bands take the
/// general loops (the same arithmetic in the same order).
macro_rules! with_width {
    ($w:expr, $f:ident, $args:tt, $general:expr) => {
        with_width!(@arms $w, $f, $args, $general;
            1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24)
    };
    (@arms $w:expr, $f:ident, $args:tt, $general:expr; $($k:literal)*) => {
        match $w {
            $($k => $f::<$k> $args,)*
            _ => $general,
        }
    };
}

pub(crate) use with_width;

impl BandLu {
    /// Storage for the factors of an `n x n` matrix with the given band.
    pub fn new(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            window: vec![0.0; (2 * kl + ku + 1) * (WINDOW_COLUMNS * (kl + ku + 1)).min(n)],
            ipiv: vec![0; n],
            inv_diag: vec![0.0; n],
            uw: ku,
            packed: vec![0.0; (2 * kl + ku) * n],
        }
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Sub-diagonals of the matrix.
    pub fn kl(&self) -> usize {
        self.kl
    }

    /// Super-diagonals of the matrix (before the fill-in of the row interchanges).
    pub fn ku(&self) -> usize {
        self.ku
    }

    /// Factorizes the matrix whose column j `load(j, column)` writes: entry (i, j) at row
    /// `kl + ku + i − j` of the `2 kl + ku + 1` given, every other entry zero. Columns are
    /// loaded once each, in order.
    pub(crate) fn factor_columns(
        &mut self,
        load: &mut dyn FnMut(usize, &mut [f64]),
    ) -> Result<(), Singular> {
        let (kl, ku) = (self.kl, self.ku);
        let mut f = Factor {
            window: &mut self.window[..],
            ipiv: &mut self.ipiv[..],
            inv_diag: &mut self.inv_diag[..],
            packed: &mut self.packed[..],
            kl,
            ku,
            load,
        };
        self.uw = with_width!(kl, factor_slices, (&mut f), factor_slices::<0>(&mut f))?;
        Ok(())
    }

    /// Factorizes `a` itself (a static Newton solve's Jacobian).
    pub fn factor(&mut self, a: &BandMatrix) -> Result<(), Singular> {
        self.factor_loading(a, 0.0, -1.0)
    }

    /// Factorizes `I - scale * a` (the Newton iteration matrix of an implicit stage).
    pub fn factor_shifted(&mut self, a: &BandMatrix, scale: f64) -> Result<(), Singular> {
        self.factor_loading(a, 1.0, scale)
    }

    /// Factorizes the matrix whose rows i with `shifted[i]` are those of `I - scale * a` and
    /// whose other rows are a's own (an augmented Newton matrix: the state rows of an implicit
    /// stage beside the algebraic rows of its constraints).
    pub fn factor_rows_shifted(
        &mut self,
        a: &BandMatrix,
        scale: f64,
        shifted: &[bool],
    ) -> Result<(), Singular> {
        debug_assert!(a.n() == self.n && a.kl() == self.kl && a.ku() == self.ku);
        debug_assert_eq!(shifted.len(), self.n);
        let (kl, ku) = (self.kl, self.ku);
        let (kv, la) = (kl + ku, kl + ku + 1);
        self.factor_columns(&mut |j, col| {
            // the top kl rows receive fill-in during the factorization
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
        })
    }

    /// Factorizes `diag * I - scale * a`.
    fn factor_loading(&mut self, a: &BandMatrix, diag: f64, scale: f64) -> Result<(), Singular> {
        debug_assert!(a.n() == self.n && a.kl() == self.kl && a.ku() == self.ku);
        let kv = self.kl + self.ku;
        self.factor_columns(&mut |j, col| {
            // the top kl rows receive fill-in during the factorization
            col.fill(0.0);
            let (r0, r1) = a.rows(j);
            for i in r0..=r1 {
                let d = if i == j { diag } else { 0.0 };
                col[kv + i - j] = d - scale * a.get(i, j);
            }
        })
    }

    /// Solves `A x = b` in place with the factors (LAPACK `dgbtrs`, no transpose).
    pub fn solve(&self, b: &mut [f64]) {
        debug_assert_eq!(b.len(), self.n);
        let b = &mut b[..self.n];
        // L: the interchanges are applied in the order they were made, interleaved with the
        // elimination, as the factorization stored them.
        let (l, u) = self.packed.split_at(self.kl * self.n);
        if self.kl > 0 {
            let l = (l, &self.ipiv[..], self.kl);
            with_width!(self.kl, forward_fixed, (l, b), forward_fixed::<0>(l, b));
        }
        // U: upper triangular with `uw` super-diagonals (of the `kl + ku` stored per column),
        // column-oriented back substitution.
        let u = ((u, &self.inv_diag[..], self.uw), self.kl + self.ku);
        with_width!(self.uw, back_fixed, (u, b), back_fixed::<0>(u, b));
    }
}

/// What one factorization works on ([`BandLu::factor_columns`]): the window, the pivots, U's
/// inverse diagonal and the packed factors as slices (known not to overlap), the band, and
/// the matrix's columns.
struct Factor<'a> {
    window: &'a mut [f64],
    ipiv: &'a mut [usize],
    inv_diag: &'a mut [f64],
    packed: &'a mut [f64],
    kl: usize,
    ku: usize,
    load: &'a mut dyn FnMut(usize, &mut [f64]),
}

/// The factorization (LAPACK `dgbtf2`: column-wise, unblocked) for `kl = KL` (`KL = 0`: any
/// `kl`, the general loops), streamed through the window; returns U's super-diagonals. The
/// columns with `KL` rows below the diagonal run the fixed-length kernel, the last `kl` ones
/// the general loops; both do the same operations in the same order.
#[inline(never)]
fn factor_slices<const KL: usize>(f: &mut Factor) -> Result<usize, Singular> {
    let (kl, ku) = (f.kl, f.ku);
    let (ab, ipiv, inv_diag) = (&mut f.window[..], &mut f.ipiv[..], &mut f.inv_diag[..]);
    let (n, ld) = (ipiv.len(), 2 * kl + ku + 1);
    debug_assert!(KL == 0 || KL == kl);
    let kv = kl + ku;
    let (l_packed, u_packed) = f.packed.split_at_mut(kl * n);
    let cols = ab.len() / ld;
    // The window holds columns base..loaded.
    let (mut base, mut loaded) = (0usize, 0usize);
    // Last column reached by the U factor so far (grows with the pivots chosen).
    let mut ju = 0usize;
    let mut uw = ku.min(n.saturating_sub(1));
    for j in 0..n {
        // step j reads and writes columns j..=j + kv at most
        while loaded < (j + kv + 1).min(n) {
            if loaded - base == cols {
                ab.copy_within((j - base) * ld..(loaded - base) * ld, 0);
                base = j;
            }
            let at = (loaded - base) * ld;
            (f.load)(loaded, &mut ab[at..at + ld]);
            loaded += 1;
        }
        let km = kl.min(n - 1 - j);
        // Pivot: largest magnitude among rows j..=j+km of column j.
        let col0 = (j - base) * ld;
        let top = col0 + kv;
        let mut jp = 0;
        let mut best = ab[top].abs();
        for (p, v) in ab[top + 1..=top + km].iter().enumerate() {
            if v.abs() > best {
                best = v.abs();
                jp = p + 1;
            }
        }
        ipiv[j] = j + jp;
        // A NaN pivot is as useless as a zero one.
        if best == 0.0 || best.is_nan() {
            return Err(Singular { column: j });
        }
        ju = ju.max((j + ku + jp).min(n - 1));
        uw = uw.max(ju - j);
        if jp != 0 {
            // Swap rows j and j + jp over columns j..=ju. Row i of column c sits at
            // (c − base) ld + kv + i − c.
            for c in j..=ju {
                let a = (c - base) * ld + kv + j - c;
                ab.swap(a, a + jp);
            }
        }
        let inv = 1.0 / ab[top];
        inv_diag[j] = inv;
        if km > 0 {
            let (left, right) = ab.split_at_mut(col0 + ld);
            let mult = &mut left[top + 1..=top + km];
            for m in mult.iter_mut() {
                *m *= inv;
            }
            // Rank-one update of rows j+1..=j+km, columns j+1..=ju. Row j of column c sits at
            // offset kv + j - c of that column, which starts at (c - j - 1) ld in `right`.
            if KL > 0 && km == KL {
                let mult: [f64; KL] = std::array::from_fn(|p| mult[p]);
                // column j + 1 + t holds row j at kv - 1 - t
                for (t, col) in right.chunks_exact_mut(ld).take(ju - j).enumerate() {
                    let (above, below) = col.split_at_mut(kv - t);
                    let u = above[kv - 1 - t];
                    if u != 0.0 {
                        let x: &mut [f64; KL] = (&mut below[..KL]).try_into().expect("KL entries");
                        for (x, m) in x.iter_mut().zip(&mult) {
                            *x -= m * u;
                        }
                    }
                }
            } else {
                let mult: &[f64] = mult;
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
        // Column j is final: its multipliers (rows j + 1..=j + kl) and U's entries above the
        // diagonal (rows j − kv..j) go to the solves' storage.
        let col = &ab[col0..col0 + ld];
        l_packed[j * kl..(j + 1) * kl].copy_from_slice(&col[kv + 1..=kv + kl]);
        u_packed[j * kv..(j + 1) * kv].copy_from_slice(&col[..kv]);
    }
    Ok(uw)
}

/// The factors as slices (the packed multipliers of L or super-diagonals of U, the pivots
/// or U's inverse diagonal, the width of L or U): slices passed to a function are known not
/// to overlap `b`, so that its fixed-length loops vectorize.
type Factors<'a, T> = (&'a [f64], &'a [T], usize);

/// L's substitution (with the interchanges) for `kl = KL` (`KL = 0`: any `kl`). Rows are
/// swapped by hand: with `slice::swap` anywhere in the function (its debug precondition
/// checks are on in the test profile) the fixed-width loop does not vectorize (measured:
/// 53.0 against 41.6 M instructions over paper 5.1's 2176 solves).
#[inline(never)]
#[allow(clippy::manual_swap)]
fn forward_fixed<const KL: usize>((lp, ipiv, kl): Factors<usize>, b: &mut [f64]) {
    let n = b.len();
    debug_assert!(KL == 0 || KL == kl);
    // columns with the full kl multipliers
    let full = if KL > 0 { n.saturating_sub(KL) } else { 0 };
    // Two columns at a time (as `back_fixed`): the second's value follows from the first's in
    // registers, and the rows below take both updates in one pass, each entry its two
    // subtractions in the column order (the same bits as one column at a time). The second
    // column's interchange comes between: rows j + 1 and l1 = ipiv[j + 1] take the first
    // column's update before it, and row l1's pass value is replaced by its own.
    let mut j = 0;
    while KL > 0 && j + 1 < full {
        let l0 = ipiv[j];
        if l0 != j {
            let t = b[l0];
            b[l0] = b[j];
            b[j] = t;
        }
        let b0 = b[j];
        let m0: &[f64; KL] = lp[j * KL..(j + 1) * KL].try_into().expect("KL entries");
        let m1: &[f64; KL] = lp[(j + 1) * KL..(j + 2) * KL]
            .try_into()
            .expect("KL entries");
        // row j + 1 after column j, and row l1 after column j (l1 <= j + 1 + KL)
        let y1 = b[j + 1] - m0[0] * b0;
        let l1 = ipiv[j + 1];
        let b1 = if l1 == j + 1 {
            y1
        } else if l1 <= j + KL {
            b[l1] - m0[l1 - j - 1] * b0
        } else {
            b[l1]
        };
        b[j + 1] = b1;
        let x: &mut [f64; KL] = (&mut b[j + 2..j + 2 + KL]).try_into().expect("KL entries");
        for t in 0..KL - 1 {
            x[t] = (x[t] - m0[t + 1] * b0) - m1[t] * b1;
        }
        x[KL - 1] -= m1[KL - 1] * b1;
        if l1 != j + 1 {
            b[l1] = y1 - m1[l1 - j - 2] * b1;
        }
        j += 2;
    }
    for j in j..full {
        let l = ipiv[j];
        if l != j {
            let t = b[l];
            b[l] = b[j];
            b[j] = t;
        }
        let bj = b[j];
        let mult: &[f64; KL] = lp[j * KL..(j + 1) * KL].try_into().expect("KL entries");
        let x: &mut [f64; KL] = (&mut b[j + 1..j + 1 + KL]).try_into().expect("KL entries");
        for (x, m) in x.iter_mut().zip(mult) {
            *x -= m * bj;
        }
    }
    for j in full..n.saturating_sub(1) {
        let km = kl.min(n - 1 - j);
        let l = ipiv[j];
        if l != j {
            let t = b[l];
            b[l] = b[j];
            b[j] = t;
        }
        let bj = b[j];
        if bj != 0.0 {
            let mult = &lp[j * kl..j * kl + km];
            for (x, m) in b[j + 1..=j + km].iter_mut().zip(mult) {
                *x -= m * bj;
            }
        }
    }
}

/// U's substitution for `uw = UW` (`UW = 0`: any `uw`), column j's entries above the diagonal
/// the last `uw` of `up[j kv..(j + 1) kv]`: columns j >= UW have all UW entries above the
/// diagonal, the first ones fewer.
#[inline(never)]
fn back_fixed<const UW: usize>(((up, inv_diag, uw), kv): (Factors<f64>, usize), b: &mut [f64]) {
    let n = b.len();
    debug_assert!(UW == 0 || UW == uw);
    debug_assert!(uw <= kv);
    let first = if UW > 0 { UW.min(n) } else { n };
    // Two columns at a time: the second's value follows from the first's in registers, and
    // the rows above take both updates in one pass (each entry its two subtractions in the
    // column order, as one column at a time).
    let mut top = n;
    while UW > 0 && top >= first + 2 {
        let (c0, c1) = (top - 1, top - 2);
        let b0 = b[c0] * inv_diag[c0];
        b[c0] = b0;
        let u0: &[f64; UW] = up[(c0 + 1) * kv - UW..(c0 + 1) * kv]
            .try_into()
            .expect("UW entries");
        let b1 = (b[c1] - u0[UW - 1] * b0) * inv_diag[c1];
        b[c1] = b1;
        let u1: &[f64; UW] = up[(c1 + 1) * kv - UW..(c1 + 1) * kv]
            .try_into()
            .expect("UW entries");
        // rows c1 − UW..c1: column c0 reaches them from the second on
        let x: &mut [f64; UW] = (&mut b[c1 - UW..c1]).try_into().expect("UW entries");
        x[0] -= u1[0] * b1;
        for t in 1..UW {
            x[t] = (x[t] - u0[t - 1] * b0) - u1[t] * b1;
        }
        top -= 2;
    }
    for j in (first..top).rev() {
        let bj = b[j] * inv_diag[j];
        b[j] = bj;
        let end = (j + 1) * kv;
        let u: &[f64; UW] = up[end - UW..end].try_into().expect("UW entries");
        let x: &mut [f64; UW] = (&mut b[j - UW..j]).try_into().expect("UW entries");
        for (x, u) in x.iter_mut().zip(u) {
            *x -= u * bj;
        }
    }
    for j in (0..first).rev() {
        b[j] *= inv_diag[j];
        let bj = b[j];
        if bj != 0.0 {
            let top = j.saturating_sub(uw);
            let end = (j + 1) * kv;
            let col = &up[end - (j - top)..end];
            for (x, u) in b[top..j].iter_mut().zip(col) {
                *x -= u * bj;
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
            // wider than the fixed-width kernels (24): the general loops; random O(1) bands
            // of 30 diagonals are worse conditioned (residuals 7e-12 and 4.5e-11, the same
            // to the last bit before the kernels)
            (70, 26, 3),
            (70, 3, 26),
            // longer than the factorization's window (8 (kl + ku + 1) columns): columns move
            // to its front
            (300, 2, 3),
            (400, 7, 7),
        ] {
            // s = -1: the matrix is I + A with A random and O(1): pivoting is needed often.
            let a = random_band(n, kl, ku, &mut rng, 0.0);
            let (r, sw) = residual(&a, -1.0, &mut rng);
            let bound = if kl + ku > 24 { 1e-10 } else { 1e-11 };
            assert!(r < bound, "n {n} kl {kl} ku {ku}: residual {r}");
            swaps += sw;
        }
        // The cases exercised the row interchanges (and the fill-in they cause).
        assert!(swaps > 20, "{swaps} interchanges");
    }

    #[test]
    fn u_keeps_ku_super_diagonals_without_interchanges_and_at_most_kl_plus_ku_with() {
        let mut rng = Lcg(19);
        let (n, kl, ku) = (50, 4, 3);
        // diagonally dominant: no interchange, U keeps A's band
        let a = random_band(n, kl, ku, &mut rng, 20.0);
        let mut lu = BandLu::new(n, kl, ku);
        lu.factor(&a).unwrap();
        assert!(lu.ipiv.iter().enumerate().all(|(j, &p)| j == p));
        assert_eq!(lu.uw, ku);
        // O(1) entries: interchanges widen U, the solve still exact
        let a = random_band(n, kl, ku, &mut rng, 0.0);
        let (r, swaps) = residual(&a, -1.0, &mut rng);
        lu.factor_shifted(&a, -1.0).unwrap();
        assert!(
            swaps > 0 && lu.uw > ku && lu.uw <= kl + ku,
            "{swaps} {}",
            lu.uw
        );
        assert!(r < 1e-11, "residual {r}");
    }

    #[test]
    fn band_lu_solve_equals_the_dense_lu_solve_through_window_moves() {
        use crate::dense_lu::{DenseLu, DenseMatrix};
        let mut rng = Lcg(23);
        // n = 500 with kl + ku + 1 = 15: the window of 120 columns moves 4 times
        for &(kl, ku, diag) in &[(7, 7, 0.0), (7, 7, 3.0), (5, 9, 0.0), (1, 0, 0.5)] {
            let n = 500;
            let a = random_band(n, kl, ku, &mut rng, diag);
            let mut dense = DenseMatrix::zeros(n);
            for j in 0..n {
                let (r0, r1) = a.rows(j);
                for i in r0..=r1 {
                    dense.set(i, j, a.get(i, j));
                }
            }
            let (mut band_lu, mut dense_lu) = (BandLu::new(n, kl, ku), DenseLu::new(n));
            band_lu.factor_shifted(&a, -1.0).unwrap();
            dense_lu.factor_shifted(&dense, -1.0).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x, mut y) = (b.clone(), b);
            band_lu.solve(&mut x);
            dense_lu.solve(&mut y);
            let scale = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let diff = x
                .iter()
                .zip(&y)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(
                diff <= 1e-10 * scale,
                "kl {kl} ku {ku} diag {diag}: band and dense differ by {diff} (scale {scale})"
            );
        }
    }

    #[test]
    fn forward_substitution_two_columns_at_a_time_gives_the_one_column_bits() {
        // O(1) random bands: interchanges in many columns, also to rows beyond the first
        // column's reach (l1 = j + 1 + kl); the fixed-width kernel (two columns at a time)
        // against the general loop (one column at a time), bit for bit
        let mut rng = Lcg(31);
        let (mut swaps, mut farthest) = (0, 0);
        for &(n, kl, ku) in &[(400, 7, 7), (301, 3, 5), (60, 1, 2), (9, 7, 1), (8, 7, 7)] {
            let a = random_band(n, kl, ku, &mut rng, 0.0);
            let mut lu = BandLu::new(n, kl, ku);
            lu.factor_shifted(&a, -1.0).unwrap();
            // the second column of a pair (odd j) interchanged with its farthest row
            farthest += (1..n).step_by(2).filter(|&j| lu.ipiv[j] == j + kl).count();
            swaps += (lu.ipiv.iter().enumerate())
                .filter(|(j, p)| *j != **p)
                .count();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut paired, mut single) = (b.clone(), b);
            let l = (&lu.packed[..kl * n], &lu.ipiv[..], kl);
            with_width!(kl, forward_fixed, (l, &mut paired), unreachable!());
            forward_fixed::<0>(l, &mut single);
            for (i, (p, q)) in paired.iter().zip(&single).enumerate() {
                assert_eq!(
                    p.to_bits(),
                    q.to_bits(),
                    "n {n} kl {kl}: row {i}: {p} vs {q}"
                );
            }
        }
        assert!(swaps > 100, "{swaps} interchanges");
        assert!(farthest > 5, "{farthest} interchanges with row j + kl");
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
