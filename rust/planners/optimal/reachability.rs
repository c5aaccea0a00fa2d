//! TOPP-RA (Pham & Pham, "A new approach to time-optimal path parameterization based on
//! reachability analysis", T-RO 2018): backward controllable sets, then a forward greedy pass.
//!
//! The grid is `s_0 = 0 < … < s_N = L`; stage `i` holds `x_i = ṡ²(s_i)` and a constant path
//! acceleration `u_i` over `[s_i, s_{i+1}]`, so `x_{i+1} = x_i + 2Δ_i u_i`. The constraints of stage
//! `i` are the node rows `lo ≤ a·u_i + b·x_i ≤ hi` ([`Row`]) at both of its ends (node `i` with
//! `x_i`, node `i+1` with `x_i + 2Δ_i u_i`: TOPP-RA's "interpolation" discretisation, which keeps
//! the limits much closer between the nodes than collocation at one end). Each stage's two-variable LP is solved
//! in closed form: for fixed `x` the feasible `u` lie between the largest lower and the smallest
//! upper bound, both linear in `x`, so their gap `g(x)` is concave and piecewise linear, and the
//! largest feasible `x` is found by Newton steps from the right on `g` (exact after finitely many
//! steps, usually one to three).
//!
//! The motion starts and ends at rest (`x_0 = x_N = 0`); rest is always feasible when every row
//! admits `a·0 + b·0` (checked by the caller), so every controllable set contains 0.

// Solver internals: every type is documented, its plain numeric fields (rows, coefficients) are not.
#![allow(missing_docs)]

use super::constraints::Row;
use super::workspace;

/// The TOPP-RA result on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Reachability {
    /// `x_i = ṡ²` at the nodes (`x_0 = x_N = 0`).
    pub x: Vec<f64>,
    /// Constant `s̈` over each stage (N values).
    pub u: Vec<f64>,
    /// Upper ends of the controllable sets `K_i = [0, kmax_i]`.
    pub kmax: Vec<f64>,
    /// `Σ 2Δ_i / (√x_i + √x_{i+1})`, the duration of the piecewise constant-acceleration profile.
    pub duration: f64,
}

/// A half-plane `α·u + β·x ≤ γ`.
#[derive(Debug, Clone, Copy)]
struct Half {
    alpha: f64,
    beta: f64,
    gamma: f64,
}

/// The stage's half-planes, sorted into bounds on `u` (upper and lower) and on `x`.
struct Stage {
    upper: Vec<(f64, f64)>, // u ≤ c0 + c1·x
    lower: Vec<(f64, f64)>, // u ≥ c0 + c1·x
    xlo: f64,
    xhi: f64,
}

impl Stage {
    fn clear(&mut self) {
        self.upper.clear();
        self.lower.clear();
        self.xlo = 0.0;
        self.xhi = f64::INFINITY;
    }

    fn push(&mut self, h: Half) {
        if !h.gamma.is_finite() && h.gamma > 0.0 {
            return;
        }
        if h.alpha.abs() <= 1e-12 * (1.0 + h.beta.abs()) {
            // β·x ≤ γ
            if h.beta > 0.0 {
                self.xhi = self.xhi.min(h.gamma / h.beta);
            } else if h.beta < 0.0 {
                self.xlo = self.xlo.max(h.gamma / h.beta);
            } else if h.gamma < 0.0 {
                self.xhi = f64::NEG_INFINITY; // 0 ≤ γ < 0: infeasible
            }
        } else if h.alpha > 0.0 {
            self.upper.push((h.gamma / h.alpha, -h.beta / h.alpha));
        } else {
            self.lower.push((h.gamma / h.alpha, -h.beta / h.alpha));
        }
    }

