//! The door path as pure geometry, parameterised by its global arc length `s ∈ [0, L]`, with the
//! arc-length derivatives `p'`, `p''`, `p'''` that a time-optimal parameterisation needs.
//!
//! The segments are the ones [`Trajectory::plan`](crate::Trajectory::plan) builds (the same
//! [`PhQuintic::symmetric`] calls through the same points), but without the paper's split point D
//! of the straight top, which only separates two speed laws: Case 1 is A-B (line), B-C (PH), C-E
//! (line, omitted when `w = 2m`), E-F (PH), F-G (line); Case 2 is A-B, B-C (PH), C-F (PH), F-G.
//!
//! On a PH curve the derivatives come from the polynomial hodograph by the chain rule with
//! `dγ/ds = 1/σ(γ)` (σ the parametric speed, eq. 17), so `|p'| = 1` and no quadrature or square
//! root is needed; evaluation is allocation-free and warm-started by a [`DoorCursor`].

use crate::error::{Error, Result};
use crate::geometry::curve::{Line, ParamCurve, ParamCurveArclen, Vec2};
use crate::geometry::ph::PhQuintic;
use crate::task::pick_place::{Case, PickPlace, PlaneFrame};
use nalgebra::Vector3;

/// A PH corner with what the third derivative needs: the hodograph `w(γ) = u(γ) + i v(γ)` of the
/// transition (`u = μ0 (1−γ)² + μ2 γ²`, `v = v2 γ²`, eq. 15-16) and its local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhCorner {
    curve: PhQuintic,
    start_dir: Vec2,
    turn_dir: Vec2,
    mu0: f64,
    mu2: f64,
    v2: f64,
}

/// One segment of the door path, in its vertical plane: the one segment type of deltaph.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(clippy::large_enum_variant)]
pub enum Segment {
    /// A straight stroke or the top: from `p0` along the unit `dir` for `len` m.
    Line {
        /// Start point (plane coordinates).
        p0: Vec2,
        /// Unit direction.
        dir: Vec2,
        /// Length (m).
        len: f64,
    },
    /// A quintic PH corner transition (eq. 14-20).
    Ph(PhCorner),
}

impl Segment {
    /// Arc length (m).
    pub fn length(&self) -> f64 {
        match self {
            Segment::Line { len, .. } => *len,
            Segment::Ph(c) => c.curve.arclen(),
        }
    }
    /// True for a PH corner.
    pub fn is_curved(&self) -> bool {
        matches!(self, Segment::Ph(_))
    }
    /// The PH curve of a corner.
    pub fn ph(&self) -> Option<&PhQuintic> {
        match self {
            Segment::Ph(c) => Some(&c.curve),
            Segment::Line { .. } => None,
        }
    }
}

/// A point of the door path with its arc-length derivatives (3-D, m and 1/m, 1/m², 1/m³ …).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Position (m).
    pub p: Vector3<f64>,
    /// `dp/ds`, the unit tangent.
    pub d1: Vector3<f64>,
    /// `d²p/ds²`, the curvature vector (normal to `d1`).
    pub d2: Vector3<f64>,
    /// `d³p/ds³`.
    pub d3: Vector3<f64>,
}

/// Where the last evaluation was: the segment and the PH curve parameter, so that the next one
/// skips the segment search and warm-starts the arc-length inversion.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DoorCursor {
    segment: usize,
    gamma: f64,
}

impl DoorCursor {
    /// A cursor at `segment` with curve parameter `gamma` (a warm start; any values are valid).
    pub(crate) fn new(segment: usize, gamma: f64) -> Self {
        DoorCursor { segment, gamma }
    }
    /// `(segment, gamma)`.
    pub(crate) fn parts(&self) -> (usize, f64) {
        (self.segment, self.gamma)
    }
}

/// The door path of a task, geometry only (no speed law). Cheap to copy, no heap data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DoorPath {
    frame: PlaneFrame,
    segments: [Segment; 5],
    names: [&'static str; 5],
    /// Global arc length at the start of each piece; `starts[count]` is the total length.
    starts: [f64; 6],
    count: usize,
    case: Case,
}

