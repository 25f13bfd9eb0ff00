//! The paper's axial regulator (eqs. 5-6, docs/model.md "Regulator `Axial`"): axial
//! projections of each element's force and velocity, each link's alpha, and the link forces by
//! running sums (O(N), equal to the paper's H = B^-1 R).

use super::data::Nodes;
use super::{Tether, STRIDE, V3};

impl Tether {
    /// The paper's axial regulator (eqs. 5-6): each element's axial force and velocity and each
    /// link's alpha (vectorised passes), then [`crate::aceam::axial::solve`]'s sums and the
    /// link forces by forward substitution (two passes of running sums).
    pub(super) fn axial(&mut self, nodes: &Nodes, springs: (V3, V3), (inv_t0, inv_t1): (f64, f64)) {
        // each element moves along its own axis here: its axial mass
        let (n, links, l_link, mu) = (self.n, self.links, self.l_link, self.mu_axial);
        let first = nodes.first;
        // elements first+1..=n: tangent e_i (the free end's is e_{n-1})
        let last = if links > n { n } else { n - 1 };
        {
            let s = &mut self.data.soa;
            let r = first + 1..last + 1;
            let (yel, _) = nodes.y[STRIDE * first..STRIDE * last].as_chunks::<STRIDE>();
            axial_kernel(
                [&s.ex[r.clone()], &s.ey[r.clone()], &s.ez[r.clone()]],
                [&s.fx[r.clone()], &s.fy[r.clone()], &s.fz[r.clone()]],
                yel,
                &mut s.fa[r.clone()],
                &mut s.va[r],
            );
        }
        // the elements at the springs, and the free end
        for i in [first + 1, n] {
            let e = self.data.soa.e(if i < links { i } else { i - 1 });
            let f = self.known_force(i, first, springs);
            let (_, v) = nodes.at(i);
            let s = &mut self.data.soa;
            s.fa[i] = f.dot(&e);
            s.va[i] = v[0] * e.x + v[1] * e.y + v[2] * e.z;
        }
        let d = &mut self.data;
        let s = &mut d.soa;
        {
            // alpha of links first+1..n-1 (between released elements)
            let r = first + 1..n;
            let (va, vb) = (&s.va[r.clone()], &s.va[first + 2..n + 1]);
            let (len, q) = (&d.len[r.clone()], &mut s.q[r]);
            for k in 0..q.len().min(va.len()).min(vb.len()).min(len.len()) {
                q[k] = ((l_link - len[k]) * inv_t0 - (vb[k] - va[k])) * inv_t1;
            }
        }
        // a_d(i) = a_d(first + 1) + A_i, A_i the sum of the alphas before element i; the sum of
        // the force equations gives a_d(first + 1)
        // at the free surface each element has its own axial mass (one copy of the sums each,
        // so that the common case tests nothing per element)
        let r = (first, n);
        if d.surface {
            let wa = &d.wa;
            running_sums(|i| 1.0 / wa[i], r, &s.q, &s.fa, &mut s.va, &mut d.tension);
        } else {
            running_sums(|_| mu, r, &s.q, &s.fa, &mut s.va, &mut d.tension);
        }
        d.slack_links = 0;
    }
}

/// The axial regulator's axial forces and velocities of elements (states `yel`) with tangent
/// `e`.
#[inline(always)]
fn axial_kernel(
    [ex, ey, ez]: [&[f64]; 3],
    [fx, fy, fz]: [&[f64]; 3],
    yel: &[[f64; STRIDE]],
    fa: &mut [f64],
    va: &mut [f64],
) {
    let m = fa.len();
    let (ex, ey, ez, fx, fy, fz) = (&ex[..m], &ey[..m], &ez[..m], &fx[..m], &fy[..m], &fz[..m]);
    let (yel, va) = (&yel[..m], &mut va[..m]);
    for j in 0..m {
        let e = V3::new(ex[j], ey[j], ez[j]);
        fa[j] = V3::new(fx[j], fy[j], fz[j]).dot(&e);
        let v = &yel[j];
        va[j] = v[3] * e.x + v[4] * e.y + v[5] * e.z;
    }
}

/// The axial regulator's two passes of running sums over elements `first + 1..=n` with axial
/// masses `mu_of(i)`: the sums of the alphas before each element into `va`, then the link
/// forces into `tension`.
#[inline(always)]
fn running_sums<M: Fn(usize) -> f64>(
    mu_of: M,
    (first, n): (usize, usize),
    q: &[f64],
    fa: &[f64],
    va: &mut [f64],
    tension: &mut [f64],
) {
    let (mut a, mut sum_mu, mut sum_mu_a, mut sum_f) = (0.0, 0.0, 0.0, 0.0);
    for i in first + 1..=n {
        let mu = mu_of(i);
        if i > first + 1 {
            a += q[i - 1];
        }
        sum_mu += mu;
        sum_mu_a += mu * a;
        sum_f += fa[i];
        va[i] = a;
    }
    let a0 = (sum_f - sum_mu_a) / sum_mu;
    let mut t = 0.0;
    for i in first + 1..n {
        t = t + mu_of(i) * (va[i] + a0) - fa[i];
        tension[i] = t;
    }
}
