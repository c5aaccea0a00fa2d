//! The paper's planned pick-and-place trajectory: phases (1)-(6) of Section 3.2 with their speed
//! laws and the cycle time of Section 3.3. It is a [`Motion`], so sampling, joint states, streaming
//! and the exact extremes come from there.
//!
//! Sampling runs time → phase → arc length (the phase's speed law) → curve parameter (PH arc-length
//! inversion) → Cartesian state, with no allocation. A [`Cursor`] carries the phase and curve
//! parameter from one servo tick to the next so that each tick starts where the last ended (one or
//! two Newton steps on the PH curves).

use crate::error::{Error, Result};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::door::{DoorCursor, DoorPath};
use crate::task::pick_place::{Case, PickPlace, PlaneFrame};
use nalgebra::Vector3;
use speed_law::SpeedLaw;

pub mod optimize;
pub mod speed_law;

/// One phase: a stretch of the door path traversed with one speed law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Phase {
    /// The paper's phase number and its end points, e.g. `"2 B-C"`.
    pub name: &'static str,
    /// When the phase starts (s).
    pub start_time: f64,
    /// The phase's speed law.
    pub law: SpeedLaw,
    /// Arc length of the door path where the phase starts (m).
    pub start_s: f64,
    /// Arc length from the start of its door segment where the phase starts (m).
    pub local_s: f64,
    /// Arc length of the phase (m).
    pub length: f64,
    /// The door-path segment it runs along (its index in [`DoorPath::segments`]).
    pub segment: usize,
}

