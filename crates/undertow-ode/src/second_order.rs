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

use crate::band_lu::{with_width, BandLu, Singular};
use undertow_core::BandMatrix;

/// "No entry".
const NONE: usize = usize::MAX;
/// "No entry" in the index lists the solves read, which are 32-bit (half the memory they
/// read per solve; a reduced matrix needs fewer than `u32::MAX` entries).
const NONE32: u32 = u32::MAX;

/// Why [`Reduced::factor`] failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Factorization {
    /// The reduced matrix is singular.
    Singular(Singular),
    /// J is no longer second order in the structure taken from the first Jacobian: factorize
    /// the full matrix (and do not use the reduced one again).
    Structure,
}

/// The reduced Newton matrix and its factors.
#[derive(Clone)]
pub(crate) struct Reduced {
    /// Whether each entry is kinematic.
    kinematic: Vec<bool>,
    /// Whether each row is a shifted one (`δ − sJ`) rather than an algebraic one (`J`).
    shifted: Vec<bool>,
    /// `shifted` of each reduced row.
    shifted_reduced: Vec<bool>,
    /// Reduced index of each dynamic entry (`NONE` for kinematic ones).
    rank: Vec<usize>,
    /// Original index of each reduced entry.
    dynamic: Vec<usize>,
    /// Where each entry is in the caller's vectors ([`Reduced::set_outer`]; `NONE`: not there,
    /// taken as zero and not written back).
    outer: Vec<usize>,
    /// For each kinematic entry k: the dynamic entry p(k) its derivative follows (`NONE` if
    /// the derivative does not depend on the state) and the factor `c_k = ∂x_k'/∂v_p(k)`.
    vel: Vec<usize>,
    coef: Vec<f64>,
    /// Whether `vel` was taken from a Jacobian (and the reduced band sized for it).
    structured: bool,
    /// The columns of J that land in each reduced column `rb`, at
    /// `sources[sources_start[rb]..sources_start[rb + 1]]`: the dynamic column of `rb` first,
    /// then the kinematic columns that follow it (ascending). The factorization loads the
    /// reduced matrix column by column from them (J's and the factor storage's columns are
    /// contiguous), so that each entry of J is read once, in storage order, and every reduced
    /// entry receives its terms in the same order (J_DD's, then the J_DK C P ones).
    sources: Vec<usize>,
    sources_start: Vec<usize>,
    /// The kinematic columns that follow no velocity (they enter the coupling only).
    orphans: Vec<usize>,
    /// Rank of each kinematic entry among the kinematic entries (`NONE` for dynamic ones).
    kinematic_rank: Vec<usize>,
    /// `rank` in 32 bits (`NONE32` for kinematic entries), for the factorization's loops.
    rank32: Vec<u32>,
    /// Where J_DK's entry (r, k) goes in `coupling_value`: `coupling_base[r] + rank(k)` (in
    /// wrapping arithmetic: `r w − coupling_first[r]`).
    coupling_base: Vec<usize>,
    /// Position of each kinematic entry in the caller's vectors, in the order of the entries
    /// (their ranks).
    kinematic_outer: Vec<u32>,
    /// Position of each reduced entry in the caller's vectors (`NONE32`: not there).
    dynamic_outer: Vec<u32>,
    /// The coupling `J_DK` of reduced row r: the kinematic entries of ranks
    /// `coupling_first[r]..` (the kinematic columns inside J's band of that row, consecutive),
    /// their values at `coupling_value[r w..(r + 1) w]` with `w = coupling_width`, the widest
    /// row's count: the shorter rows padded with zeros at their end (and `kinematic_rhs` with
    /// `w` zeros past its end), so that every row's sum runs the same fixed-length loop.
    coupling_first: Vec<u32>,
    coupling_width: usize,
    /// The values of `J_DK`, copied from J at a factorization (contiguous for the solves):
    /// entry (r, k) at `r w + rank(k) − coupling_first[r]`. They are J's own values, not
    /// scaled by `s`: a factorization for a new `s` with the same J does not copy them again.
    coupling_value: Vec<f64>,
    /// Whether `coupling_value` holds the current J's values (set by a factorization that
    /// completed, cleared by [`Reduced::update`] and [`Reduced::jacobian_written`]).
    coupling_current: bool,
    /// The kinematic entries k with a velocity: k, and for the solves (position of k in the
    /// caller's vectors, rank of k among the kinematic entries, reduced index of p(k)) and
    /// `s c_k` of the last factorization.
    follows_entry: Vec<usize>,
    follows: Vec<[u32; 3]>,
    follow_factor: Vec<f64>,
    lu: BandLu,
    /// The kinematic entries of the right-hand side being solved for.
    kinematic_rhs: Vec<f64>,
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
        if shifted.len() != n
            || n >= NONE32 as usize
            || mask.iter().zip(shifted).any(|(&k, &s)| k && !s)
        {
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
            rank,
            dynamic,
            outer: (0..n).collect(),
            vel: vec![NONE; n],
            coef: vec![0.0; n],
            structured: false,
            sources: Vec::new(),
            sources_start: Vec::new(),
            orphans: Vec::new(),
            kinematic_rank: Vec::new(),
            rank32: Vec::new(),
            coupling_base: Vec::new(),
            kinematic_outer: Vec::new(),
            dynamic_outer: Vec::new(),
            coupling_first: Vec::new(),
            coupling_width: 0,
            coupling_value: Vec::new(),
            coupling_current: false,
            follows_entry: Vec::new(),
            follows: Vec::new(),
            follow_factor: Vec::new(),
            lu: BandLu::new(nd, 0, 0),
            kinematic_rhs: Vec::new(),
            rhs: vec![0.0; nd],
            scale: 0.0,
        })
    }

    /// Solve for vectors laid out otherwise: entry i of the matrix is entry `outer[i]` of the
    /// vectors given to [`Reduced::solve`], or (`None`) none of them (an algebraic unknown
    /// of an augmented matrix: right-hand side zero, solution not returned). Kinematic
    /// entries must be there. Before the first [`Reduced::update`]; `false` (and unchanged)
    /// if the map does not fit.
    pub fn set_outer(&mut self, outer: &[Option<usize>]) -> bool {
        if self.structured
            || outer.len() != self.kinematic.len()
            || outer
                .iter()
                .zip(&self.kinematic)
                .any(|(o, &k)| k && o.is_none())
        {
            return false;
        }
        self.outer = outer.iter().map(|o| o.unwrap_or(NONE)).collect();
        true
    }

    /// Reads the kinematic rows of a fresh Jacobian `jac` (band). The first time, takes their
    /// structure and sizes the reduced band (allocation, once); later the check that it holds
    /// and the factors `c_k` are read by [`Reduced::factor`], in its one pass through J.
    /// `false`: the system is not second order in this sense (then do not use `self`).
    pub fn update(&mut self, jac: &BandMatrix) -> bool {
        self.coupling_current = false;
        if self.structured {
            return true;
        }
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
            self.vel[k] = found;
            self.coef[k] = value;
        }
        self.structured = true;
        self.lay_out(jac);
        true
    }

    /// J is being (or was) written: the next factorization copies J_DK again. For a caller
    /// that writes J and may not reach [`Reduced::update`] (an evaluation that fails).
    pub fn jacobian_written(&mut self) {
        self.coupling_current = false;
    }

    /// Sizes the reduced band and lists where every entry goes (allocation, once).
    fn lay_out(&mut self, jac: &BandMatrix) {
        let (kl, ku) = self.reduced_band(jac);
        let (n, nd) = (self.kinematic.len(), self.dynamic.len());
        self.lu = BandLu::new(nd, kl, ku);
        let mut kinematic_rank = vec![NONE; n];
        for (k, _) in self.kinematic.iter().enumerate().filter(|(_, &m)| m) {
            kinematic_rank[k] = self.kinematic_outer.len();
            self.kinematic_outer.push(to32(self.outer[k]));
        }
        let mut w = 0;
        for &a in &self.dynamic {
            self.dynamic_outer.push(to32(self.outer[a]));
            let mut first = NONE;
            let mut len = 0;
            for j in self.row_columns(jac, a) {
                if self.kinematic[j] {
                    if first == NONE {
                        first = kinematic_rank[j];
                    }
                    // the kinematic columns of a run of columns have consecutive ranks
                    debug_assert_eq!(kinematic_rank[j], first + len);
                    len += 1;
                }
            }
            self.coupling_first
                .push(if len == 0 { 0 } else { to32(first) });
            w = w.max(len);
        }
        let mut followers = vec![Vec::new(); nd];
        for (k, &p) in self.vel.iter().enumerate() {
            if !self.kinematic[k] {
                continue;
            }
            if p == NONE {
                self.orphans.push(k);
            } else {
                followers[self.rank[p]].push(k);
            }
        }
        for (rb, f) in followers.iter().enumerate() {
            self.sources_start.push(self.sources.len());
            self.sources.push(self.dynamic[rb]);
            self.sources.extend_from_slice(f);
        }
        self.sources_start.push(self.sources.len());
        self.kinematic_rank = kinematic_rank;
        self.rank32 = self.rank.iter().map(|&r| to32(r)).collect();
        self.coupling_base = (self.coupling_first.iter().enumerate())
            .map(|(r, &f)| (r * w).wrapping_sub(f as usize))
            .collect();
        self.coupling_width = w;
        self.coupling_value = vec![0.0; nd * w];
        self.kinematic_rhs = vec![0.0; self.kinematic_outer.len() + w];
        for (k, &p) in self.vel.iter().enumerate() {
            if self.kinematic[k] && p != NONE {
                self.follows_entry.push(k);
                let (tk, rp) = (self.kinematic_rank[k], self.rank[p]);
                self.follows.push([to32(self.outer[k]), to32(tk), to32(rp)]);
            }
        }
        self.follow_factor = vec![0.0; self.follows.len()];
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

    /// Factorizes `I − s J_DD − s² J_DK C P` (shifted rows; algebraic ones
    /// `K_DD + s K_DK C P`), written straight into the factor storage, and keeps what the
    /// solves need of J (`solve` does not read J). The same pass reads the factors `c_k` and
    /// checks that each kinematic row of J still has its one entry (or none) in the column
    /// of its velocity: [`Factorization::Structure`] if not (then do not use `self`).
    /// J_DK is copied only if J changed ([`Reduced::update`]) since the last factorization
    /// that completed (its values do not depend on `s`).
    pub fn factor(&mut self, jac: &BandMatrix, s: f64) -> Result<(), Factorization> {
        self.scale = s;
        let copy = !self.coupling_current;
        self.coupling_current = false;
        let (rank, shifted) = (&self.rank32[..], &self.shifted[..]);
        let (kinematic_rank, coupling_base) = (&self.kinematic_rank[..], &self.coupling_base[..]);
        let (vel, coef) = (&self.vel[..], &mut self.coef[..]);
        let coupling = &mut self.coupling_value[..];
        let column = |j: usize| band_column(jac, j, rank, shifted);
        let first_row = |j: usize| j.saturating_sub(jac.ku());
        // Whether a kinematic row has an entry elsewhere than in its velocity's column.
        let mut moved = false;
        // J_DK's entries of the kinematic columns that follow no velocity: entry (ra, k) at
        // coupling_base[ra] + rank(k)
        let orphans = if copy { &self.orphans[..] } else { &[] };
        for &k in orphans {
            for ((&v, &ra), _) in column(k) {
                if ra != NONE32 {
                    coupling[coupling_base[ra as usize].wrapping_add(kinematic_rank[k])] = v;
                } else if v != 0.0 {
                    // a kinematic row's entry in a kinematic column
                    moved = true;
                }
            }
        }
        // the shifted rows enter as −m (the matrix is I − m), the algebraic ones as m
        let (minus_s, minus_s2) = (-s, -(s * s));
        let kv = self.lu.kl() + self.lu.ku();
        let (sources, sources_start) = (&self.sources[..], &self.sources_start[..]);
        let shifted_reduced = &self.shifted_reduced[..];
        let factored = self.lu.factor_columns(&mut |rb, col| {
            // the rows above the band receive fill-in during the factorization: start from
            // zero. Entry (ra, rb) is at kv + ra − rb of the column.
            col.fill(0.0);
            let col = &mut col[kv - rb.min(kv)..];
            let off = rb.saturating_sub(kv);
            let columns = &sources[sources_start[rb]..sources_start[rb + 1]];
            // the kinematic columns (the later ones) that follow this dynamic one (the first):
            // their factors c are this column's entries in their rows, zero if none
            for &k in &columns[1..] {
                coef[k] = 0.0;
            }
            for &j in columns {
                let kr = kinematic_rank[j];
                if kr == NONE {
                    for (((&v, &ra), &sh), i) in column(j).zip(first_row(j)..) {
                        if ra != NONE32 {
                            let f = if sh { minus_s } else { 1.0 };
                            col[ra as usize - off] += f * v;
                        } else if v != 0.0 {
                            if vel[i] == j {
                                coef[i] = v;
                            } else {
                                moved = true;
                            }
                        }
                    }
                } else {
                    let c = coef[j];
                    if copy {
                        for ((&v, &ra), &sh) in column(j) {
                            if ra != NONE32 {
                                let ra = ra as usize;
                                coupling[coupling_base[ra].wrapping_add(kr)] = v;
                                let f = if sh { minus_s2 } else { s };
                                col[ra - off] += f * v * c;
                            } else if v != 0.0 {
                                // a kinematic row's entry in a kinematic column
                                moved = true;
                            }
                        }
                    } else {
                        // the same J as the copy: only the reduced column's terms
                        for ((&v, &ra), &sh) in column(j) {
                            if ra != NONE32 {
                                let f = if sh { minus_s2 } else { s };
                                col[ra as usize - off] += f * v * c;
                            } else if v != 0.0 {
                                moved = true;
                            }
                        }
                    }
                }
            }
            if shifted_reduced[rb] {
                col[rb - off] += 1.0;
            }
        });
        if moved {
            return Err(Factorization::Structure);
        }
        for (f, &k) in self.follow_factor.iter_mut().zip(&self.follows_entry) {
            *f = s * self.coef[k];
        }
        // a singular column stops the load part-way: J_DK then is not all copied
        self.coupling_current = factored.is_ok();
        factored.map_err(Factorization::Singular)
    }

    /// Solves `(I − sJ) x = b` in place with the last factorization (`b` laid out as
    /// [`Reduced::set_outer`] says).
    pub fn solve(&mut self, b: &mut [f64]) {
        let s = self.scale;
        for (x, &o) in self.kinematic_rhs.iter_mut().zip(&self.kinematic_outer) {
            *x = b[o as usize];
        }
        let (values, first, bk) = (
            &self.coupling_value[..],
            &self.coupling_first[..],
            &self.kinematic_rhs[..],
        );
        let sums = (values, first, bk, self.coupling_width);
        let rhs = &mut self.rhs[..];
        with_width!(
            self.coupling_width,
            coupling_sums,
            (sums, rhs),
            coupling_sums::<0>(sums, rhs)
        );
        let rows = self.rhs.iter_mut().zip(&self.dynamic_outer);
        for ((r, &o), &shifted) in rows.zip(&self.shifted_reduced) {
            let own = if o == NONE32 { 0.0 } else { b[o as usize] };
            *r = if shifted { own + s * *r } else { own - *r };
        }
        self.lu.solve(&mut self.rhs);
        for (r, &o) in self.rhs.iter().zip(&self.dynamic_outer) {
            if o != NONE32 {
                b[o as usize] = *r;
            }
        }
        for (&[o, tk, rp], &f) in self.follows.iter().zip(&self.follow_factor) {
            b[o as usize] = self.kinematic_rhs[tk as usize] + f * self.rhs[rp as usize];
        }
    }
}

