//! The jerk-limited stage: sequential linear programming over `x_i = ṡ²(s_i)` and `u_i = s̈(s_i)`
//! at the grid nodes, and the curvature `q_i = u''·Δ_i²` of `u` over each interior stage.
//!
//! Over an interior stage `x` is the cubic Hermite interpolant of `x_i, x_{i+1}` with the slopes
//! `x' = 2u` at both ends ([`super::profile::stage_x`]), which ties
//! `x_{i+1} − x_i = Δ_i (u_i + u_{i+1}) − Δ_i q_i/6`: the acceleration `u = x'/2` is continuous
//! and quadratic in `s`, and `u' = x''/2` linear, with its own value at each end of each stage,
//! `(u_{i+1} − u_i)/Δ_i ∓ q_i/(2Δ_i)`. Where a joint's jerk follows its limit while θ', θ'' and θ'''
//! change along the path, the profile follows it to the second order in `Δ`; a profile with `u`
//! linear over each stage (one `u'` per stage, held at the limit at the stage's tighter end) lags
//! it to the first order: on the paper's Case 1 at 2000 rad/s³ and 300 nodes, +1.5 % against the
//! best known motion, +0.2 % this way (BENCHMARKS.md). The first and the last stage leave and
//! reach rest with zero acceleration as `s ∝ t³` (a constant-jerk arc), which ties
//! `u_1 = 2x_1/(3s_1)` and `u_{N−1} = −2x_{N−1}/(3(L − s_{N−1}))` and gives `s⃛ = 2x^{3/2}/(9d²)`
//! there; the stage next to each keeps `u` linear (`q = 0`, see [`jerk_limited`]).
//!
//! The jerk rows `lo ≤ √x · g(x, u) ≤ hi` (`g = c_du·u' + c_u·u + c_x·x`, linear) are applied at
//! both ends and halfway along every stage, where the `(x, u)` rows of the limits of order 1 and 2
//! hold too (the curvature of `u` would otherwise buy speed between the nodes). `√x` is the one
//! non-linear factor; for `g > 0` the row reads `g ≤ j/√x`, and `j/√x` is convex, so its tangent
//! at the previous iterate `x̂`, `j/√x̂ · (3 − x/x̂)/2`, lies below it everywhere: every LP
//! solution satisfies the true jerk rows, the previous iterate is feasible for the next LP, and
//! the objective never decreases from one round to the next (2-4 rounds in practice).
//!
//! Each LP is banded (rows and stage equations couple neighbouring nodes only) and solved by the
//! interior point of [`super::lp`] in O(N) per iteration. Every LP solution is feasible, so the
//! rounds keep the shortest duration found and stop when it no longer improves.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

use super::constraints::{JerkRow, Row};
use super::lp::{merge_bounds, solve, BandedLp, SparseRow};
use super::profile::profile_stage_time;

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
/// where θ''' jumps); `mid_rows[i]` and `mid_jerk[i]` the rows halfway along stage `i` (read on
/// the interior stages).
#[derive(Debug, Clone, Copy)]
pub struct JerkProblem<'a> {
    pub s: &'a [f64],
    pub rows: &'a [Vec<Row>],
    pub right: &'a [Vec<JerkRow>],
    pub left: &'a [Vec<JerkRow>],
    pub mid_rows: &'a [Vec<Row>],
    pub mid_jerk: &'a [Vec<JerkRow>],
    /// Also hold `x ≥ 0` at each interior stage's quarter points: where every row is loose (a
    /// speed held far below what the acceleration and jerk limits allow), `u` and `q` are free
    /// within wide bounds, the interior point ends inside that face, and the cubic `x` between
    /// the nodes can dip to zero away from the halfway row (the profile then stops there).
    pub positive: bool,
}

/// The profile of an interior stage of length `d` as coefficients on `(x_i, u_i, x_{i+1},
/// u_{i+1}, q_i)`, with `q_i = u''·Δ²` (module docs): `x`, `u` and `u'` halfway, and `u'` at the
/// start and at the end.
struct Stage {
    x_mid: [f64; 5],
    u_mid: [f64; 5],
    du_mid: [f64; 5],
    du_start: [f64; 5],
    du_end: [f64; 5],
}