    /// The rows of a node at `x + shift·u` (shift = 0 at the stage's own node, `2Δ` for the
    /// next node, where the stage ends with `x_{i+1} = x_i + 2Δu_i`). Both sides of a row bound
    /// `u` with the same slope, computed once.
    fn add_rows(&mut self, rows: &[Row], shift: f64) {
        for r in rows {
            let a = r.a + shift * r.b;
            if a.abs() <= 1e-12 * (1.0 + r.b.abs()) {
                if r.hi != f64::INFINITY {
                    self.push(Half { alpha: a, beta: r.b, gamma: r.hi });
                }
                if r.lo != f64::NEG_INFINITY {
                    self.push(Half { alpha: -a, beta: -r.b, gamma: -r.lo });
                }
                continue;
            }
            // a·u + b·x ≤ hi and ≥ lo: u ≤ or ≥ (side − b·x)/a, by the sign of a.
            let slope = -r.b / a;
            if r.hi != f64::INFINITY {
                if a > 0.0 { &mut self.upper } else { &mut self.lower }.push((r.hi / a, slope));
            }
            if r.lo != f64::NEG_INFINITY {
                if a > 0.0 { &mut self.lower } else { &mut self.upper }.push((r.lo / a, slope));
            }
        }
    }

    /// `(min upper, its left slope)` and `(max lower, its left slope)` at `x`.
    fn bounds(&self, x: f64) -> ((f64, f64), (f64, f64)) {
        bounds(&self.upper, &self.lower, x)
    }

    /// The largest feasible `x`, or `None` when the stage is infeasible.
    fn max_x(&self) -> Option<f64> {
        if !(self.xhi >= self.xlo) {
            return None;
        }
        let mut x = self.xhi;
        if !x.is_finite() {
            // No bound on x from the rows alone: cannot happen with a controllable set K_{i+1}.
            x = 1e12;
        }
        for _ in 0..100 {
            let ((u, su), (l, sl)) = self.bounds(x);
            let g = u - l;
            if g >= -1e-12 * (1.0 + u.abs().max(l.abs())) {
                return Some(x);
            }
            let slope = su - sl; // left derivative of the concave gap
            if !(slope < 0.0) {
                return None;
            }
            let next = x - g / slope;
            if !(next < x) {
                return Some(x);
            }
            if next < self.xlo {
                return None;
            }
            x = next;
        }
        Some(x)
    }
}

/// `(min upper, its left slope)` and `(max lower, its left slope)` at `x` of the bounds
/// `u ≤ c0 + c1·x` (`upper`) and `u ≥ c0 + c1·x` (`lower`).
fn bounds(upper: &[(f64, f64)], lower: &[(f64, f64)], x: f64) -> ((f64, f64), (f64, f64)) {
    let mut up = (f64::INFINITY, f64::NEG_INFINITY);
    for &(c0, c1) in upper {
        let v = c0 + c1 * x;
        let tol = 1e-13 * (1.0 + v.abs());
        if v < up.0 - tol {
            up = (v, c1);
        } else if v <= up.0 + tol {
            up = (up.0.min(v), up.1.max(c1));
        }
    }
    let mut lo = (f64::NEG_INFINITY, f64::INFINITY);
    for &(c0, c1) in lower {
        let v = c0 + c1 * x;
        let tol = 1e-13 * (1.0 + v.abs());
        if v > lo.0 + tol {
            lo = (v, c1);
        } else if v >= lo.0 - tol {
            lo = (lo.0.max(v), lo.1.min(c1));
        }
    }
    (up, lo)
}

/// TOPP-RA on the grid `s` (N + 1 nodes) with the rows of each node (`rows[i]`).
pub fn reachability<R: AsRef<[Row]>>(s: &[f64], rows: &[R]) -> Option<Reachability> {
    reachability_with(s, rows, true)
}

/// TOPP-RA with the rows of each stage at its own node only (the "collocation" discretisation):
/// a relaxation of the limits between the nodes, so on a fine grid a time just below the
/// continuous optimum (what [`super::bound`] needs), where [`reachability`] stays just above it.
pub fn reachability_collocated<R: AsRef<[Row]>>(s: &[f64], rows: &[R]) -> Option<Reachability> {
    reachability_with(s, rows, false)
}

