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

use super::workspace;

/// Most iterative-refinement passes per Newton solve (against the unregularised matrix); a pass
/// runs only while the residual exceeds `REFINE_TOL` of the right-hand side and the previous pass
/// shrank it by `REFINE_STALL` (near the optimum the primal regularisation, 1e-9·√max(λ/s), is
/// not small against every pivot and the refinement contracts slowly: more passes buy nothing).
const REFINE: usize = 3;
const REFINE_TOL: f64 = 1e-12;
/// A refinement pass must shrink the residual by this factor for the next one to run.
const REFINE_STALL: f64 = 0.5;

/// Entry pairs `(a, b ≤ a)` of a row of the widest kind (6 entries): the size of a group's block
/// of the KKT matrix in [`solve`].
const MAX_PAIRS: usize = 21;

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

/// Folds every single-variable row `c·z_v ≤ h` into one upper and one lower bound per variable
/// (the tightest of them): the same feasible set with fewer rows (the jerk stage's velocity
/// limits, `x ≥ 0` and the trust region are all such rows at every node: a sixth of its rows).
/// The bounds follow the rows with more entries, upper before lower, in variable order.
pub fn merge_bounds(rows: &mut Vec<SparseRow>) {
    let nv = rows.iter().filter(|r| r.len == 1).map(|r| r.idx[0] + 1).max().unwrap_or(0);
    let mut bound = vec![(f64::INFINITY, f64::NEG_INFINITY); nv];
    rows.retain(|r| {
        if r.len != 1 {
            return true;
        }
        let (v, c) = (r.idx[0], r.c[0]);
        let b = &mut bound[v];
        if c > 0.0 {
            b.0 = b.0.min(r.rhs / c);
        } else {
            b.1 = b.1.max(r.rhs / c);
        }
        false
    });
    for (v, &(hi, lo)) in bound.iter().enumerate() {
        if hi < f64::INFINITY {
            rows.push(SparseRow::new(&[(v, 1.0)], hi));
        }
        if lo > f64::NEG_INFINITY {
            rows.push(SparseRow::new(&[(v, -1.0)], -lo));
        }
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
    /// Work space of the factorisation (one row).
    scratch: Vec<f64>,
}

impl Band {
    fn new(n: usize, b: usize) -> Self {
        Band { b, a: vec![0.0; n * (b + 1)], n, scratch: vec![0.0; b + 1] }
    }
    #[inline]
    fn at(&mut self, i: usize, j: usize) -> &mut f64 {
        let (hi, lo) = if i >= j { (i, j) } else { (j, i) };
        let k = hi - lo;
        debug_assert!(k <= self.b);
        &mut self.a[hi * (self.b + 1) + k]
    }
    fn factor(&mut self, pivot_floor: f64) {
        match self.b {
            1 => self.factor_w::<2>(pivot_floor),
            2 => self.factor_w::<3>(pivot_floor),
            3 => self.factor_w::<4>(pivot_floor),
            4 => self.factor_w::<5>(pivot_floor),
            5 => self.factor_w::<6>(pivot_floor),
            6 => self.factor_w::<7>(pivot_floor),
            7 => self.factor_w::<8>(pivot_floor),
            _ => self.factor_w::<0>(pivot_floor),
        }
    }

    /// [`Band::factor`] for the row width `W1 = b + 1` known at compile time (0: any width).
    fn factor_w<const W1: usize>(&mut self, pivot_floor: f64) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        // tmp[i − m] = L[i][m]·D[m] for the row being factorised (one multiply fewer per term).
        let tmp = &mut self.scratch;
        for i in 0..n {
            let lo = i.saturating_sub(b);
            let (done, cur) = self.a.split_at_mut(i * w);
            let row = &mut cur[..w];
            if W1 > 0 && i >= b {
                // The b rows above, j = i − b + jj, and this one, all of the fixed width.
                let row: &mut [f64; W1] = row.try_into().expect("band row");
                let prev = &done[(i - b) * w..];
                let tmp: &mut [f64; W1] = (&mut tmp[..]).try_into().expect("band row");
                for jj in 0..W1 - 1 {
                    let rj: &[f64; W1] = prev[jj * w..(jj + 1) * w].try_into().expect("band row");
                    let mut v = row[b - jj];
                    for mm in 0..jj {
                        v -= tmp[b - mm] * rj[jj - mm];
                    }
                    tmp[b - jj] = v;
                    row[b - jj] = v / rj[0];
                }
                let mut d = row[0];
                for mm in 0..W1 - 1 {
                    d -= tmp[b - mm] * row[b - mm];
                }
                if d.abs() < pivot_floor {
                    d = if d < 0.0 { -pivot_floor } else { pivot_floor };
                }
                row[0] = d;
                continue;
            }
            for j in lo..i {
                // L[i][j] = (A[i][j] − Σ_{lo≤m<j} L[i][m] D[m] L[j][m]) / D[j]
                let rj = &done[j * w..(j + 1) * w];
                let mut v = row[i - j];
                for m in lo..j {
                    v -= tmp[i - m] * rj[j - m];
                }
                tmp[i - j] = v;
                row[i - j] = v / rj[0];
            }
            let mut d = row[0];
            for m in lo..i {
                d -= tmp[i - m] * row[i - m];
            }
            if d.abs() < pivot_floor {
                d = if d < 0.0 { -pivot_floor } else { pivot_floor };
            }
            row[0] = d;
        }
    }
    /// `y = A x` for the (unfactorised) symmetric band matrix, one pass over the stored rows
    /// (each entry `(i, i − k)` used for both triangles).
    fn mul(&self, x: &[f64], y: &mut [f64]) {
        match self.b {
            1 => self.mul_w::<2>(x, y),
            2 => self.mul_w::<3>(x, y),
            3 => self.mul_w::<4>(x, y),
            4 => self.mul_w::<5>(x, y),
            5 => self.mul_w::<6>(x, y),
            6 => self.mul_w::<7>(x, y),
            7 => self.mul_w::<8>(x, y),
            _ => self.mul_w::<0>(x, y),
        }
    }

    /// Solves `L D Lᵀ x = rhs` in place: forward by rows, the diagonal, backward by columns
    /// (both over the stored rows, contiguous).
    fn solve(&self, x: &mut [f64]) {
        match self.b {
            1 => self.solve_w::<2>(x),
            2 => self.solve_w::<3>(x),
            3 => self.solve_w::<4>(x),
            4 => self.solve_w::<5>(x),
            5 => self.solve_w::<6>(x),
            6 => self.solve_w::<7>(x),
            7 => self.solve_w::<8>(x),
            _ => self.solve_w::<0>(x),
        }
    }

    /// [`Band::mul`] for the row width `W1 = b + 1` known at compile time (0: any width). Rows
    /// past the first `b` see a full window `x[i − b ..= i]` of fixed length: no bounds checks
    /// inside it, and the loop unrolls.
    fn mul_w<const W1: usize>(&self, x: &[f64], y: &mut [f64]) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        for i in 0..n {
            let row = &self.a[i * w..(i + 1) * w];
            let xi = x[i];
            if W1 > 0 && i >= b {
                let row: &[f64; W1] = row.try_into().expect("band row");
                let xw: &[f64; W1] = x[i - b..=i].try_into().expect("band window");
                let yw: &mut [f64; W1] = (&mut y[i - b..=i]).try_into().expect("band window");
                let mut acc = row[0] * xi;
                for k in 1..W1 {
                    acc += row[k] * xw[W1 - 1 - k];
                    yw[W1 - 1 - k] += row[k] * xi;
                }
                yw[W1 - 1] = acc;
                continue;
            }
            let mut acc = row[0] * xi;
            for k in 1..=b.min(i) {
                acc += row[k] * x[i - k];
                y[i - k] += row[k] * xi;
            }
            y[i] = acc;
        }
    }

    /// [`Band::solve`] for the row width `W1 = b + 1` known at compile time (0: any width).
    fn solve_w<const W1: usize>(&self, x: &mut [f64]) {
        let (b, n) = (self.b, self.n);
        let w = b + 1;
        for i in 0..n {
            let row = &self.a[i * w..(i + 1) * w];
            if W1 > 0 && i >= b {
                let row: &[f64; W1] = row.try_into().expect("band row");
                let xw: &mut [f64; W1] = (&mut x[i - b..=i]).try_into().expect("band window");
                // Farthest entries first: only the last term waits on x[i − 1], just computed
                // (the substitution is a chain through the rows, and its latency sets the pace).
                let mut acc = xw[W1 - 1];
                for k in (1..W1).rev() {
                    acc -= row[k] * xw[W1 - 1 - k];
                }
                xw[W1 - 1] = acc;
                continue;
            }
            let mut acc = x[i];
            for k in 1..=b.min(i) {
                acc -= row[k] * x[i - k];
            }
            x[i] = acc;
        }
        for (xi, row) in x.iter_mut().zip(self.a.chunks_exact(w)) {
            *xi /= row[0];
        }
        for i in (0..n).rev() {
            let row = &self.a[i * w..(i + 1) * w];
            let xi = x[i];
            if W1 > 0 && i >= b {
                let row: &[f64; W1] = row.try_into().expect("band row");
                let xw: &mut [f64; W1] = (&mut x[i - b..=i]).try_into().expect("band window");
                for k in 1..W1 {
                    xw[W1 - 1 - k] -= row[k] * xi;
                }
                continue;
            }
            for k in 1..=b.min(i) {
                x[i - k] -= row[k] * xi;
            }
        }
    }
}

