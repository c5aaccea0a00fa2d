//! A queue of motions on one time base, sampled forward: what a running stream holds.
//!
//! A [`MotionQueue`] starts with one motion and grows at its end ([`MotionQueue::append`]: a dwell,
//! then a move, joined by the rule of a [`Cycle`](crate::motion::cycle::Cycle)). Sampling it at a
//! time forward of the last sample drops every step that ends before it, so what a long-running
//! stream holds stays bounded (the step being sampled and those appended ahead of it), and an
//! append costs the size of the appended move whatever was streamed before: no step is copied.
//!
//! The samples are those of the cycle of the same steps, bit for bit: each step starts where the
//! cycle's entry would (the same sums of durations in the same order), a move is sampled at the
//! same local time with the same warm start, a dwell by the same formula.

use crate::error::{Error, Result};
use crate::motion::cycle::{check_dwell, check_join, Dwell, DwellAt, Role, Step, StepNames};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::robot::kinematics::{DeltaRobot, JointState};
use nalgebra::Vector3;
use std::collections::VecDeque;

/// One step held by the queue: its start on the queue's time base and its name (a cycle's naming,
/// [`StepNames`]; for messages).
#[derive(Debug, Clone, PartialEq)]
struct Held<M> {
    step: Step<M>,
    start: f64,
    name: String,
}

/// Moves and dwells on one time base, sampled forward; the steps already passed are dropped (see
/// the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct MotionQueue<M> {
    steps: VecDeque<Held<M>>,
    /// Index into `steps` of the step that held the last sample.
    current: usize,
    /// Where the last sample was inside the current step's motion.
    cursor: Cursor,
    released: usize,
    duration: f64,
    start: CartesianState,
    end: CartesianState,
    moves: usize,
    names: StepNames,
}

impl<M: Motion> MotionQueue<M> {
    /// A queue holding `first`, a motion of `moves` moves (1 for a single move; a cycle's move
    /// count), from time 0.
    pub fn new(first: M, moves: usize) -> Self {
        let (start, end, duration) = (first.start_state(), first.end_state(), first.duration());
        let mut steps = VecDeque::with_capacity(4);
        // The first motion's pieces keep their own names (a cycle's included).
        steps.push_back(Held { step: Step::Move(first), start: 0.0, name: String::new() });
        MotionQueue {
            steps,
            current: 0,
            cursor: Cursor::default(),
            released: 0,
            duration,
            start,
            end: CartesianState { p: end.p, v: end.v, a: Vector3::zeros() },
            moves,
            names: StepNames::after(moves),
        }
    }

    /// A dwell of `dwell` seconds at the end point (0: none), then `m`, which must start where the
    /// queue ends (the join rule of a cycle). Nothing changes when it is refused. Costs the size of
    /// `m`: no step held is copied.
    pub fn append(&mut self, dwell: f64, at: DwellAt, m: M) -> Result<()> {
        check_dwell(dwell)?;
        check_join(&m, self.end.p, if dwell > 0.0 { Vector3::zeros() } else { self.end.v }, self.moves + 1)?;
        if dwell > 0.0 {
            let velocity = Vector3::zeros();
            self.steps.push_back(Held {
                step: Step::Dwell(Dwell { point: self.end.p, duration: dwell, at, velocity }),
                start: self.duration,
                name: self.names.next_dwell(at),
            });
            self.duration += dwell;
            self.end.p += velocity * dwell;
            self.end.v = velocity;
        }
        self.moves += 1;
        let (d, end) = (m.duration(), m.end_state());
        let name = self.names.next_move(Role::Transfer);
        self.steps.push_back(Held { step: Step::Move(m), start: self.duration, name });
        self.duration += d;
        self.end = CartesianState { p: end.p, v: end.v, a: Vector3::zeros() };
        Ok(())
    }

    /// The duration of everything appended so far (s), from time 0.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// Moves so far (those already dropped included).
    pub fn move_count(&self) -> usize {
        self.moves
    }

    /// Steps (moves and dwells) held now: the one that holds the last sample and those after it.
    pub fn held(&self) -> usize {
        self.steps.len()
    }

    /// Steps dropped so far because every later sample lies beyond them.
    pub fn released(&self) -> usize {
        self.released
    }

    /// Back to the first step, for sampling from time 0 again; refused once a step was dropped.
    pub fn rewind(&mut self) -> Result<()> {
        if self.released > 0 {
            return Err(self.released_error());
        }
        self.current = 0;
        self.cursor = Cursor::default();
        Ok(())
    }

    fn released_error(&self) -> Error {
        Error::InvalidInput(format!(
            "the stream has already streamed and let go of its first {} steps (moves and dwells), so that what it holds stays \
             bounded however long it runs: it cannot go back to the start; make a new stream from the motion instead",
            self.released
        ))
    }

