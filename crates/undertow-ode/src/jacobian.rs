//! Finite-difference Jacobians (banded with column grouping, or dense) and the factorized
//! Newton iteration matrix `I - h γ J` of the implicit scheme.
//!
//! Column grouping (Curtis, Powell & Reid 1974): with `kl` sub- and `ku` super-diagonals,
//! column j of J touches rows `j - ku..=j + kl` only, so columns `w = kl + ku + 1` apart touch
//! disjoint rows and can be perturbed in the same evaluation: a band Jacobian costs `w` RHS
//! evaluations whatever the dimension.
//!
//! A declared band that is too narrow does not show in a grouped estimate (the rows outside a
//! column's band are silently credited to its neighbours in the group), yet it ruins Newton's
//! convergence on a stiff system. So the first estimate of a run spaces the grouped columns
//! `3 w` apart and looks at `w` more rows on either side of each band: a non-zero difference
//! there widens the band (storage re-allocated, once) and the estimate is repeated.

use crate::api::{OdeSystem, Stats};
use crate::band_lu::{BandLu, Singular};
use crate::block::{BlockJacobian, BlockLayout};
use crate::dense_lu::{DenseLu, DenseMatrix};
use crate::second_order::{Factorization, Reduced};
use undertow_core::{AugmentedLayout, BandMatrix, RhsError};

/// The perturbation of entry `y` (Hairer's `sqrt(uround max(1e-5, |y|))`), rounded so that
/// `y + δ` is exact.
#[inline]
fn perturbation(y: f64) -> f64 {
    let d = (f64::EPSILON * y.abs().max(1e-5)).sqrt();
    (y + d) - y
}

/// The one column-group loop of every forward-difference estimate here: the columns
/// `spacing` apart starting at each `g < spacing` are perturbed together (by
/// [`perturbation`]) and the system evaluated once per group into `f1`; `record(j, inv, f1)`
/// then reads column j's differences (`inv` = 1 / its perturbation). `spacing` RHS evaluations,
/// counted in `rhs_evals`. `ypert` holds `y` on return.
fn column_groups<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    spacing: usize,
    (ypert, f1): (&mut [f64], &mut [f64]),
    rhs_evals: &mut u64,
    mut record: impl FnMut(usize, f64, &[f64]),
) -> Result<(), RhsError> {
    let n = y.len();
    ypert.copy_from_slice(y);
    for g in 0..spacing {
        for j in (g..n).step_by(spacing) {
            ypert[j] = y[j] + perturbation(y[j]);
        }
        *rhs_evals += 1;
        sys.rhs(t, ypert, f1)?;
        for j in (g..n).step_by(spacing) {
            record(j, 1.0 / (ypert[j] - y[j]), f1);
            ypert[j] = y[j];
        }
    }
    Ok(())
}

/// Widens `(lower, upper)` to hold entry (i, j).
fn widen(band: &mut (usize, usize), i: usize, j: usize) {
    if i > j {
        band.0 = band.0.max(i - j);
    } else {
        band.1 = band.1.max(j - i);
    }
}

#[derive(Clone)]
enum Storage {
    Band { jac: BandMatrix, lu: BandLu },
    Dense { jac: DenseMatrix, lu: DenseLu },
}

/// A Jacobian estimate and the LU factors of `I - scale J`: the implicit scheme's Newton
/// matrix, public for measurements of its operations' cost (the cost model of `solver: Auto`,
/// docs/performance.md).
#[derive(Clone)]
pub struct NewtonMatrix {
    storage: Storage,
    ypert: Vec<f64>,
    f1: Vec<f64>,
    /// The band has not been checked against the system yet.
    unchecked: bool,
    /// The reduced matrix of a second-order band system (while its structure holds).
    reduced: Option<Reduced>,
    /// The system's augmented Jacobian (while the system provides it).
    augmented: Option<Augmented>,
    /// The system's block-structured Jacobian (while the system provides it).
    blocks: Option<BlockJacobian>,
}

/// An augmented Jacobian `K = [[A, B], [C, D]]` (see `OdeSystem::augmented_jacobian`) and the
/// LU factors of `[[I − sA, −sB], [C, D]]`.
#[derive(Clone)]
pub(crate) struct Augmented {
    states: Vec<usize>,
    is_state: Vec<bool>,
    jac: BandMatrix,
    lu: BandLu,
    /// The Newton matrix reduced to its dynamic and algebraic unknowns (the kinematic rows
    /// eliminated, [`crate::second_order`]), while the Jacobians keep that structure.
    reduced: Option<Reduced>,
    work: Vec<f64>,
    /// The state at each augmented index (`usize::MAX` for an auxiliary unknown).
    state_of: Vec<usize>,
    /// Rows of the last Jacobian's outside entries ([`BandMatrix::set_outside`]), marked while
    /// [`Augmented::update`] checks them.
    marked: Vec<bool>,
    /// `s` of the last factorization.
    scale: f64,
}