impl Reduced {
    /// Entry `i` (a dynamic or algebraic one, not kinematic) of the last [`Reduced::solve`]'s
    /// solution, also where it is not in the caller's vectors (an augmented matrix's
    /// algebraic unknown).
    pub fn solved(&self, i: usize) -> f64 {
        debug_assert!(!self.kinematic[i]);
        self.rhs[self.rank[i]]
    }
}

/// Column j of the band `jac`: its entries with the matching entries of `rank` and `kind`
/// (of its rows).
#[inline(always)]
fn band_column<'a, R, K>(
    jac: &'a BandMatrix,
    j: usize,
    rank: &'a [R],
    kind: &'a [K],
) -> impl Iterator<Item = ((&'a f64, &'a R), &'a K)> + 'a {
    let (kl, ku) = (jac.kl(), jac.ku());
    let (r0, r1) = (j.saturating_sub(ku), (j + kl).min(jac.n() - 1));
    // entry (i, j) at (ku + i − j) + j (kl + ku + 1), as [`BandMatrix::index`]
    let base = ku + r0 + j * (kl + ku);
    let values = &jac.data()[base..=base + (r1 - r0)];
    values.iter().zip(&rank[r0..=r1]).zip(&kind[r0..=r1])
}

/// An index of the solves' lists (`NONE` stays "no entry"); below `u32::MAX` by the check of
/// [`Reduced::with_rows`].
fn to32(i: usize) -> u32 {
    if i == NONE {
        NONE32
    } else {
        u32::try_from(i).expect("an index below the size checked by Reduced::with_rows")
    }
}

/// `out[r] = Σ_t values[r w + t] bk[first[r] + t]` over t < w (`W = 0`: any `w`, else
/// `W = w`), summed in two accumulators (even and odd t: the sum is a chain of dependent
/// additions otherwise).
#[inline(never)]
fn coupling_sums<const W: usize>(
    (values, first, bk, w): (&[f64], &[u32], &[f64], usize),
    out: &mut [f64],
) {
    debug_assert!(W == 0 || W == w);
    if w == 0 {
        out.fill(0.0);
        return;
    }
    for ((v, &f), o) in values.chunks_exact(w).zip(first).zip(out) {
        let f = f as usize;
        let x = &bk[f..f + w];
        let (mut acc0, mut acc1) = (0.0, 0.0);
        if W > 0 {
            let v: &[f64; W] = v.try_into().expect("W values");
            let x: &[f64; W] = x.try_into().expect("W values");
            for t in (0..W).step_by(2) {
                acc0 += v[t] * x[t];
                if t + 1 < W {
                    acc1 += v[t + 1] * x[t + 1];
                }
            }
        } else {
            let ((vp, vr), (xp, xr)) = (v.as_chunks::<2>(), x.as_chunks::<2>());
            for ([v0, v1], [x0, x1]) in vp.iter().zip(xp) {
                acc0 += v0 * x0;
                acc1 += v1 * x1;
            }
            if let (Some(v0), Some(x0)) = (vr.first(), xr.first()) {
                acc0 += v0 * x0;
            }
        }
        *o = acc0 + acc1;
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
        assert_eq!((r.lu.kl(), r.lu.ku()), (3, 5));
        for s in [1e-4, 1e-2, 0.3] {
            r.factor(&jac, s).unwrap();
            let mut full = BandLu::new(n, jac.kl(), jac.ku());
            full.factor_shifted(&jac, s).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x_red, mut x_full) = (b.clone(), b.clone());
            r.solve(&mut x_red);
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
        let m = 10;
        let mut rng = Lcg(5);
        let (jac, mask, shifted) = augmented_chain(m, None, &mut rng);
        let n = mask.len();
        assert!(Reduced::with_rows(&mask, &vec![false; n]).is_none());
        let mut r = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(r.update(&jac));
        assert_eq!(r.lu.n(), 3 * m);
        for s in [1e-4, 1e-2, 0.3] {
            r.factor(&jac, s).unwrap();
            let mut full = BandLu::new(n, jac.kl(), jac.ku());
            full.factor_rows_shifted(&jac, s, &shifted).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x_red, mut x_full) = (b.clone(), b.clone());
            r.solve(&mut x_red);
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
    fn reduced_solve_on_an_outer_layout_equals_the_solve_on_the_full_vector() {
        // the augmented case: the caller's vector holds the states only, in its own order
        // (here reversed), the algebraic unknowns (every fifth) are not in it
        let (m, w) = (8, 5);
        let n = w * m;
        let mut rng = Lcg(23);
        let mut jac = BandMatrix::zeros(n, 9, 9);
        let mask: Vec<bool> = (0..n).map(|i| i % w < 2).collect();
        let shifted: Vec<bool> = (0..n).map(|i| i % w != 4).collect();
        for i in 0..n {
            if mask[i] {
                jac.set(i, i + 2, 1.0);
                continue;
            }
            let e = i / w;
            for j in (w * e).saturating_sub(w)..(w * e + 2 * w).min(n) {
                if jac.rows(j).0 <= i && i <= jac.rows(j).1 {
                    jac.set(i, j, 1e2 * rng.signed());
                }
            }
        }
        let states: Vec<usize> = (0..n).filter(|&i| shifted[i]).collect();
        let ns = states.len();
        let mut outer = vec![None; n];
        for (q, &i) in states.iter().enumerate() {
            outer[i] = Some(ns - 1 - q);
        }
        let mut full = Reduced::with_rows(&mask, &shifted).unwrap();
        let mut mapped = full.clone();
        assert!(
            !mapped.set_outer(&vec![None; n]),
            "kinematic entries must be there"
        );
        assert!(mapped.set_outer(&outer));
        assert!(full.update(&jac) && mapped.update(&jac));
        assert!(!mapped.set_outer(&outer), "only before the first Jacobian");
        full.factor(&jac, 0.05).unwrap();
        mapped.factor(&jac, 0.05).unwrap();
        let mut x_full = vec![0.0; n];
        let mut x_mapped = vec![0.0; ns];
        for (q, &i) in states.iter().enumerate() {
            x_full[i] = rng.signed();
            x_mapped[ns - 1 - q] = x_full[i];
        }
        full.solve(&mut x_full);
        mapped.solve(&mut x_mapped);
        for (q, &i) in states.iter().enumerate() {
            assert_eq!(x_mapped[ns - 1 - q], x_full[i], "state {i}");
        }
    }

    /// The augmented chain of `reduced_augmented_solve_equals_the_full_augmented_solve`: per
    /// mass (x, y, vx, vy, T) kinematic rows c v, dynamic rows and an algebraic row (a
    /// constraint's, not shifted) random over the masses e − 1..=e + 1; with `orphan: Some(k)`
    /// mass k's x row is empty (its column enters the coupling only).
    fn augmented_chain(
        m: usize,
        orphan: Option<usize>,
        rng: &mut Lcg,
    ) -> (BandMatrix, Vec<bool>, Vec<bool>) {
        let w = 5;
        let n = w * m;
        let mut jac = BandMatrix::zeros(n, 9, 9);
        let mask: Vec<bool> = (0..n).map(|i| i % w < 2).collect();
        let shifted: Vec<bool> = (0..n).map(|i| i % w != 4).collect();
        for i in 0..n {
            if mask[i] {
                if orphan.map(|k| k * w) != Some(i) {
                    jac.set(i, i + 2, if i % w == 0 { 1.0 } else { 2.0 });
                }
                continue;
            }
            let e = i / w;
            for j in (w * e).saturating_sub(w)..(w * e + 2 * w).min(n) {
                if jac.rows(j).0 <= i && i <= jac.rows(j).1 {
                    jac.set(i, j, 1e3 * rng.signed());
                }
            }
        }
        (jac, mask, shifted)
    }

    /// `r`'s solution of `b`, bit patterns.
    fn solved_bits(r: &mut Reduced, b: &[f64]) -> Vec<u64> {
        let mut x = b.to_vec();
        r.solve(&mut x);
        x.iter().map(|v| v.to_bits()).collect()
    }

    #[test]
    fn a_factorization_for_a_new_s_with_the_same_jacobian_gives_the_bits_of_one_that_copies_j_dk() {
        let mut rng = Lcg(31);
        let (jac, mask, shifted) = augmented_chain(10, Some(3), &mut rng);
        let n = mask.len();
        let mut r = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(r.update(&jac));
        assert_eq!(r.orphans, vec![15]);
        r.factor(&jac, 0.02).unwrap();
        for s in [1e-4, 0.3, 0.02, 0.007] {
            // J_DK not copied again
            r.factor(&jac, s).unwrap();
            let mut fresh = Reduced::with_rows(&mask, &shifted).unwrap();
            assert!(fresh.update(&jac));
            fresh.factor(&jac, s).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            assert_eq!(
                solved_bits(&mut r, &b),
                solved_bits(&mut fresh, &b),
                "s {s}"
            );
        }
    }

    #[test]
    fn a_factorization_after_a_new_jacobian_copies_j_dk_again() {
        let mut rng = Lcg(37);
        let (jac, mask, shifted) = augmented_chain(10, Some(3), &mut rng);
        let n = mask.len();
        // a new Jacobian of the same structure: every dynamic and algebraic row new (J_DK,
        // the orphan's column too)
        let (next, _, _) = augmented_chain(10, Some(3), &mut rng);
        let mut r = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(r.update(&jac));
        r.factor(&jac, 0.02).unwrap();
        r.factor(&jac, 0.05).unwrap();
        assert!(r.update(&next));
        r.factor(&next, 0.01).unwrap();
        let mut fresh = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(fresh.update(&next));
        fresh.factor(&next, 0.01).unwrap();
        let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
        assert_eq!(solved_bits(&mut r, &b), solved_bits(&mut fresh, &b));
        // and J written in place without `update` (an evaluation that failed part-way):
        // `jacobian_written` makes the next factorization copy it
        let mut written = next.clone();
        written.data_mut().copy_from_slice(jac.data());
        r.jacobian_written();
        r.factor(&written, 0.01).unwrap();
        let mut fresh = Reduced::with_rows(&mask, &shifted).unwrap();
        assert!(fresh.update(&jac));
        fresh.factor(&jac, 0.01).unwrap();
        assert_eq!(solved_bits(&mut r, &b), solved_bits(&mut fresh, &b));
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
        assert_eq!(r.factor(&jac, 0.1), Ok(()));
        // A later Jacobian whose kinematic row lost its entry still fits (a zero factor)...
        jac.set(4, 6, 0.0);
        assert!(r.update(&jac));
        assert_eq!(r.factor(&jac, 0.1), Ok(()));
        // ...one where it depends on a position does not (the factorization finds it)...
        jac.set(4, 5, 0.5);
        assert!(r.update(&jac));
        assert_eq!(r.factor(&jac, 0.1), Err(Factorization::Structure));
        // ...nor one whose entry moved to another velocity's column.
        jac.set(4, 5, 0.0);
        jac.set(4, 3, 0.5);
        assert!(r.update(&jac));
        assert_eq!(r.factor(&jac, 0.1), Err(Factorization::Structure));
        jac.set(4, 3, 0.0);
        jac.set(4, 5, 0.5);
        jac.set(4, 6, 1.0);
        // Nor does a first Jacobian with a kinematic row of two entries.
        let mut r = Reduced::new(&mask).unwrap();
        assert!(!r.update(&jac));
    }
}