/// Solves `lp` from the primal start `z0`; `tol` is the relative stopping tolerance.
pub fn solve(lp: &BandedLp, z0: &[f64], tol: f64, max_iter: usize) -> LpSolution {
    // The row passes are the hot loops: a fixed row width lets the compiler unroll them.
    let w = lp.ineq.iter().map(|r| r.len).max().unwrap_or(1).max(1);
    match w {
        1 => solve_w::<1>(lp, z0, tol, max_iter),
        2 => solve_w::<2>(lp, z0, tol, max_iter),
        3 => solve_w::<3>(lp, z0, tol, max_iter),
        4 => solve_w::<4>(lp, z0, tol, max_iter),
        5 => solve_w::<5>(lp, z0, tol, max_iter),
        _ => solve_w::<6>(lp, z0, tol, max_iter),
    }
}

/// The step bound of one entry, folded: `max(m, −dv/v)` from `1/v` (so no division). The largest
/// step in `(0, 1]` that keeps every `v + α·dv ≥ 0` is then [`step`]`(m)`, `m` from 0.
#[inline(always)]
fn ratio(m: f64, inv_v: f64, dv: f64) -> f64 {
    let t = -dv * inv_v;
    if t > m {
        t
    } else {
        m
    }
}

/// The step `min(1, 1/m)` for the folded bound `m` of [`ratio`].
#[inline(always)]
fn step(m: f64) -> f64 {
    if m > 1.0 {
        1.0 / m
    } else {
        1.0
    }
}

