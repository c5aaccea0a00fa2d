//! The production cycle: moves and dwells laid end to end on one time base.
//!
//! A [`Cycle`] is a sequence of [`Step`]s — moves (each any [`Motion`]: the paper's
//! [`Trajectory`](crate::planners::paper::Trajectory), later the time-optimal profile) and dwells (the
//! platform held at rest at a pick or place point while the gripper works). It is itself a
//! [`Motion`], so sampling, joint states, streaming and the exact extremes come from there.
//!
//! Continuity at every join: every [`Motion`] rests at its start point before 0 and at its end point
//! after its duration, and a move is only appended where the cycle ends ([`Cycle::push_move`]
//! refuses a gap), so positions join exactly. The paper's moves start and end at rest with zero
//! acceleration (the cubic laws of eq. 28 and eq. 34 have zero speed and zero acceleration at A and
//! G), and a dwell holds the point at rest, so velocities and accelerations are continuous too. Only
//! the jerk may jump at a join, as it does at the paper's own phase boundaries.
//!
//! Names, the one naming of deltaph's tables, JSON, plots and messages ([`StepNames`]): a step is
//! `"move k"` (the k-th pick → place move, [`Role::Transfer`]), `"return k"` (from the place of move
//! k to the next pick, [`Role::Return`]; `"approach"` before any move), `"dwell at pick k"` or
//! `"dwell at place k"` (counted per kind), `"wait"` (before an approach, [`DwellAt::Start`]). The
//! pieces are the moves' pieces and the dwells in time order, named `"<step>: <the move's own piece
//! name>"` (`"return 1: 2 B-C"`) or `"<step>"`, so that an error or a margin says where in the
//! cycle it happened.

use crate::error::{Error, Result};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// How far (m) a move's start may lie from the cycle's end point: round-off of a plan, not a gap.
pub const JOIN_TOL: f64 = 1e-9;

/// Where a dwell holds the platform.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DwellAt {
    /// At a pick point (the gripper closing).
    Pick,
    /// At a place point (the gripper opening).
    Place,
    /// Where a cycle starts, before a first move that does not leave from a pick (a job on a belt
    /// waiting for its part to come within reach): "wait".
    Start,
}

impl DwellAt {
    /// "pick", "place" or "start".
    pub fn name(self) -> &'static str {
        match self {
            DwellAt::Pick => "pick",
            DwellAt::Place => "place",
            DwellAt::Start => "start",
        }
    }
}

/// What a move does in a cycle, which names it (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// A pick → place move: "move k".
    Transfer,
    /// To the next pick point: "return k" after move k, "approach" before any move.
    Return,
}

/// Counts a cycle's steps as they are appended and names each one: the one naming rule of a cycle
/// (module docs), shared by [`Cycle`] and the stream's queue.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StepNames {
    transfers: usize,
    pick_dwells: usize,
    place_dwells: usize,
}

impl StepNames {
    /// Names counted on from `transfers` pick → place moves already made.
    pub fn after(transfers: usize) -> Self {
        StepNames { transfers, ..Default::default() }
    }

    /// The name of the next move, of `role`.
    pub fn next_move(&mut self, role: Role) -> String {
        match role {
            Role::Transfer => {
                self.transfers += 1;
                format!("move {}", self.transfers)
            }
            Role::Return if self.transfers == 0 => String::from("approach"),
            Role::Return => format!("return {}", self.transfers),
        }
    }

    /// The name of the next dwell, at `at`.
    pub fn next_dwell(&mut self, at: DwellAt) -> String {
        let k = match at {
            DwellAt::Pick => &mut self.pick_dwells,
            DwellAt::Place => &mut self.place_dwells,
            DwellAt::Start => return String::from("wait"),
        };
        *k += 1;
        format!("dwell at {} {k}", at.name())
    }
}

/// The platform held on a point for `duration` seconds while the gripper works: at rest, or
/// following a part on a belt (moving at `velocity`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dwell {
    /// Where it starts (m).
    pub point: Vector3<f64>,
    /// How long (s), > 0.
    pub duration: f64,
    /// At a pick or a place point.
    pub at: DwellAt,
    /// The velocity it follows (m/s; zero at rest).
    pub velocity: Vector3<f64>,
}

