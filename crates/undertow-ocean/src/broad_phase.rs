//! The obstacles' broad phase: a uniform grid of cells over fixed boxes, built once at set-up,
//! so that finding the boxes near a point costs the same for 1 obstacle or 10,000 (a
//! hierarchy costs its depth, log n, per query: docs/performance.md, "Contact").
//!
//! Each obstacle is listed in every cell that its box, grown by a margin of an eighth of a
//! cell, overlaps (compressed rows: a range of entries per cell, an entry the obstacle's index
//! with a copy of its box, so that a candidate is tested without a second look-up: the whole
//! right-hand side measured 2.7 % cheaper at 1000 obstacles than with an index into the boxes).
//! A query sphere of radius up to half the margin (a tether element's, in practice) then finds
//! every box it can touch in the one cell holding its centre: per axis a subtraction, a
//! multiplication and a rounding, one test that the three indices are on the grid (a point
//! beyond the margin of every obstacle's box is turned away there), then one row. A larger
//! query visits the cells its box covers and reports a box from one of them only.
//!
//! Cell k along an axis holds the coordinates that round to k in cell units (round half to
//! even, by the 1.5 2^52 trick: one addition, no conversion checks); building and querying use
//! the same rounding, which is monotone, so a box is listed in exactly the cells its queries
//! read. The cell size starts at the median obstacle's largest box extent (a typical obstacle
//! then spans at most two cells a side) and grows by 10 % until the grid has at most
//! `32 n + 64` cells and `16 n + 64` entries: memory linear in the obstacle count whatever
//! their sizes and spread (one cell holding everything at worst): 8 bytes a cell and 56 an
//! entry, at most 1.2 kB an obstacle (120 MB for the 100 000 a scene may have).

use nalgebra::Vector3;

type V3 = Vector3<f64>;

/// The listing margin in cells.
const MARGIN: f64 = 0.125;

/// 1.5 2^52: x + ROUND, for |x| < 2^51, is x rounded to an integer, read from its bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// One obstacle's box, as listed in a cell.
#[derive(Debug, Clone, Copy)]
struct Entry {
    lo: [f64; 3],
    hi: [f64; 3],
    index: u32,
}

/// A uniform grid over the boxes of fixed obstacles.
#[derive(Debug, Clone)]
pub(crate) struct Grid {
    /// the union of the boxes \[m\], world frame (its low corner is cell 0's centre)
    lo: [f64; 3],
    hi: [f64; 3],
    /// 1 / cell size \[1/m\]
    inv_h: f64,
    /// the radius \[m\] up to which a query reads one cell (half the listing margin)
    one_cell: f64,
    /// the largest cell index along each axis
    last: [usize; 3],
    /// the same, as the clamp of a coordinate in cell units
    last_f: [f64; 3],
    /// index strides of y and z (x is 1)
    stride: [usize; 2],
    /// cell c lists `entries[rows[c][0]..rows[c][1]]`
    rows: Vec<[u32; 2]>,
    entries: Vec<Entry>,
}

/// Whether the box `a`..`b` overlaps entry `e`'s.
#[inline(always)]
fn overlaps(e: &Entry, a: &V3, b: &V3) -> bool {
    a.x <= e.hi[0]
        && a.y <= e.hi[1]
        && a.z <= e.hi[2]
        && b.x >= e.lo[0]
        && b.y >= e.lo[1]
        && b.z >= e.lo[2]
}

/// The rounding of a cell coordinate `y` to its cell: round half to even for -1/2 <= y < 2^51;
/// every other y (below, beyond, NaN, infinite) gives an index of 2^51 or more, past every
/// grid's last cell (a grid has at most 32 n + 64 cells).
#[inline(always)]
fn round(y: f64) -> usize {
    ((y + ROUND).to_bits() as usize).wrapping_sub(ROUND.to_bits() as usize)
}