    /// The Cartesian state at `t` (the state of the cycle of the same steps), dropping every step
    /// that ends at or before `t` when a later one holds it: sample forward (an earlier time than
    /// a dropped step's is refused).
    #[inline]
    pub fn state_at(&mut self, t: f64) -> Result<CartesianState> {
        if t.is_nan() {
            return Err(Error::InvalidInput("time must not be NaN".to_string()));
        }
        if !(t > 0.0) {
            if self.released > 0 {
                return Err(self.released_error());
            }
            return Ok(self.start.carried(t));
        }
        if t >= self.duration {
            return Ok(self.end.carried(t - self.duration));
        }
        let n = self.steps.len();
        let mut i = self.current.min(n - 1);
        if self.steps[i].start > t {
            if self.released > 0 && self.steps[0].start > t {
                return Err(self.released_error());
            }
            i = 0;
        }
        while i + 1 < n && self.steps[i + 1].start <= t {
            i += 1;
        }
        if i != self.current {
            self.cursor = Cursor::default();
            // Every later sample lies at or after t, in step i or later: the steps before it go.
            self.steps.drain(..i);
            self.released += i;
            self.current = 0;
        }
        let held = &self.steps[self.current];
        match &held.step {
            Step::Dwell(d) => {
                self.cursor.gamma = 0.0;
                Ok(CartesianState { p: d.point + d.velocity * (t - held.start), v: d.velocity, a: Vector3::zeros() })
            }
            Step::Move(m) => m.at_time_with(t - held.start, &mut self.cursor),
        }
    }

    /// The joint state at `t` on `robot` ([`state_at`](Self::state_at)); an error carries the time
    /// and the step, as [`Motion::joint_at`] does.
    #[inline]
    pub fn joint_at(&mut self, robot: &DeltaRobot, t: f64) -> Result<JointState> {
        let c = self.state_at(t)?;
        robot.joint_motion(&c.p, &c.v, &c.a).map_err(|e| self.context(e, t))
    }

    fn context(&self, e: Error, t: f64) -> Error {
        let name = if t >= self.duration || !(t > 0.0) {
            String::from(if t > 0.0 { "end" } else { "start" })
        } else {
            let held = &self.steps[self.current.min(self.steps.len() - 1)];
            match &held.step {
                Step::Dwell(_) => held.name.clone(),
                Step::Move(m) => {
                    let inner = m.piece_name(m.piece_index(t - held.start));
                    if held.name.is_empty() {
                        inner.to_string()
                    } else {
                        format!("{}: {inner}", held.name)
                    }
                }
            }
        };
        e.context(format_args!("at t = {t:.6} s (phase {name})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::cycle::Cycle;
    use crate::planners::paper::Trajectory;
    use crate::task::pick_place::PickPlace;

    fn mv(a: [f64; 3], b: [f64; 3]) -> Trajectory {
        let task = PickPlace::new(Vector3::from(a), Vector3::from(b), -0.75, 0.02, 15.0, 30.0).unwrap();
        Trajectory::plan(&task, 0.5, 0.5).unwrap()
    }

    const A: [f64; 3] = [-0.1, 0.0, -0.8];
    const B: [f64; 3] = [0.1, 0.0, -0.8];

    #[test]
    fn samples_equal_the_cycle_of_the_same_steps_bit_for_bit() {
        let (ab, ba) = (mv(A, B), mv(B, A));
        let mut cy = Cycle::new(ab.clone(), 0.0).unwrap();
        let mut q = MotionQueue::new(ab.clone(), 1);
        for k in 0..5 {
            let (m, dwell) = if k % 2 == 0 { (ba.clone(), 0.05) } else { (ab.clone(), 0.0) };
            cy.append(dwell, DwellAt::Place, m.clone()).unwrap();
            q.append(dwell, DwellAt::Place, m).unwrap();
        }
        assert_eq!(q.duration(), cy.duration());
        let dt = 1e-3;
        let n = crate::motion::tick_count_dt(cy.duration(), dt).unwrap();
        let mut cur = Cursor::default();
        for k in 0..n {
            let t = k as f64 * dt;
            assert_eq!(q.state_at(t).unwrap(), cy.at_time_with(t, &mut cur).unwrap(), "t = {t}");
        }
        // 6 moves and 3 dwells: all but the last move let go.
        assert!(q.held() == 1 && q.released() == 8, "held {} released {}", q.held(), q.released());
    }

    #[test]
    fn what_is_held_stays_bounded_however_many_moves_are_streamed() {
        let (ab, ba) = (mv(A, B), mv(B, A));
        let mut q = MotionQueue::new(ab.clone(), 1);
        let dt = 0.05;
        let mut tick = 0usize;
        for k in 0..10_000 {
            let m = if k % 2 == 0 { ba.clone() } else { ab.clone() };
            q.append(0.01, DwellAt::Place, m).unwrap();
            // Stream up to the end of the move just appended.
            while (tick as f64) * dt < q.duration() {
                q.state_at(tick as f64 * dt).unwrap();
                tick += 1;
            }
            assert!(q.held() <= 3, "move {k}: {} steps held", q.held());
        }
        assert_eq!(q.move_count(), 10_001);
        assert!(q.rewind().unwrap_err().message().contains("cannot go back"));
        assert!(q.state_at(0.5).is_err());
    }

    #[test]
    fn a_refused_append_changes_nothing() {
        let mut q = MotionQueue::new(mv(A, B), 1);
        let before = q.clone();
        let e = q.append(0.1, DwellAt::Place, mv(A, B)).unwrap_err();
        assert!(e.message().contains("move 2 starts at"), "{e}");
        assert!(q.append(-1.0, DwellAt::Place, mv(B, A)).is_err());
        assert_eq!(q, before);
        q.rewind().unwrap();
    }
}
