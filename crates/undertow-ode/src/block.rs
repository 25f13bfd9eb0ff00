//! The Newton matrix of a system made of several components in one implicit solve (issue 15):
//! band blocks (tethers, each with its own augmented Jacobian), a few dense unknowns (the
//! bodies' states) and the coupling between them, an arrow ("bordered band") structure solved
//! by block elimination in O(N).
//!
//! With the states ordered as the band blocks y_1 .. y_m and the dense unknowns y_d, the
//! Newton matrix `I − s J` (s = hγ) is
//!
//! ```text
//! [ M_1           M_1d ]      M_i  = block i's augmented Newton matrix ([[I − sA, −sB], [C, D]])
//! [      ...      ...  ]      M_id = −s ∂f_i/∂y_d       (block i's rows, the dense columns)
//! [          M_m  M_md ]      M_di = −s ∂f_d/∂y_i       (the dense rows, block i's columns)
//! [ M_d1 ... M_dm M_dd ]      M_dd = I − s ∂f_d/∂y_d
//! ```
//!
//! (blocks do not touch each other: two tethers meet only through a body). Factorization: each
//! M_i by its band LU (reduced to velocities and tensions where second order,
//! [`crate::second_order`]), `Z_i = M_i⁻¹ M_id` (one band solve per non-zero dense column
//! that is not a combination of the columns solved before it in block i's rows: then its Z is
//! the same combination of theirs; a tether sees a body only through its port's position, so
//! a body's 4 attitude columns combine its 3 position columns), and the Schur complement `S = M_dd − Σ M_di Z_i` (the dense unknowns' size) by a dense
//! LU, or, with many bodies, by a block-sparse LU in the bodies' groups
//! ([`SchurSolve`], `crate::block_sparse`: S_ab is non-zero only where bodies a and b share a
//! band block or a declared link). Each band keeps only the dense columns of its own groups
//! ([`BandBlock::groups`]). Solve: `w_i = M_i⁻¹ b_i`, `x_d = S⁻¹ (b_d − Σ M_di w_i)`, `x_i = w_i − Z_i x_d`. Exact
//! algebra: the eliminated matrix is `I − s J` with J the system's whole Jacobian.
//!
//! The columns of ∂f_i/∂y_d are those of the whole right-hand side (every block's tensions
//! solved again): taken so, the auxiliary rows of a block need no dense column (their effect
//! is already in ∂f_i/∂y_d), and the dense rows need ∂f_d/∂y_i only for the few states of a
//! block that the dense rows see (a tether's end elements, through its end springs).
//!
//! The dense rows may also see a block's augmented unknowns
//! ([`BlockJacobian::set_tension_column`]: a regulated end link's tension T_c, solved with
//! the whole tether, whose force is all a body sees of the tether besides its end element):
//! the row `−s K_c` in T_c's column stands for the dense rank-one part `−s K_c r_cᵀ`,
//! r_c = dT_c/dy_i, whose product with a block vector is T_c's entry of that vector's
//! augmented solve. The Schur complement takes T_c's entry of each Z column, the solve that of
//! w_i. And the layout may add algebraic dense unknowns ([`BlockLayout::algebraic`]: a fixed
//! point u = g(y, u) solved inside the right-hand side, as the da of tether ends coupled
//! through a body), whose rows are `e_r − ∂g_r` rather than `e_r − s ∂f_r` (σ = 1 for s in
//! every product with their rows); eliminating them too gives `I − s J` of the right-hand
//! side with u solved.

use crate::band_lu::Singular;
use crate::block_sparse::BlockSparseLu;
use crate::dense_lu::{DenseLu, DenseMatrix};
use crate::jacobian::{Augmented, TooLarge, MAX_NEWTON_MATRIX_BYTES};
use undertow_core::{AugmentedLayout, BandMatrix};

/// One band block of a [`BlockLayout`]: the states `start..start + layout.states.len()` of
/// the system, with an augmented Jacobian of their own (`layout`, in the block's own state
/// order; see [`crate::OdeSystem::augmented_jacobian`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BandBlock {
    /// The block's first state in the system's state vector.
    pub start: usize,
    /// Its augmented layout (states numbered from 0 within the block).
    pub layout: AugmentedLayout,
    /// The groups of dense unknowns ([`BlockLayout::groups`]) whose columns may be non-zero in
    /// the block's rows and whose rows may see the block's states (the bodies at a tether's
    /// ports, the algebraic unknowns); empty: every group. Entries outside them are not kept
    /// ([`BlockJacobian::outside`] counts the non-zero ones).
    pub groups: Vec<usize>,
}

/// How the Schur complement on the dense unknowns is factorized.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SchurSolve {
    /// Dense LU for at most [`DENSE_SCHUR_MAX`] dense unknowns or a single group, else
    /// block-sparse.
    #[default]
    Auto,
    /// A dense LU of all the dense unknowns.
    Dense,
    /// A block-sparse LU in the groups (`crate::block_sparse`).
    Sparse,
}

/// The most dense unknowns whose Schur complement [`SchurSolve::Auto`] factorizes dense (a
/// dense LU of 64 unknowns is 9e4 operations; every scene shipped has fewer and keeps the
/// dense LU it was measured with).
pub const DENSE_SCHUR_MAX: usize = 64;