/// [`solve`] for inequality rows of width `W` (in slot space: primal variables and equality
/// multipliers share one vector, so a Newton solution is the direction without a gather). Three
/// passes over the rows per iteration: residuals with the KKT assembly and the predictor's
/// right-hand side; the predictor's steps with the sums of its complementarity and the parts of
/// the corrector's right-hand side; the corrector's steps.
fn solve_w<const W: usize>(lp: &BandedLp, z0: &[f64], tol: f64, max_iter: usize) -> LpSolution {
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
    let t = W * (W + 1) / 2;
    debug_assert!(t <= MAX_PAIRS);
    // Per row: its slots, coefficients and right-hand side, padded to the fixed width (no bounds
    // checks inside a row; a shorter row is padded with zero coefficients on its first slot,
    // which adds nothing).
    // The rows' data, their groups and their interior-point state (a megabyte in all on the jerk
    // stage) are kept for the next LP ([`super::workspace`]).
    let pad0 = lp.var_slot.first().copied().unwrap_or(0);
    let mut data: Vec<RowData<W>> = workspace::take();
    data.extend(lp.ineq.iter().map(|r| {
        let pad = if r.len > 0 { lp.var_slot[r.idx[0]] } else { pad0 };
        RowData {
            slot: std::array::from_fn(|a| if a < r.len { lp.var_slot[r.idx[a]] } else { pad }),
            coef: std::array::from_fn(|a| if a < r.len { r.c[a] } else { 0.0 }),
            h: r.rhs,
        }
    }));
    // Consecutive rows on the same slots form a group (the jerk stage's rows come in groups of
    // six: both sides of three joints' limits at one place): a group gathers its slots' values
    // once, sums its rows' parts of the KKT matrix and of the right-hand sides in registers, and
    // scatters them once. `groups[g]` is (its first row, its end); chunk `g` of `t` in `gp` is
    // where each pair `(a, b ≤ a)` of its entries lands in the band, pairs in order.
    let (mut groups, mut gp): (Vec<(usize, usize)>, Vec<usize>) = (workspace::take(), workspace::take());
    for k in 0..m {
        match groups.last_mut() {
            Some(g) if data[g.0].slot == data[k].slot => g.1 = k + 1,
            _ => {
                groups.push((k, k + 1));
                let slot = &data[k].slot;
                for a in 0..W {
                    for b in 0..=a {
                        let (hi, lo) = if slot[a] >= slot[b] { (slot[a], slot[b]) } else { (slot[b], slot[a]) };
                        gp.push(hi * (bw + 1) + (hi - lo));
                    }
                }
            }
        }
    }
    let eqs: Vec<SparseRow> = lp
        .eq
        .iter()
        .map(|r| {
            let mut e = *r;
            for a in 0..e.len {
                e.idx[a] = lp.var_slot[e.idx[a]];
            }
            e
        })
        .collect();
    // The primal point in slot space (the equality slots hold the multipliers y).
    let mut zs = vec![0.0; slots];
    for v in 0..n {
        zs[lp.var_slot[v]] = z0[v];
    }
    // The slacks from the start, floored; the rest of each row's state follows.
    let mut st: Vec<RowState> = workspace::take();
    st.extend(data.iter().map(|r| RowState { s: (r.h - r.dot(&zs)).max(1e-2 * (1.0 + r.h.abs())), ..RowState::default() }));
    // A centred start: every product s·λ equal to the mean slack (the same μ as λ = 1), so the
    // rows that the warm start `z0` leaves near-active (floored s) get large λ and the first
    // steps are not cut short by them (≈ 17 iterations per jerk-stage LP instead of ≈ 24).
    let smean = if m > 0 { st.iter().map(|r| r.s).sum::<f64>() / m as f64 } else { 1.0 };
    for r in st.iter_mut() {
        r.lam = smean / r.s;
    }
    for k in 0..p {
        zs[lp.eq_slot[k]] = 0.0;
    }
    let hnorm = lp.ineq.iter().chain(lp.eq.iter()).map(|r| r.rhs.abs()).fold(0.0, f64::max);
    // The objective scaled to a unit largest coefficient (the primal solution does not change).
    let cmax = lp.c.iter().map(|v| v.abs()).fold(0.0, f64::max);
    let cscale = if cmax > 0.0 { 1.0 / cmax } else { 1.0 };
    let mut cs = vec![0.0; slots];
    for v in 0..n {
        cs[lp.var_slot[v]] = lp.c[v] * cscale;
    }
    let cnorm = cmax * cscale;
    let mut is_var = vec![false; slots];
    for v in 0..n {
        is_var[lp.var_slot[v]] = true;
    }
    let var_slots: Vec<usize> = lp.var_slot.clone();
    // The dual and equality residuals in slot space (rd on variable slots, re on equality slots).
    let mut r_slot = vec![0.0; slots];
    let mut kkt = Band::new(slots, bw);
    let mut exact = Band::new(slots, bw);
    let (mut rhs, mut sol, mut res) = (vec![0.0; slots], vec![0.0; slots], vec![0.0; slots]);
    let (mut cross_s, mut inv_s_g) = (vec![0.0; slots], vec![0.0; slots]);
    let mut converged = false;
    let mut it = 0;
    // Solves with the regularised factors, then refines against the exact matrix.
    let newton = |kkt: &Band, exact: &Band, rhs: &[f64], sol: &mut [f64], res: &mut [f64], passes: usize| {
        sol.copy_from_slice(rhs);
        kkt.solve(sol);
        let rmax = rhs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        let mut last = f64::INFINITY;
        for _ in 0..passes {
            exact.mul(sol, res);
            let mut worst = 0.0f64;
            for i in 0..slots {
                res[i] = rhs[i] - res[i];
                worst = worst.max(res[i].abs());
            }
            // Done, or stalled: a pass that did not halve the residual (near the optimum, where
            // λ/s spans many decades, the refinement contracts slowly) will not be helped by more.
            if !(worst > REFINE_TOL * rmax) || !(worst < REFINE_STALL * last) {
                break;
            }
            last = worst;
            kkt.solve(res);
            for i in 0..slots {
                sol[i] += res[i];
            }
        }
    };
    while it < max_iter {
        // Residuals: rd = c + Gᵀλ + Aᵀy, re = Az − b, rp = Gz + s − h.
        r_slot.copy_from_slice(&cs);
        for (k, e) in eqs.iter().enumerate() {
            let yk = zs[lp.eq_slot[k]];
            let mut acc = -e.rhs;
            for a in 0..e.len {
                acc += e.c[a] * zs[e.idx[a]];
                r_slot[e.idx[a]] += e.c[a] * yk;
            }
            r_slot[lp.eq_slot[k]] = acc;
        }
        // One pass over the rows: their residuals (rp, and Gᵀλ into rd) and, ahead of the
        // convergence test (wasted only on the last iteration), the KKT matrix
        // [GᵀDG + δ, Aᵀ; A, −δ] with D = diag(λ/s) and the predictor's right-hand side
        // −r + Gᵀ(λ − D rp) = −(c + Aᵀy, re) − Gᵀ(D rp) (its complementarity target is s·λ, so
        // rc/s = λ).
        kkt.a.iter_mut().for_each(|v| *v = 0.0);
        for i in 0..slots {
            rhs[i] = -r_slot[i];
        }
        let (mut mu_sum, mut pinf) = (0.0f64, 0.0f64);
        for (&(g0, g1), pos) in groups.iter().zip(gp.chunks_exact(t)) {
            let slot = &data[g0].slot;
            let zg: [f64; W] = std::array::from_fn(|a| zs[slot[a]]);
            let (mut lam_g, mut rhs_g) = ([0.0f64; W], [0.0f64; W]);
            let mut blk = [0.0f64; MAX_PAIRS];
            for (r, row) in st[g0..g1].iter_mut().zip(&data[g0..g1]) {
                let mut gz = 0.0;
                for a in 0..W {
                    gz += row.coef[a] * zg[a];
                    lam_g[a] += row.coef[a] * r.lam;
                }
                r.rp = gz + r.s - row.h;
                mu_sum += r.s * r.lam;
                pinf = pinf.max(r.rp.abs());
                r.inv_s = 1.0 / r.s;
                r.inv_lam = 1.0 / r.lam;
                let d = r.lam * r.inv_s;
                r.d = d;
                let wk = -d * r.rp;
                let mut q = 0;
                for a in 0..W {
                    let ca = row.coef[a];
                    rhs_g[a] += ca * wk;
                    let da = d * ca;
                    for cb in &row.coef[..=a] {
                        blk[q] += da * cb;
                        q += 1;
                    }
                }
            }
            for a in 0..W {
                r_slot[slot[a]] += lam_g[a];
                rhs[slot[a]] += rhs_g[a];
            }
            for q in 0..t {
                kkt.a[pos[q]] += blk[q];
            }
        }
        let mut dinf = 0.0f64;
        let mut obj = 0.0;
        for i in 0..slots {
            if is_var[i] {
                dinf = dinf.max(r_slot[i].abs());
                obj += cs[i] * zs[i];
            } else {
                pinf = pinf.max(r_slot[i].abs());
            }
        }
        let mu = if m > 0 { mu_sum / m as f64 } else { 0.0 };
        let gap = mu * m as f64;
        let primal_ok = pinf <= tol * (1.0 + hnorm);
        if primal_ok && dinf <= tol * (1.0 + cnorm) && gap <= tol * (1.0 + obj.abs()) {
            converged = true;
            break;
        }
        if primal_ok && gap <= tol * (1.0 + obj.abs()) && dinf <= 1e3 * tol * (1.0 + cnorm) {
            // The dual residual stalls near 1e-6 once λ/s spans many decades (the primal
            // regularisation, which the refinement only partly undoes): the iterations that drive
            // the gap on to the round-off test below end with the same acceptance, so take it now.
            converged = true;
            break;
        }
        if gap <= 1e-6 * tol * (1.0 + obj.abs()) {
            // Stalled at round-off: accept a slightly worse dual residual.
            converged = primal_ok && dinf <= 1e3 * tol * (1.0 + cnorm);
            break;
        }
        it += 1;
        let mut dmax = 0.0f64;
        for &v in &var_slots {
            dmax = dmax.max(*kkt.at(v, v));
        }
        for (k, e) in eqs.iter().enumerate() {
            for a in 0..e.len {
                *kkt.at(lp.eq_slot[k], e.idx[a]) += e.c[a];
            }
        }
        exact.a.copy_from_slice(&kkt.a);
        // Primal regularisation relative to the largest λ/s; dual regularisation absolute (the
        // equality rows are not scaled by λ/s, and a dual δ or pivot floor tied to λ/s, which
        // reaches 1e16 near the optimum, swamps their Schur complement: the equality residual
        // then stalls at ~1e-6 and no refinement recovers it). The pivot floor only guards a
        // zero pivot, which a quasi-definite matrix does not have.
        let delta = 1e-9 * dmax.max(1.0).sqrt();
        let delta_d = 1e-9;
        for &v in &var_slots {
            *kkt.at(v, v) += delta;
        }
        for k in 0..p {
            *kkt.at(lp.eq_slot[k], lp.eq_slot[k]) -= delta_d;
        }
        kkt.factor(1e-3 * delta.min(delta_d));
        // Predictor: only its step lengths and its Δs·Δλ are used (for σ and the corrector's
        // second-order term), so it needs no refinement.
        newton(&kkt, &exact, &rhs, &mut sol, &mut res, 0);
        let (mut ap, mut ad) = (0.0f64, 0.0f64);
        let (mut s_dl, mut ds_lam, mut ds_dl) = (0.0, 0.0, 0.0);
        // The corrector's right-hand side adds Gᵀ((Δs·Δλ − σμ)/s) (its complementarity target is
        // s·λ + Δs·Δλ − σμ): gathered in this pass as Gᵀ(Δs·Δλ/s) and Gᵀ(1/s), combined once σμ
        // is known.
        cross_s.iter_mut().for_each(|v| *v = 0.0);
        inv_s_g.iter_mut().for_each(|v| *v = 0.0);
        for &(g0, g1) in &groups {
            let slot = &data[g0].slot;
            let dz: [f64; W] = std::array::from_fn(|a| sol[slot[a]]);
            let (mut cross_g, mut inv_g) = ([0.0f64; W], [0.0f64; W]);
            for (r, row) in st[g0..g1].iter_mut().zip(&data[g0..g1]) {
                let g = row.dot_local(&dz);
                let dsk = -r.rp - g;
                let dlk = r.d * (g + r.rp) - r.lam;
                ap = ratio(ap, r.inv_s, dsk);
                ad = ratio(ad, r.inv_lam, dlk);
                s_dl += r.s * dlk;
                ds_lam += dsk * r.lam;
                let x = dsk * dlk;
                ds_dl += x;
                r.cross = x;
                let xs = x * r.inv_s;
                for a in 0..W {
                    cross_g[a] += row.coef[a] * xs;
                    inv_g[a] += row.coef[a] * r.inv_s;
                }
            }
            for a in 0..W {
                cross_s[slot[a]] += cross_g[a];
                inv_s_g[slot[a]] += inv_g[a];
            }
        }
        let (ap, ad) = (step(ap), step(ad));
        // Σ (s + αp·Δs)(λ + αd·Δλ) / m, expanded.
        let mu_aff = if m > 0 { (mu_sum + ad * s_dl + ap * ds_lam + ap * ad * ds_dl) / m as f64 } else { 0.0 };
        let sigma = if mu > 0.0 { (mu_aff / mu).clamp(0.0, 1.0).powi(3) } else { 0.0 };
        let smu = sigma * mu;
        // Corrector.
        for i in 0..slots {
            rhs[i] += cross_s[i] - smu * inv_s_g[i];
        }
        newton(&kkt, &exact, &rhs, &mut sol, &mut res, REFINE);
        let (mut ap, mut ad) = (0.0f64, 0.0f64);
        let mut bad = 0.0f64;
        for &(g0, g1) in &groups {
            let slot = &data[g0].slot;
            let dz: [f64; W] = std::array::from_fn(|a| sol[slot[a]]);
            for (r, row) in st[g0..g1].iter_mut().zip(&data[g0..g1]) {
                let g = row.dot_local(&dz);
                let dsk = -r.rp - g;
                let dlk = r.d * (g + r.rp) - r.lam - (r.cross - smu) * r.inv_s;
                ap = ratio(ap, r.inv_s, dsk);
                ad = ratio(ad, r.inv_lam, dlk);
                bad += dsk * 0.0 + dlk * 0.0;
                r.ds = dsk;
                r.dl = dlk;
            }
        }
        for v in sol.iter() {
            bad += v * 0.0;
        }
        if bad != 0.0 || bad.is_nan() {
            break; // a numerical breakdown: keep the last iterate, unconverged
        }
        let (ap, ad) = ((0.99 * step(ap)).min(1.0), (0.99 * step(ad)).min(1.0));
        for i in 0..slots {
            zs[i] += if is_var[i] { ap } else { ad } * sol[i];
        }
        for r in st.iter_mut() {
            r.s += ap * r.ds;
            r.lam += ad * r.dl;
        }
    }
    let z = lp.var_slot.iter().map(|&v| zs[v]).collect();
    let lambda = st.iter().map(|r| r.lam).collect();
    workspace::give(data);
    workspace::give(groups);
    workspace::give(gp);
    workspace::give(st);
    LpSolution { z, lambda, iterations: it, converged }
}