impl Phase {
    /// Duration of the phase (s).
    pub fn duration(&self) -> f64 {
        self.law.duration()
    }
    /// Arc length of the phase (m).
    pub fn length(&self) -> f64 {
        self.length
    }
    /// Path speed at the phase start (m/s).
    pub fn start_speed(&self) -> f64 {
        self.law.at(0.0).v
    }
    /// Path speed at the phase end (m/s).
    pub fn end_speed(&self) -> f64 {
        self.law.at(self.law.duration()).v
    }
    /// The phase's end points without its number, e.g. `"B-C"`.
    pub fn points(&self) -> &'static str {
        self.name.split_once(' ').map_or(self.name, |(_, p)| p)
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
    door: DoorPath,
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

/// The phases of one case before they are laid end to end: name, length, speed law.
struct Layout {
    phases: [(&'static str, f64, SpeedLaw); 6],
    count: usize,
    speeds: Speeds,
    w_k1: f64,
    w_k2: f64,
}

/// Case 1 (w ≥ 2m): `V_B = √(4 a1 j1 / 3)`, `V_F = √(4 a1 j2 / 3)` (from `a1max = 3V_B²/(4 j1)`),
/// `V_max² = (4 a3/3)(w/2 − m) + (2 a1/3)(j1 + j2)` and `w_k1 = (w/2 − m) + a1 (j2 − j1)/(2 a3)`,
/// `w_k2 = w − 2m − w_k1` (from `a3max = a4max`, Section 3.3). `l_ph` is the corners' length (eq. 17).
fn case_one(task: &PickPlace, p1: f64, p2: f64, l_ph: f64) -> Result<Layout> {
    let (w, m) = (task.horizontal_distance(), task.transition);
    let (j1, j2) = (task.j1(), task.j2());
    let (a1, a3) = (task.vertical_accel, task.horizontal_accel);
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
             eq. 43 needs V_B, V_F <= V_max): {fix}; or plan with the time-optimal planner, which needs no horizontal_accel"
        )));
    }
    let w_k1 = wk1.max(0.0).min(top);
    let w_k2 = (top - w_k1).max(0.0);
    Ok(Layout {
        phases: [
            ("1 A-B", j1, SpeedLaw::cubic(0.0, v_b, j1)),
            ("2 B-C", l_ph, SpeedLaw::quartic_mid(v_b, p1 * v_b, l_ph)),
            ("3 C-D", w_k1, SpeedLaw::cubic(v_b, v_max, w_k1)),
            ("4 D-E", w_k2, SpeedLaw::cubic(v_max, v_f, w_k2)),
            ("5 E-F", l_ph, SpeedLaw::quartic_mid(v_f, p2 * v_f, l_ph)),
            ("6 F-G", j2, SpeedLaw::cubic(v_f, 0.0, j2)),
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
fn case_two(task: &PickPlace, p1: f64, p2: f64, l_ph: f64) -> Layout {
    let (w, m) = (task.horizontal_distance(), task.transition);
    let (j1, j2) = (task.j1(), task.j2());
    let a1 = task.vertical_accel;
    let h = 0.5 * w;
    let (l1, l6) = (j1 + m - h, j2 + m - h);
    let v_b = (4.0 * a1 * l1 / 3.0).sqrt();
    let unused = ("", 0.0, SpeedLaw::cubic(0.0, 1.0, 0.0));
    Layout {
        phases: [
            ("1 A-B", l1, SpeedLaw::cubic(0.0, v_b, l1)),
            ("2 B-C", l_ph, SpeedLaw::quartic_mid(v_b, p1 * v_b, l_ph)),
            ("5 E-F", l_ph, SpeedLaw::quartic_mid(v_b, p2 * v_b, l_ph)),
            ("6 F-G", l6, SpeedLaw::cubic(v_b, 0.0, l6)),
            unused,
            unused,
        ],
        count: 4,
        speeds: Speeds { v_b, v_f: v_b, v_max: v_b },
        w_k1: 0.0,
        w_k2: 0.0,
    }
}

impl Trajectory {
    /// Plans the task with mid-curve speed ratios `p1` (`V_mid1 = p1·V_B`) and `p2`
    /// (`V_mid2 = p2·V_F`), both in `[0, MAX_RATIO]`: Case 1 by [`case_one`], Case 2 by [`case_two`].
    pub fn plan(task: &PickPlace, p1: f64, p2: f64) -> Result<Self> {
        check_ratio("p1", p1)?;
        check_ratio("p2", p2)?;
        let case = task.case();
        let door = DoorPath::new(task)?;
        // Both corners are the same curve (eq. 17 depends on the legs only).
        let l_ph = door.segments().iter().find(|g| g.is_curved()).map_or(0.0, |g| g.length());
        let layout = match case {
            Case::One => case_one(task, p1, p2, l_ph)?,
            Case::Two => case_two(task, p1, p2, l_ph),
        };
        // Lay the phases end to end along the door path, dropping empty ones (a zero-length C-D
        // or D-E).
        let first = layout.phases[0];
        let mut phases = [Phase { name: "", start_time: 0.0, law: first.2, start_s: 0.0, local_s: 0.0, length: 0.0, segment: 0 }; 6];
        let (mut t, mut s, mut count) = (0.0, 0.0, 0);
        for &(name, length, law) in layout.phases.iter().take(layout.count) {
            if !(law.duration() > 0.0) {
                s += length;
                continue;
            }
            let segment = door.segment_at(s + 0.5 * length);
            // Phase 4 starts inside C-E, after phase 3; every other phase starts its segment.
            let local_s =
                if count > 0 && phases[count - 1].segment == segment { phases[count - 1].local_s + phases[count - 1].length } else { 0.0 };
            phases[count] = Phase { name, start_time: t, law, start_s: s, local_s, length, segment };
            t += law.duration();
            s += length;
            count += 1;
        }
        if !(t.is_finite() && t > 0.0) {
            return Err(Error::InvalidTask(format!("the task gives a non-finite cycle time ({t} s); check its values")));
        }
        Ok(Trajectory {
            task: *task,
            door,
            case,
            p1,
            p2,
            phases,
            count,
            duration: t,
            path_length: door.length(),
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
        self.door.frame()
    }
    /// The same plan run `k` times slower (`k > 0`): the task with both accelerations divided by
    /// `k²` (the speeds scale by `1/k`, every phase time by `k`, eq. 26-41).
    pub fn stretched(&self, k: f64) -> Result<Trajectory> {
        let t = &self.task;
        let k2 = k * k;
        let slow = PickPlace::new(t.pick, t.place, t.clearance_z, t.transition, t.vertical_accel / k2, t.horizontal_accel / k2)?;
        Trajectory::plan(&slow, self.p1, self.p2)
    }
    /// The door path the phases run along.
    pub fn door(&self) -> &DoorPath {
        &self.door
    }
    /// The phase that holds time `t` (clamped to the motion), resuming from `piece`.
    #[inline]
    fn phase_at(&self, t: f64, piece: usize) -> usize {
        let ph = self.phases();
        let mut i = piece.min(self.count - 1);
        if ph[i].start_time > t {
            i = 0;
        }
        while i + 1 < self.count && ph[i + 1].start_time <= t {
            i += 1;
        }
        i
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
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        let i = self.phase_at(t, cursor.piece);
        let phase = &self.phases[i];
        let st = phase.law.at(t - phase.start_time);
        let mut door = DoorCursor::new(cursor.segment, cursor.gamma);
        let q = self.door.eval_on_no_d3(phase.segment, phase.local_s + st.s.clamp(0.0, phase.length), &mut door);
        (cursor.segment, cursor.gamma) = door.parts();
        cursor.piece = i;
        Ok(CartesianState { p: q.p, v: q.d1 * st.v, a: q.d2 * (st.v * st.v) + q.d1 * st.a })
    }
    /// `p⃛ = p'''ṡ³ + 3p''ṡs̈ + p's⃛`, in closed form from the speed law and the door path.
    fn jerk_within(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        let i = self.phase_at(t, cursor.piece);
        let phase = &self.phases[i];
        let st = phase.law.at(t - phase.start_time);
        let mut door = DoorCursor::new(cursor.segment, cursor.gamma);
        let q = self.door.eval_on(phase.segment, phase.local_s + st.s.clamp(0.0, phase.length), &mut door);
        (cursor.segment, cursor.gamma) = door.parts();
        cursor.piece = i;
        Ok(Some(q.d3 * (st.v * st.v * st.v) + q.d2 * (3.0 * st.v * st.a) + q.d1 * st.j))
    }
    fn arc_length_at(&self, t: f64) -> f64 {
        if !(t > 0.0) {
            return 0.0;
        }
        if t >= self.duration {
            return self.path_length;
        }
        let phase = &self.phases[self.phase_at(t, 0)];
        phase.start_s + phase.law.at(t - phase.start_time).s.clamp(0.0, phase.length)
    }
    fn segment_at(&self, t: f64) -> &'static str {
        self.phases[self.phase_at(t, 0)].points()
    }
}