impl Grid {
    /// The grid over `boxes` (each `(lo, hi)`, world frame, lo <= hi, finite).
    pub(crate) fn new(boxes: &[(V3, V3)]) -> Self {
        let n = boxes.len();
        let (mut lo, mut hi) = (V3::repeat(f64::INFINITY), V3::repeat(f64::NEG_INFINITY));
        for (a, b) in boxes {
            lo = lo.inf(a);
            hi = hi.sup(b);
        }
        if n == 0 {
            (lo, hi) = (V3::zeros(), V3::zeros());
        }
        let extent = hi - lo;
        let mut sizes: Vec<f64> = boxes.iter().map(|(a, b)| (b - a).max()).collect();
        sizes.sort_by(f64::total_cmp);
        let largest = extent.max();
        let mut h = sizes
            .get(n / 2)
            .copied()
            .filter(|h| *h > 0.0)
            .unwrap_or(largest)
            .max(largest * 1e-6)
            .max(f64::MIN_POSITIVE);
        let (max_cells, max_entries) = (32 * n + 64, 16 * n + 64);
        // the cells a box's listing covers: its box grown by the margin, by the queries'
        // rounding, clamped to the grid
        let span = |last: &[f64; 3], h: f64, (a, b): &(V3, V3)| {
            let (inv_h, m) = (1.0 / h, MARGIN * h);
            let c = |x: f64, k: usize| round(((x - lo[k]) * inv_h).clamp(0.0, last[k]));
            [0, 1, 2].map(|k| (c(a[k] - m, k), c(b[k] + m, k)))
        };
        let last = loop {
            // cells 0..=last hold [-1/2, last + 1/2): up to extent / h + 2 MARGIN, room
            // for the reject bound and its round-off
            let last = extent.map(|e| (e / h + 2.0 * MARGIN).ceil());
            let cells = last
                .iter()
                .try_fold(1usize, |p, l| p.checked_mul(*l as usize + 1));
            let last = [last.x, last.y, last.z];
            let fits = cells.is_some_and(|c| c <= max_cells)
                && boxes
                    .iter()
                    .map(|b| {
                        span(&last, h, b)
                            .iter()
                            .map(|(i, j)| j - i + 1)
                            .product::<usize>()
                    })
                    .sum::<usize>()
                    <= max_entries;
            if fits {
                break last;
            }
            h *= 1.1;
        };
        let dims = last.map(|l| l as usize + 1);
        let stride = [dims[0], dims[0] * dims[1]];
        let cell_index = |x: usize, y: usize, z: usize| x + stride[0] * y + stride[1] * z;
        // the rows: count, offsets, fill
        let mut count = vec![0usize; dims.iter().product::<usize>() + 1];
        let spans: Vec<_> = boxes.iter().map(|b| span(&last, h, b)).collect();
        let each_cell = |s: &[(usize, usize); 3], f: &mut dyn FnMut(usize)| {
            for z in s[2].0..=s[2].1 {
                for y in s[1].0..=s[1].1 {
                    for x in s[0].0..=s[0].1 {
                        f(cell_index(x, y, z));
                    }
                }
            }
        };
        for s in &spans {
            each_cell(s, &mut |c| count[c + 1] += 1);
        }
        for c in 1..count.len() {
            count[c] += count[c - 1];
        }
        let start = count.clone();
        let mut entries = vec![
            Entry {
                lo: [0.0; 3],
                hi: [0.0; 3],
                index: 0,
            };
            start[start.len() - 1]
        ];
        for (i, (s, (a, b))) in spans.iter().zip(boxes).enumerate() {
            let e = Entry {
                lo: [a.x, a.y, a.z],
                hi: [b.x, b.y, b.z],
                index: i as u32,
            };
            each_cell(s, &mut |c| {
                entries[count[c]] = e;
                count[c] += 1;
            });
        }
        // each row's end is now the next one's start
        let cells = count.len() - 1;
        let rows = start
            .iter()
            .zip(&count)
            .take(cells)
            .map(|(a, b)| [*a as u32, *b as u32])
            .collect();
        let inv_h = 1.0 / h;
        Self {
            lo: [lo.x, lo.y, lo.z],
            hi: [hi.x, hi.y, hi.z],
            inv_h,
            one_cell: 0.5 * MARGIN * h,
            last: last.map(|l| l as usize),
            last_f: last,
            stride,
            rows,
            entries,
        }
    }