impl Augmented {
    pub(crate) fn new(
        n: usize,
        layout: AugmentedLayout,
        mask: Option<&[bool]>,
    ) -> Result<Self, TooLarge> {
        let AugmentedLayout {
            size,
            band: (kl, ku),
            states,
        } = layout;
        check_size(size, Some((kl, ku)))?;
        let mut is_state = vec![false; size];
        if states.len() != n || states.iter().any(|&s| s >= size) {
            return Err(TooLarge::Layout {
                states: states.len(),
                size,
                n,
            });
        }
        for &s in &states {
            is_state[s] = true;
        }
        let last = size.saturating_sub(1);
        let (kl, ku) = (kl.min(last), ku.min(last));
        let reduced = mask.filter(|m| m.len() == n).and_then(|m| {
            let mut kinematic = vec![false; size];
            for (&s, &k) in states.iter().zip(m) {
                kinematic[s] = k;
            }
            let mut outer = vec![None; size];
            for (i, &s) in states.iter().enumerate() {
                outer[s] = Some(i);
            }
            // solved on the state vector itself, the tensions inside
            Reduced::with_rows(&kinematic, &is_state)
                .and_then(|mut r| r.set_outer(&outer).then_some(r))
        });
        let mut state_of = vec![usize::MAX; size];
        for (i, &s) in states.iter().enumerate() {
            state_of[s] = i;
        }
        Ok(Self {
            states,
            is_state,
            jac: BandMatrix::zeros(size, kl, ku),
            lu: BandLu::new(size, kl, ku),
            reduced,
            work: vec![0.0; size],
            state_of,
            marked: vec![false; size],
            scale: 0.0,
        })
    }

    /// The augmented Jacobian K, written by the system.
    pub(crate) fn jac_mut(&mut self) -> &mut BandMatrix {
        self.jacobian_written();
        &mut self.jac
    }

    /// K is being written: the reduced factorization copies its J_DK again.
    fn jacobian_written(&mut self) {
        if let Some(r) = &mut self.reduced {
            r.jacobian_written();
        }
    }

    /// After a new Jacobian: keeps the reduced form while its structure holds, and the
    /// entries outside the band where their structure holds (else drops them).
    pub(crate) fn update(&mut self) {
        if !self.outside_rows_follow() {
            self.jac.clear_outside();
        }
        if let Some(r) = &mut self.reduced {
            if !r.update(&self.jac) {
                self.reduced = None;
            }
        }
    }

    /// Whether the rows of the outside entries ([`BandMatrix::set_outside`]) are state rows
    /// that no other row reads (their columns hold only the diagonal inside the band) and
    /// whose outside entries lie in state columns outside those rows: then the band solve
    /// followed by [`Augmented::follow`] solves the whole matrix exactly.
    fn outside_rows_follow(&mut self) -> bool {
        let outside = self.jac.outside();
        if outside.is_empty() {
            return true;
        }
        for &(r, _, _) in outside {
            self.marked[r] = true;
        }
        let mut ok = true;
        for &(r, c, _) in outside {
            if !self.is_state[r] || !self.is_state[c] || self.marked[c] {
                ok = false;
                break;
            }
            let (r0, r1) = self.jac.rows(r);
            if (r0..=r1).any(|i| i != r && self.jac.get(i, r) != 0.0) {
                ok = false;
                break;
            }
        }
        for &(r, _, _) in self.jac.outside() {
            self.marked[r] = false;
        }
        ok
    }

    /// The outside entries' part of the solve, on the state vector `x` holding the band
    /// solve's: a row r that no other row reads solves `(1 − s J_rr) x_r − s Σ J_rc x_c = b_r`
    /// with x_c (not such rows) already exact, so `x_r += s J_rc x_c / (1 − s J_rr)`.
    fn follow(&self, x: &mut [f64]) {
        let s = self.scale;
        for &(r, c, v) in self.jac.outside() {
            let (sr, sc) = (self.state_of[r], self.state_of[c]);
            x[sr] += s * v * x[sc] / (1.0 - s * self.jac.get(r, r));
        }
    }

    pub(crate) fn factor(&mut self, scale: f64) -> Result<(), Singular> {
        self.scale = scale;
        if let Some(r) = &mut self.reduced {
            match r.factor(&self.jac, scale) {
                Ok(()) => return Ok(()),
                Err(Factorization::Singular(e)) => return Err(e),
                // no longer second order: the full matrix from now on
                Err(Factorization::Structure) => self.reduced = None,
            }
        }
        self.lu
            .factor_rows_shifted(&self.jac, scale, &self.is_state)
    }

    /// Augmented unknown `a` (not a state: a tension) of the last [`Augmented::solve`]'s
    /// solution.
    pub(crate) fn unknown(&self, a: usize) -> f64 {
        match &self.reduced {
            Some(r) => r.solved(a),
            None => self.work[a],
        }
    }

    pub(crate) fn solve(&mut self, b: &mut [f64]) {
        if let Some(r) = &mut self.reduced {
            r.solve(b);
        } else {
            self.work.fill(0.0);
            for (&s, v) in self.states.iter().zip(b.iter()) {
                self.work[s] = *v;
            }
            self.lu.solve(&mut self.work);
            for (&s, v) in self.states.iter().zip(b.iter_mut()) {
                *v = self.work[s];
            }
        }
        self.follow(b);
    }
}

/// The most memory the Newton matrix (the Jacobian estimate and its LU factors) may take:
/// 1 GiB, a dense system of 8192 states. Beyond it a dense LU (n^3 / 3 operations, a minute
/// per factorization at this size) would make the implicit scheme useless long before the
/// memory ran out, and an allocation that fails aborts the process instead of returning an
/// error; a banded system of that size needs only a few MB.
pub const MAX_NEWTON_MATRIX_BYTES: usize = 1 << 30;

