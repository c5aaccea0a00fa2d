//! Planar quintic Pythagorean-Hodograph (PH) corner transition (seed paper eq. 14-20, Fig. 4).
//!
//! The curve replaces a right-angle corner H between a leg of length `m` (along the start tangent)
//! and a leg of length `k` (along the turn direction). In its local frame (y along the start
//! tangent, x towards the turn) the hodograph is `x' = 2uv`, `y' = u² − v²` with the quadratic
//! Bernstein polynomials `u(γ) = μ0 (1−γ)² + μ2 γ²` and `v(γ) = v2 γ²`, whose integrals are the
//! paper's eq. (15). Then the parametric speed `σ = u² + v²` is a polynomial and so is the arc length
//! `l(γ) = ∫σ` (eq. 17): arc length and its inverse need no quadrature. `v` has a double root at
//! γ = 0 and `μ2 = v2` gives `u = v` at γ = 1, so the curvature vanishes at both ends: a path
//! joining straight lines with these curves has continuous acceleration.

use crate::error::{positive, Result};
use crate::geometry::curve::{invert_increasing, ParamCurve, ParamCurveArclen, Vec2};

/// Evaluates a monomial-basis polynomial (coefficient of `γ^i` at index `i`) by Horner's rule.
#[inline]
fn horner<const N: usize>(c: &[f64; N], x: f64) -> f64 {
    let mut acc = 0.0;
    for k in (0..N).rev() {
        acc = acc * x + c[k];
    }
    acc
}

/// A quintic PH corner transition placed in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhQuintic {
    origin: Vec2,
    /// Unit start tangent (the local y axis).
    start_dir: Vec2,
    /// Unit turn direction (the local x axis, the end tangent).
    turn_dir: Vec2,
    m: f64,
    k: f64,
    mu0: f64,
    mu2: f64,
    v2: f64,
    /// Local x(γ), y(γ) (eq. 15) and σ(γ), l(γ) (eq. 17) in the monomial basis.
    x: [f64; 6],
    y: [f64; 6],
    sigma: [f64; 5],
    len: [f64; 6],
    total: f64,
}

impl PhQuintic {
    /// The transition that leaves `origin` along `start_dir`, whose control polygon's corner is
    /// `origin + m·start_dir`, and that arrives at `origin + m·start_dir + k·turn_dir` along
    /// `turn_dir`. Both directions are normalised; they must be perpendicular (the door corners are).
    /// Coefficients from eq. (16); for `m = k` they reduce to eq. (20).
    pub fn new(origin: Vec2, start_dir: Vec2, turn_dir: Vec2, m: f64, k: f64) -> Result<Self> {
        positive("PH leg m", m)?;
        positive("PH leg k", k)?;
        let root = (m * m + k * k + 70.0 * m * k).sqrt();
        let mu0 = (5.0 * (35.0 * m + k - root) / 34.0).sqrt();
        let mu2 = (5.0 * (m + 35.0 * k - root) / 68.0).sqrt();
        let v2 = mu2;
        // u = μ0 − 2μ0 γ + (μ0 + μ2) γ², v = v2 γ².
        let u = [mu0, -2.0 * mu0, mu0 + mu2];
        let uu = [u[0] * u[0], 2.0 * u[0] * u[1], u[1] * u[1] + 2.0 * u[0] * u[2], 2.0 * u[1] * u[2], u[2] * u[2]];
        let vv = v2 * v2; // coefficient of γ⁴ in v²
        let xd = [0.0, 0.0, 2.0 * v2 * u[0], 2.0 * v2 * u[1], 2.0 * v2 * u[2]]; // 2uv
        let yd = [uu[0], uu[1], uu[2], uu[3], uu[4] - vv]; // u² − v²
        let sigma = [uu[0], uu[1], uu[2], uu[3], uu[4] + vv]; // u² + v²
        let integrate = |d: &[f64; 5]| {
            let mut c = [0.0; 6];
            for i in 0..5 {
                c[i + 1] = d[i] / (i + 1) as f64;
            }
            c
        };
        let len = integrate(&sigma);
        let total = horner(&len, 1.0);
        Ok(PhQuintic {
            origin,
            start_dir: start_dir.normalize(),
            turn_dir: turn_dir.normalize(),
            m,
            k,
            mu0,
            mu2,
            v2,
            x: integrate(&xd),
            y: integrate(&yd),
            sigma,
            len,
            total,
        })
    }

    /// The paper's symmetric corner (m = k) leaving `origin` along `start_dir`.
    pub fn symmetric(origin: Vec2, start_dir: Vec2, turn_dir: Vec2, m: f64) -> Result<Self> {
        Self::new(origin, start_dir, turn_dir, m, m)
    }