    /// Number of cells and of entries (for the tests of its bounds).
    #[cfg(test)]
    pub(crate) fn size(&self) -> (usize, usize) {
        (self.rows.len(), self.entries.len())
    }

    /// The cell along axis `k` of coordinate `x` \[m\], clamped to the grid.
    #[inline(always)]
    fn cell_of(&self, x: f64, k: usize) -> usize {
        round(((x - self.lo[k]) * self.inv_h).clamp(0.0, self.last_f[k]))
    }

    #[inline(always)]
    fn row(&self, c: usize) -> &[Entry] {
        let [a, b] = self.rows[c];
        &self.entries[a as usize..b as usize]
    }

    /// Calls `f` once with the index of every box that overlaps the cube of half side `r`
    /// \[m\] centred at `p` \[m\] (world frame). Allocates nothing.
    #[inline(always)]
    pub(crate) fn for_each_near(&self, p: &V3, r: f64, mut f: impl FnMut(usize)) {
        if r <= self.one_cell {
            // every box within r of p is listed in p's cell, once. A p off the grid (beyond the
            // margin of every box) is near none: its rounding is out of range, the wrapped
            // negative ones, NaN and the infinite included (their bits are larger)
            let i = [
                round((p.x - self.lo[0]) * self.inv_h),
                round((p.y - self.lo[1]) * self.inv_h),
                round((p.z - self.lo[2]) * self.inv_h),
            ];
            if (i[0] > self.last[0]) | (i[1] > self.last[1]) | (i[2] > self.last[2]) {
                return;
            }
            let c = i[0] + self.stride[0] * i[1] + self.stride[1] * i[2];
            for e in self.row(c) {
                if overlaps(e, &(p - V3::repeat(r)), &(p + V3::repeat(r))) {
                    f(e.index as usize);
                }
            }
            return;
        }
        let (a, b) = (p - V3::repeat(r), p + V3::repeat(r));
        let (lo, hi) = (&self.lo, &self.hi);
        if !(a[0] <= hi[0]
            && a[1] <= hi[1]
            && a[2] <= hi[2]
            && b[0] >= lo[0]
            && b[1] >= lo[1]
            && b[2] >= lo[2])
        {
            return;
        }
        let i0 = [
            self.cell_of(a[0], 0),
            self.cell_of(a[1], 1),
            self.cell_of(a[2], 2),
        ];
        let i1 = [
            self.cell_of(b[0], 0),
            self.cell_of(b[1], 1),
            self.cell_of(b[2], 2),
        ];
        for z in i0[2]..=i1[2] {
            for y in i0[1]..=i1[1] {
                for x in i0[0]..=i1[0] {
                    for e in self.row(x + self.stride[0] * y + self.stride[1] * z) {
                        // a box listed in several of these cells is reported from the one
                        // holding the lowest corner of its overlap with the query only (a cell
                        // that lists it: the listing covers the box)
                        if overlaps(e, &a, &b)
                            && self.cell_of(a[0].max(e.lo[0]), 0) == x
                            && self.cell_of(a[1].max(e.lo[1]), 1) == y
                            && self.cell_of(a[2].max(e.lo[2]), 2) == z
                        {
                            f(e.index as usize);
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
    use undertow_core::test_rng::Lcg;

    /// A point with coordinates uniform in [0, s).
    fn v(r: &mut Lcg, s: f64) -> V3 {
        V3::new(r.unit() * s, r.unit() * s, r.unit() * s)
    }

    fn overlap(a: &V3, b: &V3, (lo, hi): &(V3, V3)) -> bool {
        (0..3).all(|k| a[k] <= hi[k] && b[k] >= lo[k])
    }

    #[test]
    fn the_grid_reports_exactly_the_overlapping_boxes_once_each() {
        let mut r = Lcg(7);
        // boxes of sizes from 1 cm to 50 m spread over 100 m, queries from points to boxes
        // spanning many cells
        for (n, size) in [(1, 1.0), (7, 5.0), (300, 3.0), (1000, 0.5), (200, 50.0)] {
            let boxes: Vec<(V3, V3)> = (0..n)
                .map(|_| {
                    let a = v(&mut r, 100.0);
                    (a, a + v(&mut r, size) + V3::repeat(0.01))
                })
                .collect();
            let g = Grid::new(&boxes);
            for q in 0..2000 {
                let p = v(&mut r, 110.0) - V3::repeat(5.0);
                // from a point to a query spanning many cells
                let h = [0.0, 0.01, 0.1, 1.0, 20.0][q % 5];
                let (a, b) = (p - V3::repeat(h), p + V3::repeat(h));
                let mut seen = vec![0u32; n];
                g.for_each_near(&p, h, |i| seen[i] += 1);
                for (i, bx) in boxes.iter().enumerate() {
                    assert_eq!(
                        seen[i],
                        overlap(&a, &b, bx) as u32,
                        "n {n} box {i} query {q}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_point_off_the_grid_rounds_out_of_range_and_finds_nothing() {
        for y in [
            -0.51,
            -1.0,
            -1e300,
            2.0f64.powi(51),
            1e300,
            f64::INFINITY,
            f64::NAN,
        ] {
            assert!(round(y) >= 1 << 51, "{y}: {}", round(y));
            assert!(round(-y) >= 1 << 51 || -y >= -0.5, "{}: {}", -y, round(-y));
        }
        for (y, k) in [
            (-0.5, 0),
            (0.49, 0),
            (0.5, 0),
            (0.51, 1),
            (1.5, 2),
            (1e6 + 0.2, 1_000_000),
        ] {
            assert_eq!(round(y), k, "{y}");
        }
        let g = Grid::new(&[(V3::zeros(), V3::repeat(1.0))]);
        for p in [
            V3::new(f64::NAN, 0.5, 0.5),
            V3::new(0.5, 1e300, 0.5),
            V3::repeat(-3.0),
        ] {
            for r in [0.0, 0.01, 1.0] {
                g.for_each_near(&p, r, |i| panic!("{p:?} {r}: found {i}"));
            }
        }
    }

    #[test]
    fn the_grid_stays_linear_in_the_obstacle_count_for_any_sizes() {
        // one box of 10 km among 1000 of 1 cm: the small ones set the cell size, the large
        // one would fill 1e18 cells; the grid coarsens until both bounds hold
        let mut boxes = vec![(V3::repeat(-5000.0), V3::repeat(5000.0))];
        let mut r = Lcg(3);
        boxes.extend((0..1000).map(|_| {
            let a = v(&mut r, 10_000.0) - V3::repeat(5000.0);
            (a, a + V3::repeat(0.01))
        }));
        let n = boxes.len();
        let (cells, entries) = Grid::new(&boxes).size();
        assert!(cells <= 32 * n + 64, "{cells} cells");
        assert!(entries <= 16 * n + 64, "{entries} entries");
        // a flat layer (zero extent in z) and a single box
        let flat: Vec<(V3, V3)> = (0..100)
            .map(|i| {
                let a = V3::new(i as f64, 0.0, 0.0);
                (a, a + V3::new(0.5, 0.5, 0.0))
            })
            .collect();
        let (cells, _) = Grid::new(&flat).size();
        assert!(cells <= 32 * 100 + 64);
        // one box one cell wide: three cells a side (its extent and the margins), the box
        // listed in the two a side its grown box reaches
        assert_eq!(Grid::new(&boxes[..1]).size(), (27, 8));
    }
}
