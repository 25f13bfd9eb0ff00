//! A block-sparse LU of the Schur complement of a block Jacobian with many bodies
//! ([`crate::BlockJacobian`], issue 15): the dense unknowns come in groups (a body's states,
//! the algebraic unknowns), and two groups' block of the Schur complement is non-zero only
//! where they share a band block (a tether between two bodies) or a declared link. The
//! groups are ordered at set-up by minimum degree (a vessel with many ROVs on tethers, an
//! arrow, eliminates the ROVs first and fills nothing; a chain of buoys is block tridiagonal
//! and fills nothing either), the fill that order makes is found then, and every later
//! factorization is a right-looking block LU in that order with partial pivoting within each
//! diagonal block, writing into storage made at set-up (nothing allocated per factorization).
//!
//! With `S_kk = P_k L_k U_k` the diagonal blocks' factors, step k (in elimination order)
//! replaces each upper block `S_kj` by `W_kj = S_kk⁻¹ S_kj` and updates
//! `S_ij −= S_ik W_kj` for every pair of groups i, j after k that neighbour k (the fill).
//! The solve: forward `y_k = S_kk⁻¹ b_k`, `b_i −= S_ik y_k`; backward
//! `x_k = y_k − Σ_j W_kj x_j`. Pivoting within the diagonal blocks only: a diagonal block is
//! a body's own Newton matrix `I − s J_body` less its tethers' share, regular for the
//! Newton matrices an implicit stage makes; where one is singular the factorization says so
//! ([`Singular`], the step is retried smaller).

use crate::band_lu::Singular;
use crate::dense_lu::{lu_in_place, lu_solve};

/// The symbolic structure and the values of a block-sparse matrix of groups of unknowns,
/// and its LU factors in place.
#[derive(Clone, Debug)]
pub(crate) struct BlockSparseLu {
    /// Group g covers the unknowns `starts[g]..starts[g + 1]`.
    starts: Vec<usize>,
    group_of: Vec<usize>,
    /// Elimination order and each group's place in it.
    order: Vec<usize>,
    pos: Vec<usize>,
    /// Per group: its stored blocks (other group, offset into `vals`), sorted by the other
    /// group; the diagonal block included. Block (i, j) is `size_i x size_j`, column-major.
    adj: Vec<Vec<(usize, usize)>>,
    len: usize,
    vals: Vec<f64>,
    /// Each diagonal block's pivots (indices within the group), per unknown.
    ipiv: Vec<usize>,
}

impl BlockSparseLu {
    /// The structure for groups of `sizes` unknowns with non-zero blocks between the groups of
    /// each pair in `pairs` (both ways; the diagonal blocks always), ordered and filled. Its
    /// values are not allocated ([`BlockSparseLu::allocate`]), so that its size
    /// ([`BlockSparseLu::bytes`]) can be refused first.
    pub(crate) fn new(sizes: &[usize], pairs: &[(usize, usize)]) -> Self {
        let g = sizes.len();
        let mut starts = Vec::with_capacity(g + 1);
        starts.push(0);
        for &s in sizes {
            starts.push(starts.last().copied().unwrap_or(0) + s);
        }
        let n = starts[g];
        let mut group_of = vec![0; n];
        for k in 0..g {
            group_of[starts[k]..starts[k + 1]].fill(k);
        }
        // the graph of groups: sorted neighbour lists (no self)
        let mut nb: Vec<Vec<usize>> = vec![Vec::new(); g];
        for &(a, b) in pairs {
            if a != b && a < g && b < g {
                nb[a].push(b);
                nb[b].push(a);
            }
        }
        for v in &mut nb {
            v.sort_unstable();
            v.dedup();
        }
        // minimum degree (in unknowns: the sizes of the remaining neighbours), ties to the
        // lowest index; eliminating a group joins its remaining neighbours (the fill)
        let mut all = nb.clone();
        let mut done = vec![false; g];
        let mut order = Vec::with_capacity(g);
        for _ in 0..g {
            let degree = |v: usize| nb[v].iter().map(|&u| sizes[u]).sum::<usize>();
            let Some(v) = (0..g).filter(|&v| !done[v]).min_by_key(|&v| (degree(v), v)) else {
                break;
            };
            done[v] = true;
            order.push(v);
            let rest = std::mem::take(&mut nb[v]);
            for &a in &rest {
                nb[a].retain(|&u| u != v);
                for &b in &rest {
                    if a != b {
                        if let Err(at) = nb[a].binary_search(&b) {
                            nb[a].insert(at, b);
                        }
                        if let Err(at) = all[a].binary_search(&b) {
                            all[a].insert(at, b);
                        }
                    }
                }
            }
        }
        let mut pos = vec![0; g];
        for (p, &v) in order.iter().enumerate() {
            pos[v] = p;
        }
        let mut len = 0;
        let mut adj = Vec::with_capacity(g);
        for (i, others) in all.iter_mut().enumerate() {
            if let Err(at) = others.binary_search(&i) {
                others.insert(at, i);
            }
            let mut row = Vec::with_capacity(others.len());
            for &j in others.iter() {
                row.push((j, len));
                len += sizes[i] * sizes[j];
            }
            adj.push(row);
        }
        Self {
            starts,
            group_of,
            order,
            pos,
            adj,
            len,
            vals: Vec::new(),
            ipiv: vec![0; n],
        }
    }

