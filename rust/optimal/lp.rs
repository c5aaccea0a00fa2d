//! A primal-dual interior-point LP solver (Mehrotra predictor-corrector) for banded problems:
//! `minimise cᵀz subject to G z ≤ h, A z = b`, where every row touches a few variables that are
//! close to each other in a given ordering of the variables and the equality multipliers (the
//! "slots"). Then the Newton system
//! `[Gᵀ diag(λ/s) G  Aᵀ; A  0]` is banded in slot order, and it is solved by a banded LDLᵀ of
//! the regularised, quasi-definite matrix (`+δ` on the primal, `−δ` on the dual diagonal, so the
//! factorisation needs no pivoting) in O(slots · bandwidth²) per iteration, against O(n³) for a
//! dense solver.
//!
//! The jerk stage's LPs over `(x_i, u_i)` at the grid nodes have this shape: every row and every
//! stage equation `x_{i+1} − x_i = Δ_i (u_i + u_{i+1})` touches two neighbouring nodes.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

/// Most iterative-refinement passes per Newton solve (against the unregularised matrix); a pass
/// runs only while the residual exceeds `REFINE_TOL` of the right-hand side (usually none does:
/// the regularisation is 1e-9 of the diagonal).
const REFINE: usize = 3;
const REFINE_TOL: f64 = 1e-9;

/// A sparse row with up to 6 entries: `Σ c[k]·z[idx[k]]` (≤ or = `rhs`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SparseRow {
    pub idx: [usize; 6],
    pub c: [f64; 6],
    pub len: usize,
    pub rhs: f64,
}

impl SparseRow {
    /// A row from `(variable, coefficient)` pairs (at most 6; zero coefficients are dropped).
    pub fn new(entries: &[(usize, f64)], rhs: f64) -> Self {
        let mut r = SparseRow { idx: [0; 6], c: [0.0; 6], len: 0, rhs };
        for &(i, c) in entries.iter().take(6) {
            if c != 0.0 {
                r.idx[r.len] = i;
                r.c[r.len] = c;
                r.len += 1;
            }
        }
        r
    }
    #[inline]
    fn dot(&self, z: &[f64]) -> f64 {
        (0..self.len).map(|k| self.c[k] * z[self.idx[k]]).sum()
    }
    #[inline]
    fn add_t(&self, y: f64, out: &mut [f64]) {
        for k in 0..self.len {
            out[self.idx[k]] += self.c[k] * y;
        }
    }
    /// `row·z − rhs` (positive when an inequality is violated).
    pub fn violation(&self, z: &[f64]) -> f64 {
        self.dot(z) - self.rhs
    }
    /// Divides the row by its largest coefficient (for the interior point's conditioning).
    pub fn normalised(mut self) -> Option<Self> {
        let m = (0..self.len).fold(0.0f64, |a, k| a.max(self.c[k].abs()));
        if !(m > 0.0) || !self.rhs.is_finite() {
            return None;
        }
        for k in 0..self.len {
            self.c[k] /= m;
        }
        self.rhs /= m;
        Some(self)
    }
}

/// An LP in the banded form described in the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct BandedLp {
    /// The objective `c` (minimised), one per variable.
    pub c: Vec<f64>,
    /// Inequality rows `G z ≤ h`.
    pub ineq: Vec<SparseRow>,
    /// Equality rows `A z = b`.
    pub eq: Vec<SparseRow>,
    /// The slot of each variable.
    pub var_slot: Vec<usize>,
    /// The slot of each equality's multiplier.
    pub eq_slot: Vec<usize>,
}

/// Result of [`solve`]: the primal point, the inequality multipliers (≥ 0), the iterations.
#[derive(Debug, Clone, PartialEq)]
pub struct LpSolution {
    pub z: Vec<f64>,
    pub lambda: Vec<f64>,
    pub iterations: usize,
    /// True when the residuals and the gap met the tolerance.
    pub converged: bool,
}

/// A symmetric band matrix (lower band `b`) in slot order, factorised in place as `L D Lᵀ`.
struct Band {
    b: usize,
    /// `a[i*(b+1) + k]` = entry `(i, i − k)`.
    a: Vec<f64>,
    n: usize,
}

