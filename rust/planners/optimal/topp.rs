//! The profile without jerk: TOPP-RA ([`reachability`]) on a grid finer than the planner's, as a
//! C¹ law of quintic pieces on the planner's nodes.
//!
//! A motion of constant-s̈ pieces loses time in the first order of the piece length wherever it
//! follows a limit whose s̈ changes along the path: each piece keeps the limit at both its ends,
//! so its s̈ is the smaller of the two ends' and the speed lags behind (Case 1: +0.48 % at 300
//! nodes, +0.22 % at 600, +0.11 % at 1200 against the converged time). So:
//! 1. TOPP-RA runs on a grid [`FINE_NODES`] long, the planner's stages cut into equal parts, with
//!    the rows between the planner's nodes from the dense check's joint interpolant
//!    ([`JointPath`], solved exactly where it fails its test, and for the torque rows).
//! 2. Its profile becomes a law on the planner's nodes: quintic pieces through the fine profile's
//!    `ṡ` and `s̈` at the nodes (`s̈` the mean of the fine stages on both sides) and its time
//!    between them, C¹ in `s`. Where the fine profile switches (its `s̈` jumps: from accelerating
//!    to braking, onto or off a limit), a quintic across the jump would overshoot it by 16 %, so
//!    on a stage with a switch (at either end or within) the law is the fine profile itself, one
//!    constant-`s̈` piece per fine stage.
//! 3. The law is verified on the dense resample, and the fine rows of every piece that breaks a
//!    limit are tightened and TOPP-RA is solved again, as on the planner's grid.
//!
//! Case 1 comes out at +0.06 % and Case 2 at +0.05 % of the converged time with 300 nodes
//! (BENCHMARKS.md).

use super::constraints::{ConstraintSet, Row};
use super::grid::{self, Grid};
use super::profile::{OptimalMotion, PathTime, TimingLaw};
use super::reachability::{reachability, stage_times, Reachability};
use super::verify::{scaled, verify, Check, JointPath};
use super::{infeasible_at, workspace, Failure};
use crate::error::Error;
use crate::task::door::DoorCursor;
use crate::task::pick_place::PickPlace;

/// About how many nodes the fine grid has: the planner's stages are each cut into
/// `FINE_NODES / stages` parts (at most [`MAX_SPLIT`], at least 1).
pub const FINE_NODES: usize = 2400;
/// Most parts a planner's stage is cut into.
pub const MAX_SPLIT: usize = 8;
/// A jump of the fine profile's `s̈` from one fine stage to the next larger than this share of
/// the largest `|s̈|` is a switch.
const SWITCH: f64 = 0.1;

/// The verified no-jerk profile.
pub struct Topp {
    /// The law on the planner's nodes and the switches.
    pub law: TimingLaw,
    /// Its dense check.
    pub check: Check,
    /// `x = ṡ²` of the fine profile at the planner's nodes.
    pub x: Vec<f64>,
    /// Tighten-and-re-solve rounds.
    pub refinements: usize,
}

/// How many parts each of the `stages` of the planner's grid is cut into: about [`FINE_NODES`]
/// fine nodes in all.
pub fn split(stages: usize) -> usize {
    FINE_NODES.div_ceil(stages.max(1)).clamp(1, MAX_SPLIT)
}

/// The fine grid and its rows.
struct Fine {
    /// Fine stages per stage of the planner's grid.
    split: usize,
    s: Vec<f64>,
    /// The rows of every fine node, node `i`'s at `at[i]..at[i + 1]`.
    rows: Vec<Row>,
    at: Vec<usize>,
    /// The fine index of each of the planner's nodes.
    coarse: Vec<usize>,
}

