//! The paper's planned pick-and-place trajectory: phases (1)-(6) of Section 3.2 with their speed
//! laws and the cycle time of Section 3.3. It is a [`Motion`], so sampling, joint states, streaming
//! and the exact extremes come from there.
//!
//! Sampling runs time → phase → arc length (the phase's speed law) → curve parameter (PH arc-length
//! inversion) → Cartesian state, with no allocation. A [`Cursor`] carries the phase and curve
//! parameter from one servo tick to the next so that each tick starts where the last ended (one or
//! two Newton steps on the PH curves).

use crate::error::{Error, Result};
use crate::geometry::curve::{Line, ParamCurveArclen, Vec2};
use crate::geometry::ph::PhQuintic;
use crate::limits::{JointLimits, Margin};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::robot::dynamics::DeltaDynamics;
use crate::robot::kinematics::DeltaRobot;
use crate::task::pick_place::{Case, PickPlace, PlaneFrame, Segment};
use nalgebra::Vector3;
use speed_law::SpeedLaw;

pub mod speed_law;

/// One phase: a path segment traversed with one speed law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// The paper's phase number and its end points, e.g. `"2 B-C"`.
    pub name: &'static str,
    /// When the phase starts (s).
    pub start_time: f64,
    /// The phase's speed law.
    pub law: SpeedLaw,
    /// The path segment it runs along.
    pub segment: Segment,
}

impl Phase {
    /// Duration of the phase (s).
    pub fn duration(&self) -> f64 {
        self.law.duration()
    }
    /// Arc length of the phase (m).
    pub fn length(&self) -> f64 {
        self.segment.length()
    }
    /// Path speed at the phase start (m/s).
    pub fn start_speed(&self) -> f64 {
        self.law.at(0.0).v
    }
    /// Path speed at the phase end (m/s).
    pub fn end_speed(&self) -> f64 {
        self.law.at(self.law.duration()).v
    }
}

/// The path speeds the paper's plan sets (m/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Speeds {
    /// `V_B`, at the end of the pick stroke.
    pub v_b: f64,
    /// `V_F`, at the start of the place stroke.
    pub v_f: f64,
    /// `V_max`, the peak of the top (= `V_B` in Case 2).
    pub v_max: f64,
}

/// A planned trajectory. Cheap to clone, no heap data.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    task: PickPlace,
    frame: PlaneFrame,
    case: Case,
    p1: f64,
    p2: f64,
    phases: [Phase; 6],
    count: usize,
    duration: f64,
    path_length: f64,
    speeds: Speeds,
    w_k1: f64,
    w_k2: f64,
}

/// Largest accepted mid-curve speed ratio: beyond it the PH phase lasts less than a nanosecond
/// and its acceleration exceeds any drive's by many orders of magnitude.
pub const MAX_RATIO: f64 = 1e6;

/// Checks a mid-curve speed ratio `p1`/`p2` (named `name`).
pub fn check_ratio(name: &str, p: f64) -> Result<()> {
    if !(p.is_finite() && p >= 0.0) {
        return Err(Error::InvalidTask(format!(
            "{name} = {p} is not allowed: it must be finite and >= 0. The quartic speed law on the PH curve, \
             v(Φ) = V[1 + 16({name} − 1)Φ²(1 − Φ)²] (eq. 37/39), has its minimum V·{name} at Φ = 1/2, so the \
             speed goes negative for {name} < 0"
        )));
    }
    if p > MAX_RATIO {
        return Err(Error::InvalidTask(format!(
            "{name} = {p:e} is too large: the mid-curve speed would be {name} times V_B, so the PH phase would last \
             about 1/{name} of its p = 1 duration and accelerate {name}² times harder; use {name} <= {MAX_RATIO:e} \
             (the paper's optimum lies near 0.5)"
        )));
    }
    Ok(())
}