impl Band {
    fn new(n: usize, b: usize) -> Self {
        Band { b, a: vec![0.0; n * (b + 1)], n }
    }
    #[inline]
    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
        let k = hi - lo;
        debug_assert!(k <= self.b);
        &mut self.a[hi * (self.b + 1) + k]
    }
    fn factor(&mut self, pivot_floor: f64) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        for i in 0..n {
            let lo = i.saturating_sub(b);
            for j in lo..i {
                // L[i][j] = (A[i][j] − Σ_{m<j} L[i][m] L[j][m] D[m]) / D[j]
                let mut v = self.a[i * w + (i - j)];
                let mlo = lo.max(j.saturating_sub(b));
                for m in mlo..j {
                    v -= self.a[i * w + (i - m)] * self.a[j * w + (j - m)] * self.a[m * w];
                }
                self.a[i * w + (i - j)] = v / self.a[j * w];
            }
            let mut d = self.a[i * w];
            for m in lo..i {
                let l = self.a[i * w + (i - m)];
                d -= l * l * self.a[m * w];
            }
            if d.abs() < pivot_floor {
                d = if d < 0.0 { -pivot_floor } else { pivot_floor };
            }
            self.a[i * w] = d;
        }
    }
    /// `y = A x` for the (unfactorised) symmetric band matrix.
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        for i in 0..n {
            let mut acc = self.a[i * w] * x[i];
            for k in 1..=b.min(i) {
                acc += self.a[i * w + k] * x[i - k];
            }
            for k in 1..=b {
                if i + k < n {
                    acc += self.a[(i + k) * w + k] * x[i + k];
                }
            }
            y[i] = acc;
        }
    }

    fn solve(&self, x: &mut [f64]) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        for i in 0..n {
            for m in i.saturating_sub(b)..i {
                x[i] -= self.a[i * w + (i - m)] * x[m];
            }
        }
        for i in 0..n {
            x[i] /= self.a[i * w];
        }
        for i in (0..n).rev() {
            for m in (i + 1)..(i + b + 1).min(n) {
                x[i] -= self.a[m * w + (m - i)] * x[m];
            }
        }
    }
}

