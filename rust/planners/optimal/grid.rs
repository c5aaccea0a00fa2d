//! The grid of the time-optimal planner along the door path, and what the rows need at each node.

use super::constraints::Node;
use crate::error::{Error, Result};
use crate::limits::{Limits, Quantity, Range};
use crate::robot::dynamics::DeltaDynamics;
use crate::robot::kinematics::DeltaRobot;
use crate::task::door::{DoorCursor, DoorPath};

/// A grid on a door path with what its rows come from: the path, the robot, the limits, the node
/// positions `s` and their data `nodes` ([`nodes`]).
#[derive(Debug, Clone, Copy)]
pub struct Grid<'a> {
    /// The path.
    pub door: &'a DoorPath,
    /// The robot.
    pub robot: &'a DeltaRobot,
    /// The limits the rows hold.
    pub limits: &'a Limits,
    /// The node positions (m of arc length).
    pub s: &'a [f64],
    /// The nodes' data.
    pub nodes: &'a [Node],
}

/// Fewest grid intervals on a PH corner, whatever its length: a corner of 0.1 mm turns the
/// joints as sharply as one of 20 mm turns them slowly, and the jerk stage only sees the limits
/// at the nodes (with fewer, the motion between two nodes of a short corner breaks the jerk limit
/// by orders of magnitude and the re-solves crawl).
pub const MIN_CORNER_INTERVALS: usize = 16;

/// The grid: every segment joint is a node; nodes are spread by a density that is 4× higher on
/// the PH corners and up to 15× higher near both ends of the path (5× over the last 5% of the
/// length, where the speed is low, and 10× more over the last 1%, where the jerk-limited start
/// from rest ramps the acceleration up: a coarse first stage forces its constant-jerk arc
/// `s ∝ t³` over too long a distance, which cost Case 1 0.6% of its cycle at 8000 rad/s³), with
/// at least [`MIN_CORNER_INTERVALS`] intervals on every corner and 2 on every other segment.
pub fn grid(door: &DoorPath, nodes: usize) -> Vec<f64> {
    let len = door.length();
    let joints = door.joints();
    let nseg = door.segment_count();
    let density = |s: f64, curved: bool| {
        let d = s.min(len - s).max(0.0) / (0.05 * len);
        (if curved { 4.0 } else { 1.0 }) + 4.0 * (-d).exp() + 10.0 * (-5.0 * d).exp()
    };
    // Mass of each segment by a fine trapezoid rule.
    const FINE: usize = 256;
    let mut cum: Vec<Vec<f64>> = Vec::with_capacity(nseg);
    let mut mass = Vec::with_capacity(nseg);
    for k in 0..nseg {
        let (a, b) = (joints[k], joints[k + 1]);
        let curved = door.is_curved(k);
        let mut c = vec![0.0; FINE + 1];
        for i in 0..FINE {
            let (x0, x1) = (a + (b - a) * i as f64 / FINE as f64, a + (b - a) * (i + 1) as f64 / FINE as f64);
            c[i + 1] = c[i] + 0.5 * (density(x0, curved) + density(x1, curved)) * (x1 - x0);
        }
        mass.push(c[FINE]);
        cum.push(c);
    }
    let total: f64 = mass.iter().sum();
    let intervals = nodes.saturating_sub(1).max(nseg * 2);
    let mut s = vec![0.0];
    for k in 0..nseg {
        let (a, b) = (joints[k], joints[k + 1]);
        let least = if door.is_curved(k) { MIN_CORNER_INTERVALS } else { 2 };
        let m = ((intervals as f64 * mass[k] / total).round() as usize).max(least);
        let c = &cum[k];
        for i in 1..m {
            let target = c[FINE] * i as f64 / m as f64;
            let j = c.partition_point(|&v| v < target).clamp(1, FINE);
            let f = (target - c[j - 1]) / (c[j] - c[j - 1]);
            s.push(a + (b - a) * (j as f64 - 1.0 + f) / FINE as f64);
        }
        s.push(b);
    }
    s
}

