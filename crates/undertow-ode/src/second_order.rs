//! The Newton matrix of a second-order system reduced to its dynamic entries.
//!
//! Mechanical systems come as `x' = v, v' = a(t, x, v)`: the kinematic rows of the Jacobian
//! hold one entry each, a 1 in the column of the matching velocity. With `s = hγ` the Newton
//! system `(I − sJ) d = b` then splits: a kinematic row reads `d_k − s c_k d_p(k) = b_k`, so
//! `d_k = b_k + s c_k d_p(k)`, and the dynamic rows become
//!
//! `(I − s J_DD − s² J_DK C P) d_D = b_D + s J_DK b_K`,
//!
//! half the size, and for a chain of point masses (interleaved `x y z vx vy vz` per mass) of
//! band (5, 5) instead of (11, 5) with (11, 16) after pivoting: the factorization is about ten
//! times, the solve about three times cheaper. This is exact algebra (the Schur complement of
//! the identity block), not an approximation.
//!
//! The same elimination serves an augmented Newton matrix (`[[I − sA, −sB], [C, D]]`, see
//! `OdeSystem::augmented_jacobian`): its algebraic rows are not shifted (`M_rj = K_rj`), so a
//! kinematic column k adds `s c_k K_rk` to column p(k) of such a row and `−K_rk b_k` to its
//! right-hand side ([`Reduced::with_rows`]). For the exact regulator's tether (per element
//! x, v and one link tension) that leaves v and T: 4N + 1 unknowns instead of 7N + 1.
//!
//! The structure is taken from the first Jacobian (every kinematic row: at most one non-zero,
//! in a dynamic column) and checked on every later one; a Jacobian that breaks it switches the
//! Newton matrix back to the full band for the rest of the run.

use crate::band_lu::{BandLu, Singular};
use undertow_core::BandMatrix;

/// "No entry".
const NONE: usize = usize::MAX;

/// The reduced Newton matrix and its factors.
#[derive(Clone)]
pub(crate) struct Reduced {
    /// Whether each entry is kinematic.
    kinematic: Vec<bool>,
    /// Whether each row is a shifted one (`δ − sJ`) rather than an algebraic one (`J`).
    shifted: Vec<bool>,
    /// `shifted` of each reduced row.
    shifted_reduced: Vec<bool>,
    /// Every row is shifted (the plain second-order case).
    all_shifted: bool,
    /// Reduced index of each dynamic entry (`NONE` for kinematic ones).
    rank: Vec<usize>,
    /// Original index of each reduced entry.
    dynamic: Vec<usize>,
    /// For each kinematic entry k: the dynamic entry p(k) its derivative follows (`NONE` if
    /// the derivative does not depend on the state) and the factor `c_k = ∂x_k'/∂v_p(k)`.
    vel: Vec<usize>,
    coef: Vec<f64>,
    /// Whether `vel` was taken from a Jacobian (and the reduced band sized for it).
    structured: bool,
    /// Every entry of J in a dynamic row inside the band that lands in the reduced matrix, as
    /// (position in J's storage, position in `m`'s storage, column of J).
    entries: Vec<(usize, usize, usize)>,
    /// The entries of reduced row r are `entries[entry_start[r]..entry_start[r + 1]]`.
    entry_start: Vec<usize>,
    /// The entries of `J_DK` (dynamic row, kinematic column) row by row, as (position in J's
    /// storage, column of J), for the reduced right-hand side; those of reduced row r are
    /// `coupling[coupling_start[r]..coupling_start[r + 1]]`.
    coupling: Vec<(usize, usize)>,
    coupling_start: Vec<usize>,
    /// The kinematic entries with a velocity: (k, p(k)).
    follows: Vec<(usize, usize)>,
    /// `s J_DD + s² J_DK C P`, so that the reduced matrix is `I − m`.
    m: BandMatrix,
    lu: BandLu,
    /// Right-hand side of the reduced system.
    rhs: Vec<f64>,
    /// `s = hγ` of the last factorization.
    scale: f64,
}

impl Reduced {
    /// Work space for a system with this kinematic mask, if it has both kinds of entries.
    pub fn new(mask: &[bool]) -> Option<Self> {
        Self::with_rows(mask, &vec![true; mask.len()])
    }