/// Bytes of the Jacobian and its LU factors: `2 n^2` values dense; `(kl + ku + 1) n` in band
/// storage, `(2 kl + ku) n` for the factors as the solves read them (`kl` multipliers and
/// `kl + ku` super-diagonals per column, the fill-in from pivoting included) and the
/// factorization's window of at most `8 (kl + ku + 1)` columns of `2 kl + ku + 1`; `None`
/// where that overflows `usize`.
pub fn newton_matrix_bytes(n: usize, bandwidth: Option<(usize, usize)>) -> Option<usize> {
    let values = match bandwidth {
        None => n.checked_mul(n)?.checked_mul(2)?,
        Some((kl, ku)) => {
            let last = n.saturating_sub(1);
            let (kl, ku) = (kl.min(last), ku.min(last));
            let window = (2 * kl + ku + 1).checked_mul((8 * (kl + ku + 1)).min(n))?;
            (3 * kl + 2 * ku + 1).checked_mul(n)?.checked_add(window)?
        }
    };
    values.checked_mul(std::mem::size_of::<f64>())
}

/// A Newton matrix above [`MAX_NEWTON_MATRIX_BYTES`]: its size, what it would need and what to
/// do.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub(crate) enum TooLarge {
    #[error(
        "the implicit scheme's dense Jacobian of {n} states would need {need} (the matrix and \
         its LU factors), above the limit of {limit}: declare the Jacobian's band \
         (OdeSystem::jacobian_bandwidth), or use an explicit scheme"
    )]
    Dense {
        n: usize,
        need: String,
        limit: String,
    },
    #[error(
        "the implicit scheme's band Jacobian of {n} states with band ({kl}, {ku}) would need \
         {need} (the matrix and its LU factors), above the limit of {limit}: a band that wide \
         is no band; check the declared one (OdeSystem::jacobian_bandwidth), or use an \
         explicit scheme"
    )]
    Band {
        n: usize,
        kl: usize,
        ku: usize,
        need: String,
        limit: String,
    },
    #[error(
        "the implicit scheme's block Jacobian of {nd} body unknowns in {groups} groups (bodies) \
         would need {need} (the bodies' columns in the tethers' rows, the Schur complement and \
         its factors), above the limit of {limit}: use an explicit scheme, or fewer bodies"
    )]
    Blocks {
        nd: usize,
        groups: usize,
        need: String,
        limit: String,
    },
    /// Not a size: a system's augmented layout that does not fit it (a bug in the system).
    #[error("an augmented Jacobian layout of {states} states in {size} rows for a system of {n}")]
    Layout {
        states: usize,
        size: usize,
        n: usize,
    },
}

/// Refuses a Newton matrix above [`MAX_NEWTON_MATRIX_BYTES`].
fn check_size(n: usize, bandwidth: Option<(usize, usize)>) -> Result<(), TooLarge> {
    let bytes = newton_matrix_bytes(n, bandwidth);
    if bytes.is_some_and(|b| b <= MAX_NEWTON_MATRIX_BYTES) {
        return Ok(());
    }
    let need = bytes.map_or_else(|| "more than usize::MAX bytes".to_string(), gigabytes);
    let limit = gigabytes(MAX_NEWTON_MATRIX_BYTES);
    Err(match bandwidth {
        None => TooLarge::Dense { n, need, limit },
        Some((kl, ku)) => TooLarge::Band {
            n,
            kl,
            ku,
            need,
            limit,
        },
    })
}

fn gigabytes(bytes: usize) -> String {
    format!("{:.2} GB", bytes as f64 / 1e9)
}

fn band_storage(n: usize, kl: usize, ku: usize) -> Result<Storage, TooLarge> {
    check_size(n, Some((kl, ku)))?;
    let last = n.saturating_sub(1);
    let (kl, ku) = (kl.min(last), ku.min(last));
    Ok(Storage::Band {
        jac: BandMatrix::zeros(n, kl, ku),
        lu: BandLu::new(n, kl, ku),
    })
}

impl NewtonMatrix {
    /// Work space for dimension `n`; `bandwidth` as [`OdeSystem::jacobian_bandwidth`] (clamped
    /// to the matrix); `mask` as [`OdeSystem::kinematic_mask`]: with a band, a second-order
    /// structure is looked for in the Jacobian and, where found, the Newton systems are
    /// reduced to the dynamic entries (see [`crate::second_order`]). `Err` for a matrix above
    /// [`MAX_NEWTON_MATRIX_BYTES`].
    pub(crate) fn new(
        n: usize,
        bandwidth: Option<(usize, usize)>,
        mask: Option<&[bool]>,
        augmented: Option<AugmentedLayout>,
    ) -> Result<Self, TooLarge> {
        Self::with_blocks(n, bandwidth, mask, augmented, None)
    }