    /// The stored entries (the filled pattern's blocks).
    pub(crate) fn len(&self) -> usize {
        self.len
    }

    /// The bytes its values take.
    pub(crate) fn bytes(&self) -> usize {
        self.len * 8
    }

    /// Makes the storage of the values (zero).
    pub(crate) fn allocate(&mut self) {
        self.vals = vec![0.0; self.len];
    }

    /// The stored blocks between distinct groups (each pair counted once), before and with
    /// the fill: for tests and reports.
    pub(crate) fn off_diagonal_blocks(&self) -> usize {
        self.adj.iter().map(|r| r.len() - 1).sum::<usize>() / 2
    }

    /// The place of entry (r, c) in the values, `None` outside the stored blocks.
    #[inline]
    pub(crate) fn index(&self, r: usize, c: usize) -> Option<usize> {
        let (gi, gj) = (self.group_of[r], self.group_of[c]);
        let row = &self.adj[gi];
        let k = row.binary_search_by_key(&gj, |&(j, _)| j).ok()?;
        let si = self.starts[gi + 1] - self.starts[gi];
        Some(row[k].1 + (r - self.starts[gi]) + si * (c - self.starts[gj]))
    }

    /// The values, laid out as [`BlockSparseLu::index`] says.
    pub(crate) fn vals_mut(&mut self) -> &mut [f64] {
        &mut self.vals
    }

    /// Sets the values to `I − σ(r) a` for `a` laid out as the values (`σ` per row).
    pub(crate) fn load_shifted(&mut self, a: &[f64], sigma: impl Fn(usize) -> f64) {
        for gi in 0..self.adj.len() {
            let (r0, si) = (self.starts[gi], self.starts[gi + 1] - self.starts[gi]);
            for &(gj, off) in &self.adj[gi] {
                let sj = self.starts[gj + 1] - self.starts[gj];
                for c in 0..sj {
                    for r in 0..si {
                        let e = off + r + si * c;
                        let one = if gi == gj && r == c { 1.0 } else { 0.0 };
                        self.vals[e] = one - sigma(r0 + r) * a[e];
                    }
                }
            }
        }
    }

    fn size(&self, g: usize) -> usize {
        self.starts[g + 1] - self.starts[g]
    }

    fn offset(&self, i: usize, j: usize) -> usize {
        let row = &self.adj[i];
        let k = row
            .binary_search_by_key(&j, |&(g, _)| g)
            .expect("a block of the filled pattern");
        row[k].1
    }