    /// As [`Reduced::new`] for a matrix whose rows with `shifted[i]` false are algebraic
    /// (taken as J's own rather than `δ − sJ`); kinematic rows must be shifted.
    pub fn with_rows(mask: &[bool], shifted: &[bool]) -> Option<Self> {
        let n = mask.len();
        if shifted.len() != n || mask.iter().zip(shifted).any(|(&k, &s)| k && !s) {
            return None;
        }
        let nd = mask.iter().filter(|k| !**k).count();
        if nd == 0 || nd == n {
            return None;
        }
        let mut rank = vec![NONE; n];
        let mut dynamic = Vec::with_capacity(nd);
        for (i, &k) in mask.iter().enumerate() {
            if !k {
                rank[i] = dynamic.len();
                dynamic.push(i);
            }
        }
        Some(Self {
            kinematic: mask.to_vec(),
            shifted: shifted.to_vec(),
            shifted_reduced: dynamic.iter().map(|&a| shifted[a]).collect(),
            all_shifted: shifted.iter().all(|&s| s),
            rank,
            dynamic,
            vel: vec![NONE; n],
            coef: vec![0.0; n],
            structured: false,
            entries: Vec::new(),
            entry_start: Vec::new(),
            coupling: Vec::new(),
            coupling_start: Vec::new(),
            follows: Vec::new(),
            m: BandMatrix::zeros(nd, 0, 0),
            lu: BandLu::new(nd, 0, 0),
            rhs: vec![0.0; nd],
            scale: 0.0,
        })
    }

    /// Reads the kinematic rows of a fresh Jacobian `jac` (band). The first time, takes their
    /// structure and sizes the reduced band (allocation, once); later, checks that it holds.
    /// `false`: the system is not second order in this sense (then do not use `self`).
    pub fn update(&mut self, jac: &BandMatrix) -> bool {
        let n = self.kinematic.len();
        for k in 0..n {
            if !self.kinematic[k] {
                continue;
            }
            let (c0, c1) = (k.saturating_sub(jac.kl()), (k + jac.ku()).min(n - 1));
            let mut found = NONE;
            let mut value = 0.0;
            // row k's entries lie kl + ku apart in band storage
            let (data, stride) = (jac.data(), (jac.kl() + jac.ku()).max(1));
            let first = jac.index(k, c0);
            for (j, &v) in (c0..=c1).zip(data[first..].iter().step_by(stride)) {
                if v != 0.0 {
                    if found != NONE || self.kinematic[j] {
                        return false;
                    }
                    found = j;
                    value = v;
                }
            }
            if self.structured {
                // A row that lost its entry is fine (c = 0); one that moved is not.
                if found != NONE && found != self.vel[k] {
                    return false;
                }
            } else {
                self.vel[k] = found;
            }
            self.coef[k] = value;
        }
        if !self.structured {
            self.structured = true;
            self.lay_out(jac);
        }
        true
    }

    /// Sizes the reduced band and lists where every entry goes (allocation, once).
    fn lay_out(&mut self, jac: &BandMatrix) {
        let (kl, ku) = self.reduced_band(jac);
        let nd = self.dynamic.len();
        self.m = BandMatrix::zeros(nd, kl, ku);
        self.lu = BandLu::new(nd, kl, ku);
        for (ra, &a) in self.dynamic.iter().enumerate() {
            self.coupling_start.push(self.coupling.len());
            self.entry_start.push(self.entries.len());
            for j in self.row_columns(jac, a) {
                let rb = self.target(j);
                if rb != NONE {
                    self.entries
                        .push((jac.index(a, j), self.m.index(ra, rb), j));
                }
                if self.kinematic[j] {
                    self.coupling.push((jac.index(a, j), j));
                }
            }
        }
        self.coupling_start.push(self.coupling.len());
        self.entry_start.push(self.entries.len());
        for (k, &p) in self.vel.iter().enumerate() {
            if self.kinematic[k] && p != NONE {
                self.follows.push((k, p));
            }
        }
    }

    /// The band of the reduced matrix: every place an entry of `J_DD` or `J_DK C P` can land
    /// on, given the band of J and the map p.
    fn reduced_band(&self, jac: &BandMatrix) -> (usize, usize) {
        let (mut kl, mut ku) = (0, 0);
        for (ra, &a) in self.dynamic.iter().enumerate() {
            for j in self.row_columns(jac, a) {
                let rb = self.target(j);
                if rb == NONE {
                    continue;
                }
                if rb < ra {
                    kl = kl.max(ra - rb);
                } else {
                    ku = ku.max(rb - ra);
                }
            }
        }
        (kl, ku)
    }