/// The block structure of a system's Jacobian ([`crate::OdeSystem::block_jacobian_layout`]):
/// band blocks that touch only the dense unknowns, and the dense unknowns. Together they
/// cover every state once.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct BlockLayout {
    /// The band blocks.
    pub bands: Vec<BandBlock>,
    /// The states of the dense unknowns (indices into the system's state vector).
    pub dense: Vec<usize>,
    /// Algebraic dense unknowns that are not states, after them (a system's internal
    /// unknowns solved with the Newton step: tether end accelerations coupled through a body).
    /// Their rows are not shifted: the Newton matrix's row is `e_r − ∂g_r/∂(y, u)` for an
    /// unknown u = g(y, u) defined as a fixed point, and the system writes ∂g_r (columns of
    /// length `n + algebraic`, their entries `n..` the algebraic rows). Their right-hand side is
    /// zero and their solution is not returned.
    pub algebraic: usize,
    /// The dense unknowns (states, then algebraic ones) in consecutive groups of these sizes
    /// (a body's states each, the algebraic unknowns one group); empty: one group of all.
    pub groups: Vec<usize>,
    /// Pairs of groups whose block of the Jacobian may be non-zero besides those that share a
    /// band block (the algebraic unknowns' group and the bodies whose ends they couple).
    pub links: Vec<(usize, usize)>,
    /// How the Schur complement is factorized.
    pub schur: SchurSolve,
}

/// One band block's Jacobian pieces, factors and work space.
#[derive(Clone)]
struct Block {
    start: usize,
    n: usize,
    aug: Augmented,
    /// The dense unknowns the block sees (its groups'), in order: its local columns; and the
    /// local column of each dense unknown (`usize::MAX` outside them).
    local: Vec<usize>,
    lidx: Vec<usize>,
    /// ∂f_block/∂y_dense, `n x nl` (nl = `local.len()`), column-major (local column c at
    /// `c n..(c + 1) n`).
    cols: Vec<f64>,
    /// `Z = M⁻¹ M_id` after a factorization, laid out as `cols`.
    z: Vec<f64>,
    /// Local columns with a non-zero `cols` column.
    active: Vec<bool>,
    /// The local columns whose Z is solved ([`BlockJacobian::factor`]: the others are
    /// combinations of these), in order; their columns orthonormalized (`n` each, laid out as
    /// `cols`) and the triangular factor R (`nl x nl`, column-major) with cols_basis = Q R.
    basis: Vec<usize>,
    q: Vec<f64>,
    r: Vec<f64>,
    /// The coefficients of one column on Q, then on the basis columns.
    g: Vec<f64>,
    /// ∂f_dense/∂y_block: (dense row, block state, value), the non-zero entries.
    rows: Vec<(usize, usize, f64)>,
    /// The block's augmented unknowns the dense rows see (a regulated end link's tension at a
    /// body's port), their entries ∂f_dense/∂T at fixed states (dense row, index into
    /// `aux`, value), and their values in Z's local columns (`zt[c na + k]`, na =
    /// `aux.len()`).
    aux: Vec<usize>,
    aux_rows: Vec<(usize, usize, f64)>,
    zt: Vec<f64>,
    work: Vec<f64>,
}

/// The block-structured Jacobian of a system and the factors of its Newton matrix: what
/// [`crate::OdeSystem::block_jacobian`] writes (cleared before each call).
#[derive(Clone)]
pub struct BlockJacobian {
    blocks: Vec<Block>,
    /// State index of each dense unknown that is a state.
    dense: Vec<usize>,
    /// Where each dense unknown's row is in a column the system writes (the states, then
    /// `n + k` for algebraic unknown k).
    rows_at: Vec<usize>,
    /// Where each state sits: `(block, index within it)`, block `usize::MAX` for a dense one
    /// (index: its dense index).
    place: Vec<(usize, usize)>,
    /// ∂f_d/∂y_d: `nd x nd`, column-major (dense Schur complement), or laid out as the
    /// block-sparse factors' values (`sparse`).
    jdd: Vec<f64>,
    /// `I − S`, S the Schur complement, and S's factors (dense; empty when `sparse`).
    schur: DenseMatrix,
    lu: DenseLu,
    /// The Schur complement's block-sparse factors.
    sparse: Option<BlockSparseLu>,
    /// Non-zero entries written outside the stored structure since the last clear.
    outside: usize,
    xd: Vec<f64>,
    scale: f64,
    /// Band solves for Z in the last factorization, and dense columns taken as combinations.
    solves: usize,
    combined: usize,
}

/// The largest residual, relative to the column's 2-norm, of a dense column fitted by the
/// columns already solved for ([`Block::combine`]). Measured: a body's attitude columns in a
/// tether's rows fit its position columns to 1e-13-4e-7 (the differences' errors), while a
/// position column of the ROV's tether lies 2.8e-4 off the other two (independent, nearly
/// parallel directions of a taut tether) and the vessel's qw column 4.4e-5 off (the heading
/// kink of its wave motion): those are solved.
const COMBINE_TOL: f64 = 1e-6;

const DENSE: usize = usize::MAX;