    /// As [`NewtonMatrix::new`], with the system's block structure
    /// ([`OdeSystem::block_jacobian_layout`], used when there is no augmented layout).
    pub(crate) fn with_blocks(
        n: usize,
        bandwidth: Option<(usize, usize)>,
        mask: Option<&[bool]>,
        augmented: Option<AugmentedLayout>,
        blocks: Option<BlockLayout>,
    ) -> Result<Self, TooLarge> {
        let augmented = augmented.map(|l| Augmented::new(n, l, mask)).transpose()?;
        let blocks = match (&augmented, blocks) {
            (None, Some(l)) => Some(BlockJacobian::new(n, l, mask)?),
            _ => None,
        };
        // with an augmented or block Jacobian the system's own matrix is not needed: a
        // diagonal band stands in (widened by the band check if the system ever stops
        // providing it)
        let bandwidth = if augmented.is_some() || blocks.is_some() {
            Some((0, 0))
        } else {
            bandwidth
        };
        let storage = match bandwidth {
            Some((kl, ku)) => band_storage(n, kl, ku)?,
            None => {
                check_size(n, None)?;
                Storage::Dense {
                    jac: DenseMatrix::zeros(n),
                    lu: DenseLu::new(n),
                }
            }
        };
        let reduced = match (&storage, mask) {
            (Storage::Band { .. }, Some(m)) if m.len() == n => Reduced::new(m),
            _ => None,
        };
        Ok(Self {
            storage,
            ypert: vec![0.0; n],
            f1: vec![0.0; n],
            unchecked: true,
            reduced,
            augmented,
            blocks,
        })
    }

    /// The Newton matrix the implicit scheme builds for `sys` (from its declared band, mask,
    /// augmented and block layouts), or why it cannot (too large).
    pub fn for_system<S: OdeSystem + ?Sized>(sys: &S) -> Result<Self, String> {
        Self::with_blocks(
            sys.dim(),
            sys.jacobian_bandwidth(),
            sys.kinematic_mask(),
            sys.augmented_jacobian_layout(),
            sys.block_jacobian_layout(),
        )
        .map_err(|e| e.to_string())
    }

    /// Whether the Newton systems are solved in the reduced (second-order) form.
    #[cfg(test)]
    pub fn is_reduced(&self) -> bool {
        self.reduced.is_some()
    }

    /// The band in use, `(lower, upper)`, or `None` for a dense matrix.
    #[cfg(test)]
    pub fn band(&self) -> Option<(usize, usize)> {
        match &self.storage {
            Storage::Band { jac, .. } => Some((jac.kl(), jac.ku())),
            Storage::Dense { .. } => None,
        }
    }

    /// RHS evaluations per Jacobian (besides `f0`).
    pub fn evals_per_jacobian(&self) -> usize {
        match &self.storage {
            Storage::Band { jac, .. } => (jac.kl() + jac.ku() + 1).min(jac.n()),
            Storage::Dense { .. } => self.ypert.len(),
        }
    }