impl DoorPath {
    /// The door path of `task`, built exactly as [`Trajectory::plan`](crate::Trajectory::plan)
    /// builds its segments (Section 3.1: Case 1 for `w ≥ 2m`, Case 2 with legs `w/2` otherwise).
    pub fn new(task: &PickPlace) -> Result<Self> {
        let (w, m) = (task.horizontal_distance(), task.transition);
        let zc = task.clearance_z;
        let (up, down, ahead) = (Vec2::new(0.0, 1.0), Vec2::new(0.0, -1.0), Vec2::new(1.0, 0.0));
        let a = Vec2::new(0.0, task.pick.z);
        let g = Vec2::new(w, task.place.z);
        let case = task.case();
        let mut list: [(&'static str, Option<Segment>); 5] = [("", None); 5];
        match case {
            Case::One => {
                let b = Vec2::new(0.0, zc);
                let c = Vec2::new(m, zc + m);
                let e = Vec2::new(w - m, zc + m);
                let f = Vec2::new(w, zc);
                let bc = PhQuintic::symmetric(b, up, ahead, m)?;
                let ef = PhQuintic::symmetric(e, ahead, down, m)?;
                list[0] = ("A-B", Some(line(a, b)));
                list[1] = ("B-C", Some(ph(bc, up, ahead)));
                list[2] = ("C-E", Some(line(c, e)));
                list[3] = ("E-F", Some(ph(ef, ahead, down)));
                list[4] = ("F-G", Some(line(f, g)));
            }
            Case::Two => {
                let h = 0.5 * w;
                let (l1, l6) = (task.j1() + m - h, task.j2() + m - h);
                let b = Vec2::new(0.0, task.pick.z + l1);
                let c = Vec2::new(h, zc + m);
                let f = Vec2::new(w, task.place.z + l6);
                let bc = PhQuintic::symmetric(b, up, ahead, h)?;
                let cf = PhQuintic::symmetric(c, ahead, down, h)?;
                list[0] = ("A-B", Some(line(a, b)));
                list[1] = ("B-C", Some(ph(bc, up, ahead)));
                list[2] = ("C-F", Some(ph(cf, ahead, down)));
                list[3] = ("F-G", Some(line(f, g)));
            }
        }
        DoorPath::from_segments(task.frame(), case, &list)
    }

    /// The path of ref. [4]'s PH-corner method as the Section 4.3 comparison reconstructs it: no
    /// vertical strokes, the first corner leaving the pick point vertically with both legs `h1`,
    /// a straight top, the second corner arriving at the place point vertically with legs `h2`
    /// (segments B-C, C-E, E-F of a Case 1 door path whose strokes have zero length). The top is
    /// `pick z + h1 = place z + h2`.
    ///
    /// Errors: `InvalidInput` when the legs are not > 0, give two top heights, or exceed the
    /// horizontal distance.
    pub fn corners(pick: &Vector3<f64>, place: &Vector3<f64>, h1: f64, h2: f64) -> Result<Self> {
        let d = place.xy() - pick.xy();
        let w = d.norm();
        let top = pick.z + h1;
        if !(w > 0.0) {
            return Err(Error::InvalidInput(
                "pick and place are at the same horizontal position; the corners need a horizontal move".into(),
            ));
        }
        if !(h1 > 0.0 && h2 > 0.0 && (top - (place.z + h2)).abs() < 1e-9) {
            return Err(Error::InvalidInput(format!(
                "h1 = {h1} and h2 = {h2} m must be > 0 and give one top height: pick z + h1 = place z + h2"
            )));
        }
        if !(h1 + h2 <= w) {
            return Err(Error::InvalidInput(format!("the corners' legs h1 + h2 = {} m exceed w = {w} m", h1 + h2)));
        }
        let (up, down, ahead) = (Vec2::new(0.0, 1.0), Vec2::new(0.0, -1.0), Vec2::new(1.0, 0.0));
        let frame = PlaneFrame { origin: pick.xy(), dir: d / w };
        let bc = PhQuintic::symmetric(Vec2::new(0.0, pick.z), up, ahead, h1)?;
        let ef = PhQuintic::symmetric(Vec2::new(w - h2, top), ahead, down, h2)?;
        let list = [
            ("B-C", Some(ph(bc, up, ahead))),
            ("C-E", Some(line(Vec2::new(h1, top), Vec2::new(w - h2, top)))),
            ("E-F", Some(ph(ef, ahead, down))),
            ("", None),
            ("", None),
        ];
        DoorPath::from_segments(frame, Case::One, &list)
    }

    /// The path of the given segments in order (those of zero length dropped).
    fn from_segments(frame: PlaneFrame, case: Case, list: &[(&'static str, Option<Segment>); 5]) -> Result<Self> {
        let dummy = line(Vec2::zeros(), Vec2::zeros());
        let mut out = DoorPath { frame, segments: [dummy; 5], names: [""; 5], starts: [0.0; 6], count: 0, case };
        let mut s = 0.0;
        for (name, piece) in list.iter() {
            let Some(piece) = piece else { continue };
            let len = piece.length();
            if !(len > 0.0) {
                continue; // a zero-length top (w = 2m) or vertical stroke
            }
            out.segments[out.count] = *piece;
            out.names[out.count] = name;
            out.starts[out.count] = s;
            s += len;
            out.count += 1;
        }
        out.starts[out.count] = s;
        if out.count == 0 || !(s.is_finite() && s > 0.0) {
            return Err(Error::InvalidTask(format!("the task gives a door path of length {s} m; check its values")));
        }
        Ok(out)
    }

    /// Total arc length `L` (m); equals [`Trajectory::path_length`](crate::Trajectory::path_length).
    pub fn length(&self) -> f64 {
        self.starts[self.count]
    }
    /// Case 1 or 2 of the paper.
    pub fn case(&self) -> Case {
        self.case
    }
    /// Number of segments (3 to 5).
    pub fn segment_count(&self) -> usize {
        self.count
    }
    /// The segment joints: the global arc length at the start of each segment and, last, `L`.
    pub fn joints(&self) -> &[f64] {
        &self.starts[..=self.count]
    }
    /// The segment names, e.g. `"B-C"`, in order.
    pub fn names(&self) -> &[&'static str] {
        &self.names[..self.count]
    }
    /// True for the PH segments (where the curvature and its derivatives are not zero).
    pub fn is_curved(&self, segment: usize) -> bool {
        matches!(self.segments.get(segment), Some(Segment::Ph(_)))
    }
    /// The segments in order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments[..self.count]
    }
    /// The 3-D point at arc length `s` (clamped to the path).
    pub fn point_at(&self, s: f64) -> Vector3<f64> {
        self.eval_no_d3(s, &mut DoorCursor::default()).p
    }
    /// The index of the segment holding arc length `s` (clamped to the path).
    pub fn segment_at(&self, s: f64) -> usize {
        let mut i = 0;
        while i + 1 < self.count && self.starts[i + 1] <= s {
            i += 1;
        }
        i
    }
    /// The name of the segment holding arc length `s` (for error messages).
    pub fn name_at(&self, s: f64) -> &'static str {
        self.names[self.segment_at(s)]
    }
    /// The path's plane.
    pub fn frame(&self) -> &PlaneFrame {
        &self.frame
    }

    /// The point at arc length `s` (clamped to `[0, L]`) and its arc-length derivatives, resuming
    /// from `cursor` and updating it. No allocation.
    #[inline]
    pub fn eval(&self, s: f64, cursor: &mut DoorCursor) -> PathPoint {
        self.eval_to::<true>(s, cursor)
    }

    /// As [`eval`](Self::eval) without the third derivative (`d3` is zero): what sampling the
    /// position, velocity and acceleration of a motion needs, a few flops cheaper per tick.
    #[inline]
    pub fn eval_no_d3(&self, s: f64, cursor: &mut DoorCursor) -> PathPoint {
        self.eval_to::<false>(s, cursor)
    }

    #[inline(always)]
    fn eval_to<const D3: bool>(&self, s: f64, cursor: &mut DoorCursor) -> PathPoint {
        let s = if s > 0.0 { s.min(self.length()) } else { 0.0 };
        let mut i = cursor.segment.min(self.count - 1);
        if self.starts[i] > s {
            while i > 0 && self.starts[i] > s {
                i -= 1;
            }
            cursor.gamma = 0.5;
        }
        while i + 1 < self.count && self.starts[i + 1] <= s {
            i += 1;
            cursor.gamma = 0.0;
        }
        self.eval_local::<D3>(i, s - self.starts[i], cursor)
    }

    /// The point at arc length `local` from the start of segment `segment` (clamped to the
    /// segment), with its derivatives on that segment: a motion whose pieces follow the segments
    /// evaluates each piece on its own segment, so that a derivative that jumps at a joint (the
    /// third, at a line/PH joint) jumps exactly at the piece boundary.
    #[inline]
    pub fn eval_on(&self, segment: usize, local: f64, cursor: &mut DoorCursor) -> PathPoint {
        self.eval_on_to::<true>(segment, local, cursor)
    }

    /// As [`eval_on`](Self::eval_on) without the third derivative.
    #[inline]
    pub fn eval_on_no_d3(&self, segment: usize, local: f64, cursor: &mut DoorCursor) -> PathPoint {
        self.eval_on_to::<false>(segment, local, cursor)
    }

    #[inline(always)]
    fn eval_on_to<const D3: bool>(&self, segment: usize, local: f64, cursor: &mut DoorCursor) -> PathPoint {
        let i = segment.min(self.count - 1);
        if cursor.segment != i {
            cursor.segment = i;
            cursor.gamma = 0.5;
        }
        let len = self.starts[i + 1] - self.starts[i];
        self.eval_local::<D3>(i, local.clamp(0.0, len), cursor)
    }

    #[inline(always)]
    fn eval_local<const D3: bool>(&self, i: usize, local: f64, cursor: &mut DoorCursor) -> PathPoint {
        cursor.segment = i;
        let (q, d1, d2, d3) = match &self.segments[i] {
            Segment::Line { p0, dir, len } => (p0 + local.min(*len) * dir, *dir, Vec2::zeros(), Vec2::zeros()),
            Segment::Ph(c) => {
                let g = c.curve.inv_arclen(local, cursor.gamma);
                cursor.gamma = g;
                let (d1, d2, d3) = c.derivatives::<D3>(g);
                (c.curve.eval(g), d1, d2, d3)
            }
        };
        let f = &self.frame;
        PathPoint { p: f.point(q), d1: f.vector(d1), d2: f.vector(d2), d3: if D3 { f.vector(d3) } else { Vector3::zeros() } }
    }
}

fn line(p0: Vec2, p1: Vec2) -> Segment {
    let l = Line { p0, p1 };
    let len = l.arclen();
    Segment::Line { p0, dir: if len > 0.0 { (p1 - p0) / len } else { Vec2::zeros() }, len }
}

fn ph(curve: PhQuintic, start_dir: Vec2, turn_dir: Vec2) -> Segment {
    let (mu0, mu2, v2) = curve.coefficients();
    Segment::Ph(PhCorner { curve, start_dir: start_dir.normalize(), turn_dir: turn_dir.normalize(), mu0, mu2, v2 })
}

impl PhCorner {
    /// `dp/ds`, `d²p/ds²`, `d³p/ds³` at curve parameter `γ`.
    ///
    /// With the hodograph `P' = 2uv·x̂ + (u² − v²)·ŷ` (x̂ the turn, ŷ the start direction) and
    /// `σ = u² + v²`, the derivatives of `γ(s)` are `γ' = 1/σ`, `γ'' = −σ_γ/σ³`,
    /// `γ''' = 3σ_γ²/σ⁵ − σ_γγ/σ⁴`, and `p' = P'γ'`, `p'' = P''γ'² + P'γ''`,
    /// `p''' = P'''γ'³ + 3P''γ'γ'' + P'γ'''`.
    /// The third derivative is zero unless `D3`.
    #[inline(always)]
    fn derivatives<const D3: bool>(&self, g: f64) -> (Vec2, Vec2, Vec2) {
        let (mu0, mu2, v2) = (self.mu0, self.mu2, self.v2);
        let h = 1.0 - g;
        let (u, u1, u2) = (mu0 * h * h + mu2 * g * g, -2.0 * mu0 * h + 2.0 * mu2 * g, 2.0 * (mu0 + mu2));
        let (v, v1, v2d) = (v2 * g * g, 2.0 * v2 * g, 2.0 * v2);
        let local = |x: f64, y: f64| x * self.turn_dir + y * self.start_dir;
        let p1 = local(2.0 * u * v, u * u - v * v);
        let p2 = local(2.0 * (u1 * v + u * v1), 2.0 * (u * u1 - v * v1));
        let sigma = u * u + v * v;
        let sg = 2.0 * (u * u1 + v * v1);
        let g1 = 1.0 / sigma;
        let g2 = -sg * g1 * g1 * g1;
        let d3 = if D3 {
            let p3 = local(2.0 * (u2 * v + 2.0 * u1 * v1 + u * v2d), 2.0 * (u1 * u1 + u * u2 - v1 * v1 - v * v2d));
            let sgg = 2.0 * (u1 * u1 + u * u2 + v1 * v1 + v * v2d);
            let g3 = 3.0 * sg * sg * g1.powi(5) - sgg * g1.powi(4);
            p3 * (g1 * g1 * g1) + p2 * (3.0 * g1 * g2) + p1 * g3
        } else {
            Vec2::zeros()
        };
        (p1 * g1, p2 * (g1 * g1) + p1 * g2, d3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Motion;
    use crate::planners::paper::Trajectory;

    fn tasks() -> Vec<PickPlace> {
        let t = |a: [f64; 3], b: [f64; 3], zc: f64, m: f64| PickPlace::new(Vector3::from(a), Vector3::from(b), zc, m, 15.0, 30.0).unwrap();
        vec![
            t([-0.14, 0.0, -0.78], [0.14, 0.0, -0.775], -0.75, 0.02),
            t([-0.025, 0.0, -0.78], [0.025, 0.0, -0.775], -0.75, 0.03),
            t([0.05, -0.1, -0.8], [-0.07, 0.08, -0.79], -0.74, 0.015),
            t([0.0, 0.0, -0.8], [0.04, 0.0, -0.8], -0.76, 0.02), // w = 2m exactly: no top line
        ]
    }

    #[test]
    fn points_match_the_paper_trajectory_at_the_same_arc_length() {
        for task in tasks() {
            let door = DoorPath::new(&task).unwrap();
            let traj = Trajectory::plan(&task, 0.7, 0.9).unwrap();
            assert!((door.length() - traj.path_length()).abs() < 1e-14, "{} {}", door.length(), traj.path_length());
            let mut cur = DoorCursor::default();
            let mut tc = crate::Cursor::default();
            let mut s_before = 0.0;
            for ph in traj.phases() {
                for k in 0..=40 {
                    let tl = ph.duration() * k as f64 / 40.0;
                    let st = ph.law.at(tl);
                    let s = s_before + st.s.clamp(0.0, ph.length());
                    let p = traj.at_time_with(ph.start_time + tl, &mut tc).unwrap().p;
                    let q = door.eval(s, &mut cur).p;
                    assert!((p - q).norm() < 1e-12, "{} at s = {s}: {p:?} vs {q:?}", ph.name);
                }
                s_before += ph.length();
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        for task in tasks() {
            let door = DoorPath::new(&task).unwrap();
            let h = 1e-5;
            for (i, w) in door.joints().windows(2).enumerate() {
                for k in 1..20 {
                    let s = w[0] + (w[1] - w[0]) * k as f64 / 20.0;
                    if s - 2.0 * h < w[0] || s + 2.0 * h > w[1] {
                        continue;
                    }
                    let mut c = DoorCursor::default();
                    let at = |x: f64, c: &mut DoorCursor| door.eval(x, c);
                    let (m, p) = (at(s - h, &mut c), at(s + h, &mut c));
                    let o = at(s, &mut c);
                    assert!((o.d1.norm() - 1.0).abs() < 1e-12);
                    let scale = 1.0 / task.transition;
                    let e1 = ((p.p - m.p) / (2.0 * h) - o.d1).norm();
                    assert!(
                        e1 < h * h * o.d3.norm() / 4.0 + 1e-9,
                        "seg {i} p' {e1:e} at {s} d1 {:?} fd {:?}",
                        o.d1,
                        (p.p - m.p) / (2.0 * h)
                    );
                    let fd2 = (p.d1 - m.d1) / (2.0 * h);
                    assert!((fd2 - o.d2).norm() < 1e-5 * fd2.norm() + 1e-6, "seg {i} p''");
                    let fd3 = (p.d2 - m.d2) / (2.0 * h);
                    assert!((fd3 - o.d3).norm() < 1e-4 * fd3.norm() + 1e-3, "seg {i} p''' {:?} fd {fd3:?}", o.d3);
                    assert!(o.d1.dot(&o.d2).abs() < 1e-9 * scale);
                }
            }
            // Ends and joints: rest at A and G, continuous tangent and (zero) curvature at the joints.
            let mut c = DoorCursor::default();
            assert!((door.eval(0.0, &mut c).p - task.pick).norm() < 1e-15);
            assert!((door.eval(door.length(), &mut c).p - task.place).norm() < 1e-12);
            for &s in &door.joints()[1..door.segment_count()] {
                let (a, b) = (door.eval(s - 1e-12, &mut c), door.eval(s + 1e-12, &mut c));
                assert!((a.p - b.p).norm() < 1e-11 && (a.d1 - b.d1).norm() < 1e-9);
                assert!(a.d2.norm() < 1e-6 / task.transition && b.d2.norm() < 1e-6 / task.transition);
            }
        }
    }
}