impl Block {
    /// Dense column `c` in this block's rows against the columns already solved for
    /// (`basis`, orthonormalized in `q`, modified Gram-Schmidt): where its residual is within
    /// [`COMBINE_TOL`], Z's column is the same combination of theirs (`true`); else `c` joins
    /// the basis (`false`, its Z to be solved). A tether sees a body only through its port's
    /// position (3 numbers), so its rows of the body's 7 position and attitude columns are
    /// `∂f/∂p ∂p/∂y`: three solves per port instead of seven.
    fn combine(&mut self, c: usize) -> bool {
        let (n, nd, k) = (self.n, self.g.len(), self.basis.len());
        let col = &self.cols[c * n..(c + 1) * n];
        let norm = col.iter().map(|v| v * v).sum::<f64>().sqrt();
        let w = &mut self.work;
        w.copy_from_slice(col);
        for j in 0..k {
            let qj = &self.q[j * n..(j + 1) * n];
            let gj: f64 = qj.iter().zip(w.iter()).map(|(a, b)| a * b).sum();
            for (wi, &qi) in w.iter_mut().zip(qj) {
                *wi -= gj * qi;
            }
            self.g[j] = gj;
        }
        let res = w.iter().map(|v| v * v).sum::<f64>().sqrt();
        if k > 0 && res <= COMBINE_TOL * norm {
            // coefficients on the basis columns: R a = g (R upper triangular, k x k)
            for j in (0..k).rev() {
                let mut v = self.g[j];
                for i in j + 1..k {
                    v -= self.r[j + nd * i] * self.g[i];
                }
                self.g[j] = v / self.r[j + nd * j];
            }
            let (head, tail) = self.z.split_at_mut(c * n);
            let z = &mut tail[..n];
            z.fill(0.0);
            for (j, &b) in self.basis.iter().enumerate() {
                let a = self.g[j];
                for (zi, &zb) in z.iter_mut().zip(&head[b * n..(b + 1) * n]) {
                    *zi += a * zb;
                }
            }
            // the augmented unknowns of Z's column: the same combination (Z is linear in
            // the column, whose auxiliary rows are zero)
            let na = self.aux.len();
            for k in 0..na {
                self.zt[c * na + k] = self
                    .basis
                    .iter()
                    .enumerate()
                    .map(|(j, &b)| self.g[j] * self.zt[b * na + k])
                    .sum();
            }
            return true;
        }
        if k == nd || res == 0.0 {
            return false;
        }
        for j in 0..k {
            self.r[j + nd * k] = self.g[j];
        }
        self.r[k + nd * k] = res;
        let qk = &mut self.q[k * n..(k + 1) * n];
        for (qi, &wi) in qk.iter_mut().zip(w.iter()) {
            *qi = wi / res;
        }
        self.basis.push(c);
        false
    }
}

impl BlockJacobian {
    /// Storage for a system of `n` states with this layout; `mask` as
    /// [`crate::OdeSystem::kinematic_mask`] (each block reduced to its dynamic and auxiliary
    /// unknowns where its Jacobian is second order). `Err` for a layout that does not cover the
    /// states once, or storage above [`MAX_NEWTON_MATRIX_BYTES`].
    pub(crate) fn new(
        n: usize,
        layout: BlockLayout,
        mask: Option<&[bool]>,
    ) -> Result<Self, TooLarge> {
        let BlockLayout {
            bands,
            dense,
            algebraic,
            groups,
            links,
            schur,
        } = layout;
        let nd = dense.len() + algebraic;
        let mut place = vec![(DENSE, usize::MAX); n + algebraic];
        for (k, p) in place[n..].iter_mut().enumerate() {
            *p = (DENSE, dense.len() + k);
        }
        let rows_at: Vec<usize> = dense.iter().copied().chain(n..n + algebraic).collect();
        let bad = |states| TooLarge::Layout { states, size: n, n };
        let mut covered = 0usize;
        for (d, &s) in dense.iter().enumerate() {
            if s >= n || place[s].1 != usize::MAX {
                return Err(bad(nd));
            }
            place[s] = (DENSE, d);
            covered += 1;
        }
        // the groups of dense unknowns (one of all when none are given)
        let sizes = if groups.is_empty() { vec![nd] } else { groups };
        if sizes.iter().sum::<usize>() != nd {
            return Err(bad(nd));
        }
        let mut gstart = vec![0usize];
        for &g in &sizes {
            gstart.push(gstart.last().copied().unwrap_or(0) + g);
        }
        let ng = sizes.len();
        let locals: Vec<Vec<usize>> = bands
            .iter()
            .map(|b| {
                if b.groups.is_empty() {
                    return Ok((0..nd).collect());
                }
                let mut gs = b.groups.clone();
                gs.sort_unstable();
                gs.dedup();
                if gs.iter().any(|&g| g >= ng) {
                    return Err(bad(nd));
                }
                Ok(gs.iter().flat_map(|&g| gstart[g]..gstart[g + 1]).collect())
            })
            .collect::<Result<_, _>>()?;
        let sparse = match schur {
            SchurSolve::Dense => false,
            SchurSolve::Sparse => true,
            SchurSolve::Auto => ng > 1 && nd > DENSE_SCHUR_MAX,
        };
        let sparse = sparse.then(|| {
            let mut pairs = links.clone();
            for b in &bands {
                let gs: Vec<usize> = if b.groups.is_empty() {
                    (0..ng).collect()
                } else {
                    b.groups.clone()
                };
                for &a in &gs {
                    pairs.extend(gs.iter().filter(|&&c| c > a).map(|&c| (a, c)));
                }
            }
            BlockSparseLu::new(&sizes, &pairs)
        });
        // every piece's bytes, refused before any is allocated
        let mut bytes = match &sparse {
            Some(sp) => 2 * sp.bytes(),
            None => 2 * nd * nd * 8,
        };
        for (band, local) in bands.iter().zip(&locals) {
            let (m, nl) = (band.layout.states.len(), local.len());
            bytes += (3 * m * nl + nl * nl + nd) * 8;
        }
        if bytes > MAX_NEWTON_MATRIX_BYTES {
            return Err(TooLarge::Blocks {
                nd,
                groups: ng,
                need: format!("{:.2} GB", bytes as f64 / 1e9),
                limit: format!("{:.2} GB", MAX_NEWTON_MATRIX_BYTES as f64 / 1e9),
            });
        }
        let mut blocks = Vec::with_capacity(bands.len());
        for (b, (band, local)) in bands.into_iter().zip(locals).enumerate() {
            let m = band.layout.states.len();
            if band.start + m > n {
                return Err(bad(m));
            }
            for (k, p) in place[band.start..band.start + m].iter_mut().enumerate() {
                if p.1 != usize::MAX {
                    return Err(bad(m));
                }
                *p = (b, k);
            }
            covered += m;
            let nl = local.len();
            let mut lidx = vec![usize::MAX; nd];
            for (l, &c) in local.iter().enumerate() {
                lidx[c] = l;
            }
            let sub = mask
                .filter(|k| k.len() == n)
                .map(|k| &k[band.start..band.start + m]);
            blocks.push(Block {
                start: band.start,
                n: m,
                aug: Augmented::new(m, band.layout, sub)?,
                local,
                lidx,
                cols: vec![0.0; m * nl],
                z: vec![0.0; m * nl],
                active: vec![false; nl],
                basis: Vec::with_capacity(nl),
                q: vec![0.0; m * nl],
                r: vec![0.0; nl * nl],
                g: vec![0.0; nl],
                rows: Vec::new(),
                aux: Vec::new(),
                aux_rows: Vec::new(),
                zt: Vec::new(),
                work: vec![0.0; m],
            });
        }
        if covered != n {
            return Err(bad(covered));
        }
        let mut sparse = sparse;
        let (jdd, schur, lu) = match &mut sparse {
            Some(sp) => {
                sp.allocate();
                (vec![0.0; sp.len()], DenseMatrix::zeros(0), DenseLu::new(0))
            }
            None => (vec![0.0; nd * nd], DenseMatrix::zeros(nd), DenseLu::new(nd)),
        };
        Ok(Self {
            blocks,
            dense,
            rows_at,
            place,
            jdd,
            schur,
            lu,
            sparse,
            outside: 0,
            xd: vec![0.0; nd],
            scale: 0.0,
            solves: 0,
            combined: 0,
        })
    }