    /// Factorizes the values in place (module documentation).
    pub(crate) fn factor(&mut self) -> Result<(), Singular> {
        for p in 0..self.order.len() {
            let k = self.order[p];
            let sk = self.size(k);
            let dk = self.offset(k, k);
            let s0 = self.starts[k];
            lu_in_place(
                &mut self.vals[dk..dk + sk * sk],
                sk,
                &mut self.ipiv[s0..s0 + sk],
            )
            .map_err(|j| Singular { column: s0 + j })?;
            for a in 0..self.adj[k].len() {
                let (j, off) = self.adj[k][a];
                if self.pos[j] <= p {
                    continue;
                }
                let sj = self.size(j);
                let (head, tail) = self.vals.split_at_mut(off.max(dk));
                let (d, w) = if off > dk {
                    (&head[dk..dk + sk * sk], &mut tail[..sk * sj])
                } else {
                    // off < dk: the W block sits before the diagonal one
                    let d = &tail[..sk * sk];
                    let w = &mut head[off..off + sk * sj];
                    (d, w)
                };
                for c in 0..sj {
                    lu_solve(d, sk, &self.ipiv[s0..s0 + sk], &mut w[c * sk..(c + 1) * sk]);
                }
            }
            for a in 0..self.adj[k].len() {
                let i = self.adj[k][a].0;
                if self.pos[i] <= p {
                    continue;
                }
                // S_ik sits in group i's row of blocks
                let off_ik = self.offset(i, k);
                let si = self.size(i);
                for b in 0..self.adj[k].len() {
                    let (j, off_kj) = self.adj[k][b];
                    if self.pos[j] <= p {
                        continue;
                    }
                    let sj = self.size(j);
                    let off_ij = self.offset(i, j);
                    // S_ij −= S_ik W_kj (si x sk times sk x sj)
                    for c in 0..sj {
                        for m in 0..sk {
                            let wv = self.vals[off_kj + m + sk * c];
                            if wv == 0.0 {
                                continue;
                            }
                            for r in 0..si {
                                let v = self.vals[off_ik + r + si * m];
                                self.vals[off_ij + r + si * c] -= v * wv;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves with the last factorization, `b` of the unknowns' length, in place.
    pub(crate) fn solve(&self, b: &mut [f64]) {
        for p in 0..self.order.len() {
            let k = self.order[p];
            let (s0, sk) = (self.starts[k], self.size(k));
            let dk = self.offset(k, k);
            let (head, tail) = b.split_at_mut(s0);
            let (bk, rest) = tail.split_at_mut(sk);
            lu_solve(
                &self.vals[dk..dk + sk * sk],
                sk,
                &self.ipiv[s0..s0 + sk],
                bk,
            );
            for &(i, _) in &self.adj[k] {
                if self.pos[i] <= p {
                    continue;
                }
                let (si, i0) = (self.size(i), self.starts[i]);
                let off = self.offset(i, k);
                let bi = if i0 < s0 {
                    &mut head[i0..i0 + si]
                } else {
                    &mut rest[i0 - s0 - sk..i0 - s0 - sk + si]
                };
                for (m, &y) in bk.iter().enumerate() {
                    if y != 0.0 {
                        for (r, v) in bi.iter_mut().enumerate() {
                            *v -= self.vals[off + r + si * m] * y;
                        }
                    }
                }
            }
        }
        for p in (0..self.order.len()).rev() {
            let k = self.order[p];
            let (s0, sk) = (self.starts[k], self.size(k));
            for &(j, off) in &self.adj[k] {
                if self.pos[j] <= p {
                    continue;
                }
                let (sj, j0) = (self.size(j), self.starts[j]);
                for c in 0..sj {
                    let x = b[j0 + c];
                    if x != 0.0 {
                        for r in 0..sk {
                            b[s0 + r] -= self.vals[off + r + sk * c] * x;
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dense_lu::{DenseLu, DenseMatrix};
    use undertow_core::test_rng::Lcg;

    /// A matrix of groups on `pairs`, random in its blocks (strong diagonal blocks), solved
    /// by the block-sparse LU and by a dense LU of the same matrix: the solutions to 1e-12,
    /// and the fill the order made.
    fn against_dense(sizes: &[usize], pairs: &[(usize, usize)]) -> usize {
        let mut sp = BlockSparseLu::new(sizes, pairs);
        sp.allocate();
        let n: usize = sizes.iter().sum();
        let mut rng = Lcg(3);
        let mut m = DenseMatrix::zeros(n);
        let mut start = vec![0];
        for &s in sizes {
            start.push(start.last().unwrap() + s);
        }
        let mut linked = pairs.to_vec();
        linked.extend((0..sizes.len()).map(|g| (g, g)));
        for &(a, b) in &linked {
            for (gi, gj) in [(a, b), (b, a)] {
                for r in start[gi]..start[gi + 1] {
                    for c in start[gj]..start[gj + 1] {
                        let v = if r == c { 8.0 } else { rng.signed() };
                        m.set(r, c, v);
                        let e = sp.index(r, c).expect("stored");
                        sp.vals_mut()[e] = v;
                    }
                }
            }
        }
        sp.factor().unwrap();
        let mut lu = DenseLu::new(n);
        lu.factor(&m).unwrap();
        let b: Vec<f64> = (0..n).map(|_| rng.signed()).collect();
        let (mut x1, mut x2) = (b.clone(), b);
        sp.solve(&mut x1);
        lu.solve(&mut x2);
        for i in 0..n {
            assert!(
                (x1[i] - x2[i]).abs() < 1e-12 * x2[i].abs().max(1.0),
                "entry {i}: {} vs {}",
                x1[i],
                x2[i]
            );
        }
        sp.off_diagonal_blocks() - {
            let mut p: Vec<(usize, usize)> = pairs
                .iter()
                .filter(|(a, b)| a != b)
                .map(|&(a, b)| (a.min(b), a.max(b)))
                .collect();
            p.sort_unstable();
            p.dedup();
            p.len()
        }
    }

    #[test]
    fn an_arrow_of_bodies_is_solved_exactly_without_fill() {
        // a vessel (group 0, 13 states) with 12 ROVs on tethers (21 states each)
        let mut sizes = vec![13];
        sizes.extend([21; 12]);
        let pairs: Vec<(usize, usize)> = (1..13).map(|k| (0, k)).collect();
        assert_eq!(against_dense(&sizes, &pairs), 0);
    }

    #[test]
    fn a_chain_of_bodies_is_solved_exactly_without_fill() {
        let sizes = vec![13; 20];
        let pairs: Vec<(usize, usize)> = (0..19).map(|k| (k, k + 1)).collect();
        assert_eq!(against_dense(&sizes, &pairs), 0);
    }

    #[test]
    fn a_ring_of_bodies_is_solved_exactly_with_its_fill() {
        // a ring of 10: eliminating around it fills one chord per step but the last two
        let sizes = vec![6; 10];
        let mut pairs: Vec<(usize, usize)> = (0..9).map(|k| (k, k + 1)).collect();
        pairs.push((9, 0));
        let fill = against_dense(&sizes, &pairs);
        assert!(fill > 0 && fill <= 8, "{fill}");
    }

    #[test]
    fn a_zero_diagonal_block_is_singular() {
        let mut sp = BlockSparseLu::new(&[2, 2], &[(0, 1)]);
        sp.allocate();
        let e = sp.index(2, 2).unwrap();
        sp.vals_mut()[e] = 1.0;
        assert_eq!(sp.factor(), Err(Singular { column: 0 }));
    }
}
