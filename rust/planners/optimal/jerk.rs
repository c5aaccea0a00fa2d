//! The jerk-limited stage: sequential linear programming over `x_i = ṡ²(s_i)` and `u_i = s̈(s_i)`
//! at the grid nodes.
//!
//! Between two interior nodes `x` is quadratic in `s` and `u = x'/2` linear:
//! `x_{i+1} − x_i = Δ_i (u_i + u_{i+1})`, so the acceleration is continuous and `u' = du/ds` is
//! constant over each stage, `(u_{i+1} − u_i)/Δ_i`. The first and the last stage leave and reach
//! rest with zero acceleration as `s ∝ t³` (a constant-jerk arc), which ties `u_1 = 2x_1/(3s_1)`
//! and `u_{N−1} = −2x_{N−1}/(3(L − s_{N−1}))` and gives `s⃛ = 2x^{3/2}/(9d²)` there.
//!
//! The jerk rows `lo ≤ √x · g(x, u) ≤ hi` (`g = c_du·u' + c_u·u + c_x·x`, linear) are applied at both
//! ends of every stage. `√x` is the one non-linear factor; for `g > 0` the row reads
//! `g ≤ j/√x`, and `j/√x` is convex, so its tangent at the previous iterate `x̂`,
//! `j/√x̂ · (3 − x/x̂)/2`, lies below it everywhere: every LP solution satisfies the true jerk rows,
//! the previous iterate is feasible for the next LP, and the objective never decreases from one
//! round to the next (2-4 rounds in practice).
//!
//! Each LP is banded (rows and stage equations couple neighbouring nodes only) and solved by the
//! interior point of [`super::lp`] in O(N) per iteration. Every LP solution is feasible, so the
//! rounds keep the shortest duration found and stop when it no longer improves.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

use super::constraints::{JerkRow, Row};
use super::lp::{merge_bounds, solve, BandedLp, SparseRow};

/// Relative trust region of the rounds that minimise the linearised duration.
const TRUST: f64 = 0.25;

/// The result of the jerk stage.
#[derive(Debug, Clone, PartialEq)]
pub struct JerkSolution {
    /// `ṡ²` at the nodes (`x_0 = x_N = 0`).
    pub x: Vec<f64>,
    /// `s̈` at the nodes (`u_0 = u_N = 0`).
    pub u: Vec<f64>,
    /// SLP rounds run.
    pub rounds: usize,
    /// Interior-point iterations over all rounds.
    pub lp_iterations: usize,
    /// True when at least one round gave a feasible LP point (else `x` is the last
    /// linearisation point and `u` zero: not a consistent profile).
    pub feasible: bool,
}

/// The grid and the rows of the jerk stage: `rows[i]` are node `i`'s `(x, u)` rows; `right[i]`
/// and `left[i]` its jerk rows on the stage after and before it (they differ at a segment joint,
/// where θ''' jumps).
#[derive(Debug, Clone, Copy)]
pub struct JerkProblem<'a> {
    pub s: &'a [f64],
    pub rows: &'a [Vec<Row>],
    pub right: &'a [Vec<JerkRow>],
    pub left: &'a [Vec<JerkRow>],
}

