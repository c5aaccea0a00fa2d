//! Polynomial speed laws of one phase (seed paper, Section 3.2, eq. 26-39).
//!
//! A phase of duration `T` runs its path speed as a polynomial in normalised time `Φ = t/T`:
//! `v(Φ) = Σ c_k Φ^k` (cubic on the straight segments, eq. 26; quartic on the PH curves, eq. 35).
//! Then arc length `s = T Σ c_k Φ^{k+1}/(k+1)` and tangential acceleration `a = Σ k c_k Φ^{k−1} / T`.

/// Speed, arc length and tangential acceleration of one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedLaw {
    duration: f64,
    c: [f64; 5],
}

/// Path state within a phase: arc length from the phase start, speed, tangential acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathState {
    /// Arc length from the phase start (m).
    pub s: f64,
    /// Path speed (m/s).
    pub v: f64,
    /// Tangential acceleration (m/s²).
    pub a: f64,
    /// Tangential jerk (m/s³).
    pub j: f64,
}

impl SpeedLaw {
    /// The cubic law from `v0` to `v1` with zero acceleration at both ends over `length`:
    /// `v = v0 + 3(v1 − v0)Φ² − 2(v1 − v0)Φ³`, `T = 2·length/(v0 + v1)`. This is eq. (28) with
    /// `(0, V_B)`, eq. (30) with `(V_B, V_max)`, eq. (32) with `(V_max, V_F)` and eq. (34) with `(V_F, 0)`.
    /// Requires `v0 + v1 > 0`.
    pub fn cubic(v0: f64, v1: f64, length: f64) -> Self {
        let dv = v1 - v0;
        SpeedLaw { duration: 2.0 * length / (v0 + v1), c: [v0, 0.0, 3.0 * dv, -2.0 * dv, 0.0] }
    }

    /// The quartic law of eq. (37)/(39) over `length`: `v(0) = v(1) = v_end`, `v(½) = v_mid`, zero
    /// acceleration at both ends: `v = v_end + 16(v_mid − v_end)Φ²(1 − Φ)²`,
    /// `T = length / (7/15 v_end + 8/15 v_mid)`. Its minimum over the phase is `min(v_end, v_mid)`, so
    /// the speed never goes negative when `v_mid ≥ 0`.
    pub fn quartic_mid(v_end: f64, v_mid: f64, length: f64) -> Self {
        let dv = v_mid - v_end;
        SpeedLaw { duration: length / (7.0 / 15.0 * v_end + 8.0 / 15.0 * v_mid), c: [v_end, 0.0, 16.0 * dv, -32.0 * dv, 16.0 * dv] }
    }

    /// Duration of the phase (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }
    /// Speed polynomial coefficients `c_0..c_4` (of `Φ^0..Φ^4`).
    pub fn coefficients(&self) -> [f64; 5] {
        self.c
    }
    /// Arc length covered over the whole phase.
    pub fn length(&self) -> f64 {
        self.at(self.duration).s
    }

    /// State at time `t` from the phase start (`0 ≤ t ≤ T`).
    #[inline]
    pub fn at(&self, t: f64) -> PathState {
        let c = &self.c;
        let phi = if self.duration > 0.0 { t / self.duration } else { 0.0 };
        let v = c[0] + phi * (c[1] + phi * (c[2] + phi * (c[3] + phi * c[4])));
        let s = self.duration * phi * (c[0] + phi * (c[1] / 2.0 + phi * (c[2] / 3.0 + phi * (c[3] / 4.0 + phi * c[4] / 5.0))));
        let a = if self.duration > 0.0 { (c[1] + phi * (2.0 * c[2] + phi * (3.0 * c[3] + phi * 4.0 * c[4]))) / self.duration } else { 0.0 };
        let j =
            if self.duration > 0.0 { (2.0 * c[2] + phi * (6.0 * c[3] + phi * 12.0 * c[4])) / (self.duration * self.duration) } else { 0.0 };
        PathState { s, v, a, j }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cubic_meets_its_boundary_conditions() {
        let law = SpeedLaw::cubic(0.3, 1.7, 0.05);
        let (a, b) = (law.at(0.0), law.at(law.duration()));
        assert_eq!((a.s, a.v, a.a), (0.0, 0.3, 0.0));
        assert!((b.s - 0.05).abs() < 1e-16 && (b.v - 1.7).abs() < 1e-15 && b.a.abs() < 1e-12);
        // Eq. (28)/(a1max): peak acceleration 3 V_B² / (4 j1) at Φ = 0.5 for v0 = 0.
        let up = SpeedLaw::cubic(0.0, 2.0, 0.03);
        assert!((up.at(up.duration() / 2.0).a - 3.0 * 4.0 / (4.0 * 0.03)).abs() < 1e-9);
    }

    #[test]
    fn quartic_matches_eq37() {
        let (vb, vm, l) = (0.6, 0.3, 0.04);
        let law = SpeedLaw::quartic_mid(vb, vm, l);
        let t2 = law.duration();
        assert!((t2 - l / (7.0 / 15.0 * vb + 8.0 / 15.0 * vm)).abs() < 1e-16);
        for i in 0..=10 {
            let p = i as f64 / 10.0;
            let st = law.at(p * t2);
            let v37 = vb + 16.0 * (vm - vb) * p * p + 32.0 * (vb - vm) * p.powi(3) + 16.0 * (vm - vb) * p.powi(4);
            let s37 = t2 * (vb * p + 16.0 / 3.0 * (vm - vb) * p.powi(3) + 8.0 * (vb - vm) * p.powi(4) + 16.0 / 5.0 * (vm - vb) * p.powi(5));
            assert!((st.v - v37).abs() < 1e-14 && (st.s - s37).abs() < 1e-15);
        }
        assert!((law.at(t2 / 2.0).v - vm).abs() < 1e-15);
        assert!((law.length() - l).abs() < 1e-16);
    }
}
