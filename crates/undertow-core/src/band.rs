//! The band storage of Jacobians shared by the integrators (`undertow-ode`, which factorizes
//! it) and the components that write their own (`Component::augmented_jacobian`): LAPACK's
//! `gbtrf` layout, column by column, `kl + ku + 1` entries per column.

/// Where the states sit in an augmented Jacobian (`undertow_ode::OdeSystem::augmented_jacobian`;
/// for one component, [`crate::Component::augmented_jacobian`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AugmentedLayout {
    /// Rows (= columns) of the augmented matrix: the states and the auxiliary unknowns.
    pub size: usize,
    /// Sub- and super-diagonals of its band.
    pub band: (usize, usize),
    /// The augmented index of each state (length: the system's dimension, distinct, below
    /// `size`).
    pub states: Vec<usize>,
}

/// A square band matrix: `kl` sub-diagonals, `ku` super-diagonals.
#[derive(Debug, Clone)]
pub struct BandMatrix {
    n: usize,
    kl: usize,
    ku: usize,
    /// Column-major, `kl + ku + 1` rows: entry (i, j) at `(ku + i - j) + j (kl + ku + 1)`.
    data: Vec<f64>,
    /// Entries outside the band, `(i, j, value)`: see [`BandMatrix::set_outside`].
    outside: Vec<(usize, usize, f64)>,
}

impl BandMatrix {
    /// A zero `n x n` band matrix.
    pub fn zeros(n: usize, kl: usize, ku: usize) -> Self {
        Self {
            n,
            kl,
            ku,
            data: vec![0.0; (kl + ku + 1) * n],
            outside: Vec::new(),
        }
    }

    /// Dimension.
    #[inline]
    pub fn n(&self) -> usize {
        self.n
    }

    /// Sub-diagonals.
    #[inline]
    pub fn kl(&self) -> usize {
        self.kl
    }

    /// Super-diagonals.
    #[inline]
    pub fn ku(&self) -> usize {
        self.ku
    }

    /// Rows of column j inside the band: `first..=last`.
    #[inline]
    pub fn rows(&self, j: usize) -> (usize, usize) {
        (j.saturating_sub(self.ku), (j + self.kl).min(self.n - 1))
    }

    /// Position of entry (i, j), which must lie inside the band, in [`BandMatrix::data`].
    #[inline]
    pub fn index(&self, i: usize, j: usize) -> usize {
        debug_assert!(i + self.ku >= j && i <= j + self.kl && i < self.n && j < self.n);
        (self.ku + i - j) + j * (self.kl + self.ku + 1)
    }

    /// The stored entries (see [`BandMatrix::index`]).
    #[inline]
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    /// The stored entries, writable.
    #[inline]
    pub fn data_mut(&mut self) -> &mut [f64] {
        &mut self.data
    }

    /// Entry (i, j), which must lie inside the band.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.data[self.index(i, j)]
    }

    /// Sets entry (i, j), which must lie inside the band.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        let k = self.index(i, j);
        self.data[k] = v;
    }

    /// Records entry (i, j) outside the band, in a row that no other row reads: the column
    /// of state `i` holds only its diagonal inside the band, and no outside entry lies in
    /// column `i` (a state that follows others, as a winch's coiled elements follow the first
    /// released one). The band solves of `undertow-ode` then take these rows exactly (a
    /// back-substitution after the band solve), and drop them when the structure does not
    /// hold. `reserve` sizes the list (allocation only the first time it grows).
    pub fn set_outside(&mut self, i: usize, j: usize, v: f64) {
        debug_assert!(i < self.n && j < self.n && (i > j + self.kl || j > i + self.ku));
        self.outside.push((i, j, v));
    }

    /// Room for `extra` more outside entries.
    pub fn reserve_outside(&mut self, extra: usize) {
        self.outside.reserve(extra);
    }

    /// The entries outside the band ([`BandMatrix::set_outside`]).
    #[inline]
    pub fn outside(&self) -> &[(usize, usize, f64)] {
        &self.outside
    }

    /// Forgets the entries outside the band.
    pub fn clear_outside(&mut self) {
        self.outside.clear();
    }
}