/// One step of a cycle.
#[derive(Debug, Clone, PartialEq)]
pub enum Step<M> {
    /// A move from its task's pick point to its place point.
    Move(M),
    /// A rest.
    Dwell(Dwell),
}

/// A step and when it starts on the cycle's time base.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry<M> {
    /// The step.
    pub step: Step<M>,
    /// Its start time (s) from the start of the cycle.
    pub start: f64,
    /// Its duration (s).
    pub duration: f64,
    /// Its name (module docs).
    pub name: String,
    /// For a move, what it does; `None` for a dwell.
    pub role: Option<Role>,
    first_piece: usize,
}

#[derive(Debug, Clone, PartialEq)]
struct Piece {
    entry: usize,
    inner: usize,
    start: f64,
    name: String,
}

/// Moves and dwells on one time base; a [`Motion`]. Build it with [`Cycle::new`], then
/// [`push_dwell`](Cycle::push_dwell) / [`push_move`](Cycle::push_move) or [`append`](Cycle::append).
///
/// [`Motion::task`] of a cycle is the task of its first move (the trait has one task per motion;
/// [`Cycle::moves`] lists all of them).
#[derive(Debug, Clone, PartialEq)]
pub struct Cycle<M> {
    entries: Vec<Entry<M>>,
    pieces: Vec<Piece>,
    duration: f64,
    path_length: f64,
    first_move: usize,
    moves: usize,
    names: StepNames,
    start_point: Vector3<f64>,
    end_point: Vector3<f64>,
    start_velocity: Vector3<f64>,
    end_velocity: Vector3<f64>,
}

pub(crate) fn check_dwell(duration: f64) -> Result<()> {
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(Error::InvalidInput(format!("dwell must be a finite number of seconds >= 0, got {duration}")));
    }
    Ok(())
}

/// Checks that move number `number` (from 1, for the message) can follow a motion that ends at
/// `end_point` moving at `end_velocity`: it starts there (within [`JOIN_TOL`]) with that velocity
/// and lasts a positive finite time. The one join rule of a cycle and of a stream that is extended.
pub(crate) fn check_join<M: Motion>(m: &M, end_point: Vector3<f64>, end_velocity: Vector3<f64>, number: usize) -> Result<()> {
    let start = m.at_time(0.0)?.p;
    let gap = (start - end_point).norm();
    if !(gap <= JOIN_TOL) {
        let (s, e) = (start, end_point);
        return Err(Error::InvalidInput(format!(
            "move {number} starts at ({}, {}, {}) m but the cycle ends at ({}, {}, {}) m ({gap:e} m apart): plan it from the \
             previous move's place point (a return move place → pick goes in between)",
            s.x, s.y, s.z, e.x, e.y, e.z
        )));
    }
    let jump = (m.start_state().v - end_velocity).norm();
    if !(jump <= JOIN_TOL * (1.0 + end_velocity.norm())) {
        return Err(Error::InvalidInput(format!(
            "move {number} starts at {:?} m/s but the cycle ends moving at {:?} m/s: a move must start with the velocity the \
             cycle ends with (at rest, or following the belt it is on)",
            m.start_state().v.as_slice(),
            end_velocity.as_slice()
        )));
    }
    let d = m.duration();
    if !(d.is_finite() && d > 0.0) {
        return Err(Error::InvalidInput(format!("move {number} has duration {d} s; a move must last a finite time > 0")));
    }
    Ok(())
}

impl<M: Motion> Cycle<M> {
    /// A cycle that starts with `first` (a pick → place move), preceded by a dwell of `lead_dwell`
    /// seconds at its start point (0: none).
    pub fn new(first: M, lead_dwell: f64) -> Result<Self> {
        let p = first.start_point();
        Cycle::starting_at(p, lead_dwell, Vector3::zeros(), first, Role::Transfer)
    }