/// The phases of one case before they are laid end to end.
struct Layout {
    phases: [(&'static str, Segment, SpeedLaw); 6],
    count: usize,
    speeds: Speeds,
    w_k1: f64,
    w_k2: f64,
}

fn line(p0: Vec2, p1: Vec2) -> Segment {
    Segment::Line(Line { p0, p1 })
}

const UP: Vec2 = Vec2::new(0.0, 1.0);
const DOWN: Vec2 = Vec2::new(0.0, -1.0);
const AHEAD: Vec2 = Vec2::new(1.0, 0.0);

/// Case 1 (w ≥ 2m): `V_B = √(4 a1 j1 / 3)`, `V_F = √(4 a1 j2 / 3)` (from `a1max = 3V_B²/(4 j1)`),
/// `V_max² = (4 a3/3)(w/2 − m) + (2 a1/3)(j1 + j2)` and `w_k1 = (w/2 − m) + a1 (j2 − j1)/(2 a3)`,
/// `w_k2 = w − 2m − w_k1` (from `a3max = a4max`, Section 3.3).
fn case_one(task: &PickPlace, p1: f64, p2: f64) -> Result<Layout> {
    let (w, m) = (task.horizontal_distance(), task.transition);
    let (j1, j2) = (task.j1(), task.j2());
    let (a1, a3) = (task.vertical_accel, task.horizontal_accel);
    let zc = task.clearance_z;
    let v_b = (4.0 * a1 * j1 / 3.0).sqrt();
    let v_f = (4.0 * a1 * j2 / 3.0).sqrt();
    let top = w - 2.0 * m;
    let vmax2 = 2.0 * a3 * top / 3.0 + 0.5 * (v_b * v_b + v_f * v_f);
    let v_max = vmax2.sqrt();
    let wk1 = 3.0 * (vmax2 - v_b * v_b) / (4.0 * a3);
    let wk2 = 3.0 * (vmax2 - v_f * v_f) / (4.0 * a3);
    let slack = 1e-12 * w;
    if wk1 < -slack || wk2 < -slack {
        let need = a1 * (j1 - j2).abs() / top;
        let fix = if top > 0.0 {
            format!(
                "raise horizontal_accel to at least {need:.6} m/s² (a1·|j1 − j2| / (w − 2m)), or bring the pick and place heights closer"
            )
        } else {
            "with w = 2·transition exactly the pick and place heights must be equal; lower transition".to_string()
        };
        return Err(Error::InvalidTask(format!(
            "the straight top C-E ({top:.6} m = w − 2·transition) is too short to change speed between V_B = {v_b:.6} \
             and V_F = {v_f:.6} m/s at horizontal_accel = {a3} m/s² (w_k1 = {wk1:.3e} m, w_k2 = {wk2:.3e} m; \
             eq. 43 needs V_B, V_F <= V_max): {fix}"
        )));
    }
    let w_k1 = wk1.max(0.0).min(top);
    let w_k2 = (top - w_k1).max(0.0);
    let a = Vec2::new(0.0, task.pick.z);
    let b = Vec2::new(0.0, zc);
    let c = Vec2::new(m, zc + m);
    let d = Vec2::new(m + w_k1, zc + m);
    let e = Vec2::new(w - m, zc + m);
    let f = Vec2::new(w, zc);
    let g = Vec2::new(w, task.place.z);
    let bc = PhQuintic::symmetric(b, UP, AHEAD, m)?;
    let ef = PhQuintic::symmetric(e, AHEAD, DOWN, m)?;
    let l_ph = bc.arclen();
    Ok(Layout {
        phases: [
            ("1 A-B", line(a, b), SpeedLaw::cubic(0.0, v_b, j1)),
            ("2 B-C", Segment::Ph(bc), SpeedLaw::quartic_mid(v_b, p1 * v_b, l_ph)),
            ("3 C-D", line(c, d), SpeedLaw::cubic(v_b, v_max, w_k1)),
            ("4 D-E", line(d, e), SpeedLaw::cubic(v_max, v_f, w_k2)),
            ("5 E-F", Segment::Ph(ef), SpeedLaw::quartic_mid(v_f, p2 * v_f, l_ph)),
            ("6 F-G", line(f, g), SpeedLaw::cubic(v_f, 0.0, j2)),
        ],
        count: 6,
        speeds: Speeds { v_b, v_f, v_max },
        w_k1,
        w_k2,
    })
}

/// Case 2 (w < 2m): the legs become `w/2`, the vertical strokes `j1 + m − w/2` and `j2 + m − w/2`,
/// and `V_B = V_F` from the pick stroke (eq. 40-41, 47) — so when `j2 < j1` the place stroke peaks
/// above `vertical_accel`, by the ratio of the strokes.
fn case_two(task: &PickPlace, p1: f64, p2: f64) -> Result<Layout> {
    let (w, m) = (task.horizontal_distance(), task.transition);
    let (j1, j2) = (task.j1(), task.j2());
    let a1 = task.vertical_accel;
    let zc = task.clearance_z;
    let h = 0.5 * w;
    let (l1, l6) = (j1 + m - h, j2 + m - h);
    let v_b = (4.0 * a1 * l1 / 3.0).sqrt();
    let a = Vec2::new(0.0, task.pick.z);
    let b = Vec2::new(0.0, task.pick.z + l1);
    let c = Vec2::new(h, zc + m);
    let f = Vec2::new(w, task.place.z + l6);
    let g = Vec2::new(w, task.place.z);
    let bc = PhQuintic::symmetric(b, UP, AHEAD, h)?;
    let ef = PhQuintic::symmetric(c, AHEAD, DOWN, h)?;
    let l_ph = bc.arclen();
    let unused = ("", line(a, a), SpeedLaw::cubic(0.0, 1.0, 0.0));
    Ok(Layout {
        phases: [
            ("1 A-B", line(a, b), SpeedLaw::cubic(0.0, v_b, l1)),
            ("2 B-C", Segment::Ph(bc), SpeedLaw::quartic_mid(v_b, p1 * v_b, l_ph)),
            ("5 E-F", Segment::Ph(ef), SpeedLaw::quartic_mid(v_b, p2 * v_b, l_ph)),
            ("6 F-G", line(f, g), SpeedLaw::cubic(v_b, 0.0, l6)),
            unused,
            unused,
        ],
        count: 4,
        speeds: Speeds { v_b, v_f: v_b, v_max: v_b },
        w_k1: 0.0,
        w_k2: 0.0,
    })
}

impl Trajectory {
    /// Plans the task with mid-curve speed ratios `p1` (`V_mid1 = p1·V_B`) and `p2`
    /// (`V_mid2 = p2·V_F`), both in `[0, MAX_RATIO]`: Case 1 by [`case_one`], Case 2 by [`case_two`].
    pub fn plan(task: &PickPlace, p1: f64, p2: f64) -> Result<Self> {
        check_ratio("p1", p1)?;
        check_ratio("p2", p2)?;
        let case = task.case();
        let layout = match case {
            Case::One => case_one(task, p1, p2)?,
            Case::Two => case_two(task, p1, p2)?,
        };
        // Lay the phases end to end, dropping empty ones (a zero-length C-D or D-E).
        let first = layout.phases[0];
        let mut phases = [Phase { name: "", start_time: 0.0, law: first.2, segment: first.1 }; 6];
        let (mut t, mut s, mut count) = (0.0, 0.0, 0);
        for &(name, segment, law) in layout.phases.iter().take(layout.count) {
            if !(law.duration() > 0.0) {
                continue;
            }
            phases[count] = Phase { name, start_time: t, law, segment };
            t += law.duration();
            s += segment.length();
            count += 1;
        }
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::InvalidTask(format!("the task gives a non-finite cycle time ({t} s); check its values")));
        }
        Ok(Trajectory {
            task: *task,
            frame: task.frame(),
            case,
            p1,
            p2,
            phases,
            count,
            duration: t,
            path_length: s,
            speeds: layout.speeds,
            w_k1: layout.w_k1,
            w_k2: layout.w_k2,
        })
    }
    /// Which of the paper's path shapes the task has.
    pub fn case(&self) -> Case {
        self.case
    }
    /// The mid-curve speed ratio of the first PH curve.
    pub fn p1(&self) -> f64 {
        self.p1
    }
    /// The mid-curve speed ratio of the second PH curve.
    pub fn p2(&self) -> f64 {
        self.p2
    }
    /// The phases in order (4 in Case 2, up to 6 in Case 1).
    pub fn phases(&self) -> &[Phase] {
        &self.phases[..self.count]
    }
    /// `V_B`, `V_F` and `V_max` (m/s).
    pub fn speeds(&self) -> Speeds {
        self.speeds
    }
    /// `(w_k1, w_k2)` (m), zero in Case 2.
    pub fn top_split(&self) -> (f64, f64) {
        (self.w_k1, self.w_k2)
    }
    /// The vertical plane of the path.
    pub fn frame(&self) -> &PlaneFrame {
        &self.frame
    }
}