impl Stage {
    /// `x` at the share `f` of a stage of length `d`: `x_i + 2Δ(f − f²/2)·u_i + Δf²·u_{i+1} −
    /// Δ(f²/2 − f³/3)·q_i` (the stage's `u` is linear plus `−(q/2)·f(1 − f)`).
    fn x_at(d: f64, f: f64) -> [f64; 5] {
        [1.0, 2.0 * d * (f - 0.5 * f * f), 0.0, d * f * f, -d * (0.5 * f * f - f * f * f / 3.0)]
    }

    fn new(d: f64) -> Self {
        Stage {
            x_mid: [1.0, 0.75 * d, 0.0, 0.25 * d, -d / 12.0],
            u_mid: [0.0, 0.5, 0.0, 0.5, -0.125],
            du_mid: [0.0, -1.0 / d, 0.0, 1.0 / d, 0.0],
            du_start: [0.0, -1.0 / d, 0.0, 1.0 / d, -0.5 / d],
            du_end: [0.0, -1.0 / d, 0.0, 1.0 / d, 0.5 / d],
        }
    }
}

/// `sign·g + slope·xmap` as one sparse row (at most 6 variables; entries on the same variable
/// summed).
fn merged(g: &[(usize, f64)], sign: f64, xmap: &[(usize, f64)], slope: f64) -> ([(usize, f64); 6], usize) {
    let mut e = [(0, 0.0); 6];
    let mut len = 0;
    for (v, c) in g.iter().map(|&(v, c)| (v, sign * c)).chain(xmap.iter().map(|&(v, c)| (v, slope * c))) {
        match e[..len].iter_mut().find(|(w, _)| *w == v) {
            Some(entry) => entry.1 += c,
            None if len < 6 => {
                e[len] = (v, c);
                len += 1;
            }
            None => debug_assert!(false, "a jerk row on more than 6 variables"),
        }
    }
    (e, len)
}

/// The profile's duration ([`profile_stage_time`] over the stages, as the law takes them).
pub fn duration(s: &[f64], x: &[f64], u: &[f64]) -> f64 {
    (0..s.len() - 1).map(|i| profile_stage_time(s, x, u, i)).sum()
}