/// Runs the SLP from the linearisation point `x0`; every round minimises the linearised duration.
/// `from_seed`: `x0` is the TOPP-RA-based envelope (the first round has no trust region: the seed
/// is no feasible profile to stay near), else a previous solution.
pub fn jerk_limited(problem: &JerkProblem<'_>, x0: &[f64], from_seed: bool, max_rounds: usize, tol: f64) -> JerkSolution {
    let JerkProblem { s, rows, right, left } = *problem;
    // The end arcs (s ∝ t³) take 3Δ/ṡ where a constant-acceleration stage takes 2Δ/ṡ
    // ([`super::profile::TimingLaw::hermite`]): the duration and its gradient weigh them 3/2.
    let end_w = 1.5;
    let n = s.len() - 1;
    assert!(n >= 3, "the jerk stage needs at least 4 nodes");
    // Variables: x_i = 2(i−1), u_i = 2(i−1)+1 for i = 1 … N−1. Slots: [y_{i−1}, x_i, u_i] per node,
    // then the end equation; y_{i−1} is the equation of stage i−1.
    let nv = 2 * (n - 1);
    let xv = |i: usize| 2 * (i - 1);
    let uv = |i: usize| 2 * (i - 1) + 1;
    let mut var_slot: Vec<usize> = (0..nv).map(|v| 3 * (v / 2) + 1 + v % 2).collect();
    let mut eq_slot: Vec<usize> = (0..n).map(|k| 3 * k).collect();
    let (d_start, d_end) = (s[1] - s[0], s[n] - s[n - 1]);
    let mut eq = Vec::with_capacity(n);
    // Stage 0: u_1 = 2x_1/(3 s_1).
    eq.push(SparseRow::new(&[(uv(1), 1.0), (xv(1), -2.0 / (3.0 * d_start))], 0.0));
    for i in 1..n - 1 {
        let d = s[i + 1] - s[i];
        // x_{i+1} − x_i − Δ(u_i + u_{i+1}) = 0, scaled by 1/Δ.
        eq.push(SparseRow::new(&[(xv(i + 1), 1.0 / d), (xv(i), -1.0 / d), (uv(i), -1.0), (uv(i + 1), -1.0)], 0.0));
    }
    // Stage N−1: u_{N−1} = −2x_{N−1}/(3(L − s_{N−1})).
    eq.push(SparseRow::new(&[(uv(n - 1), 1.0), (xv(n - 1), 2.0 / (3.0 * d_end))], 0.0));
    // Every round minimises the first-order change of T = Σ 2Δ/(√x_i + √x_{i+1}) at the current
    // iterate, which weighs the slow places by x^{-3/2} and keeps the LP from trading a near-stop
    // at one node for speed elsewhere.
    let gradient = |x: &[f64], floor: f64| {
        let mut c = vec![0.0; nv];
        for i in 1..n {
            let xi = x[i].max(floor);
            let mut g = 0.0;
            for (a, b) in [(i - 1, i), (i, i + 1)] {
                let v = x[a].max(0.0).sqrt() + x[b].max(0.0).sqrt();
                let w = if a == 0 || b == n { end_w } else { 1.0 };
                g += w * (s[b] - s[a]) / (v * v).max(floor);
            }
            c[xv(i)] = -g / xi.sqrt();
        }
        // Clamp the dynamic range of the weights (100× the median): near the ends of the path
        // x → 0 and the raw gradient would leave the LP badly scaled.
        let mut mags: Vec<f64> = c.iter().filter(|v| **v != 0.0).map(|v| -v).collect();
        if !mags.is_empty() {
            let mid = mags.len() / 2;
            let median = *mags.select_nth_unstable_by(mid, f64::total_cmp).1;
            for v in c.iter_mut() {
                *v = v.max(-100.0 * median);
            }
        }
        c
    };
    let xscale = x0.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-12);
    let mut x = x0.to_vec();
    let mut u = vec![0.0; n + 1];
    let mut z = vec![0.0; nv];
    for i in 1..n {
        z[xv(i)] = 0.5 * x0[i];
    }
    let mut best = f64::INFINITY;
    let (mut rounds, mut lp_iterations) = (0, 0);
    let (mut accepted, mut retries) = (0, 0);
    // The rows of a round: kept for the next round ([`super::workspace`]).
    let mut ineq: Vec<SparseRow> = super::workspace::take();
    ineq.reserve(n * 24);
    // A normalised row (largest coefficient 1) whose right-hand side exceeds this cannot bind for
    // any plausible x, u (e.g. the velocity row of a joint with θ' ≈ 1e-16 on a plane of symmetry);
    // left in, its slack of 1e30 would ruin the interior point's scaling.
    let slack = 1e12 * (1.0 + xscale);
    while rounds < max_rounds {
        ineq.clear();
        let mut push = |entries: &[(usize, f64)], rhs: f64| {
            if let Some(r) = SparseRow::new(entries, rhs).normalised().filter(|r| r.rhs < slack) {
                ineq.push(r);
            }
        };
        for i in 1..n {
            push(&[(xv(i), -1.0)], 0.0);
            for r in &rows[i] {
                if r.hi.is_finite() {
                    push(&[(uv(i), r.a), (xv(i), r.b)], r.hi);
                }
                if r.lo.is_finite() {
                    push(&[(uv(i), -r.a), (xv(i), -r.b)], -r.lo);
                }
            }
        }
        // A jerk row lo ≤ √x_k · (Σ coef·var) ≤ hi, each side linearised at x̂_k: for g > 0 the row
        // reads g ≤ hi/√x, whose tangent hi/√x̂·(3 − x/x̂)/2 lies below it; the same for −g and −lo.
        let mut jerk = |k: usize, g: &[(usize, f64)], lo: f64, hi: f64| {
            let xh = x[k].max(1e-9 * xscale);
            for (sign, j) in [(1.0, hi), (-1.0, -lo)] {
                let slope = j * 0.5 / (xh * xh.sqrt());
                let level = j * 1.5 / xh.sqrt();
                let mut e: Vec<(usize, f64)> = g.iter().map(|&(v, c)| (v, sign * c)).collect();
                match e.iter_mut().find(|(v, _)| *v == xv(k)) {
                    Some(entry) => entry.1 += slope,
                    None => e.push((xv(k), slope)),
                }
                if let Some(r) = SparseRow::new(&e, level).normalised().filter(|r| r.rhs < slack) {
                    ineq.push(r);
                }
            }
        };
        // Interior stages: u' = (u_{i+1} − u_i)/Δ at both ends.
        for i in 1..n - 1 {
            let d = s[i + 1] - s[i];
            for r in &right[i] {
                jerk(i, &[(uv(i + 1), r.c_du / d), (uv(i), -r.c_du / d + r.c_u), (xv(i), r.c_x)], r.lo, r.hi);
            }
            for r in &left[i + 1] {
                jerk(i + 1, &[(uv(i + 1), r.c_du / d + r.c_u), (uv(i), -r.c_du / d), (xv(i + 1), r.c_x)], r.lo, r.hi);
            }
        }
        // The end stages: s⃛ = 2x^{3/2}/(9d²) = √x · (2/(9d²))·x, and ṡ = 0 at the path ends.
        for (node, d) in [(1, d_start), (n - 1, d_end)] {
            let k = 2.0 / (9.0 * d * d);
            let inner = if node == 1 { &left[1] } else { &right[n - 1] };
            for r in inner {
                jerk(node, &[(xv(node), r.c_du * k + r.c_x), (uv(node), r.c_u)], r.lo, r.hi);
            }
            let outer = if node == 1 { &right[0] } else { &left[n] };
            for r in outer {
                jerk(node, &[(xv(node), r.c_du * k)], r.lo, r.hi);
            }
        }
        let c = gradient(&x, 1e-6 * xscale);
        if rounds > 0 || !from_seed {
            // A trust region about the iterate (which is feasible for this LP): the linearised
            // duration is only good nearby.
            for i in 1..n {
                // Upper side only: the objective pushes every x up, and x = 0 stays feasible
                // (a re-solve after tightening may need x below the previous iterate).
                ineq.push(SparseRow::new(&[(xv(i), 1.0)], x[i] * (1.0 + TRUST) + 1e-9 * xscale));
            }
        }
        merge_bounds(&mut ineq);
        // The rows move into the LP and back (no copy per round).
        let lp = BandedLp {
            c,
            ineq: std::mem::take(&mut ineq),
            eq: std::mem::take(&mut eq),
            var_slot: std::mem::take(&mut var_slot),
            eq_slot: std::mem::take(&mut eq_slot),
        };
        // A round from a feasible iterate converges in ~20 interior-point iterations; one that
        // takes many more is badly conditioned and its point not worth the time.
        let sol = solve(&lp, &z, tol, if rounds == 0 && from_seed { 200 } else { 80 });
        (ineq, eq, var_slot, eq_slot) = (lp.ineq, lp.eq, lp.var_slot, lp.eq_slot);
        rounds += 1;
        lp_iterations += sol.iterations;
        // Accept only a feasible point: every row within 1e-4 of its own scale, nothing NaN. (A
        // converged LP is within ~1e-8 of the largest right-hand side, which leaves single rows
        // at a few 1e-6 of their own: rejecting those made the re-solves restart from a quarter
        // of the speed² and end on profiles 3× too slow. The dense verification and the exact
        // fit catch what such a point exceeds.)
        let rel = |r: &SparseRow, v: f64| v / (1.0 + r.rhs.abs());
        let violation = ineq
            .iter()
            .map(|r| rel(r, r.violation(&sol.z)))
            .chain(eq.iter().map(|r| rel(r, r.violation(&sol.z)).abs()))
            .fold(0.0f64, |a, v| if v.is_nan() || a.is_nan() { f64::NAN } else { a.max(v) });
        if !(violation <= 1e-4) {
            if accepted == 0 && retries < 3 {
                // No feasible iterate yet: linearise lower (the tangents at a lower point are
                // looser at low speed) and start again.
                retries += 1;
                rounds -= 1;
                if retries == 1 {
                    // First the same LP from the feasible start z = 0.
                    z.iter_mut().for_each(|v| *v = 0.0);
                } else {
                    for v in x.iter_mut() {
                        *v *= 0.25;
                    }
                }
                continue;
            }
            break;
        }
        accepted += 1;
        let tnew: f64 = {
            let mut xx = x.clone();
            for i in 1..n {
                xx[i] = sol.z[xv(i)].max(0.0);
            }
            let st = super::reachability::stage_times(s, &xx);
            st.iter().sum::<f64>() + (end_w - 1.0) * (st[0] + st[n - 1])
        };
        if !(tnew < best * (1.0 - 5e-4)) && rounds > 1 {
            break;
        }
        best = tnew;
        for i in 1..n {
            x[i] = sol.z[xv(i)].max(0.0);
            u[i] = sol.z[uv(i)];
        }
        z = sol.z;
    }
    super::workspace::give(ineq);
    x[0] = 0.0;
    x[n] = 0.0;
    u[0] = 0.0;
    u[n] = 0.0;
    JerkSolution { x, u, rounds, lp_iterations, feasible: accepted > 0 }
}