    /// A cycle that starts at `point`, follows `velocity` from there for `lead` seconds (at rest
    /// for a zero velocity; 0: no lead), then runs `first`, a move of `role`, from where that
    /// leaves it.
    pub fn starting_at(point: Vector3<f64>, lead: f64, velocity: Vector3<f64>, first: M, role: Role) -> Result<Self> {
        check_dwell(lead)?;
        let p = point;
        let mut c = Cycle {
            entries: Vec::new(),
            pieces: Vec::new(),
            duration: 0.0,
            path_length: 0.0,
            first_move: 0,
            moves: 0,
            names: StepNames::default(),
            start_point: p,
            end_point: p,
            start_velocity: velocity,
            end_velocity: velocity,
        };
        // The lead is the grip at the first pick before a pick → place move; before any other, a
        // wait.
        c.push_track(lead, if role == Role::Transfer { DwellAt::Pick } else { DwellAt::Start }, velocity)?;
        c.first_move = c.entries.len();
        c.push(first, role)?;
        Ok(c)
    }

    /// Appends every step of `other` (which must start where this cycle ends).
    pub fn extend(&mut self, other: &Cycle<M>) -> Result<()>
    where
        M: Clone,
    {
        for e in &other.entries {
            match &e.step {
                Step::Move(m) => self.push(m.clone(), e.role.unwrap_or(Role::Transfer))?,
                Step::Dwell(d) => self.push_track(d.duration, d.at, d.velocity)?,
            }
        }
        Ok(())
    }

    /// Holds the end point for `duration` seconds (0 adds nothing).
    pub fn push_dwell(&mut self, duration: f64, at: DwellAt) -> Result<()> {
        self.push_track(duration, at, Vector3::zeros())
    }

    /// Follows a point moving at `velocity` from the end point for `duration` seconds (a part on a
    /// belt while the gripper works; 0 adds nothing).
    pub fn push_track(&mut self, duration: f64, at: DwellAt, velocity: Vector3<f64>) -> Result<()> {
        check_dwell(duration)?;
        if !velocity.iter().all(|v| v.is_finite()) {
            return Err(Error::InvalidInput(format!("a dwell's velocity must be finite, got {velocity:?}")));
        }
        if duration == 0.0 {
            return Ok(());
        }
        let name = self.names.next_dwell(at);
        let e = self.entries.len();
        self.pieces.push(Piece { entry: e, inner: 0, start: self.duration, name: name.clone() });
        self.entries.push(Entry {
            step: Step::Dwell(Dwell { point: self.end_point, duration, at, velocity }),
            start: self.duration,
            duration,
            name,
            role: None,
            first_piece: self.pieces.len() - 1,
        });
        self.duration += duration;
        self.end_point += velocity * duration;
        self.end_velocity = velocity;
        Ok(())
    }

    /// Appends a pick → place move; it must start where the cycle ends (within [`JOIN_TOL`]) and
    /// have a positive finite duration.
    pub fn push_move(&mut self, m: M) -> Result<()> {
        self.push(m, Role::Transfer)
    }

    /// Appends a move to the next pick point (as [`push_move`](Cycle::push_move) checks it).
    pub fn push_return(&mut self, m: M) -> Result<()> {
        self.push(m, Role::Return)
    }

    fn push(&mut self, m: M, role: Role) -> Result<()> {
        check_join(&m, self.end_point, self.end_velocity, self.moves + 1)?;
        let d = m.duration();
        let end = m.end_state();
        self.moves += 1;
        let name = self.names.next_move(role);
        let e = self.entries.len();
        let first_piece = self.pieces.len();
        for i in 0..m.piece_count() {
            let piece = format!("{name}: {}", m.piece_name(i));
            self.pieces.push(Piece { entry: e, inner: i, start: self.duration + m.piece_start(i), name: piece });
        }
        self.path_length += m.path_length();
        self.entries.push(Entry { step: Step::Move(m), start: self.duration, duration: d, name, role: Some(role), first_piece });
        self.duration += d;
        self.end_point = end.p;
        self.end_velocity = end.v;
        Ok(())
    }