    /// Storage for a system of `n` states with this layout (as the implicit scheme makes it),
    /// for tests and tools that evaluate a system's block Jacobian themselves; the error says
    /// why the layout does not fit.
    pub fn for_layout(
        n: usize,
        layout: BlockLayout,
        mask: Option<&[bool]>,
    ) -> Result<Self, String> {
        Self::new(n, layout, mask).map_err(|e| e.to_string())
    }

    /// The number of band blocks.
    pub fn blocks(&self) -> usize {
        self.blocks.len()
    }

    /// The number of dense unknowns (states and algebraic ones).
    pub fn dense_len(&self) -> usize {
        self.rows_at.len()
    }

    /// The last factorization's band solves for Z (`Z_i = M_i⁻¹ M_id`) and the dense
    /// columns whose Z was a combination of solved ones instead (module documentation).
    pub fn z_counts(&self) -> (usize, usize) {
        (self.solves, self.combined)
    }

    /// Band block `i`'s augmented Jacobian (its layout's size and band), to be written as
    /// [`crate::OdeSystem::augmented_jacobian`] writes one.
    pub fn band_mut(&mut self, i: usize) -> &mut BandMatrix {
        self.blocks[i].aug.jac_mut()
    }

    /// Column `c` of the dense unknowns (the state `layout.dense[c]`, or algebraic unknown
    /// `c − layout.dense.len()`) of the whole Jacobian: `column[r] = ∂f_r/∂y_dense[c]` for
    /// every state r (the length of the system), then the algebraic rows' `∂g/∂y_dense[c]`.
    pub fn set_dense_column(&mut self, c: usize, column: &[f64]) {
        let all = 0..column.len();
        self.set_dense_rows(c, column, std::slice::from_ref(&all));
    }

    /// [`BlockJacobian::set_dense_column`] reading only the rows in `rows` (the others are
    /// zero: left as the clear left them), for a column that is known to be zero elsewhere
    /// (a body's column, non-zero only in its own rows and its tethers': colored differences).
    pub fn set_dense_rows(&mut self, c: usize, column: &[f64], rows: &[std::ops::Range<usize>]) {
        let nd = self.rows_at.len();
        for range in rows {
            for r in range.clone() {
                let v = column[r];
                match self.place[r] {
                    (DENSE, d) => match &self.sparse {
                        None => self.jdd[d + nd * c] = v,
                        Some(sp) => match sp.index(d, c) {
                            Some(e) => self.jdd[e] = v,
                            None => self.outside += usize::from(v != 0.0),
                        },
                    },
                    (b, k) => {
                        let blk = &mut self.blocks[b];
                        match blk.lidx[c] {
                            usize::MAX => self.outside += usize::from(v != 0.0),
                            l => blk.cols[k + blk.n * l] = v,
                        }
                    }
                }
            }
        }
    }

    /// The non-zero entries written since the last clear outside the layout's structure (a
    /// body's column in a tether not at its ports, a band's states in the rows of a body not
    /// at its ports): not kept, so the Jacobian is not the system's where this is not zero.
    pub fn outside(&self) -> usize {
        self.outside
    }

    /// Whether the Schur complement is factorized block-sparse ([`SchurSolve`]), and its
    /// stored blocks between distinct groups (0 when dense).
    pub fn sparse_schur(&self) -> Option<usize> {
        self.sparse.as_ref().map(BlockSparseLu::off_diagonal_blocks)
    }

    /// Column `j` of band block `i` (its state `start + j`) in the dense rows:
    /// `column[r] = ∂f_r/∂y_(start + j)`, read at the dense unknowns' states only (the band's
    /// own rows are in [`BlockJacobian::band_mut`]). Entries that are zero are not kept.
    pub fn set_coupling_column(&mut self, i: usize, j: usize, column: &[f64]) {
        let blk = &mut self.blocks[i];
        for (d, &s) in self.rows_at.iter().enumerate() {
            let v = column.get(s).copied().unwrap_or(0.0);
            if v != 0.0 {
                if blk.lidx[d] == usize::MAX {
                    self.outside += 1;
                } else {
                    blk.rows.push((d, j, v));
                }
            }
        }
    }

    /// The entries of band block `i`'s states in the dense rows as written since the last
    /// clear ([`BlockJacobian::set_coupling_column`], [`BlockJacobian::set_coupling_dense`]):
    /// (dense unknown, the block's state, value), the non-zero ones; for tests and tools.
    pub fn coupling_entries(&self, i: usize) -> &[(usize, usize, f64)] {
        &self.blocks[i].rows
    }