fn reachability_with<R: AsRef<[Row]>>(s: &[f64], rows: &[R], both_ends: bool) -> Option<Reachability> {
    // A megabyte on a fine grid: kept for the next pass ([`super::workspace`]).
    let (mut upper, mut lower) = (workspace::take(), workspace::take());
    let stages = s.len().saturating_sub(1);
    upper.reserve(12 * stages);
    lower.reserve(12 * stages);
    let out = passes(s, rows, both_ends, &mut upper, &mut lower);
    workspace::give(upper);
    workspace::give(lower);
    out
}

/// The backward and forward passes of [`reachability_with`], with the stages' bounds on u kept
/// in `upper` and `lower` for the forward pass.
fn passes<R: AsRef<[Row]>>(
    s: &[f64],
    rows: &[R],
    both_ends: bool,
    upper: &mut Vec<(f64, f64)>,
    lower: &mut Vec<(f64, f64)>,
) -> Option<Reachability> {
    let n = s.len() - 1;
    let mut kmax = vec![0.0; n + 1];
    let mut st = Stage { upper: Vec::with_capacity(64), lower: Vec::with_capacity(64), xlo: 0.0, xhi: f64::INFINITY };
    // Backward pass: K_N = {0}; K_i = {x : ∃u, rows_i(x, u), x + 2Δu ∈ K_{i+1}}. Each stage's
    // bounds on u are kept for the forward pass (`upper[up[i].0..up[i].1]`).
    let (mut up, mut lo) = (vec![(0, 0); n], vec![(0, 0); n]);
    for i in (0..n).rev() {
        let d = s[i + 1] - s[i];
        st.clear();
        st.add_rows(rows[i].as_ref(), 0.0);
        if both_ends {
            st.add_rows(rows[i + 1].as_ref(), 2.0 * d);
        }
        st.push(Half { alpha: 2.0 * d, beta: 1.0, gamma: kmax[i + 1] });
        st.push(Half { alpha: -2.0 * d, beta: -1.0, gamma: 0.0 });
        kmax[i] = st.max_x()?.max(0.0);
        up[i] = (upper.len(), upper.len() + st.upper.len());
        lo[i] = (lower.len(), lower.len() + st.lower.len());
        upper.extend_from_slice(&st.upper);
        lower.extend_from_slice(&st.lower);
    }
    // Forward greedy pass from rest: the largest u that keeps x_{i+1} in K_{i+1} (each stage's
    // bounds on u are the backward pass's, whose last one is x_i + 2Δu ≥ 0).
    let mut x = vec![0.0; n + 1];
    let mut u = vec![0.0; n];
    for i in 0..n {
        let d = s[i + 1] - s[i];
        let ((hi, _), (lo, _)) = bounds(&upper[up[i].0..up[i].1], &lower[lo[i].0..lo[i].1], x[i]);
        let mut ui = if hi.is_finite() { hi } else { lo.max(0.0) };
        let floor = -x[i] / (2.0 * d);
        if ui < floor {
            ui = floor;
        }
        let next = (x[i] + 2.0 * d * ui).clamp(0.0, kmax[i + 1]);
        u[i] = (next - x[i]) / (2.0 * d);
        x[i + 1] = next;
    }
    x[n] = 0.0;
    u[n - 1] = -x[n - 1] / (2.0 * (s[n] - s[n - 1]));
    let duration = stage_times(s, &x).iter().sum();
    Some(Reachability { x, u, kmax, duration })
}

/// Stage durations `2Δ_i / (√x_i + √x_{i+1})` (exact for constant acceleration over the stage).
pub fn stage_times(s: &[f64], x: &[f64]) -> Vec<f64> {
    (0..s.len() - 1)
        .map(|i| {
            let v = x[i].max(0.0).sqrt() + x[i + 1].max(0.0).sqrt();
            if v > 0.0 {
                2.0 * (s[i + 1] - s[i]) / v
            } else {
                f64::INFINITY
            }
        })
        .collect()
}
