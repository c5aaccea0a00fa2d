//! Small composable curve traits, in the manner of kurbo's `ParamCurve` / `ParamCurveArclen`.
//!
//! Curves are planar, parameterised on `t ∈ [0, 1]`. A door path lives in one vertical plane, so
//! its segments are planar too (horizontal coordinate along the pick→place direction, and z).

use nalgebra::Vector2;

/// A point or vector in the path's vertical plane: (ξ, z).
pub type Vec2 = Vector2<f64>;

/// A parametric planar curve with two derivatives.
pub trait ParamCurve {
    /// The point at parameter `t`.
    fn eval(&self, t: f64) -> Vec2;
    /// `dP/dt`.
    fn deriv(&self, t: f64) -> Vec2;
    /// `d²P/dt²`.
    fn deriv2(&self, t: f64) -> Vec2;

    /// Parametric speed `σ(t) = |dP/dt|`.
    fn speed(&self, t: f64) -> f64 {
        self.deriv(t).norm()
    }
    /// Unit tangent `P'/|P'|`.
    fn unit_tangent(&self, t: f64) -> Vec2 {
        let d = self.deriv(t);
        d / d.norm()
    }
    /// Signed curvature `(x'y'' − y'x'') / σ³` (positive when turning counter-clockwise).
    fn curvature(&self, t: f64) -> f64 {
        let (d1, d2) = (self.deriv(t), self.deriv2(t));
        (d1.x * d2.y - d1.y * d2.x) / d1.norm().powi(3)
    }
}

/// Arc length and its inverse.
pub trait ParamCurveArclen: ParamCurve {
    /// Arc length from 0 to `t`. The default integrates `σ` by 8-point Gauss-Legendre on 16
    /// panels; curves with a closed form (PH curves, lines) override it.
    fn arclen_to(&self, t: f64) -> f64 {
        gauss_legendre(|x| self.speed(x), 0.0, t, 16)
    }
    /// Total arc length.
    fn arclen(&self) -> f64 {
        self.arclen_to(1.0)
    }
    /// The parameter at which the arc length from 0 is `s` (clamped to `[0, arclen]`):
    /// a safeguarded Newton iteration on `arclen_to`, started from `guess`.
    fn inv_arclen(&self, s: f64, guess: f64) -> f64 {
        let total = self.arclen();
        invert_increasing(|t| (self.arclen_to(t), self.speed(t)), s.max(0.0).min(total), total, guess)
    }
}

/// Solves `f(t) = target` for `t ∈ [0, 1]`, where `f` is increasing with `f(0) = 0`,
/// `f(1) = total`, and `fd(t) = (f(t), f'(t))`.
///
/// Newton steps that would leave the current bracket, or a non-positive derivative, fall back to
/// bisection, so the iteration always converges; it stops when the residual is below 1e-14 of the
/// total (relative error far below 1e-12) or the step below 1e-15. At most 100 iterations; no
/// allocation.
#[inline]
pub fn invert_increasing<F: Fn(f64) -> (f64, f64)>(fd: F, target: f64, total: f64, guess: f64) -> f64 {
    if !(target > 0.0) {
        return 0.0;
    }
    if !(target < total) {
        return 1.0;
    }
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut t = if guess > 0.0 && guess < 1.0 { guess } else { target / total };
    let tol = 1e-14 * total;
    for _ in 0..100 {
        let (f, d) = fd(t);
        let r = f - target;
        if r.abs() <= tol {
            return t;
        }
        if r > 0.0 {
            hi = t;
        } else {
            lo = t;
        }
        let newton = t - r / d;
        let next = if d > 0.0 && newton > lo && newton < hi { newton } else { 0.5 * (lo + hi) };
        if (next - t).abs() <= 1e-15 {
            return next;
        }
        t = next;
    }
    t
}

/// Composite Gauss-Legendre quadrature (8 points per panel) of `f` over `[a, b]`.
pub fn gauss_legendre<F: Fn(f64) -> f64>(f: F, a: f64, b: f64, panels: usize) -> f64 {
    const X: [f64; 4] = [0.183_434_642_495_649_8, 0.525_532_409_916_329, 0.796_666_477_413_626_7, 0.960_289_856_497_536_3];
    const W: [f64; 4] = [0.362_683_783_378_362, 0.313_706_645_877_887_3, 0.222_381_034_453_374_5, 0.101_228_536_290_376_3];
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for k in 0..panels {
        let mid = a + (k as f64 + 0.5) * h;
        for (x, w) in X.iter().zip(W.iter()) {
            sum += w * (f(mid - 0.5 * h * x) + f(mid + 0.5 * h * x));
        }
    }
    0.5 * h * sum
}

/// A straight segment from `p0` to `p1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start point.
    pub p0: Vec2,
    /// End point.
    pub p1: Vec2,
}

impl ParamCurve for Line {
    fn eval(&self, t: f64) -> Vec2 {
        self.p0 + t * (self.p1 - self.p0)
    }
    fn deriv(&self, _t: f64) -> Vec2 {
        self.p1 - self.p0
    }
    fn deriv2(&self, _t: f64) -> Vec2 {
        Vec2::zeros()
    }
    fn curvature(&self, _t: f64) -> f64 {
        0.0
    }
}

impl ParamCurveArclen for Line {
    fn arclen_to(&self, t: f64) -> f64 {
        t * (self.p1 - self.p0).norm()
    }
    fn inv_arclen(&self, s: f64, _guess: f64) -> f64 {
        let len = (self.p1 - self.p0).norm();
        if len > 0.0 {
            (s / len).clamp(0.0, 1.0)
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A parabola, which has no closed-form inverse arc length: exercises the trait defaults.
    struct Parabola;
    impl ParamCurve for Parabola {
        fn eval(&self, t: f64) -> Vec2 {
            Vec2::new(t, t * t)
        }
        fn deriv(&self, t: f64) -> Vec2 {
            Vec2::new(1.0, 2.0 * t)
        }
        fn deriv2(&self, _t: f64) -> Vec2 {
            Vec2::new(0.0, 2.0)
        }
    }
    impl ParamCurveArclen for Parabola {}

    #[test]
    fn default_arclen_matches_closed_form() {
        // ∫₀¹ √(1 + 4t²) dt = (2√5 + asinh 2) / 4
        let exact = (2.0 * 5f64.sqrt() + 2f64.asinh()) / 4.0;
        assert!((Parabola.arclen() - exact).abs() < 1e-13);
        assert!((Parabola.curvature(0.0) - 2.0).abs() < 1e-15);
        for k in 1..10 {
            let t = k as f64 / 10.0;
            let back = Parabola.inv_arclen(Parabola.arclen_to(t), 0.5);
            assert!((back - t).abs() < 1e-12, "{t} -> {back}");
        }
    }

    #[test]
    fn line_is_exact() {
        let l = Line { p0: Vec2::new(1.0, 2.0), p1: Vec2::new(4.0, 6.0) };
        assert_eq!(l.arclen(), 5.0);
        assert_eq!(l.inv_arclen(2.5, 0.0), 0.5);
        assert_eq!(l.eval(0.5), Vec2::new(2.5, 4.0));
    }
}