    /// [`BlockJacobian::set_coupling_column`] from the dense rows `dense` (ascending ranges
    /// of dense unknowns) only, `values` their entries in that order; the other dense rows
    /// are zero.
    pub fn set_coupling_dense(
        &mut self,
        i: usize,
        j: usize,
        dense: &[std::ops::Range<usize>],
        values: &[f64],
    ) {
        let blk = &mut self.blocks[i];
        for (d, &v) in dense.iter().flat_map(|r| r.clone()).zip(values) {
            if v != 0.0 {
                if blk.lidx[d] == usize::MAX {
                    self.outside += 1;
                } else {
                    blk.rows.push((d, j, v));
                }
            }
        }
    }

    /// Column `a` of band block `i`'s augmented unknowns (not a state: a regulated end link's
    /// tension, index `a` of its augmented layout) in the dense rows, at fixed states:
    /// `column[r] = ∂f_r/∂T_a`, read at the dense unknowns' states only. The dense rows'
    /// entries of the block's states ([`BlockJacobian::set_coupling_column`]) are then those
    /// at fixed T_a: the whole derivative of a dense row along a block state is its entry
    /// there plus `column[r] dT_a/dy`, and the elimination supplies `dT_a/dy` (the
    /// augmented solve's value of T_a), dense in the block's states, at no cost.
    pub fn set_tension_column(&mut self, i: usize, a: usize, column: &[f64]) {
        let blk = &mut self.blocks[i];
        let nl = blk.local.len();
        let k = match blk.aux.iter().position(|&u| u == a) {
            Some(k) => k,
            None => {
                blk.aux.push(a);
                blk.zt.resize(blk.aux.len() * nl, 0.0);
                blk.aux.len() - 1
            }
        };
        for (d, &s) in self.rows_at.iter().enumerate() {
            let v = column.get(s).copied().unwrap_or(0.0);
            if v != 0.0 {
                if blk.lidx[d] == usize::MAX {
                    self.outside += 1;
                } else {
                    blk.aux_rows.push((d, k, v));
                }
            }
        }
    }

    /// Zeroes every piece (before a new Jacobian).
    pub(crate) fn clear(&mut self) {
        for b in &mut self.blocks {
            b.aug.jac_mut().data_mut().fill(0.0);
            b.aug.jac_mut().clear_outside();
            b.cols.fill(0.0);
            b.rows.clear();
            b.aux.clear();
            b.aux_rows.clear();
            b.zt.clear();
        }
        self.jdd.fill(0.0);
        self.outside = 0;
    }

    /// After the system wrote a new Jacobian (the implicit scheme calls it): each block
    /// keeps its reduced form while its structure holds.
    pub fn update(&mut self) {
        for b in &mut self.blocks {
            b.aug.update();
        }
    }

    /// Factorizes `I − s J` (module documentation).
    pub fn factor(&mut self, s: f64) -> Result<(), Singular> {
        self.scale = s;
        let (nd, ns) = (self.rows_at.len(), self.dense.len());
        // the dense rows' factor: s for a state's (shifted) row, 1 for an algebraic one
        let sigma = |r: usize| if r < ns { s } else { 1.0 };
        // I − S = s J_dd − s Σ ∂f_d/∂y_i Z_i (σ = 1 instead of s in an algebraic row); the
        // block-sparse form holds I − S itself: its Schur entries enter with the other sign
        match &mut self.sparse {
            None => {
                for c in 0..nd {
                    for r in 0..nd {
                        self.schur.set(r, c, sigma(r) * self.jdd[r + nd * c]);
                    }
                }
            }
            Some(sp) => sp.load_shifted(&self.jdd, sigma),
        }
        self.solves = 0;
        self.combined = 0;
        for b in &mut self.blocks {
            b.aug.factor(s)?;
            let (n, na, nl) = (b.n, b.aux.len(), b.local.len());
            b.basis.clear();
            for c in 0..nl {
                b.active[c] = b.cols[c * n..(c + 1) * n].iter().any(|&v| v != 0.0);
                if !b.active[c] {
                    b.z[c * n..(c + 1) * n].fill(0.0);
                    b.zt[c * na..(c + 1) * na].fill(0.0);
                    continue;
                }
                if b.combine(c) {
                    self.combined += 1;
                    continue;
                }
                let col = &b.cols[c * n..(c + 1) * n];
                let z = &mut b.z[c * n..(c + 1) * n];
                for (zi, &v) in z.iter_mut().zip(col) {
                    *zi = -s * v;
                }
                b.aug.solve(z);
                for (k, &a) in b.aux.iter().enumerate() {
                    b.zt[c * na + k] = b.aug.unknown(a);
                }
                self.solves += 1;
            }
            match &mut self.sparse {
                None => {
                    for &(r, j, v) in &b.rows {
                        for (l, &c) in b.local.iter().enumerate() {
                            if b.active[l] {
                                let e = self.schur.get(r, c) - sigma(r) * v * b.z[j + n * l];
                                self.schur.set(r, c, e);
                            }
                        }
                    }
                    for &(r, k, v) in &b.aux_rows {
                        for (l, &c) in b.local.iter().enumerate() {
                            if b.active[l] {
                                let e = self.schur.get(r, c) - sigma(r) * v * b.zt[l * na + k];
                                self.schur.set(r, c, e);
                            }
                        }
                    }
                }
                Some(sp) => {
                    for &(r, j, v) in &b.rows {
                        for (l, &c) in b.local.iter().enumerate() {
                            if b.active[l] {
                                let e = sp.index(r, c).expect("the block's groups are stored");
                                sp.vals_mut()[e] += sigma(r) * v * b.z[j + n * l];
                            }
                        }
                    }
                    for &(r, k, v) in &b.aux_rows {
                        for (l, &c) in b.local.iter().enumerate() {
                            if b.active[l] {
                                let e = sp.index(r, c).expect("the block's groups are stored");
                                sp.vals_mut()[e] += sigma(r) * v * b.zt[l * na + k];
                            }
                        }
                    }
                }
            }
        }
        match &mut self.sparse {
            None => self.lu.factor_shifted(&self.schur, 1.0),
            Some(sp) => sp.factor(),
        }
    }