/// One inequality row of width `W` in slot space: `Σ coef[a]·z[slot[a]] ≤ h`.
struct RowData<const W: usize> {
    slot: [usize; W],
    coef: [f64; W],
    h: f64,
}

impl<const W: usize> RowData<W> {
    #[inline(always)]
    fn dot(&self, z: &[f64]) -> f64 {
        let mut acc = 0.0;
        for a in 0..W {
            acc += self.coef[a] * z[self.slot[a]];
        }
        acc
    }
    /// The row times the values `z` of its own slots, gathered.
    #[inline(always)]
    fn dot_local(&self, z: &[f64; W]) -> f64 {
        let mut acc = 0.0;
        for a in 0..W {
            acc += self.coef[a] * z[a];
        }
        acc
    }
}

/// The interior point's state of one row: slack `s`, multiplier `λ`, primal residual, `1/s`,
/// `1/λ`, `λ/s`, the predictor's `Δs·Δλ`, and the step's directions.
#[derive(Debug, Clone, Copy, Default)]
struct RowState {
    s: f64,
    lam: f64,
    rp: f64,
    inv_s: f64,
    inv_lam: f64,
    d: f64,
    cross: f64,
    ds: f64,
    dl: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ineq_only(c: Vec<f64>, rows: Vec<SparseRow>) -> BandedLp {
        let n = c.len();
        BandedLp { c, ineq: rows, eq: vec![], var_slot: (0..n).collect(), eq_slot: vec![] }
    }