    /// A dwell of `dwell` seconds at the end point, then `m` (a pick → place move): what a running
    /// line appends when the next move is known.
    pub fn append(&mut self, dwell: f64, at: DwellAt, m: M) -> Result<()> {
        check_dwell(dwell)?;
        // Both checks pass before anything changes, so a refused move leaves the cycle as it was.
        check_join(&m, self.end_point, if dwell > 0.0 { Vector3::zeros() } else { self.end_velocity }, self.moves + 1)?;
        self.push_dwell(dwell, at)?;
        self.push_move(m)
    }

    /// The steps in time order.
    pub fn entries(&self) -> &[Entry<M>] {
        &self.entries
    }

    /// The moves in order.
    pub fn moves(&self) -> impl Iterator<Item = &M> {
        self.entries.iter().filter_map(|e| match &e.step {
            Step::Move(m) => Some(m),
            Step::Dwell(_) => None,
        })
    }

    /// Number of moves.
    pub fn move_count(&self) -> usize {
        self.moves
    }

    /// The first move.
    pub fn first(&self) -> &M {
        match &self.entries[self.first_move].step {
            Step::Move(m) => m,
            Step::Dwell(_) => unreachable!("first_move indexes a move"),
        }
    }

    /// Where the cycle starts (m).
    pub fn start_point(&self) -> Vector3<f64> {
        self.start_point
    }

    /// Where the cycle ends and rests (m).
    pub fn end_point(&self) -> Vector3<f64> {
        self.end_point
    }

    /// Index into [`entries`](Cycle::entries) of the step holding piece `i`.
    pub fn entry_of_piece(&self, i: usize) -> usize {
        self.pieces[i.min(self.pieces.len() - 1)].entry
    }
}

impl<M: Motion> Motion for Cycle<M> {
    fn task(&self) -> &PickPlace {
        self.first().task()
    }
    fn duration(&self) -> f64 {
        self.duration
    }
    fn path_length(&self) -> f64 {
        self.path_length
    }
    fn piece_count(&self) -> usize {
        self.pieces.len()
    }
    fn piece_start(&self, i: usize) -> f64 {
        self.pieces[i.min(self.pieces.len() - 1)].start
    }
    fn piece_name(&self, i: usize) -> &str {
        &self.pieces[i.min(self.pieces.len() - 1)].name
    }
    fn start_point(&self) -> Vector3<f64> {
        self.start_point
    }
    fn end_point(&self) -> Vector3<f64> {
        self.end_point
    }
    fn start_state(&self) -> CartesianState {
        CartesianState { p: self.start_point, v: self.start_velocity, a: Vector3::zeros() }
    }
    fn end_state(&self) -> CartesianState {
        CartesianState { p: self.end_point, v: self.end_velocity, a: Vector3::zeros() }
    }
    fn min_samples_per_piece(&self) -> usize {
        self.moves().map(|m| m.min_samples_per_piece()).min().unwrap_or(crate::motion::MIN_SAMPLES_PER_PIECE)
    }
    fn waypoints(&self) -> Vec<(String, Vector3<f64>)> {
        // Each move by its step name ("the place point of return 1").
        let mut out = Vec::new();
        for e in &self.entries {
            if let Step::Move(m) = &e.step {
                out.extend(m.waypoints().into_iter().map(|(name, p)| (format!("{name} of {}", e.name), p)));
            }
        }
        out
    }
    #[inline]
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        match self.locate(t, cursor) {
            Located::Dwell(p, v) => Ok(CartesianState { p, v, a: Vector3::zeros() }),
            Located::Move(m, local, mut inner, e) => {
                let s = m.at_time_with(local, &mut inner)?;
                self.store(cursor, e, m, &inner);
                Ok(s)
            }
        }
    }
    fn jerk_within(&self, t: f64, cursor: &mut Cursor) -> Result<Option<Vector3<f64>>> {
        match self.locate(t, cursor) {
            Located::Dwell(..) => Ok(Some(Vector3::zeros())),
            Located::Move(m, local, mut inner, e) => {
                let j = m.jerk_at(local, &mut inner)?;
                self.store(cursor, e, m, &inner);
                Ok(j)
            }
        }
    }
    fn arc_length_at(&self, t: f64) -> f64 {
        match self.locate(t, &mut Cursor::default()) {
            Located::Dwell(..) => f64::NAN,
            Located::Move(m, local, _, _) => m.arc_length_at(local),
        }
    }
    fn segment_at(&self, t: f64) -> &'static str {
        match self.locate(t, &mut Cursor::default()) {
            Located::Dwell(..) => "dwell",
            Located::Move(m, local, _, _) => m.segment_at(local),
        }
    }
}