    /// Estimates J = df/dy at (t, y) by forward differences, given `f0 = f(t, y)` (a true
    /// evaluation: the check of the band compares it bitwise). The first call checks a band
    /// and widens it if the system's entries reach beyond it (see the module documentation).
    pub fn evaluate<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let before = stats.rhs_evals;
        let result = self.evaluate_counted(sys, t, y, f0, stats);
        stats.jacobian_rhs_evals += stats.rhs_evals - before;
        result
    }

    /// [`NewtonMatrix::evaluate`] without the count of its evaluations.
    fn evaluate_counted<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        if let Some(b) = &mut self.blocks {
            stats.rhs_evals += 1;
            sys.rhs(t, y, &mut self.f1)?;
            b.clear();
            match sys.block_jacobian(t, y, &self.f1, b)? {
                Some(evals) => {
                    b.update();
                    stats.rhs_evals += evals;
                    stats.jacobian_evals += 1;
                    return Ok(());
                }
                None => {
                    stats.rhs_evals -= 1;
                    self.blocks = None;
                }
            }
        }
        if let Some(a) = &mut self.augmented {
            stats.rhs_evals += 1;
            sys.rhs(t, y, &mut self.f1)?;
            // not zeroed: it holds the system's last write (`OdeSystem::augmented_jacobian`)
            a.jacobian_written();
            a.jac.clear_outside();
            match sys.augmented_jacobian(t, y, &mut a.jac)? {
                Some(evals) => {
                    a.update();
                    stats.rhs_evals += evals;
                    stats.jacobian_evals += 1;
                    return Ok(());
                }
                None => {
                    stats.rhs_evals -= 1;
                    self.augmented = None;
                }
            }
        }
        if let Some(r) = &mut self.reduced {
            r.jacobian_written();
        }
        if self.unchecked {
            self.unchecked = false;
            if let Storage::Band { .. } = self.storage {
                self.evaluate_checking_band(sys, t, y, f0, stats)?;
            } else {
                self.evaluate_grouped(sys, t, y, f0, stats)?;
            }
        } else {
            self.evaluate_grouped(sys, t, y, f0, stats)?;
        }
        if let (Some(r), Storage::Band { jac, .. }) = (&mut self.reduced, &self.storage) {
            if !r.update(jac) {
                // Not (or no longer) second order: the full band from now on.
                self.reduced = None;
            }
        }
        Ok(())
    }

    /// The grouped estimate (columns `w` apart perturbed together).
    fn evaluate_grouped<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let groups = self.evals_per_jacobian();
        let Self {
            storage, ypert, f1, ..
        } = self;
        stats.jacobian_evals += 1;
        column_groups(
            sys,
            t,
            y,
            groups,
            (ypert, f1),
            &mut stats.rhs_evals,
            |j, inv, f1| match storage {
                Storage::Band { jac, .. } => {
                    let (r0, r1) = jac.rows(j);
                    for i in r0..=r1 {
                        jac.set(i, j, (f1[i] - f0[i]) * inv);
                    }
                }
                Storage::Dense { jac, .. } => {
                    for (c, (a, b)) in jac.col_mut(j).iter_mut().zip(f1.iter().zip(f0)) {
                        *c = (a - b) * inv;
                    }
                }
            },
        )
    }

    /// A band estimate with the grouped columns `3 w` apart, which also sees `w` rows beyond
    /// the band on either side of each column; repeated with a wider band (re-allocated) while
    /// some of those rows differ from `f0`. A banded Jacobian whose band (widened or not)
    /// reaches the whole matrix is estimated column by column.
    fn evaluate_checking_band<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
        f0: &[f64],
        stats: &mut Stats,
    ) -> Result<(), RhsError> {
        let n = y.len();
        loop {
            let Self {
                storage, ypert, f1, ..
            } = self;
            let Storage::Band { jac, .. } = storage else {
                unreachable!("only a band is checked")
            };
            let (kl, ku) = (jac.kl(), jac.ku());
            let w = kl + ku + 1;
            let spacing = (3 * w).min(n);
            // Rows of column j looked at: the band plus `margin` on each side, which columns
            // `spacing` apart do not share.
            let margin = if spacing == n { n } else { w };
            let mut band = (kl, ku);
            stats.jacobian_evals += 1;
            column_groups(
                sys,
                t,
                y,
                spacing,
                (ypert, f1),
                &mut stats.rhs_evals,
                |j, inv, f1| {
                    let (r0, r1) = jac.rows(j);
                    let (w0, w1) = (j.saturating_sub(ku + margin), (j + kl + margin).min(n - 1));
                    for i in w0..=w1 {
                        let d = f1[i] - f0[i];
                        if (r0..=r1).contains(&i) {
                            jac.set(i, j, d * inv);
                        } else if d != 0.0 {
                            widen(&mut band, i, j);
                        }
                    }
                },
            )?;
            if band == (kl, ku) {
                return Ok(());
            }
            self.storage = band_storage(n, band.0, band.1).map_err(|e| RhsError {
                message: e.to_string(),
            })?;
        }
    }

    /// Factorizes `I - scale J` with the current Jacobian.
    pub fn factor(&mut self, scale: f64, stats: &mut Stats) -> Result<(), Singular> {
        stats.factorizations += 1;
        if let Some(b) = &mut self.blocks {
            return b.factor(scale);
        }
        if let Some(a) = &mut self.augmented {
            return a.factor(scale);
        }
        if let (Storage::Band { jac, .. }, Some(r)) = (&mut self.storage, &mut self.reduced) {
            match r.factor(jac, scale) {
                Ok(()) => return Ok(()),
                Err(Factorization::Singular(e)) => return Err(e),
                // Not (or no longer) second order: the full band from now on.
                Err(Factorization::Structure) => self.reduced = None,
            }
        }
        match &mut self.storage {
            Storage::Band { jac, lu } => lu.factor_shifted(jac, scale),
            Storage::Dense { jac, lu } => lu.factor_shifted(jac, scale),
        }
    }

    /// Solves `(I - scale J) x = b` in place with the last factorization.
    pub fn solve(&mut self, b: &mut [f64]) {
        if let Some(m) = &mut self.blocks {
            return m.solve(b);
        }
        if let Some(a) = &mut self.augmented {
            return a.solve(b);
        }
        match (&self.storage, &mut self.reduced) {
            (Storage::Band { .. }, Some(r)) => r.solve(b),
            (Storage::Band { lu, .. }, None) => lu.solve(b),
            (Storage::Dense { lu, .. }, _) => lu.solve(b),
        }
    }
}