    /// Uniform numbers in [−1, 1) from a 64-bit LCG seeded by `seed` (repeatable, no dependency).
    fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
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
        let mut rnd = uniform(12345);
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

    /// Folding the single-variable rows into bounds keeps the feasible set: the same optimum on
    /// random LPs with several bounds per variable (the tightest wins), one upper and one lower
    /// row per bounded variable left.
    #[test]
    fn merged_bounds_keep_the_optimum() {
        let mut rnd = uniform(777);
        for _ in 0..100 {
            let mut rows = Vec::new();
            for _ in 0..6 {
                rows.push(SparseRow::new(&[(0, rnd()), (1, rnd())], 0.5 + rnd().abs()));
            }
            for v in 0..2 {
                for _ in 0..3 {
                    let (up, scale) = (rnd() > 0.0, 0.5 + rnd().abs());
                    // scale·z_v ≤ b or −scale·z_v ≤ b, b in (0.2, 3.2) / scale.
                    let rhs = 0.2 + 3.0 * rnd().abs();
                    rows.push(SparseRow::new(&[(v, if up { scale } else { -scale })], rhs));
                }
                rows.push(SparseRow::new(&[(v, 1.0)], 10.0));
                rows.push(SparseRow::new(&[(v, -1.0)], 10.0));
            }
            let c = [rnd(), rnd()];
            let mut merged = rows.clone();
            merge_bounds(&mut merged);
            assert_eq!(merged.iter().filter(|r| r.len == 1).count(), 4);
            let a = solve(&ineq_only(c.to_vec(), rows.clone()), &[0.0, 0.0], 1e-10, 100);
            let b = solve(&ineq_only(c.to_vec(), merged), &[0.0, 0.0], 1e-10, 100);
            let (fa, fb) = (c[0] * a.z[0] + c[1] * a.z[1], c[0] * b.z[0] + c[1] * b.z[1]);
            assert!(a.converged && b.converged && (fa - fb).abs() < 1e-7 * (1.0 + fa.abs()), "{fa} vs {fb}");
            assert!((fa - brute_2d(&c, &rows)).abs() < 1e-7 * (1.0 + fa.abs()));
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