/// The rows' data at every grid node `s`: the path point and the joint path derivatives (from
/// both sides at a segment joint, where θ''' jumps, and halfway to the next node), the torque rows
/// and the torque's position-only parts (at the node and at the quarter points of the stage after
/// it) when torque is limited.
///
/// Errors (each a property of the path, which no timing can fix): a point out of reach or
/// singular, and a joint position limit broken by the path itself.
pub fn nodes(door: &DoorPath, robot: &DeltaRobot, s: &[f64], limits: &Limits) -> Result<Vec<Node>> {
    let position = limits.joint.get(Quantity::Position);
    // The pick and place points first: out of reach or beyond a position limit there is the
    // task's fault, and says more than the first path point the search would meet.
    for (name, at) in [("pick point", 0.0), ("place point", door.length())] {
        let p = door.eval(at, &mut DoorCursor::default()).p;
        let theta = robot.reach(name, &p)?;
        if let Some(pos) = position {
            for j in 0..3 {
                if !(theta[j] >= pos[j].lo && theta[j] <= pos[j].hi) {
                    return Err(Error::InvalidTask(format!(
                        "the {name} ({}, {}, {}) m needs joint {} at θ = {:.6} rad, outside its position limit [{}, {}] rad: \
                         move the {name}, or widen the position limit",
                        p.x,
                        p.y,
                        p.z,
                        j + 1,
                        theta[j],
                        pos[j].lo,
                        pos[j].hi
                    )));
                }
            }
        }
    }
    let mut cur = DoorCursor::default();
    let mut out = s.iter().map(|&si| node_at(door, robot, si, limits, &mut cur)).collect::<Result<Vec<_>>>()?;
    // A cursor of its own: it follows the path forward from its start.
    let mut cur = DoorCursor::default();
    for i in 0..out.len().saturating_sub(1) {
        fill_stage(door, robot, &mut out[i], s[i + 1], limits, &mut cur)?;
    }
    Ok(out)
}

/// The rows' data halfway along every stage of the grid `s` (one per stage; no segment joint lies
/// inside a stage, so the third derivatives have one side), for the jerk stage's rows there
/// ([`super::jerk`]).
pub fn midpoints(door: &DoorPath, robot: &DeltaRobot, s: &[f64], limits: &Limits) -> Result<Vec<Node>> {
    let mut cur = DoorCursor::default();
    s.windows(2).map(|w| node_at(door, robot, 0.5 * (w[0] + w[1]), limits, &mut cur)).collect()
}

/// The nodes of a grid `law` that holds every node of `grid` and a few more, into `out`: the
/// nodes of `grid` are reused, with their stage data recomputed where a node of `law` splits
/// their stage.
pub fn refined_nodes(grid: &Grid<'_>, law: &[f64], out: &mut Vec<Node>) -> Result<()> {
    let Grid { door, robot, limits, s, nodes } = *grid;
    let (mut cur, mut stage_cur) = (DoorCursor::default(), DoorCursor::default());
    out.clear();
    let mut i = 0;
    for (k, &sk) in law.iter().enumerate() {
        while i + 1 < s.len() && s[i] < sk {
            i += 1;
        }
        let mut node = if s[i] == sk { nodes[i] } else { node_at(door, robot, sk, limits, &mut cur)? };
        if let Some(&next) = law.get(k + 1) {
            if !(s[i] == sk && s.get(i + 1) == Some(&next)) {
                fill_stage(door, robot, &mut node, next, limits, &mut stage_cur)?;
            }
        }
        out.push(node);
    }
    Ok(())
}