/// The band of `sys`'s Jacobian at `(t, y)`, `(lower, upper)` as
/// [`OdeSystem::jacobian_bandwidth`]: the smallest band holding every entry whose forward
/// difference is not exactly zero. Costs `dim + 1` RHS evaluations (one column at a time).
/// Entries that vanish at this state (a slack link, a velocity-dependent force at rest) are
/// not seen: measure at a few representative states.
pub fn measure_jacobian_band<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
) -> Result<(usize, usize), RhsError> {
    let n = y.len();
    let (mut f0, mut f1, mut yp) = (vec![0.0; n], vec![0.0; n], y.to_vec());
    sys.rhs(t, y, &mut f0)?;
    let mut band = (0, 0);
    let mut evals = 0;
    column_groups(sys, t, y, n, (&mut yp, &mut f1), &mut evals, |j, _, f1| {
        for i in 0..n {
            if f1[i] != f0[i] {
                widen(&mut band, i, j);
            }
        }
    })?;
    Ok(band)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f_i = -(2 + i) y_i^2 + y_{i-1} - 3 y_{i+1}^3 (tridiagonal), plus 0.5 y_{i-far}^2 if
    /// `far` is set: known derivatives.
    struct Tri {
        n: usize,
        far: Option<usize>,
        calls: u64,
    }

    impl OdeSystem for Tri {
        fn dim(&self) -> usize {
            self.n
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
            self.calls += 1;
            let n = y.len();
            for i in 0..n {
                let left = if i > 0 { y[i - 1] } else { 0.0 };
                let right = if i + 1 < n { y[i + 1] } else { 0.0 };
                d[i] = -(2.0 + i as f64) * y[i] * y[i] + left - 3.0 * right.powi(3);
                if let Some(k) = self.far.filter(|&k| i >= k) {
                    d[i] += 0.5 * y[i - k] * y[i - k];
                }
            }
            Ok(())
        }
    }

    fn exact(sys: &Tri, y: &[f64], i: usize, j: usize) -> f64 {
        let mut d = if i == j {
            -2.0 * (2.0 + i as f64) * y[i]
        } else if j + 1 == i {
            1.0
        } else if j == i + 1 {
            -9.0 * y[j] * y[j]
        } else {
            0.0
        };
        if sys.far.is_some_and(|k| i == j + k) {
            d += y[j];
        }
        d
    }

    fn get(m: &NewtonMatrix, i: usize, j: usize) -> f64 {
        match &m.storage {
            Storage::Band { jac, .. } => {
                let (r0, r1) = jac.rows(j);
                if i >= r0 && i <= r1 {
                    jac.get(i, j)
                } else {
                    0.0
                }
            }
            Storage::Dense { jac, .. } => jac.get(i, j),
        }
    }

    /// Evaluates the Jacobian of `sys` at a fixed point; returns the RHS calls it took after
    /// checking the counters and comparing every entry with the exact derivative.
    fn evaluate_and_compare(m: &mut NewtonMatrix, sys: &mut Tri) -> u64 {
        let n = sys.n;
        let y: Vec<f64> = (0..n).map(|i| 0.3 + 0.1 * i as f64).collect();
        let mut f0 = vec![0.0; n];
        sys.rhs(0.0, &y, &mut f0).unwrap();
        let mut stats = Stats::default();
        sys.calls = 0;
        m.evaluate(sys, 0.0, &y, &f0, &mut stats).unwrap();
        assert_eq!(sys.calls, stats.rhs_evals);
        for i in 0..n {
            for j in 0..n {
                let (got, want) = (get(m, i, j), exact(sys, &y, i, j));
                // Forward differences: error about δ |f''| with δ ~ 1e-8 |y|.
                assert!(
                    (got - want).abs() < 1e-6 * (1.0 + want.abs()),
                    "{:?} ({i},{j}): {got} vs {want}",
                    m.band()
                );
            }
        }
        sys.calls
    }

    #[test]
    fn grouped_band_jacobian_costs_bandwidth_evaluations_and_matches_derivatives() {
        let n = 30;
        let mut sys = Tri {
            n,
            far: None,
            calls: 0,
        };
        // The first estimate of a band also checks it: columns 3 w apart.
        for (bw, first, then) in [(Some((1, 1)), 9, 3), (Some((2, 3)), 18, 6), (None, 30, 30)] {
            let mut m = NewtonMatrix::new(n, bw, None, None).unwrap();
            assert_eq!(evaluate_and_compare(&mut m, &mut sys), first, "{bw:?}");
            assert_eq!(evaluate_and_compare(&mut m, &mut sys), then, "{bw:?}");
            assert_eq!(m.band(), bw);
        }
    }

    #[test]
    fn too_narrow_declared_band_is_widened_to_the_true_one() {
        let n = 30;
        // Tridiagonal declared diagonal: widened to (1, 1) after one check of 3 evaluations,
        // then checked again with 9.
        let mut sys = Tri {
            n,
            far: None,
            calls: 0,
        };
        let mut m = NewtonMatrix::new(n, Some((0, 0)), None, None).unwrap();
        assert_eq!(evaluate_and_compare(&mut m, &mut sys), 3 + 9);
        assert_eq!(m.band(), Some((1, 1)));
        assert_eq!(evaluate_and_compare(&mut m, &mut sys), 3);
        // An entry three below the diagonal, declared (1, 1) as a tether's rows reaching one
        // column too few: found within the margin of the check, widened to (3, 1).
        let mut sys = Tri {
            n,
            far: Some(3),
            calls: 0,
        };
        let mut m = NewtonMatrix::new(n, Some((1, 1)), None, None).unwrap();
        assert_eq!(evaluate_and_compare(&mut m, &mut sys), 9 + 15);
        assert_eq!(m.band(), Some((3, 1)));
        assert_eq!(evaluate_and_compare(&mut m, &mut sys), 5);
        // A declared band wider than the true one is kept (only more evaluations).
        let mut m = NewtonMatrix::new(n, Some((4, 2)), None, None).unwrap();
        assert_eq!(evaluate_and_compare(&mut m, &mut sys), 21);
        assert_eq!(m.band(), Some((4, 2)));
    }

    /// x_i' = v_i, v_i' = x_{i-1} - 2 x_i + x_{i+1} (fixed ends), interleaved (x, v).
    struct Springs;

    impl OdeSystem for Springs {
        fn dim(&self) -> usize {
            8
        }
        fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
            let m = y.len() / 2;
            for i in 0..m {
                let l = if i > 0 { y[2 * i - 2] } else { 0.0 };
                let r = if i + 1 < m { y[2 * i + 2] } else { 0.0 };
                d[2 * i] = y[2 * i + 1];
                d[2 * i + 1] = l - 2.0 * y[2 * i] + r;
            }
            Ok(())
        }
    }

    #[test]
    fn measured_band_is_the_smallest_holding_every_entry() {
        let y: Vec<f64> = (0..30).map(|i| 0.3 + 0.1 * i as f64).collect();
        for (far, want) in [(None, (1, 1)), (Some(3), (3, 1)), (Some(7), (7, 1))] {
            let mut sys = Tri {
                n: 30,
                far,
                calls: 0,
            };
            assert_eq!(measure_jacobian_band(&mut sys, 0.0, &y).unwrap(), want);
            assert_eq!(sys.calls, 31);
        }
        assert_eq!(
            measure_jacobian_band(&mut Springs, 0.0, &y[..8]).unwrap(),
            (3, 1)
        );
    }

    #[test]
    fn second_order_structure_is_found_only_where_it_is() {
        let mask: Vec<bool> = (0..8).map(|i| i % 2 == 0).collect();
        let y = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8];
        let mut f0 = [0.0; 8];
        let mut stats = Stats::default();
        Springs.rhs(0.0, &y, &mut f0).unwrap();
        let mut m = NewtonMatrix::new(8, Some((3, 1)), Some(&mask), None).unwrap();
        m.evaluate(&mut Springs, 0.0, &y, &f0, &mut stats).unwrap();
        assert!(m.is_reduced());
        // Without a mask, or dense, no reduction.
        let mut m = NewtonMatrix::new(8, Some((3, 1)), None, None).unwrap();
        m.evaluate(&mut Springs, 0.0, &y, &f0, &mut stats).unwrap();
        assert!(!m.is_reduced());
        assert!(!NewtonMatrix::new(8, None, Some(&mask), None)
            .unwrap()
            .is_reduced());
        // A mask that calls entries kinematic whose derivative is not a velocity: dropped at
        // the first Jacobian.
        let mut sys = Tri {
            n: 8,
            far: None,
            calls: 0,
        };
        let mut f0 = vec![0.0; 8];
        sys.rhs(0.0, &y, &mut f0).unwrap();
        let mut m = NewtonMatrix::new(8, Some((1, 1)), Some(&mask), None).unwrap();
        assert!(m.is_reduced());
        m.evaluate(&mut sys, 0.0, &y, &f0, &mut stats).unwrap();
        assert!(!m.is_reduced());
    }

    /// y' = A y + B z with z solving D z + C y = 0 (D lower triangular), 6 states and 3
    /// auxiliary unknowns interleaved as [z_0, y_0, y_1, z_1, y_2, y_3, z_2, y_4, y_5].
    struct Constrained;

    const A: [[f64; 6]; 6] = [
        [-2.0, 1.0, 0.0, 0.0, 0.0, 0.0],
        [1.0, -3.0, 1.0, 0.0, 0.0, 0.5],
        [0.0, 1.0, -2.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, -4.0, 1.0, 0.0],
        [0.2, 0.0, 0.0, 1.0, -2.0, 1.0],
        [0.0, 0.0, 0.0, 0.0, 1.0, -1.0],
    ];
    const B: [[f64; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 1.0, 0.0],
        [0.0, -1.0, 0.5],
        [0.0, 2.0, -1.0],
        [0.0, 0.0, 1.0],
        [0.3, 0.0, -1.0],
    ];
    const C: [[f64; 6]; 3] = [
        [1.0, -1.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, -1.0, 0.5, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, -1.0, 2.0],
    ];
    const D: [[f64; 3]; 3] = [[-2.0, 0.0, 0.0], [1.0, -3.0, 0.0], [0.0, 1.0, -2.5]];

    // matrices written out by index, as in the equations
    #[allow(clippy::needless_range_loop)]
    impl OdeSystem for Constrained {
        fn dim(&self) -> usize {
            6
        }
        fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), RhsError> {
            let mut z = [0.0; 3];
            for k in 0..3 {
                let cy: f64 = (0..6).map(|j| C[k][j] * y[j]).sum();
                let dz: f64 = (0..k).map(|j| D[k][j] * z[j]).sum();
                z[k] = -(cy + dz) / D[k][k];
            }
            for i in 0..6 {
                f[i] = (0..6).map(|j| A[i][j] * y[j]).sum::<f64>()
                    + (0..3).map(|k| B[i][k] * z[k]).sum::<f64>();
            }
            Ok(())
        }
        fn augmented_jacobian_layout(&self) -> Option<AugmentedLayout> {
            Some(AugmentedLayout {
                size: 9,
                band: (8, 8),
                states: vec![1, 2, 4, 5, 7, 8],
            })
        }
        fn augmented_jacobian(
            &mut self,
            _t: f64,
            _y: &[f64],
            jac: &mut BandMatrix,
        ) -> Result<Option<u64>, RhsError> {
            let st = [1, 2, 4, 5, 7, 8];
            for i in 0..6 {
                for j in 0..6 {
                    jac.set(st[i], st[j], A[i][j]);
                }
                for k in 0..3 {
                    jac.set(st[i], 3 * k, B[i][k]);
                }
            }
            for k in 0..3 {
                for j in 0..6 {
                    jac.set(3 * k, st[j], C[k][j]);
                }
                for l in 0..3 {
                    jac.set(3 * k, 3 * l, D[k][l]);
                }
            }
            Ok(Some(2))
        }
    }

    #[test]
    fn augmented_newton_solve_equals_the_dense_one_of_the_eliminated_jacobian() {
        let y = [0.3, -0.2, 0.5, 0.1, -0.4, 0.7];
        let mut f0 = [0.0; 6];
        Constrained.rhs(0.0, &y, &mut f0).unwrap();
        let mut stats = Stats::default();
        let mut aug =
            NewtonMatrix::new(6, None, None, Constrained.augmented_jacobian_layout()).unwrap();
        aug.evaluate(&mut Constrained, 0.0, &y, &f0, &mut stats)
            .unwrap();
        // one evaluation at (t, y) and the two the system reported
        assert_eq!((stats.rhs_evals, stats.jacobian_evals), (3, 1));
        // a dense difference Jacobian of the system (z eliminated inside its RHS)
        let mut dense = NewtonMatrix::new(6, None, None, None).unwrap();
        let mut s2 = Stats::default();
        dense
            .evaluate(&mut Constrained, 0.0, &y, &f0, &mut s2)
            .unwrap();
        for scale in [0.01, 0.3, 5.0] {
            aug.factor(scale, &mut stats).unwrap();
            dense.factor(scale, &mut s2).unwrap();
            let b = [1.0, -2.0, 0.5, 0.25, 3.0, -1.0];
            let (mut x1, mut x2) = (b, b);
            aug.solve(&mut x1);
            dense.solve(&mut x2);
            for (a, d) in x1.iter().zip(&x2) {
                assert!((a - d).abs() < 1e-6 * d.abs().max(1.0), "{x1:?} {x2:?}");
            }
        }
    }

    /// States 4..12 a tridiagonal chain, states 0..4 followers of state 10 (as a winch's
    /// coiled elements follow the first released one): f_i = −2 y_i + (i + 1) y_10² for
    /// i < 4, read by no other row. Band (1, 1): the followers' entries in column 10 lie
    /// beyond it, written as outside entries.
    struct Followers;

    impl OdeSystem for Followers {
        fn dim(&self) -> usize {
            12
        }
        fn rhs(&mut self, _t: f64, y: &[f64], f: &mut [f64]) -> Result<(), RhsError> {
            for i in 0..4 {
                f[i] = -2.0 * y[i] + (i as f64 + 1.0) * y[10] * y[10];
            }
            for i in 4..12 {
                let left = if i > 4 { y[i - 1] } else { 0.0 };
                let right = if i < 11 { y[i + 1] } else { 0.0 };
                f[i] = -3.0 * y[i] + left - 0.5 * right * right;
            }
            Ok(())
        }
        fn augmented_jacobian_layout(&self) -> Option<AugmentedLayout> {
            Some(AugmentedLayout {
                size: 12,
                band: (1, 1),
                states: (0..12).collect(),
            })
        }
        fn augmented_jacobian(
            &mut self,
            _t: f64,
            y: &[f64],
            jac: &mut BandMatrix,
        ) -> Result<Option<u64>, RhsError> {
            for i in 0..4 {
                jac.set(i, i, -2.0);
                jac.set_outside(i, 10, 2.0 * (i as f64 + 1.0) * y[10]);
            }
            for i in 4..12 {
                jac.set(i, i, -3.0);
                if i > 4 {
                    jac.set(i, i - 1, 1.0);
                }
                if i < 11 {
                    jac.set(i, i + 1, -y[i + 1]);
                }
            }
            Ok(Some(0))
        }
    }

    #[test]
    fn outside_entries_of_rows_no_other_reads_are_solved_exactly() {
        let y: Vec<f64> = (0..12).map(|i| 0.1 * i as f64 - 0.4).collect();
        let mut f0 = [0.0; 12];
        Followers.rhs(0.0, &y, &mut f0).unwrap();
        let (mut stats, mut s2) = (Stats::default(), Stats::default());
        let mut band =
            NewtonMatrix::new(12, None, None, Followers.augmented_jacobian_layout()).unwrap();
        band.evaluate(&mut Followers, 0.0, &y, &f0, &mut stats)
            .unwrap();
        let mut dense = NewtonMatrix::new(12, None, None, None).unwrap();
        dense
            .evaluate(&mut Followers, 0.0, &y, &f0, &mut s2)
            .unwrap();
        for scale in [0.01, 0.3, 5.0] {
            band.factor(scale, &mut stats).unwrap();
            dense.factor(scale, &mut s2).unwrap();
            let b: Vec<f64> = (0..12).map(|i| ((i * 7 % 5) as f64 - 2.0) / 2.0).collect();
            let (mut x1, mut x2) = (b.clone(), b);
            band.solve(&mut x1);
            dense.solve(&mut x2);
            // the followers' rows move by s (i + 1) 2 y_10 x_10 / (1 + 2 s): of order 1 here
            assert!(x2[0].abs() > 0.05, "{x2:?}");
            for (a, d) in x1.iter().zip(&x2) {
                assert!((a - d).abs() < 1e-6 * d.abs().max(1.0), "{x1:?} {x2:?}");
            }
        }
    }
}