    /// Columns of row `a` inside the band of `jac`.
    fn row_columns(&self, jac: &BandMatrix, a: usize) -> std::ops::RangeInclusive<usize> {
        let n = self.kinematic.len();
        a.saturating_sub(jac.kl())..=(a + jac.ku()).min(n - 1)
    }

    /// The reduced column an entry in column j of J lands in.
    fn target(&self, j: usize) -> usize {
        if self.kinematic[j] {
            match self.vel[j] {
                NONE => NONE,
                p => self.rank[p],
            }
        } else {
            self.rank[j]
        }
    }

    /// Factorizes `I − s J_DD − s² J_DK C P`.
    pub fn factor(&mut self, jac: &BandMatrix, s: f64) -> Result<(), Singular> {
        self.scale = s;
        let (jd, md) = (jac.data(), self.m.data_mut());
        md.fill(0.0);
        if self.all_shifted {
            for &(src, dst, j) in &self.entries {
                let v = jd[src];
                md[dst] += if self.kinematic[j] {
                    s * s * v * self.coef[j]
                } else {
                    s * v
                };
            }
            return self.lu.factor_shifted(&self.m, 1.0);
        }
        for (ra, &a) in self.dynamic.iter().enumerate() {
            // a shifted row's m is s J_DD + s² J_DK C P (the matrix is I − m), an algebraic
            // row's is K_DD + s K_DK C P (the matrix is m)
            let f = if self.shifted[a] { s } else { 1.0 };
            let row = self.entry_start[ra]..self.entry_start[ra + 1];
            for &(src, dst, j) in &self.entries[row] {
                let v = jd[src];
                md[dst] += if self.kinematic[j] {
                    f * s * v * self.coef[j]
                } else {
                    f * v
                };
            }
        }
        self.lu
            .factor_rows_shifted(&self.m, 1.0, &self.shifted_reduced)
    }