    /// Solves `(I − s J) x = b` in place with the last factorization.
    pub fn solve(&mut self, b: &mut [f64]) {
        let (s, ns) = (self.scale, self.dense.len());
        let sigma = |r: usize| if r < ns { s } else { 1.0 };
        self.xd.fill(0.0);
        for (d, &st) in self.dense.iter().enumerate() {
            self.xd[d] = b[st];
        }
        for blk in &mut self.blocks {
            blk.work.copy_from_slice(&b[blk.start..blk.start + blk.n]);
            blk.aug.solve(&mut blk.work);
            for &(r, j, v) in &blk.rows {
                self.xd[r] += sigma(r) * v * blk.work[j];
            }
            for &(r, k, v) in &blk.aux_rows {
                self.xd[r] += sigma(r) * v * blk.aug.unknown(blk.aux[k]);
            }
        }
        match &self.sparse {
            None => self.lu.solve(&mut self.xd),
            Some(sp) => sp.solve(&mut self.xd),
        }
        for blk in &mut self.blocks {
            let n = blk.n;
            for (l, &c) in blk.local.iter().enumerate() {
                let x = self.xd[c];
                if blk.active[l] && x != 0.0 {
                    let z = &blk.z[l * n..(l + 1) * n];
                    for (w, &zi) in blk.work.iter_mut().zip(z) {
                        *w -= zi * x;
                    }
                }
            }
            b[blk.start..blk.start + n].copy_from_slice(&blk.work);
        }
        for (d, &st) in self.dense.iter().enumerate() {
            b[st] = self.xd[d];
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)] // index notation mirrors the matrix algebra
mod tests {
    use super::*;
    use undertow_core::test_rng::Lcg;

    /// Two tridiagonal band blocks of 5 and 4 states (no auxiliary unknowns) around 3 dense
    /// ones (states 5..8), coupled at the blocks' ends: the block solve against a dense solve
    /// of the same `I − s J`.
    #[test]
    fn block_elimination_solves_the_whole_newton_system() {
        assert_eq!(block_elimination_against_dense_lu(false), (6, 0));
    }

    /// The same with dense column 7 a combination of columns 5 and 6 in the blocks' rows (as
    /// a body's attitude columns are of its position columns in a tether's rows): its Z is
    /// combined, not solved, and the solve is as exact.
    #[test]
    fn a_dense_column_that_combines_others_needs_no_band_solve() {
        assert_eq!(block_elimination_against_dense_lu(true), (4, 2));
    }

    /// Factorizes `bj` (updated from the dense `j`) at three scales s and checks its solve of
    /// `(I − s J) x = b` for a random b against a dense LU of the same matrix, to 1e-12.
    fn solves_as_a_dense_lu<R: AsRef<[f64]>>(
        bj: &mut BlockJacobian,
        j: &[R],
        rng: &mut Lcg,
        label: &str,
    ) {
        let n = j.len();
        for s in [1e-3, 0.1, 2.0] {
            bj.factor(s).unwrap();
            let mut m = DenseMatrix::zeros(n);
            for (r, row) in j.iter().enumerate() {
                for (c, &v) in row.as_ref().iter().enumerate() {
                    m.set(r, c, v);
                }
            }
            let mut lu = DenseLu::new(n);
            lu.factor_shifted(&m, s).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let (mut x1, mut x2) = (b.clone(), b);
            bj.solve(&mut x1);
            lu.solve(&mut x2);
            for i in 0..n {
                assert!(
                    (x1[i] - x2[i]).abs() < 1e-12 * x2[i].abs().max(1.0),
                    "{label} s {s}, entry {i}: {} vs {}",
                    x1[i],
                    x2[i]
                );
            }
        }
    }

    /// The block solve against a dense LU of the same `I − s J` for three scales, to 1e-12;
    /// the last factorization's Z counts.
    fn block_elimination_against_dense_lu(combo: bool) -> (usize, usize) {
        let n = 12;
        let mut rng = Lcg(7);
        let (b0, b1) = (0..5usize, 8..12usize);
        let dense: Vec<usize> = (5..8).collect();
        let layout = |m: usize| AugmentedLayout {
            size: m,
            band: (1, 1),
            states: (0..m).collect(),
        };
        let mut bj = BlockJacobian::new(
            n,
            BlockLayout {
                bands: vec![
                    BandBlock {
                        start: 0,
                        layout: layout(5),
                        groups: vec![],
                    },
                    BandBlock {
                        start: 8,
                        layout: layout(4),
                        groups: vec![],
                    },
                ],
                dense: dense.clone(),
                algebraic: 0,
                ..Default::default()
            },
            None,
        )
        .unwrap();
        let mut j = vec![[0.0; 12]; 12];
        for (blk, r) in [b0.clone(), b1.clone()].into_iter().enumerate() {
            let start = r.start;
            for i in r.clone() {
                for k in r.clone() {
                    if i.abs_diff(k) <= 1 {
                        j[i][k] = 10.0 * rng.signed();
                        bj.band_mut(blk).set(i - start, k - start, j[i][k]);
                    }
                }
                // every state of the block sees the dense unknowns (dense columns)
                for &d in &dense {
                    j[i][d] = rng.signed();
                }
                if combo {
                    j[i][7] = 0.3 * j[i][5] - 2.0 * j[i][6];
                }
            }
            // the dense rows see the block's last two states only
            for &d in &dense {
                for k in [r.end - 2, r.end - 1] {
                    j[d][k] = rng.signed();
                }
            }
        }
        for &d in &dense {
            for &e in &dense {
                j[d][e] = 3.0 * rng.signed();
            }
        }
        for (c, &d) in dense.iter().enumerate() {
            let col: Vec<f64> = (0..n).map(|r| j[r][d]).collect();
            bj.set_dense_column(c, &col);
        }
        for (blk, r) in [b0, b1].into_iter().enumerate() {
            for k in r.clone() {
                let col: Vec<f64> = (0..n).map(|i| j[i][k]).collect();
                bj.set_coupling_column(blk, k - r.start, &col);
            }
        }
        bj.update();
        solves_as_a_dense_lu(&mut bj, &j, &mut rng, "");
        bj.z_counts()
    }