/// The profile of the module docs of `task` on the planner's `grid`, within its limits (no
/// jerk), its stages each cut into `split` ([`split`]; with 1, the law is TOPP-RA's own
/// constant-`s̈` profile on the planner's grid), verified at `rate_hz` and re-solved at most
/// `max_refinements` times.
pub fn topp(task: &PickPlace, grid: &Grid<'_>, split: usize, rate_hz: f64, max_refinements: usize) -> Result<Topp, Failure> {
    let Grid { door, robot, limits, .. } = *grid;
    // Up to a megabyte each: kept for the next plan ([`super::workspace`]; a plan that fails
    // drops them).
    let (rows, mut flat, mut law_nodes) = (workspace::take(), workspace::take(), workspace::take());
    let fine = fine_grid(grid, split, rows).map_err(Failure::Infeasible)?;
    flat.clear();
    flat.extend_from_slice(&fine.rows);
    let mut tight = vec![[1.0f64; 3]; fine.s.len()];
    let mut refinements = 0;
    let (law, check, x) = loop {
        for (i, f) in tight.iter().enumerate() {
            for k in fine.at[i]..fine.at[i + 1] {
                flat[k] = scaled(&fine.rows[k], *f);
            }
        }
        let rows: Vec<&[Row]> = fine.at.windows(2).map(|w| &flat[w[0]..w[1]]).collect();
        let profile = reachability(&fine.s, &rows).ok_or_else(|| infeasible_at(door, &fine.s, &rows, limits))?;
        let (law, at) =
            if fine.split == 1 { (TimingLaw::bang_bang(&fine.s, &profile.x), (0..fine.s.len()).collect()) } else { law(&fine, &profile) };
        let law = law.map_err(|e| Failure::Numerical(e.message().to_string()))?;
        let law_s: Vec<f64> = at.iter().map(|&j| fine.s[j]).collect();
        grid::refined_nodes(grid, &law_s, &mut law_nodes).map_err(Failure::Infeasible)?;
        let check = verify(&OptimalMotion::new(*task, *door, law.clone()), robot, limits, &law_nodes, rate_hz)?;
        if check.stretch_cost() <= super::STRETCH_ACCEPT || refinements >= max_refinements {
            break (law, check, fine.coarse.iter().map(|&j| profile.x[j]).collect());
        }
        // Tighten the fine nodes of every piece that broke a limit, each by what its worst piece
        // needs (as `Tightening::tighten` on the planner's grid).
        let mut need = vec![[1.0f64; 3]; tight.len()];
        for (k, r) in check.piece.iter().enumerate() {
            for q in 0..3 {
                if r[q] > 1.0 + 1e-5 {
                    let f = (1.0 - 2e-4) / r[q];
                    for n in &mut need[at[k]..=at[k + 1]] {
                        n[q] = n[q].min(f);
                    }
                }
            }
        }
        for (t, n) in tight.iter_mut().zip(&need) {
            for q in 0..3 {
                t[q] *= n[q];
            }
        }
        refinements += 1;
    };
    workspace::give(fine.rows);
    workspace::give(flat);
    workspace::give(law_nodes);
    Ok(Topp { law, check, x, refinements })
}

/// The fine grid of `grid`: each stage cut into `split` equal parts, with their rows (module docs,
/// 1) in `rows` (emptied first: a buffer kept from the last plan).
fn fine_grid(grid: &Grid<'_>, split: usize, mut rows: Vec<Row>) -> crate::error::Result<Fine> {
    let Grid { door, robot, limits, s, nodes } = *grid;
    let set = ConstraintSet::new(limits, super::Fit::Inside, false);
    let dynamics = grid::torque_dynamics(limits);
    let n = s.len() - 1;
    let mut fine = Fine {
        split,
        s: Vec::with_capacity(n * split + 1),
        rows: {
            rows.clear();
            rows.reserve(8 * (n * split + 1));
            rows
        },
        at: Vec::with_capacity(n * split + 2),
        coarse: Vec::with_capacity(n + 1),
    };
    fine.at.push(0);
    let mut buf = Vec::new();
    let mut cur = DoorCursor::default();
    for i in 0..=n {
        fine.coarse.push(fine.s.len());
        fine.s.push(s[i]);
        set.rows(&nodes[i], &mut buf);
        fine.rows.extend_from_slice(&buf);
        fine.at.push(fine.rows.len());
        if i == n {
            break;
        }
        let path = JointPath::new(&nodes[i..i + 2]);
        // One node for the stage's points, its fields the rows read set at each.
        let mut node = nodes[i];
        for k in 1..split {
            let si = s[i] + (s[i + 1] - s[i]) * k as f64 / split as f64;
            let q = door.eval(si, &mut cur);
            let place = |e: Error| e.context(format_args!("at s = {si:.6} m (segment {})", door.name_at(si)));
            (node.s, node.point, node.d3_left) = (si, q, q.d3);
            match &path {
                Some(p) => (node.joint.d1, node.joint.d2, node.joint.d3) = p.at(si),
                None => node.joint = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3).map_err(place)?,
            }
            node.joint_d3_left = node.joint.d3;
            if let Some(d) = &dynamics {
                node.torque = Some(d.torque_rows(robot, &q.p, &q.d1, &q.d2).map_err(place)?);
            }
            set.rows(&node, &mut buf);
            fine.s.push(si);
            fine.rows.extend_from_slice(&buf);
            fine.at.push(fine.rows.len());
        }
    }
    Ok(fine)
}