    /// Eq. (18): the closed-form total length for legs `m`, `k`.
    pub fn closed_form_length(m: f64, k: f64) -> f64 {
        let root = (m * m + k * k + 70.0 * m * k).sqrt();
        m + k + (m + k - root + ((m * m + k * k + 36.0 * m * k - (m + k) * root) / 2.0).sqrt()) / 17.0
    }

    /// `(μ0, μ2, v2)` of eq. (16).
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.mu0, self.mu2, self.v2)
    }
    /// The curve in its local frame (eq. 15): `(x(γ), y(γ))`, x towards the turn, y along the start.
    pub fn local(&self, g: f64) -> (f64, f64) {
        (horner(&self.x, g), horner(&self.y, g))
    }
    /// The Bézier control points `P0..P5` of the quintic (eq. 14), from the hodograph's Bernstein
    /// coefficients `w0 = μ0`, `w1 = 0`, `w2 = μ2 + i v2`.
    pub fn control_points(&self) -> [Vec2; 6] {
        let to_world = |x: f64, y: f64| self.origin + x * self.turn_dir + y * self.start_dir;
        let (mu0, mu2, v2) = (self.mu0, self.mu2, self.v2);
        // Increments in local (x, y): ΔP1 = w0²/5, ΔP2 = w0 w1/5, ΔP3 = (2w1² + w0 w2)/15,
        // ΔP4 = w1 w2/5, ΔP5 = w2²/5 with w² = (u² − v², 2uv) → (y, x).
        let steps = [
            (0.0, mu0 * mu0 / 5.0),
            (0.0, 0.0),
            (mu0 * v2 / 15.0, mu0 * mu2 / 15.0),
            (0.0, 0.0),
            (2.0 * mu2 * v2 / 5.0, (mu2 * mu2 - v2 * v2) / 5.0),
        ];
        let mut pts = [self.origin; 6];
        let (mut x, mut y) = (0.0, 0.0);
        for (i, (dx, dy)) in steps.iter().enumerate() {
            x += dx;
            y += dy;
            pts[i + 1] = to_world(x, y);
        }
        pts
    }
    /// `dσ/dγ`.
    #[inline]
    fn speed_deriv(&self, g: f64) -> f64 {
        let s = &self.sigma;
        s[1] + g * (2.0 * s[2] + g * (3.0 * s[3] + g * 4.0 * s[4]))
    }

    /// Position, velocity and acceleration at arc length `s` with path speed `v` and tangential
    /// acceleration `a`: `γ = l⁻¹(s)`, `γ̇ = v/σ`, `γ̈ = (a − σ' γ̇²)/σ`, `ṗ = P' γ̇`,
    /// `p̈ = P'' γ̇² + P' γ̈`. `guess` seeds the inversion; the parameter found is returned last.
    #[inline]
    pub fn state_at_arclen(&self, s: f64, v: f64, a: f64, guess: f64) -> (Vec2, Vec2, Vec2, f64) {
        let g = self.inv_arclen(s, guess);
        let (d1, d2) = (self.deriv(g), self.deriv2(g));
        let sigma = horner(&self.sigma, g);
        let gd = v / sigma;
        let gdd = (a - self.speed_deriv(g) * gd * gd) / sigma;
        (self.eval(g), d1 * gd, d2 * (gd * gd) + d1 * gdd, g)
    }
}

impl ParamCurve for PhQuintic {
    #[inline]
    fn eval(&self, g: f64) -> Vec2 {
        let (x, y) = self.local(g);
        self.origin + x * self.turn_dir + y * self.start_dir
    }
    #[inline]
    fn deriv(&self, g: f64) -> Vec2 {
        let (x, y) = (&self.x, &self.y);
        let dx = x[1] + g * (2.0 * x[2] + g * (3.0 * x[3] + g * (4.0 * x[4] + g * 5.0 * x[5])));
        let dy = y[1] + g * (2.0 * y[2] + g * (3.0 * y[3] + g * (4.0 * y[4] + g * 5.0 * y[5])));
        dx * self.turn_dir + dy * self.start_dir
    }
    #[inline]
    fn deriv2(&self, g: f64) -> Vec2 {
        let (x, y) = (&self.x, &self.y);
        let ddx = 2.0 * x[2] + g * (6.0 * x[3] + g * (12.0 * x[4] + g * 20.0 * x[5]));
        let ddy = 2.0 * y[2] + g * (6.0 * y[3] + g * (12.0 * y[4] + g * 20.0 * y[5]));
        ddx * self.turn_dir + ddy * self.start_dir
    }
    /// The PH property: `|P'| = σ(γ)`, a polynomial, no square root.
    #[inline]
    fn speed(&self, g: f64) -> f64 {
        horner(&self.sigma, g)
    }
}