    /// A band block of 4 states and one augmented unknown T (a regulated end link's tension),
    /// 2 dense states that see the block through T and its last state, and one algebraic
    /// dense unknown u (a fixed point u = g(y, T, u), its row not shifted): the block solve
    /// of the states against a dense LU of the whole augmented system (states, T, u), to 1e-12.
    #[test]
    fn dense_rows_that_see_an_augmented_unknown_and_an_algebraic_unknown_solve_exactly() {
        let mut rng = Lcg(11);
        let (nb, n) = (4usize, 6usize);
        let mut bj = BlockJacobian::new(
            n,
            BlockLayout {
                bands: vec![BandBlock {
                    start: 0,
                    layout: AugmentedLayout {
                        size: nb + 1,
                        band: (4, 4),
                        states: (0..nb).collect(),
                    },
                    groups: vec![],
                }],
                dense: vec![4, 5],
                algebraic: 1,
                ..Default::default()
            },
            None,
        )
        .unwrap();
        // the whole augmented matrix's pieces: K = [[A, B], [C, D]] of the block, its dense
        // columns (tether rows: y_d0, y_d1, u), the dense rows (y_d0, y_d1, then g's row)
        let mut k = [[0.0; 5]; 5];
        for row in k.iter_mut() {
            for v in row.iter_mut() {
                *v = 3.0 * rng.signed();
            }
        }
        k[4][4] = 4.0 + rng.signed();
        let cols: Vec<[f64; 3]> = (0..nb)
            .map(|_| [rng.signed(), rng.signed(), rng.signed()])
            .collect();
        let mut dd = [[0.0; 3]; 3];
        for row in dd.iter_mut() {
            for v in row.iter_mut() {
                *v = rng.signed();
            }
        }
        // the dense rows' entries in the block's last state and in T
        let (last, tcol): ([f64; 3], [f64; 3]) = (
            [rng.signed(), rng.signed(), rng.signed()],
            [rng.signed(), rng.signed(), 0.5 * rng.signed()],
        );
        for i in 0..5 {
            for j in 0..5 {
                bj.band_mut(0).set(i, j, k[i][j]);
            }
        }
        for c in 0..3 {
            let mut col = vec![0.0; n + 1];
            for i in 0..nb {
                col[i] = cols[i][c];
            }
            col[4] = dd[0][c];
            col[5] = dd[1][c];
            col[6] = dd[2][c];
            bj.set_dense_column(c, &col);
        }
        let mut col = vec![0.0; n + 1];
        (col[4], col[5], col[6]) = (last[0], last[1], last[2]);
        bj.set_coupling_column(0, nb - 1, &col);
        (col[4], col[5], col[6]) = (tcol[0], tcol[1], tcol[2]);
        bj.set_tension_column(0, nb, &col);
        bj.update();
        for s in [1e-3, 0.1, 2.0] {
            bj.factor(s).unwrap();
            // unknowns [y_b (0..4), T (4), y_d (5, 6), u (7)]
            let mut m = DenseMatrix::zeros(8);
            let sig = |r: usize| if r < 2 { s } else { 1.0 };
            for i in 0..nb {
                for j in 0..nb {
                    m.set(i, j, f64::from(u8::from(i == j)) - s * k[i][j]);
                }
                m.set(i, 4, -s * k[i][4]);
                for c in 0..3 {
                    m.set(i, 5 + c, -s * cols[i][c]);
                }
            }
            for j in 0..5 {
                m.set(4, j, k[4][j]);
            }
            for r in 0..3 {
                for c in 0..3 {
                    m.set(
                        5 + r,
                        5 + c,
                        f64::from(u8::from(r == c)) - sig(r) * dd[r][c],
                    );
                }
                m.set(5 + r, nb - 1, -sig(r) * last[r]);
                m.set(5 + r, 4, -sig(r) * tcol[r]);
            }
            let mut lu = DenseLu::new(8);
            lu.factor(&m).unwrap();
            let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
            let mut x1 = b.clone();
            bj.solve(&mut x1);
            let mut x2 = vec![0.0; 8];
            x2[..nb].copy_from_slice(&b[..nb]);
            (x2[5], x2[6]) = (b[4], b[5]);
            lu.solve(&mut x2);
            let want = [x2[0], x2[1], x2[2], x2[3], x2[5], x2[6]];
            for i in 0..n {
                assert!(
                    (x1[i] - want[i]).abs() < 1e-12 * want[i].abs().max(1.0),
                    "s {s}, entry {i}: {} vs {}",
                    x1[i],
                    want[i]
                );
            }
        }
    }