/// Solves `lp` from the primal start `z0`; `tol` is the relative stopping tolerance.
pub fn solve(lp: &BandedLp, z0: &[f64], tol: f64, max_iter: usize) -> LpSolution {
    let n = lp.c.len();
    let (m, p) = (lp.ineq.len(), lp.eq.len());
    let slots = n + p;
    // Bandwidth in slot order.
    let mut bw = 0;
    for r in lp.ineq.iter() {
        for a in 0..r.len {
            for b in 0..r.len {
                bw = bw.max(lp.var_slot[r.idx[a]].abs_diff(lp.var_slot[r.idx[b]]));
            }
        }
    }
    for (k, r) in lp.eq.iter().enumerate() {
        for a in 0..r.len {
            bw = bw.max(lp.var_slot[r.idx[a]].abs_diff(lp.eq_slot[k]));
        }
    }
    let mut z = z0.to_vec();
    let mut s: Vec<f64> = lp.ineq.iter().map(|r| (r.rhs - r.dot(&z)).max(1e-2 * (1.0 + r.rhs.abs()))).collect();
    let mut lam = vec![1.0; m];
    let mut y = vec![0.0; p];
    let hnorm = lp.ineq.iter().chain(lp.eq.iter()).map(|r| r.rhs.abs()).fold(0.0, f64::max);
    // The objective scaled to a unit largest coefficient (the primal solution does not change).
    let cmax = lp.c.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let cscale = if cmax > 0.0 { 1.0 / cmax } else { 1.0 };
    let cvec: Vec<f64> = lp.c.iter().map(|v| v * cscale).collect();
    let cnorm = cmax * cscale;
    let (mut rp, mut re, mut rd) = (vec![0.0; m], vec![0.0; p], vec![0.0; n]);
    let mut rc = vec![0.0; m];
    let mut kkt = Band::new(slots, bw);
    let mut exact = Band::new(slots, bw);
    // Where each pair (a, b ≤ a) of an inequality row's entries lands in the band (fixed over
    // the iterations: the assembly of GᵀDG is the hot loop).
    let positions: Vec<[usize; 21]> = lp
        .ineq
        .iter()
        .map(|r| {
            let mut pos = [0usize; 21];
            let mut q = 0;
            for a in 0..r.len {
                for b in 0..=a {
                    let (i, j) = (lp.var_slot[r.idx[a]], lp.var_slot[r.idx[b]]);
                    let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
                    pos[q] = hi * (bw + 1) + (hi - lo);
                    q += 1;
                }
            }
            pos
        })
        .collect();
    let mut rhs = vec![0.0; slots];
    let (mut sol, mut res) = (vec![0.0; slots], vec![0.0; slots]);
    let (mut dz, mut dy, mut ds, mut dl) = (vec![0.0; n], vec![0.0; p], vec![0.0; m], vec![0.0; m]);
    let (mut dz_a, mut dy_a, mut ds_a, mut dl_a) = (vec![0.0; n], vec![0.0; p], vec![0.0; m], vec![0.0; m]);
    let mut converged = false;
    let mut it = 0;
    while it < max_iter {
        for (k, r) in lp.ineq.iter().enumerate() {
            rp[k] = r.dot(&z) + s[k] - r.rhs;
        }
        for (k, r) in lp.eq.iter().enumerate() {
            re[k] = r.dot(&z) - r.rhs;
        }
        rd.copy_from_slice(&cvec);
        for (k, r) in lp.ineq.iter().enumerate() {
            r.add_t(lam[k], &mut rd);
        }
        for (k, r) in lp.eq.iter().enumerate() {
            r.add_t(y[k], &mut rd);
        }
        let mu = if m > 0 { s.iter().zip(&lam).map(|(a, b)| a * b).sum::<f64>() / m as f64 } else { 0.0 };
        let pinf = rp.iter().chain(re.iter()).map(|v| v.abs()).fold(0.0, f64::max);
        let dinf = rd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let obj: f64 = cvec.iter().zip(&z).map(|(a, b)| a * b).sum();
        let gap = mu * m as f64;
        let primal_ok = pinf <= tol * (1.0 + hnorm);
        if primal_ok && dinf <= tol * (1.0 + cnorm) && gap <= tol * (1.0 + obj.abs()) {
            converged = true;
            break;
        }
        if gap <= 1e-6 * tol * (1.0 + obj.abs()) {
            // Stalled at round-off: accept a slightly worse dual residual.
            converged = primal_ok && dinf <= 1e3 * tol * (1.0 + cnorm);
            break;
        }
        it += 1;
        // KKT matrix: [GᵀDG + δ, Aᵀ; A, −δ].
        kkt.a.iter_mut().for_each(|v| *v = 0.0);
        let mut dmax = 0.0f64;
        for (k, r) in lp.ineq.iter().enumerate() {
            let d = lam[k] / s[k];
            let pos = &positions[k];
            let mut q = 0;
            for a in 0..r.len {
                let da = d * r.c[a];
                for b in 0..=a {
                    kkt.a[pos[q]] += da * r.c[b];
                    q += 1;
                }
            }
        }
        for v in 0..n {
            dmax = dmax.max(*kkt.at(lp.var_slot[v], lp.var_slot[v]));
        }
        for (k, r) in lp.eq.iter().enumerate() {
            for a in 0..r.len {
                *kkt.at(lp.eq_slot[k], lp.var_slot[r.idx[a]]) += r.c[a];
            }
        }
        exact.a.copy_from_slice(&kkt.a);
        let delta = 1e-9 * dmax.max(1.0).sqrt();
        for v in 0..n {
            *kkt.at(lp.var_slot[v], lp.var_slot[v]) += delta;
        }
        for k in 0..p {
            *kkt.at(lp.eq_slot[k], lp.eq_slot[k]) -= delta;
        }
        kkt.factor(1e-14 * dmax.max(1.0));
        let mut direction = |rc: &[f64], dz: &mut [f64], dy: &mut [f64], ds: &mut [f64], dl: &mut [f64]| {
            rhs.iter_mut().for_each(|v| *v = 0.0);
            for v in 0..n {
                rhs[lp.var_slot[v]] = -rd[v];
            }
            for (k, r) in lp.ineq.iter().enumerate() {
                let w = -(lam[k] / s[k] * rp[k] - rc[k] / s[k]);
                for a in 0..r.len {
                    rhs[lp.var_slot[r.idx[a]]] += r.c[a] * w;
                }
            }
            for k in 0..p {
                rhs[lp.eq_slot[k]] = -re[k];
            }
            // Solve with the regularised factors, then refine against the exact matrix.
            sol.copy_from_slice(&rhs);
            kkt.solve(&mut sol);
            let rmax = rhs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            for _ in 0..REFINE {
                exact.mul(&sol, &mut res);
                let mut worst = 0.0f64;
                for i in 0..slots {
                    res[i] = rhs[i] - res[i];
                    worst = worst.max(res[i].abs());
                }
                if !(worst > REFINE_TOL * rmax) {
                    break;
                }
                kkt.solve(&mut res);
                for i in 0..slots {
                    sol[i] += res[i];
                }
            }
            let rhs = &sol;
            for v in 0..n {
                dz[v] = rhs[lp.var_slot[v]];
            }
            for k in 0..p {
                dy[k] = rhs[lp.eq_slot[k]];
            }
            for (k, r) in lp.ineq.iter().enumerate() {
                let g = r.dot(dz);
                ds[k] = -rp[k] - g;
                dl[k] = lam[k] / s[k] * (g + rp[k]) - rc[k] / s[k];
            }
        };
        let step = |v: &[f64], dv: &[f64]| {
            let mut a = 1.0f64;
            for (vi, dvi) in v.iter().zip(dv) {
                if *dvi < 0.0 {
                    a = a.min(-vi / dvi);
                }
            }
            a
        };
        for k in 0..m {
            rc[k] = s[k] * lam[k];
        }
        direction(&rc, &mut dz_a, &mut dy_a, &mut ds_a, &mut dl_a);
        let (ap, ad) = (step(&s, &ds_a), step(&lam, &dl_a));
        let mu_aff = if m > 0 { (0..m).map(|k| (s[k] + ap * ds_a[k]) * (lam[k] + ad * dl_a[k])).sum::<f64>() / m as f64 } else { 0.0 };
        let sigma = if mu > 0.0 { (mu_aff / mu).clamp(0.0, 1.0).powi(3) } else { 0.0 };
        for k in 0..m {
            rc[k] = s[k] * lam[k] + ds_a[k] * dl_a[k] - sigma * mu;
        }
        direction(&rc, &mut dz, &mut dy, &mut ds, &mut dl);
        if !(dz.iter().chain(dl.iter()).chain(ds.iter()).all(|v| v.is_finite())) {
            break; // a numerical breakdown: keep the last iterate, unconverged
        }
        let (ap, ad) = ((0.99 * step(&s, &ds)).min(1.0), (0.99 * step(&lam, &dl)).min(1.0));
        for v in 0..n {
            z[v] += ap * dz[v];
        }
        for k in 0..m {
            s[k] += ap * ds[k];
            lam[k] += ad * dl[k];
        }
        for k in 0..p {
            y[k] += ad * dy[k];
        }
    }
    LpSolution { z, lambda: lam, iterations: it, converged }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ineq_only(c: Vec<f64>, rows: Vec<SparseRow>) -> BandedLp {
        let n = c.len();
        BandedLp { c, ineq: rows, eq: vec![], var_slot: (0..n).collect(), eq_slot: vec![] }
    }

    /// Brute force for two variables: the best vertex over all pairs of rows.
    fn brute_2d(c: &[f64; 2], rows: &[SparseRow]) -> f64 {
        let mut best = f64::INFINITY;
        let coef = |r: &SparseRow| {
            let mut v = [0.0; 2];
            for k in 0..r.len {
                v[r.idx[k]] = r.c[k];
            }
            v
        };
        let feasible = |x: &[f64; 2]| rows.iter().all(|r| r.dot(x) <= r.rhs + 1e-9);
        for i in 0..rows.len() {
            for j in (i + 1)..rows.len() {
                let (a, b) = (&rows[i], &rows[j]);
                let (ca, cb) = (coef(a), coef(b));
                let det = ca[0] * cb[1] - ca[1] * cb[0];
                if det.abs() < 1e-12 {
                    continue;
                }
                let x = [(a.rhs * cb[1] - ca[1] * b.rhs) / det, (ca[0] * b.rhs - a.rhs * cb[0]) / det];
                if feasible(&x) {
                    best = best.min(c[0] * x[0] + c[1] * x[1]);
                }
            }
        }
        best
    }

    #[test]
    fn matches_vertex_enumeration_on_small_lps() {
        let mut seed = 12345u64;
        let mut rnd = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..200 {
            let mut rows = Vec::new();
            for _ in 0..8 {
                let (a, b) = (rnd(), rnd());
                rows.push(SparseRow::new(&[(0, a), (1, b)], 0.1 + rnd().abs()));
            }
            for (a, b) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                rows.push(SparseRow::new(&[(0, a), (1, b)], 10.0));
            }
            let c = [rnd(), rnd()];
            let sol = solve(&ineq_only(c.to_vec(), rows.clone()), &[0.0, 0.0], 1e-10, 100);
            let got = c[0] * sol.z[0] + c[1] * sol.z[1];
            let want = brute_2d(&c, &rows);
            assert!(sol.converged && (got - want).abs() < 1e-7 * (1.0 + want.abs()), "{got} vs {want}");
        }
    }

    /// max Σ x_i over a chain with |u_i| ≤ 1 and x_{i+1} − x_i = u_i + u_{i+1}, x ≤ cap, x_0 = 0:
    /// the equalities make the band; the answer is checked by its KKT certificate.
    #[test]
    fn chain_with_equalities_satisfies_kkt() {
        let nn = 40;
        // Variables: x_i = 2i, u_i = 2i + 1; slots: [x_0, u_0, y_0, x_1, u_1, y_1, …].
        let (xv, uv) = (|i: usize| 2 * i, |i: usize| 2 * i + 1);
        let mut c = vec![0.0; 2 * nn];
        let mut ineq = Vec::new();
        let mut eq = Vec::new();
        for i in 0..nn {
            c[xv(i)] = -1.0;
            ineq.push(SparseRow::new(&[(uv(i), 1.0)], 1.0));
            ineq.push(SparseRow::new(&[(uv(i), -1.0)], 1.0));
            ineq.push(SparseRow::new(&[(xv(i), 1.0)], if i == 0 || i == nn - 1 { 0.0 } else { 5.0 }));
            ineq.push(SparseRow::new(&[(xv(i), -1.0)], 0.0));
        }
        for i in 0..nn - 1 {
            eq.push(SparseRow::new(&[(xv(i + 1), 1.0), (xv(i), -1.0), (uv(i), -0.1), (uv(i + 1), -0.1)], 0.0));
        }
        let var_slot = (0..2 * nn).map(|v| 3 * (v / 2) + v % 2).collect();
        let eq_slot = (0..nn - 1).map(|k| 3 * k + 2).collect();
        let lp = BandedLp { c: c.clone(), ineq: ineq.clone(), eq: eq.clone(), var_slot, eq_slot };
        let sol = solve(&lp, &vec![0.0; 2 * nn], 1e-10, 200);
        assert!(sol.converged);
        for r in &ineq {
            assert!(r.dot(&sol.z) <= r.rhs + 1e-7);
        }
        for r in &eq {
            assert!((r.dot(&sol.z) - r.rhs).abs() < 1e-7);
        }
        // Peak: x rises by at most 0.2 per stage from both ends and is capped at 5.
        for i in 0..nn {
            let want = (0.2 * i.min(nn - 1 - i) as f64).min(5.0);
            assert!((sol.z[xv(i)] - want).abs() < 1e-5, "{i}: {} vs {want}", sol.z[xv(i)]);
        }
        assert!(sol.lambda.iter().all(|&l| l >= 0.0));
    }
}