/// Where a time falls in a cycle: a dwell's point and velocity then, or a move with the time from
/// its start, the cursor to resume it from and its entry.
enum Located<'a, M> {
    Dwell(Vector3<f64>, Vector3<f64>),
    Move(&'a M, f64, Cursor, usize),
}

impl<M: Motion> Cycle<M> {
    /// The step that holds `0 < t < duration` (the piece search resumes from `cursor`).
    #[inline]
    fn locate(&self, t: f64, cursor: &mut Cursor) -> Located<'_, M> {
        let n = self.pieces.len();
        let prev = cursor.piece.min(n - 1);
        let mut i = prev;
        if self.pieces[i].start > t {
            i = 0;
        }
        while i + 1 < n && self.pieces[i + 1].start <= t {
            i += 1;
        }
        let e = self.pieces[i].entry;
        let entry = &self.entries[e];
        match &entry.step {
            Step::Dwell(d) => {
                cursor.piece = i;
                cursor.gamma = 0.0;
                Located::Dwell(d.point + d.velocity * (t - entry.start), d.velocity)
            }
            Step::Move(m) => {
                let inner = if self.pieces[prev].entry == e {
                    Cursor { piece: self.pieces[prev].inner, gamma: cursor.gamma, segment: cursor.segment }
                } else {
                    Cursor::default()
                };
                Located::Move(m, t - entry.start, inner, e)
            }
        }
    }

    /// Carries a move's cursor back into the cycle's.
    #[inline]
    fn store(&self, cursor: &mut Cursor, e: usize, m: &M, inner: &Cursor) {
        let entry = &self.entries[e];
        let last = entry.first_piece + m.piece_count() - 1;
        cursor.piece = (entry.first_piece + inner.piece).min(last);
        cursor.gamma = inner.gamma;
        cursor.segment = inner.segment;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::paper::Trajectory;

    fn mv(a: [f64; 3], b: [f64; 3]) -> Trajectory {
        let task = PickPlace::new(Vector3::from(a), Vector3::from(b), -0.75, 0.02, 15.0, 30.0).unwrap();
        Trajectory::plan(&task, 0.5, 0.5).unwrap()
    }

    fn sample_cycle() -> Cycle<Trajectory> {
        let (a, b, c) = ([-0.1, 0.0, -0.8], [0.1, 0.0, -0.8], [0.0, 0.1, -0.79]);
        let mut cy = Cycle::new(mv(a, b), 0.05).unwrap();
        cy.push_dwell(0.05, DwellAt::Place).unwrap();
        cy.push_move(mv(b, c)).unwrap();
        cy.push_dwell(0.04, DwellAt::Pick).unwrap();
        cy.push_move(mv(c, a)).unwrap();
        cy
    }

    #[test]
    fn steps_and_pieces_are_named_by_one_rule() {
        let (a, b, c) = ([-0.1, 0.0, -0.8], [0.1, 0.0, -0.8], [0.0, 0.1, -0.79]);
        let mut cy = Cycle::new(mv(a, b), 0.05).unwrap();
        cy.push_dwell(0.05, DwellAt::Place).unwrap();
        cy.push_return(mv(b, c)).unwrap();
        cy.push_dwell(0.04, DwellAt::Pick).unwrap();
        cy.push_move(mv(c, a)).unwrap();
        cy.push_dwell(0.03, DwellAt::Place).unwrap();
        let names: Vec<&str> = cy.entries().iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["dwell at pick 1", "move 1", "dwell at place 1", "return 1", "dwell at pick 2", "move 2", "dwell at place 2"]);
        // Every piece is "<its step>: <the move's own piece>" or, for a dwell, its step.
        for i in 0..cy.piece_count() {
            let e = &cy.entries()[cy.entry_of_piece(i)];
            match &e.step {
                Step::Dwell(_) => assert_eq!(cy.piece_name(i), e.name),
                Step::Move(m) => {
                    let first = cy.entries()[..cy.entry_of_piece(i)]
                        .iter()
                        .map(|x| if let Step::Move(m) = &x.step { m.piece_count() } else { 1 })
                        .sum::<usize>();
                    assert_eq!(cy.piece_name(i), format!("{}: {}", e.name, m.piece_name(i - first)));
                }
            }
        }
        // A cycle that starts with an approach; extending keeps each step's role and counts on.
        let mut line = Cycle::starting_at(Vector3::from(c), 0.0, Vector3::zeros(), mv(c, a), Role::Return).unwrap();
        line.push_move(mv(a, b)).unwrap();
        line.extend(&Cycle::starting_at(Vector3::from(b), 0.0, Vector3::zeros(), mv(b, c), Role::Return).unwrap()).unwrap();
        let names: Vec<&str> = line.entries().iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["approach", "move 1", "return 1"]);
        // A lead before an approach is a wait, not a pick's dwell; before a pick → place move, the
        // first pick's dwell.
        let mut job = Cycle::starting_at(Vector3::from(c), 0.2, Vector3::zeros(), mv(c, a), Role::Return).unwrap();
        job.push_dwell(0.05, DwellAt::Pick).unwrap();
        job.push_move(mv(a, b)).unwrap();
        let names: Vec<&str> = job.entries().iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["wait", "approach", "dwell at pick 1", "move 1"]);
        let cy = Cycle::starting_at(Vector3::from(a), 0.2, Vector3::zeros(), mv(a, b), Role::Transfer).unwrap();
        assert_eq!(cy.entries()[0].name, "dwell at pick 1");
    }

    #[test]
    fn duration_is_the_sum_of_the_steps() {
        let cy = sample_cycle();
        let sum: f64 = cy.entries().iter().map(|e| e.duration).sum();
        let moves: f64 = cy.moves().map(|m| m.duration()).sum();
        assert!((cy.duration() - sum).abs() < 1e-12);
        assert!((cy.duration() - moves - 0.14).abs() < 1e-12);
        assert_eq!(cy.move_count(), 3);
        assert_eq!(cy.piece_count(), 3 + cy.moves().map(|m| m.piece_count()).sum::<usize>());
        assert!((cy.end_point() - cy.start_point()).norm() < 1e-12);
    }

    #[test]
    fn each_move_is_its_own_motion_shifted() {
        let cy = sample_cycle();
        for e in cy.entries() {
            if let Step::Move(m) = &e.step {
                for k in 0..=50 {
                    let t = e.duration * k as f64 / 50.0;
                    let (a, b) = (cy.at_time(e.start + t).unwrap(), m.at_time(t).unwrap());
                    assert!((a.p - b.p).norm() < 1e-9 && (a.v - b.v).norm() < 1e-6, "t = {t}");
                }
            }
        }
    }

    #[test]
    fn continuous_at_every_join() {
        // Position, velocity and acceleration on both sides of every piece start agree; finite
        // differences of the position agree with the velocity everywhere on a dense grid.
        let cy = sample_cycle();
        let eps = 1e-7;
        for i in 1..cy.piece_count() {
            let t = cy.piece_start(i);
            let (l, r) = (cy.at_time(t - eps).unwrap(), cy.at_time(t + eps).unwrap());
            assert!((r.p - l.p - (l.v + r.v) * eps).norm() < 1e-10, "p jumps at {}", cy.piece_name(i));
            assert!((l.v - r.v).norm() < 1e-4, "v jumps at {}: {} vs {}", cy.piece_name(i), l.v, r.v);
            assert!((l.a - r.a).norm() < 1e-2, "a jumps at {}: {} vs {}", cy.piece_name(i), l.a, r.a);
        }
        let n = 20_000;
        let h = cy.duration() / n as f64;
        let mut cur = Cursor::default();
        let s: Vec<CartesianState> = (0..=n).map(|k| cy.at_time_with(k as f64 * h, &mut cur).unwrap()).collect();
        for k in 1..n {
            let fd_v = (s[k + 1].p - s[k - 1].p) / (2.0 * h);
            let fd_a = (s[k + 1].v - s[k - 1].v) / (2.0 * h);
            assert!((fd_v - s[k].v).norm() < 1e-3, "v at t = {}", k as f64 * h);
            assert!((fd_a - s[k].a).norm() < 0.5, "a at t = {}", k as f64 * h);
        }
    }

    #[test]
    fn cursor_and_fresh_samples_agree() {
        let cy = sample_cycle();
        let mut cur = Cursor::default();
        for k in 0..3000 {
            let t = cy.duration() * k as f64 / 2999.0;
            let (a, b) = (cy.at_time_with(t, &mut cur).unwrap(), cy.at_time(t).unwrap());
            assert!((a.p - b.p).norm() < 1e-10, "t = {t}");
        }
        // backwards too
        for k in (0..300).rev() {
            let t = cy.duration() * k as f64 / 299.0;
            let (a, b) = (cy.at_time_with(t, &mut cur).unwrap(), cy.at_time(t).unwrap());
            assert!((a.p - b.p).norm() < 1e-10, "t = {t}");
        }
    }

    #[test]
    fn rests_outside_the_cycle() {
        let cy = sample_cycle();
        let before = cy.at_time(-1.0).unwrap();
        let after = cy.at_time(cy.duration() + 1.0).unwrap();
        assert_eq!(before.p, cy.start_point());
        assert_eq!(after.p, cy.end_point());
        assert_eq!(before.v.norm() + after.v.norm() + after.a.norm(), 0.0);
        assert!(cy.at_time(f64::NAN).is_err());
    }

    #[test]
    fn a_gap_is_refused_and_leaves_the_cycle_unchanged() {
        let mut cy = Cycle::new(mv([-0.1, 0.0, -0.8], [0.1, 0.0, -0.8]), 0.0).unwrap();
        let before = cy.clone();
        let e = cy.append(0.1, DwellAt::Place, mv([0.0, 0.1, -0.8], [0.1, 0.1, -0.8])).unwrap_err();
        assert!(e.message().contains("starts at"), "{e}");
        assert_eq!(cy, before);
        assert!(cy.push_dwell(-1.0, DwellAt::Pick).is_err());
        assert!(cy.push_dwell(f64::NAN, DwellAt::Pick).is_err());
        cy.append(0.1, DwellAt::Place, mv([0.1, 0.0, -0.8], [-0.1, 0.0, -0.8])).unwrap();
        assert_eq!(cy.move_count(), 2);
        assert!(cy.piece_name(cy.piece_count() - 1).starts_with("move 2: "));
    }

    #[test]
    fn extremes_cover_every_move() {
        let cy = sample_cycle();
        let robot = crate::robot::kinematics::DeltaRobot::paper();
        let req = crate::limits::extremes::ExtremesRequest::kinematic(1000.0);
        let ex = crate::limits::extremes::extremes(&cy, &robot, &req).unwrap();
        for m in cy.moves() {
            let e = crate::limits::extremes::extremes(m, &robot, &req).unwrap();
            for j in 0..3 {
                let q = crate::limits::Quantity::Velocity;
                assert!(ex.max(q, j).unwrap().value >= e.max(q, j).unwrap().value - 1e-9);
                assert!(ex.min(q, j).unwrap().value <= e.min(q, j).unwrap().value + 1e-9);
            }
        }
    }
}