impl ParamCurveArclen for PhQuintic {
    /// Eq. (17), exact.
    #[inline]
    fn arclen_to(&self, g: f64) -> f64 {
        horner(&self.len, g)
    }
    #[inline]
    fn arclen(&self) -> f64 {
        self.total
    }
    /// Safeguarded Newton on the polynomial `l(γ) − s` (eq. 17), bracketed in [0, 1].
    #[inline]
    fn inv_arclen(&self, s: f64, guess: f64) -> f64 {
        invert_increasing(|g| (horner(&self.len, g), horner(&self.sigma, g)), s, self.total, guess)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn up_right(m: f64, k: f64) -> PhQuintic {
        PhQuintic::new(Vec2::zeros(), Vec2::new(0.0, 1.0), Vec2::new(1.0, 0.0), m, k).unwrap()
    }

    /// Eq. (15) exactly as printed (Bernstein form of y, monomial form of x).
    fn eq15(c: &PhQuintic, g: f64) -> (f64, f64) {
        let (mu0, mu2, v2) = c.coefficients();
        let x = 0.4 * (mu0 * v2 + mu2 * v2) * g.powi(5) - mu0 * v2 * g.powi(4) + 2.0 / 3.0 * mu0 * v2 * g.powi(3);
        let h = 1.0 - g;
        let y = mu0 * mu0 * g * h.powi(4)
            + 2.0 * mu0 * mu0 * g * g * h.powi(3)
            + (2.0 * mu0 * mu0 + 2.0 / 3.0 * mu0 * mu2) * g.powi(3) * h * h
            + (mu0 * mu0 + mu0 * mu2 / 3.0) * g.powi(4) * h
            + (mu0 * mu0 / 5.0 + mu0 * mu2 / 15.0) * g.powi(5);
        (x, y)
    }

    #[test]
    fn matches_eq15_and_reaches_the_legs() {
        for (m, k) in [(0.02, 0.02), (0.01, 0.03), (0.05, 0.02), (1.0, 1.0)] {
            let c = up_right(m, k);
            for i in 0..=20 {
                let g = i as f64 / 20.0;
                let (x, y) = c.local(g);
                let (ex, ey) = eq15(&c, g);
                assert!((x - ex).abs() < 1e-14 * m.max(k) && (y - ey).abs() < 1e-14 * m.max(k));
            }
            let end = c.eval(1.0);
            assert!((end - Vec2::new(k, m)).norm() < 1e-14 * m.max(k), "{end:?}");
            // Tangents along the legs, zero curvature at both ends.
            assert!(c.unit_tangent(0.0).x.abs() < 1e-15 && c.unit_tangent(1.0).y.abs() < 1e-12);
            assert!(c.curvature(0.0).abs() < 1e-9 / m && c.curvature(1.0).abs() < 1e-9 / m);
            assert!((c.arclen() - PhQuintic::closed_form_length(m, k)).abs() < 1e-14 * (m + k));
        }
    }

    #[test]
    fn symmetric_coefficients_are_eq20() {
        let m = 0.02;
        let c = up_right(m, m);
        let base = 5.0 * (18.0 * m - 3.0 * (2.0 * m * m).sqrt());
        let (mu0, mu2, v2) = c.coefficients();
        assert!((mu0 - (base / 17.0).sqrt()).abs() < 1e-15);
        assert!((mu2 - (base / 34.0).sqrt()).abs() < 1e-15 && (v2 - mu2).abs() < 1e-15);
        // Eq. (21): l = 2m + m/17 (2 − 6√2 + √(19 − 6√2)).
        let s2 = 2f64.sqrt();
        let l21 = 2.0 * m + m / 17.0 * (2.0 - 6.0 * s2 + (19.0 - 6.0 * s2).sqrt());
        assert!((c.arclen() - l21).abs() < 1e-15);
    }

    #[test]
    fn speed_is_the_hodograph_norm_and_arclen_inverts() {
        let c = up_right(0.013, 0.041);
        for i in 0..=50 {
            let g = i as f64 / 50.0;
            assert!((c.speed(g) - c.deriv(g).norm()).abs() < 1e-15);
            let back = c.inv_arclen(c.arclen_to(g), 0.5);
            assert!((back - g).abs() < 1e-12, "{g} {back}");
        }
    }

    #[test]
    fn control_polygon_is_in_the_corner_triangle() {
        let c = up_right(0.02, 0.035);
        let pts = c.control_points();
        assert!((pts[5] - c.eval(1.0)).norm() < 1e-15);
        for p in pts {
            assert!(p.x >= -1e-15 && p.y >= -1e-15 && p.x <= 0.035 + 1e-15 && p.y <= 0.02 + 1e-15);
        }
    }
}