/// Runs the SLP from the linearisation point `(x0, u0)` (as in [`JerkSolution`]); every round
/// minimises the linearised duration. `from_seed`: `x0` is the TOPP-RA-based envelope (`u0` is
/// not read; the first round has no trust region: the seed is no feasible profile to stay near),
/// else a previous solution.
pub fn jerk_limited(problem: &JerkProblem<'_>, x0: &[f64], u0: &[f64], from_seed: bool, max_rounds: usize, tol: f64) -> JerkSolution {
    let JerkProblem { s, rows, right, left, mid_rows, mid_jerk, positive } = *problem;
    let n = s.len() - 1;
    assert!(n >= 3, "the jerk stage needs at least 4 nodes");
    // Variables: x_i = 3(i−1), u_i = 3(i−1)+1 for i = 1 … N−1, and the curvature of u over each
    // interior stage, q_i = u''·Δ² = 3(i−1)+2 for i = 1 … N−2: the cubic Hermite x of the module
    // docs has x_{i+1} − x_i = Δ(u_i + u_{i+1}) − Δq_i/6. (Substituting q out leaves rows on
    // (x_{i+1} − x_i)/Δ², which the interior point solves far less reliably on short stages.)
    let nv = 3 * (n - 1) - 1;
    let xv = |i: usize| 3 * (i - 1);
    let uv = |i: usize| 3 * (i - 1) + 1;
    let qv = |i: usize| 3 * (i - 1) + 2;
    let (d_start, d_end) = (s[1] - s[0], s[n] - s[n - 1]);
    // The two stages next to the end arcs keep u linear (q = 0, a constant u'): the speed falls
    // there by a large factor towards rest, and s⃛ = u'·ṡ with u' linear would peak inside the
    // stage, between its rows; with u' constant it is monotone and holds at the stage's ends.
    let straight = |k: usize| k == 1 || k == n - 2;
    // The equation of stage k: u_1 = 2x_1/(3 s_1) and u_{N−1} = −2x_{N−1}/(3(L − s_{N−1})) on
    // the end arcs, x_{k+1} − x_k − Δ(u_k + u_{k+1}) + Δq_k/6 = 0 (scaled by 1/Δ) on the others.
    let stage_eq = |k: usize| {
        if k == 0 {
            SparseRow::new(&[(uv(1), 1.0), (xv(1), -2.0 / (3.0 * d_start))], 0.0)
        } else if k == n - 1 {
            SparseRow::new(&[(uv(n - 1), 1.0), (xv(n - 1), 2.0 / (3.0 * d_end))], 0.0)
        } else {
            let d = s[k + 1] - s[k];
            SparseRow::new(&[(xv(k + 1), 1.0 / d), (xv(k), -1.0 / d), (uv(k), -1.0), (uv(k + 1), -1.0), (qv(k), 1.0 / 6.0)], 0.0)
        }
    };
    // Slots, in order: per node i, [y_{i−1}, x_i, u_i, q_i (and q_i = 0 on a straight stage)],
    // then the end arc's equation; y_{i−1} is the equation of stage i−1.
    let (mut var_slot, mut eq_slot, mut eq) = (vec![0; nv], Vec::with_capacity(n + 2), Vec::with_capacity(n + 2));
    let mut slot = 0;
    for i in 1..n {
        eq.push(stage_eq(i - 1));
        eq_slot.push(slot);
        var_slot[xv(i)] = slot + 1;
        var_slot[uv(i)] = slot + 2;
        slot += 3;
        if i + 1 < n {
            var_slot[qv(i)] = slot;
            slot += 1;
            if straight(i) {
                eq.push(SparseRow::new(&[(qv(i), 1.0)], 0.0));
                eq_slot.push(slot);
                slot += 1;
            }
        }
    }
    eq.push(stage_eq(n - 1));
    eq_slot.push(slot);
    let stages: Vec<Stage> = (0..n).map(|i| Stage::new(s[i + 1] - s[i])).collect();
    // The variables of interior stage i, in the order of [`Stage`]'s coefficients.
    let vars = |i: usize| [xv(i), uv(i), xv(i + 1), uv(i + 1), qv(i)];
    let on = |c: &[f64; 5], i: usize| -> [(usize, f64); 5] {
        let v = vars(i);
        std::array::from_fn(|k| (v[k], c[k]))
    };
    let at = |c: &[f64; 5], z: &[f64], i: usize| vars(i).iter().zip(c).map(|(&v, &k)| k * z[v]).sum::<f64>();
    // Every round minimises the first-order change of the duration at the current iterate,
    // Simpson's rule on the interior stages, Δ/6·(x_i^{-1/2} + 4x_m^{-1/2} + x_{i+1}^{-1/2}) with
    // x_m halfway, and 3Δ/√x on the end arcs. It weighs the slow places by x^{-3/2}, which keeps
    // the LP from trading a near-stop at one node for speed elsewhere, and it sees x between the
    // nodes, which the slopes could otherwise lower for speed at them.
    let gradient = |z: &[f64], xm: &[f64], floor: f64| {
        // (weight, variable, coefficient) of each term's x, the weight ½·w·x^{-3/2}.
        let mut terms: Vec<(f64, usize, f64)> = Vec::with_capacity(6 * n);
        let mut term = |w: f64, xval: f64, entries: &[(usize, f64)]| {
            let f = 0.5 * w / xval.max(floor).powf(1.5);
            terms.extend(entries.iter().map(|&(v, c)| (f, v, c)));
        };
        term(3.0 * d_start, z[xv(1)], &[(xv(1), 1.0)]);
        term(3.0 * d_end, z[xv(n - 1)], &[(xv(n - 1), 1.0)]);
        for i in 1..n - 1 {
            let d = s[i + 1] - s[i];
            term(d / 6.0, z[xv(i)], &[(xv(i), 1.0)]);
            term(d / 6.0, z[xv(i + 1)], &[(xv(i + 1), 1.0)]);
            term(4.0 * d / 6.0, xm[i], &on(&stages[i].x_mid, i));
        }
        // Clamp the dynamic range of the weights (100× the median): near the ends of the path
        // x → 0 and the raw gradient would leave the LP badly scaled.
        let mut mags: Vec<f64> = terms.iter().map(|t| t.0).collect();
        let mid = mags.len() / 2;
        let cap = 100.0 * *mags.select_nth_unstable_by(mid, f64::total_cmp).1;
        let mut c = vec![0.0; nv];
        for (f, v, k) in terms {
            c[v] -= f.min(cap) * k;
        }
        c
    };
    let xscale = x0.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-12);
    let mut x = x0.to_vec();
    let mut u = if from_seed { vec![0.0; n + 1] } else { u0.to_vec() };
    let mut z = vec![0.0; nv];
    for i in 1..n {
        z[xv(i)] = 0.5 * x0[i];
    }
    // The linearisation point as LP variables (the halfway x of a seed is its nodes' mean).
    let mut zh = vec![0.0; nv];
    for i in 1..n {
        zh[xv(i)] = x[i];
        zh[uv(i)] = u[i];
        if i + 1 < n && !from_seed {
            // The curvature the stage equation gives the previous solution's x and u.
            let d = s[i + 1] - s[i];
            zh[qv(i)] = 6.0 * (u[i] + u[i + 1]) - 6.0 * (x[i + 1] - x[i]) / d;
        }
    }
    let mut seeded = from_seed;
    let mut best = f64::INFINITY;
    let (mut rounds, mut lp_iterations) = (0, 0);
    let (mut accepted, mut retries) = (0, 0);
    // The rows of a round: kept for the next round ([`super::workspace`]).
    let mut ineq: Vec<SparseRow> = super::workspace::take();
    ineq.reserve(n * 40);
    // A normalised row (largest coefficient 1) whose right-hand side exceeds this cannot bind for
    // any plausible x, u (e.g. the velocity row of a joint with θ' ≈ 1e-16 on a plane of symmetry);
    // left in, its slack of 1e30 would ruin the interior point's scaling.
    let slack = 1e12 * (1.0 + xscale);
    let mut xm = vec![0.0; n];
    while rounds < max_rounds {
        ineq.clear();
        // x halfway along each interior stage at the linearisation point.
        for i in 1..n - 1 {
            xm[i] = if seeded { 0.5 * (zh[xv(i)] + zh[xv(i + 1)]) } else { at(&stages[i].x_mid, &zh, i) };
        }
        let push = |ineq: &mut Vec<SparseRow>, entries: &[(usize, f64)], rhs: f64| {
            if let Some(r) = SparseRow::new(entries, rhs).normalised().filter(|r| r.rhs < slack) {
                ineq.push(r);
            }
        };
        // A jerk row lo ≤ √x · (Σ coef·var) ≤ hi with x = Σ xc·var, each side linearised at x̂: for
        // g > 0 the row reads g ≤ hi/√x, whose tangent hi/√x̂·(3 − x/x̂)/2 lies below it; the same
        // for −g and −lo.
        let jerk = |ineq: &mut Vec<SparseRow>, xh: f64, xmap: &[(usize, f64)], g: &[(usize, f64)], lo: f64, hi: f64| {
            let xh = xh.max(1e-9 * xscale);
            for (sign, j) in [(1.0, hi), (-1.0, -lo)] {
                let slope = j * 0.5 / (xh * xh.sqrt());
                let level = j * 1.5 / xh.sqrt();
                let (e, len) = merged(g, sign, xmap, slope);
                push(ineq, &e[..len], level);
            }
        };
        // g = c_du·u' + c_u·u + c_x·x on a stage's variables, from the coefficients of u', u, x.
        let g_on = |r: &JerkRow, du: &[f64; 5], u: &[f64; 5], x: &[f64; 5], i: usize| {
            on(&std::array::from_fn(|k| r.c_du * du[k] + r.c_u * u[k] + r.c_x * x[k]), i)
        };
        for i in 1..n {
            push(&mut ineq, &[(xv(i), -1.0)], 0.0);
            for r in &rows[i] {
                if r.hi.is_finite() {
                    push(&mut ineq, &[(uv(i), r.a), (xv(i), r.b)], r.hi);
                }
                if r.lo.is_finite() {
                    push(&mut ineq, &[(uv(i), -r.a), (xv(i), -r.b)], -r.lo);
                }
            }
        }
        const AT_START: ([f64; 5], [f64; 5]) = ([0.0, 1.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0]);
        const AT_END: ([f64; 5], [f64; 5]) = ([0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 1.0, 0.0, 0.0]);
        for i in 1..n - 1 {
            let st = &stages[i];
            // The stage's start.
            for r in &right[i] {
                jerk(&mut ineq, zh[xv(i)], &[(xv(i), 1.0)], &g_on(r, &st.du_start, &AT_START.0, &AT_START.1, i), r.lo, r.hi);
            }
            // Halfway: the rows on x_m alone (speed limits) fold into one upper bound, with
            // x_m ≥ 0; then the other (x, u) rows on x_m, u_m and the jerk rows.
            let xmap = on(&st.x_mid, i);
            let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
            for r in mid_rows[i].iter().filter(|r| r.a == 0.0 && r.b != 0.0) {
                let (l, h) = if r.b > 0.0 { (r.lo / r.b, r.hi / r.b) } else { (r.hi / r.b, r.lo / r.b) };
                (lo, hi) = (lo.max(l), hi.min(h));
            }
            push(&mut ineq, &xmap.map(|(v, c)| (v, -c)), -lo);
            if hi.is_finite() {
                push(&mut ineq, &xmap, hi);
            }
            if positive {
                for f in [0.25, 0.75] {
                    push(&mut ineq, &on(&Stage::x_at(s[i + 1] - s[i], f).map(|v| -v), i), 0.0);
                }
            }
            for r in mid_rows[i].iter().filter(|r| r.a != 0.0) {
                let e = on(&std::array::from_fn(|k| r.a * st.u_mid[k] + r.b * st.x_mid[k]), i);
                if r.hi.is_finite() {
                    push(&mut ineq, &e, r.hi);
                }
                if r.lo.is_finite() {
                    push(&mut ineq, &e.map(|(v, c)| (v, -c)), -r.lo);
                }
            }
            for r in &mid_jerk[i] {
                jerk(&mut ineq, xm[i], &xmap, &g_on(r, &st.du_mid, &st.u_mid, &st.x_mid, i), r.lo, r.hi);
            }
            // The stage's end (its start's rows and the halfway ones share their variables: one
            // group of the LP's rows).
            for r in &left[i + 1] {
                jerk(&mut ineq, zh[xv(i + 1)], &[(xv(i + 1), 1.0)], &g_on(r, &st.du_end, &AT_END.0, &AT_END.1, i), r.lo, r.hi);
            }
        }
        // The end stages: s⃛ = 2x^{3/2}/(9d²) = √x · (2/(9d²))·x, and ṡ = 0 at the path ends.
        for (node, d) in [(1, d_start), (n - 1, d_end)] {
            let k = 2.0 / (9.0 * d * d);
            let inner = if node == 1 { &left[1] } else { &right[n - 1] };
            for r in inner {
                jerk(&mut ineq, zh[xv(node)], &[(xv(node), 1.0)], &[(xv(node), r.c_du * k + r.c_x), (uv(node), r.c_u)], r.lo, r.hi);
            }
            let outer = if node == 1 { &right[0] } else { &left[n] };
            for r in outer {
                jerk(&mut ineq, zh[xv(node)], &[(xv(node), 1.0)], &[(xv(node), r.c_du * k)], r.lo, r.hi);
            }
        }
        let c = gradient(&zh, &xm, 1e-6 * xscale);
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
                    for i in 1..n {
                        zh[xv(i)] *= 0.25;
                    }
                }
                continue;
            }
            break;
        }
        accepted += 1;
        let (mut xx, mut uu) = (x.clone(), u.clone());
        for i in 1..n {
            xx[i] = sol.z[xv(i)].max(0.0);
            uu[i] = sol.z[uv(i)];
        }
        let tnew = duration(s, &xx, &uu);
        if !(tnew < best * (1.0 - 5e-4)) && rounds > 1 {
            break;
        }
        best = tnew;
        (x, u) = (xx, uu);
        z = sol.z;
        zh.copy_from_slice(&z);
        seeded = false;
    }
    super::workspace::give(ineq);
    x[0] = 0.0;
    x[n] = 0.0;
    u[0] = 0.0;
    u[n] = 0.0;
    JerkSolution { x, u, rounds, lp_iterations, feasible: accepted > 0 }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::optimal::profile::stage_x;
    use crate::planners::optimal::{plan_time_optimal, OptimalOptions};
    use crate::{DeltaRobot, JointLimits, Limits, PickPlace};

    /// The LP's coefficient maps of a stage (x, u, u' halfway, u' at both ends, on
    /// `(x_i, u_i, x_{i+1}, u_{i+1}, q_i)` with `q_i` from the stage equation) against central
    /// differences of the cubic Hermite profile itself (`u = x'/2`, `u' = x''/2`), on random
    /// stages; and `q_i/Δ²` is its `u''`.
    #[test]
    fn the_stage_rows_read_the_cubic_profile() {
        let mut seed = 3u64;
        let mut r = || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..100 {
            let d = 1e-4 + 3e-3 * r();
            let (x, u) = ([0.5 + 4.0 * r(), 0.5 + 4.0 * r()], [40.0 * r() - 20.0, 40.0 * r() - 20.0]);
            let q = 6.0 * (u[0] + u[1]) - 6.0 * (x[1] - x[0]) / d;
            let z = [x[0], u[0], x[1], u[1], q];
            let dot = |c: &[f64; 5]| c.iter().zip(&z).map(|(a, b)| a * b).sum::<f64>();
            let f = |sig: f64| stage_x(d, x, u, sig);
            let e = 0.01 * d;
            // x' and x'' by central differences with one Richardson step (exact for a cubic).
            let d1 = |at: f64| {
                let g = |e: f64| (f(at + e) - f(at - e)) / (2.0 * e);
                (4.0 * g(e / 2.0) - g(e)) / 3.0
            };
            let d2 = |at: f64| {
                let g = |e: f64| (f(at + e) - 2.0 * f(at) + f(at - e)) / (e * e);
                (4.0 * g(e / 2.0) - g(e)) / 3.0
            };
            let st = Stage::new(d);
            let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-6 * (scale + b.abs());
            assert!(close(dot(&st.x_mid), f(0.5 * d), 1.0));
            for share in [0.1, 0.25, 0.5, 0.75, 1.0] {
                assert!(close(dot(&Stage::x_at(d, share)), f(share * d), 1.0), "x at {share} of the stage");
            }
            assert!(close(dot(&st.u_mid), d1(0.5 * d) / 2.0, 20.0));
            for (c, at) in [(&st.du_mid, 0.5 * d), (&st.du_start, 0.0), (&st.du_end, d)] {
                assert!(close(dot(c), d2(at) / 2.0, 20.0 / d), "u' {} vs {}", dot(c), d2(at) / 2.0);
            }
            // u'' = x'''/2, constant: the difference of u' over the stage.
            assert!(close(q / (d * d), (d2(d) - d2(0.0)) / (2.0 * d), 20.0 / (d * d)));
        }
    }

    /// The paper's two cells with jerk limits of 8000 and 2000 rad/s³ come within the issue's
    /// targets of the best motions found independently of deltaph (a time-domain SLP, each
    /// re-verified at 1 MHz): 0.15 % at 8000 and 0.3 % at 2000 rad/s³, and not below them by more
    /// than the references' own uncertainty (0.1 %: the 2000 rad/s³ references still improved
    /// with their grid). With `u` linear over each stage the 2000 rad/s³ plans were +1.5 % and
    /// +0.7 %.
    #[test]
    fn the_paper_cases_come_within_the_targets_of_the_best_known_motions() {
        let h = std::f64::consts::FRAC_PI_2;
        let t3 = 2.0 * std::f64::consts::PI / 3.0;
        let c1 = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, [h, h + t3, h + 2.0 * t3]).unwrap();
        let c2 = DeltaRobot::new(0.150, 0.051, 0.325, 0.800, [0.0, t3, 2.0 * t3]).unwrap();
        let t1 = PickPlace::new([-0.14, 0.0, -0.78].into(), [0.14, 0.0, -0.775].into(), -0.75, 0.02, 15.0, 30.0).unwrap();
        let t2 = PickPlace::new([-0.025, 0.0, -0.78].into(), [0.025, 0.0, -0.775].into(), -0.75, 0.03, 15.0, 30.0).unwrap();
        for (robot, task, v, jerk, best, target) in [
            (&c1, &t1, 4.0, 8000.0, 0.33847, 1.5e-3),
            (&c2, &t2, 3.0, 8000.0, 0.24633, 1.5e-3),
            (&c1, &t1, 4.0, 2000.0, 0.39278, 3e-3),
            (&c2, &t2, 3.0, 2000.0, 0.29859, 3e-3),
        ] {
            let limits = Limits::joint(JointLimits::symmetric(std::f64::consts::TAU, v, 70.0).unwrap().with_jerk(jerk).unwrap()).unwrap();
            let plan = plan_time_optimal(task, robot, &limits, &OptimalOptions::default()).unwrap();
            let off = plan.duration / best - 1.0;
            assert!((-1e-3..target).contains(&off), "{jerk} rad/s³: {} s against {best} s: {:+.3} %", plan.duration, off * 100.0);
        }
    }
}