    /// A chain of 5 bodies (3 states each, states 0..15) and 4 tridiagonal band blocks of 4
    /// states between consecutive bodies (states 15..31), each seeing its two bodies only:
    /// the block-sparse Schur complement (and the dense one, each block keeping its two
    /// bodies' columns only) against a dense LU of the whole `I − s J`, to 1e-12.
    #[test]
    fn a_chain_of_bodies_solves_the_whole_newton_system_with_a_sparse_schur_complement() {
        for schur in [SchurSolve::Sparse, SchurSolve::Dense] {
            let (nb, m, nbody) = (5usize, 4usize, 3usize);
            let n = nb * nbody + (nb - 1) * m;
            let mut rng = Lcg(5);
            let band0 = nb * nbody;
            let bands: Vec<BandBlock> = (0..nb - 1)
                .map(|k| BandBlock {
                    start: band0 + k * m,
                    layout: AugmentedLayout {
                        size: m,
                        band: (1, 1),
                        states: (0..m).collect(),
                    },
                    groups: vec![k, k + 1],
                })
                .collect();
            let mut bj = BlockJacobian::new(
                n,
                BlockLayout {
                    bands,
                    dense: (0..band0).collect(),
                    algebraic: 0,
                    groups: vec![nbody; nb],
                    links: vec![],
                    schur,
                },
                None,
            )
            .unwrap();
            assert_eq!(
                bj.sparse_schur(),
                (schur == SchurSolve::Sparse).then_some(4)
            );
            let mut j = vec![vec![0.0; n]; n];
            for b in 0..nb {
                for r in 0..nbody {
                    for c in 0..nbody {
                        j[b * nbody + r][b * nbody + c] = 3.0 * rng.signed();
                    }
                }
            }
            for k in 0..nb - 1 {
                let o = band0 + k * m;
                for i in 0..m {
                    for l in 0..m {
                        if i.abs_diff(l) <= 1 {
                            j[o + i][o + l] = 10.0 * rng.signed();
                            bj.band_mut(k).set(i, l, j[o + i][o + l]);
                        }
                    }
                    // the block's rows see both bodies; the bodies' rows its end states
                    for d in k * nbody..(k + 2) * nbody {
                        j[o + i][d] = rng.signed();
                    }
                }
                for d in 0..nbody {
                    j[k * nbody + d][o] = rng.signed();
                    j[(k + 1) * nbody + d][o + m - 1] = rng.signed();
                }
            }
            for d in 0..band0 {
                let col: Vec<f64> = (0..n).map(|r| j[r][d]).collect();
                bj.set_dense_column(d, &col);
            }
            for k in 0..nb - 1 {
                for l in 0..m {
                    let col: Vec<f64> = (0..n).map(|r| j[r][band0 + k * m + l]).collect();
                    bj.set_coupling_column(k, l, &col);
                }
            }
            assert_eq!(bj.outside(), 0);
            bj.update();
            solves_as_a_dense_lu(&mut bj, &j, &mut rng, &format!("{schur:?}"));
        }
    }

    /// An entry outside the layout's structure (a body's column in a tether not at it) is
    /// counted, not kept.
    #[test]
    fn an_entry_outside_the_bodies_a_band_sees_is_counted() {
        let mut bj = BlockJacobian::new(
            5,
            BlockLayout {
                bands: vec![BandBlock {
                    start: 2,
                    layout: AugmentedLayout {
                        size: 3,
                        band: (1, 1),
                        states: vec![0, 1, 2],
                    },
                    groups: vec![0],
                }],
                dense: vec![0, 1],
                algebraic: 0,
                groups: vec![1, 1],
                links: vec![],
                schur: SchurSolve::Sparse,
            },
            None,
        )
        .unwrap();
        bj.set_dense_column(0, &[1.0, 0.0, 2.0, 0.0, 0.0]);
        assert_eq!(bj.outside(), 0);
        bj.set_dense_column(1, &[0.0, 1.0, 2.0, 0.0, 0.0]);
        assert_eq!(bj.outside(), 1);
    }

    /// 20 000 body states with a dense Schur complement (6.4 GB, and 3.2 GB for the band's
    /// R factor of its 20 000 columns) are refused before any of
    /// it is allocated, with an error that says what and how much; the same bodies in groups
    /// of 20 on one band each with a block-sparse one are not.
    #[test]
    fn a_block_jacobian_above_the_memory_limit_is_refused_with_its_size() {
        let (nd, m) = (20_000usize, 3usize);
        let layout = |schur, groups: Vec<usize>, bands: usize| BlockLayout {
            bands: (0..bands)
                .map(|k| BandBlock {
                    start: nd + k * m,
                    layout: AugmentedLayout {
                        size: m,
                        band: (1, 1),
                        states: (0..m).collect(),
                    },
                    groups: if bands == 1 { vec![] } else { vec![k] },
                })
                .collect(),
            dense: (0..nd).collect(),
            algebraic: 0,
            groups,
            links: vec![],
            schur,
        };
        let err = BlockJacobian::new(nd + m, layout(SchurSolve::Dense, vec![], 1), None)
            .err()
            .expect("refused")
            .to_string();
        assert!(
            err.contains("20000 body unknowns") && err.contains("9.60 GB"),
            "{err}"
        );
        let groups = nd / 20;
        let ok = BlockJacobian::new(
            nd + groups * m,
            layout(SchurSolve::Auto, vec![20; groups], groups),
            None,
        )
        .expect("block-sparse fits");
        assert_eq!(ok.sparse_schur(), Some(0));
    }

    #[test]
    fn a_layout_that_misses_or_repeats_a_state_is_refused() {
        let band = |start| BandBlock {
            start,
            layout: AugmentedLayout {
                size: 3,
                band: (1, 1),
                states: vec![0, 1, 2],
            },
            groups: vec![],
        };
        let make = |bands, dense| {
            BlockJacobian::new(
                6,
                BlockLayout {
                    bands,
                    dense,
                    algebraic: 0,
                    ..Default::default()
                },
                None,
            )
        };
        assert!(make(vec![band(0)], vec![3, 4, 5]).is_ok());
        assert!(make(vec![band(0)], vec![3, 4]).is_err());
        assert!(make(vec![band(0)], vec![2, 3, 4, 5]).is_err());
        assert!(make(vec![band(0), band(2)], vec![5]).is_err());
        assert!(make(vec![band(4)], vec![0, 1, 2, 3]).is_err());
    }
}