impl Motion for Trajectory {
    fn task(&self) -> &PickPlace {
        &self.task
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn path_length(&self) -> f64 {
        self.path_length
    }
    fn piece_count(&self) -> usize {
        self.count
    }
    fn piece_start(&self, i: usize) -> f64 {
        self.phases[i.min(self.count - 1)].start_time
    }
    fn piece_name(&self, i: usize) -> &str {
        self.phases[i.min(self.count - 1)].name
    }
    #[inline]
    fn at_time_with(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        if t.is_nan() {
            return Err(Error::InvalidInput("time must not be NaN".to_string()));
        }
        let rest = |p: Vector3<f64>| CartesianState { p, v: Vector3::zeros(), a: Vector3::zeros() };
        if t <= 0.0 {
            return Ok(rest(self.task.pick));
        }
        if t >= self.duration {
            return Ok(rest(self.task.place));
        }
        let ph = self.phases();
        let mut i = cursor.piece.min(self.count - 1);
        if ph[i].start_time > t {
            i = 0;
            cursor.gamma = 0.0;
        }
        while i + 1 < self.count && ph[i + 1].start_time <= t {
            i += 1;
            cursor.gamma = 0.0;
        }
        let phase = &ph[i];
        let st = phase.law.at(t - phase.start_time);
        let s = st.s.max(0.0).min(phase.segment.length());
        let (q, v, a, g) = phase.segment.state(s, st.v, st.a, cursor.gamma);
        cursor.piece = i;
        cursor.gamma = g;
        Ok(CartesianState { p: self.frame.point(q), v: self.frame.vector(v), a: self.frame.vector(a) })
    }
}

/// The most-used limit of `task` planned at each of `p1s` (with p2 = p1), each a
/// [`Motion::peak_usage`] (with `refine = false` a lower bound from the samples only): the batch
/// planner of the optimisers and sweeps, spread over every core. One task's failure is its own entry.
pub fn peak_usage_many(
    task: &PickPlace,
    robot: &DeltaRobot,
    dynamics: Option<&DeltaDynamics>,
    p1s: &[f64],
    limits: &JointLimits,
    rate_hz: f64,
    refine: bool,
) -> Vec<Result<Margin>> {
    use rayon::prelude::*;
    p1s.par_iter()
        .map(|&p| crate::limits::extremes::peak_usage_with(&Trajectory::plan(task, p, p)?, robot, dynamics, limits, rate_hz, refine))
        .collect()
}