    /// Solves `(I − sJ) x = b` in place with the last factorization.
    pub fn solve(&mut self, jac: &BandMatrix, b: &mut [f64]) {
        let s = self.scale;
        let jd = jac.data();
        for (ra, (r, &a)) in self.rhs.iter_mut().zip(&self.dynamic).enumerate() {
            let row = &self.coupling[self.coupling_start[ra]..self.coupling_start[ra + 1]];
            // Two accumulators: the sum is a chain of dependent additions otherwise.
            let (mut acc0, mut acc1) = (0.0, 0.0);
            let (pairs, rest) = row.as_chunks::<2>();
            for [(s0, k0), (s1, k1)] in pairs {
                acc0 += jd[*s0] * b[*k0];
                acc1 += jd[*s1] * b[*k1];
            }
            for (s0, k0) in rest {
                acc0 += jd[*s0] * b[*k0];
            }
            *r = if self.shifted[a] {
                b[a] + s * (acc0 + acc1)
            } else {
                b[a] - (acc0 + acc1)
            };
        }
        self.lu.solve(&mut self.rhs);
        for (r, &a) in self.rhs.iter().zip(&self.dynamic) {
            b[a] = *r;
        }
        for &(k, p) in &self.follows {
            b[k] += s * self.coef[k] * b[p];
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index notation mirrors the matrix algebra
mod tests {
    use super::*;

    // a deterministic generator (numbers in [-1, 1) by `signed`)
    use undertow_core::test_rng::Lcg;

    /// A chain of `m` point masses in 2-D, interleaved (x, y, vx, vy) per mass: kinematic rows
    /// `c v` (c = 1, or 2 for the y rows), dynamic rows random over the masses i − 1..=i + 1.
    fn chain_jacobian(m: usize, rng: &mut Lcg) -> (BandMatrix, Vec<bool>) {
        let n = 4 * m;
        let mut jac = BandMatrix::zeros(n, 7, 7);
        let mask: Vec<bool> = (0..n).map(|i| i % 4 < 2).collect();
        for i in 0..n {
            if mask[i] {
                jac.set(i, i + 2, if i % 4 == 0 { 1.0 } else { 2.0 });
                continue;
            }
            let e = i / 4;
            for j in (4 * e).saturating_sub(4)..(4 * e + 8).min(n) {
                if jac.rows(j).0 <= i && i <= jac.rows(j).1 {
                    jac.set(i, j, 1e3 * rng.signed());
                }
            }
        }
        (jac, mask)
    }

    #[test]
    fn reduced_solve_equals_the_full_band_solve() {
        let mut rng = Lcg(11);
        let (jac, mask) = chain_jacobian(12, &mut rng);
        let n = mask.len();
        let mut r = Reduced::new(&mask).unwrap();
        assert!(r.update(&jac));
        // Where an entry of J's (7, 7) band can land: for the vx row of mass e, J's band
        // reaches the y of mass e + 2, hence its vy (reduced index 2e + 5); for the vy row,
        // the x of mass e − 1. Half the rows, and less than (7, 14), J's band after pivoting.
        assert_eq!((r.m.kl(), r.m.ku()), (3, 5));
        for s in [1e-4, 1e-2, 0.3] {
            r.factor(&jac, s).unwrap();
            let mut full = BandLu::new(n, jac.kl(), jac.ku());
            full.factor_shifted(&jac, s).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x_red, mut x_full) = (b.clone(), b.clone());
            r.solve(&jac, &mut x_red);
            full.solve(&mut x_full);
            let scale = x_full.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for i in 0..n {
                assert!(
                    (x_red[i] - x_full[i]).abs() < 1e-11 * scale,
                    "s {s}, entry {i}: {} vs {}",
                    x_red[i],
                    x_full[i]
                );
            }
        }
    }

    #[test]
    fn reduced_augmented_solve_equals_the_full_augmented_solve() {
        // per mass (x, y, vx, vy, T): kinematic rows c v, dynamic rows and an algebraic row
        // (a constraint's, not shifted) random over the masses e − 1..=e + 1
        let (m, w) = (10, 5);
        let n = w * m;
        let mut rng = Lcg(5);
        let mut jac = BandMatrix::zeros(n, 9, 9);
        let mask: Vec<bool> = (0..n).map(|i| i % w < 2).collect();
        let shifted: Vec<bool> = (0..n).map(|i| i % w != 4).collect();
        for i in 0..n {
            if mask[i] {
                jac.set(i, i + 2, if i % w == 0 { 1.0 } else { 2.0 });
                continue;
            }
            let e = i / w;
            for j in (w * e).saturating_sub(w)..(w * e + 2 * w).min(n) {
                if jac.rows(j).0 <= i && i <= jac.rows(j).1 {
                    jac.set(i, j, 1e3 * rng.signed());
                }
            }
        }
        assert!(Reduced::with_rows(&mask, &vec![false; n]).is_none());
        let mut r = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(r.update(&jac));
        assert_eq!(r.m.n(), 3 * m);
        for s in [1e-4, 1e-2, 0.3] {
            r.factor(&jac, s).unwrap();
            let mut full = BandLu::new(n, jac.kl(), jac.ku());
            full.factor_rows_shifted(&jac, s, &shifted).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x_red, mut x_full) = (b.clone(), b.clone());
            r.solve(&jac, &mut x_red);
            full.solve(&mut x_full);
            let scale = x_full.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            for i in 0..n {
                assert!(
                    (x_red[i] - x_full[i]).abs() < 1e-10 * scale,
                    "s {s}, entry {i}: {} vs {}",
                    x_red[i],
                    x_full[i]
                );
            }
        }
    }

    #[test]
    fn structure_is_refused_or_dropped_when_a_kinematic_row_is_not_a_velocity() {
        let mut rng = Lcg(3);
        let (mut jac, mask) = chain_jacobian(4, &mut rng);
        // Only kinematic or only dynamic entries: nothing to reduce.
        assert!(Reduced::new(&[true, true]).is_none());
        assert!(Reduced::new(&[false, false]).is_none());
        let mut r = Reduced::new(&mask).unwrap();
        assert!(r.update(&jac));
        // A later Jacobian whose kinematic row lost its entry still fits (a zero factor)...
        jac.set(4, 6, 0.0);
        assert!(r.update(&jac));
        // ...one where it depends on a position does not.
        jac.set(4, 5, 0.5);
        assert!(!r.update(&jac));
        // Nor does a first Jacobian with a kinematic row of two entries.
        let mut r = Reduced::new(&mask).unwrap();
        assert!(!r.update(&jac));
    }
}