/// The law of the fine `profile` on the planner's nodes (module docs, 2), and the fine index of
/// each of its nodes.
fn law(fine: &Fine, profile: &Reachability) -> (crate::error::Result<TimingLaw>, Vec<usize>) {
    let u = &profile.u;
    let m = u.len();
    let umax = u.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let switch = |j: usize| j > 0 && j < m && (u[j] - u[j - 1]).abs() > SWITCH * umax;
    // The law's nodes, and whether the piece after each follows the fine profile stage by stage.
    let mut at = Vec::with_capacity(fine.coarse.len() + 64);
    let mut fine_piece = Vec::with_capacity(fine.coarse.len() + 64);
    for w in fine.coarse.windows(2) {
        let switched = (w[0]..=w[1]).any(switch);
        let nodes = if switched { w[0]..w[1] } else { w[0]..w[0] + 1 };
        fine_piece.extend(nodes.clone().map(|_| switched));
        at.extend(nodes);
    }
    at.push(m);
    let times = stage_times(&fine.s, &profile.x);
    let mut ends = Vec::with_capacity(at.len());
    let mut left = Vec::with_capacity(at.len());
    for (k, &j) in at.iter().enumerate() {
        let (before, after) = (u[j.saturating_sub(1)], u[j.min(m - 1)]);
        // The mean where quintics meet; next to a piece of the fine profile, each side its own.
        let beside_fine = (k > 0 && fine_piece[k - 1]) || fine_piece.get(k).copied().unwrap_or(false);
        let (l, r) = if beside_fine || j == 0 || j == m { (before, after) } else { (0.5 * (before + after), 0.5 * (before + after)) };
        ends.push(PathTime { s: fine.s[j], sd: profile.x[j].max(0.0).sqrt(), sdd: r, sddd: 0.0 });
        left.push(l);
    }
    let h: Vec<f64> = at.windows(2).map(|w| times[w[0]..w[1]].iter().sum()).collect();
    (TimingLaw::quintics(&ends, &left, &h), at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::limits::{JointLimits, Limits, Quantity, Range};
    use crate::planners::optimal::{plan_time_optimal, OptimalOptions};
    use crate::robot::dynamics::{DeltaDynamics, CODOUREY_SPLIT};
    use crate::robot::kinematics::DeltaRobot;
    use crate::task::door::DoorPath;

    fn robot(angles: [f64; 3]) -> DeltaRobot {
        DeltaRobot::new(0.150, 0.051, 0.325, 0.800, angles).unwrap()
    }

    /// The paper's Case 1 and Case 2 without jerk come within 0.1 % of the converged TOPP times
    /// of the issue (64 000 nodes, found independently of deltaph), and not below them: 300 nodes
    /// of constant-s̈ pieces were +0.48 % and +0.32 %.
    #[test]
    fn the_paper_cases_come_within_a_tenth_of_a_percent_of_the_converged_time() {
        let h = std::f64::consts::FRAC_PI_2;
        let t3 = 2.0 * std::f64::consts::PI / 3.0;
        let cases = [
            (robot([h, h + t3, h + 2.0 * t3]), ([-0.14, 0.0, -0.78], [0.14, 0.0, -0.775], 0.02), 4.0, 0.32859),
            (robot([0.0, t3, 2.0 * t3]), ([-0.025, 0.0, -0.78], [0.025, 0.0, -0.775], 0.03), 3.0, 0.23641),
        ];
        for (robot, (pick, place, corner), v, converged) in cases {
            let task = PickPlace::new(pick.into(), place.into(), -0.75, corner, 15.0, 30.0).unwrap();
            let limits = Limits::joint(JointLimits::symmetric(std::f64::consts::TAU, v, 70.0).unwrap()).unwrap();
            let plan = plan_time_optimal(&task, &robot, &limits, &OptimalOptions::default()).unwrap();
            let off = plan.duration / converged - 1.0;
            assert!((-1e-4..1e-3).contains(&off), "{} s against {converged} s: {:+.3} %", plan.duration, off * 100.0);
        }
    }

    /// On every piece of the law, `s` and `ṡ` join the next piece's, `ṡ` stays positive inside,
    /// `s̈` stays within the fine profile's accelerations over the piece (a quintic across a
    /// switch would overshoot them by 16 %), and the law takes the fine profile's time; on
    /// tasks with corners of 3-30 mm, TCP and torque limits.
    #[test]
    fn the_law_follows_the_fine_profile() {
        let h = std::f64::consts::FRAC_PI_2;
        let t3 = 2.0 * std::f64::consts::PI / 3.0;
        let robot = robot([h, h + t3, h + 2.0 * t3]);
        let mut switched = 0;
        for (k, (pick, place, up, corner)) in [
            ([-0.14, 0.0, -0.78], [0.14, 0.0, -0.775], -0.75, 0.02),
            ([-0.1, 0.12, -0.8], [0.15, -0.05, -0.82], -0.74, 0.01),
            ([0.05, -0.15, -0.85], [-0.12, 0.1, -0.79], -0.72, 0.03),
            ([0.1, -0.05, -0.8], [-0.15, 0.02, -0.78], -0.75, 0.003),
        ]
        .into_iter()
        .enumerate()
        {
            let task = PickPlace::new(pick.into(), place.into(), up, corner, 15.0, 30.0).unwrap();
            let mut limits = Limits::joint(JointLimits::symmetric(std::f64::consts::TAU, 4.0, 70.0).unwrap()).unwrap();
            if k == 1 {
                limits.tcp.speed = Some(1.8);
                limits.tcp.acceleration = Some(40.0);
            }
            if k == 2 {
                let mut j = limits.joint;
                j.set(Quantity::Torque, Some([Range { lo: -4.0, hi: 4.0 }; 3])).unwrap();
                let d = DeltaDynamics::new(0.02, 0.4, 0.12, 0.05, 0.2, 0.3, 0.1, CODOUREY_SPLIT, 9.81).unwrap();
                limits = Limits::new(j, limits.tcp, Some(d)).unwrap();
            }
            let door = DoorPath::new(&task).unwrap();
            let s = grid::grid(&door, 300);
            let nodes = grid::nodes(&door, &robot, &s, &limits).unwrap();
            let g = Grid { door: &door, robot: &robot, limits: &limits, s: &s, nodes: &nodes };
            let fine = fine_grid(&g, split(s.len() - 1), Vec::new()).unwrap();
            assert_eq!(fine.split, MAX_SPLIT);
            let rows: Vec<&[Row]> = fine.at.windows(2).map(|w| &fine.rows[w[0]..w[1]]).collect();
            let profile = reachability(&fine.s, &rows).unwrap();
            let (law, at) = law(&fine, &profile);
            let law = law.unwrap();
            let time: f64 = stage_times(&fine.s, &profile.x).iter().sum();
            assert!((law.duration() / time - 1.0).abs() < 1e-12, "task {k}: {} against {time}", law.duration());
            let umax = profile.u.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            switched += at.windows(2).filter(|w| w[1] == w[0] + 1).count();
            for p in 0..law.pieces() {
                let (a, b) = (law.on_piece(p, 0.0), law.on_piece(p, law.piece_duration(p)));
                assert_eq!(a.s, fine.s[at[p]]);
                assert!((b.s - fine.s[at[p + 1]]).abs() < 1e-12, "task {k} piece {p}: ends at s = {} not {}", b.s, fine.s[at[p + 1]]);
                assert!((b.sd - profile.x[at[p + 1]].max(0.0).sqrt()).abs() < 1e-9, "task {k} piece {p}: ṡ {} at its end", b.sd);
                let fine_u = &profile.u[at[p]..at[p + 1]];
                let (lo, hi) = fine_u.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &u| (l.min(u), h.max(u)));
                for i in 1..32 {
                    let st = law.on_piece(p, law.piece_duration(p) * i as f64 / 32.0);
                    assert!(st.sd > 0.0, "task {k} piece {p}: ṡ = {} inside", st.sd);
                    assert!(
                        st.sdd >= lo - 0.02 * umax && st.sdd <= hi + 0.02 * umax,
                        "task {k} piece {p}: s̈ = {} outside the fine profile's [{lo}, {hi}]",
                        st.sdd
                    );
                }
            }
        }
        assert!(switched > 0, "some stages follow the fine profile stage by stage");
    }
}