/// The node at `si`, without the data of the stage after it ([`fill_stage`]).
fn node_at(door: &DoorPath, robot: &DeltaRobot, si: f64, limits: &Limits, cur: &mut DoorCursor) -> Result<Node> {
    let joints = door.joints();
    let eps = 1e-12 * door.length();
    let place = |e: Error| e.context(format_args!("at s = {si:.6} m (segment {})", door.name_at(si)));
    let q = door.eval(si, cur);
    let jd = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).map_err(place)?;
    let (mut d3l, mut jd3l) = (q.d3, jd.d3);
    if joints[1..joints.len() - 1].iter().any(|&j| (j - si).abs() <= eps) {
        let mut c = DoorCursor::default();
        let ql = door.eval(si - 1e-12 * door.length(), &mut c);
        d3l = ql.d3;
        jd3l = robot.joint_path_derivatives(&ql.p, &ql.d1, &ql.d2, &ql.d3).map_err(place)?.d3;
    }
    if let Some(pos) = limits.joint.get(Quantity::Position) {
        check_position(pos, &jd.theta, si, door)?;
    }
    let (torque, frame) = match torque_dynamics(limits) {
        Some(d) => {
            (Some(d.torque_rows(robot, &q.p, &q.d1, &q.d2).map_err(place)?), Some(d.torque_frame(robot, &q.p, &jd.theta).map_err(place)?))
        }
        None => (None, None),
    };
    Ok(Node { s: si, point: q, joint: jd, d3_left: d3l, joint_d3_left: jd3l, torque, joint_mid: None, frame, stage_frames: None })
}

/// The dynamics whose torque the limits limit.
pub fn torque_dynamics(limits: &Limits) -> Option<DeltaDynamics> {
    limits.dynamics.filter(|_| limits.has(Quantity::Torque))
}

/// Sets the data of the stage from `node` to the node at `next`: the joint path derivatives at
/// its middle and, when torque is limited, the torque's position-only parts at its quarter points.
fn fill_stage(door: &DoorPath, robot: &DeltaRobot, node: &mut Node, next: f64, limits: &Limits, cur: &mut DoorCursor) -> Result<()> {
    let a = node.s;
    let at = |f: f64| a + f * (next - a);
    let place = |e: Error, s: f64| e.context(format_args!("at s = {s:.6} m (segment {})", door.name_at(s)));
    let dynamics = torque_dynamics(limits);
    let frame_at = |d: &DeltaDynamics, f: f64, cur: &mut DoorCursor| {
        let p = door.eval(at(f), cur).p;
        robot.inverse(&p).and_then(|theta| d.torque_frame(robot, &p, &theta)).map_err(|e| place(e, at(f)))
    };
    let quarter = match dynamics {
        Some(d) => Some(frame_at(&d, 0.25, cur)?),
        None => None,
    };
    let q = door.eval(at(0.5), cur);
    let mid = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).map_err(|e| place(e, at(0.5)))?;
    node.joint_mid = Some(mid);
    if let (Some(d), Some(quarter)) = (dynamics, quarter) {
        let half = d.torque_frame(robot, &q.p, &mid.theta).map_err(|e| place(e, at(0.5)))?;
        node.stage_frames = Some([quarter, half, frame_at(&d, 0.75, cur)?]);
    }
    Ok(())
}

/// The error for a joint position limit that the path itself breaks at `s`.
pub fn check_position(pos: &[Range; 3], theta: &nalgebra::Vector3<f64>, s: f64, door: &DoorPath) -> Result<()> {
    for j in 0..3 {
        if !(theta[j] >= pos[j].lo && theta[j] <= pos[j].hi) {
            return Err(position_broken(j, theta[j], pos[j], &format!("s = {s:.6} m (segment {})", door.name_at(s))));
        }
    }
    Ok(())
}

/// The error for joint `j`'s position `theta` outside `range` at `place`: no timing can fix it.
pub fn position_broken(j: usize, theta: f64, range: Range, place: &str) -> Error {
    Error::InvalidTask(format!(
        "joint position limit of joint {} is broken by the path itself: θ = {theta:.6} rad outside [{}, {}] at {place}; no \
         timing can fix this: move the task or widen the position limit",
        j + 1,
        range.lo,
        range.hi,
    ))
}
