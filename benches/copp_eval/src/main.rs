//! Evaluates the `copp` crate (TOPP2-RA, TOPP3-LP and TOPP3-SOCP on clarabel) and a plain
//! clarabel LP against deltaph's own time-optimal planner, on the paper's two cells.
//!
//! Every solver gets the same input: deltaph's grid (`deltaph::planners::optimal::grid`) on the door path,
//! and at each node the joint angles with their analytic path derivatives θ', θ'', θ'''
//! (`DeltaRobot::joint_path_derivatives`). Every result is checked on a dense resample between the
//! nodes with the solver's own interpolation (see `check_topp2`, `check_topp3`), and the worst use
//! of the joint velocity, acceleration and jerk limits is reported.
//!
//! Run: `cargo run --release --manifest-path benches/copp_eval/Cargo.toml [-- --runs K]`.
//! Prints a Markdown table on stdout. With `-- --export-paths DIR` it writes instead, for each cell,
//! `DIR/path_case1.csv` and `DIR/path_case2.csv`: θ, θ', θ'', θ''' of the door path at 8001 uniform
//! arc lengths (the input of `benches/nlp_crosscheck/solve.py`).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use copp::robot::Robot;
use copp::solver::topp2_ra::{ReachSet2OptionsBuilder, Topp2ProblemBuilder, s_to_t_topp2, topp2_ra};
use copp::solver::topp3_lp::{LinearizationModeTopp3, Topp3ProblemBuilder, Topp3Profile, s_to_t_topp3, topp3_lp_expert};
use copp::solver::topp3_socp::topp3_socp_expert;
use deltaph::task::door::{DoorCursor, DoorPath};
use deltaph::planners::optimal::constraints::Quantity as OptQuantity;
use deltaph::planners::optimal::lp::{BandedLp, SparseRow};
use deltaph::planners::optimal::{self, ConstraintSet, JerkRow, Node, OptimalLimits, OptimalOptions, Row, reachability};
use deltaph::{DeltaRobot, PickPlace};
use nalgebra::{DMatrix, Vector3};
use std::error::Error;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

type Res<T> = Result<T, Box<dyn Error>>;

/// One of the paper's cells with its experiment limits (eq. 49 / eq. 50).
struct Cell {
    name: &'static str,
    task: PickPlace,
    robot: DeltaRobot,
    velocity: f64,
    acceleration: f64,
}

/// Reads a cell from one of deltaph's example configs (`[robot]`, `[task]`, `[limits]`).
fn load_cell(name: &'static str, file: &Path) -> Res<Cell> {
    let text = std::fs::read_to_string(file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
    let doc: toml::Table = text.parse()?;
    let table = |k: &str| doc.get(k).and_then(|v| v.as_table()).ok_or_else(|| format!("{}: no [{k}] table", file.display()));
    let num = |t: &toml::Table, k: &str| -> Res<f64> {
        match t.get(k) {
            Some(toml::Value::Float(x)) => Ok(*x),
            Some(toml::Value::Integer(x)) => Ok(*x as f64),
            _ => Err(format!("{}: missing number {k}", file.display()).into()),
        }
    };
    let arr = |t: &toml::Table, k: &str| -> Res<Vec<f64>> {
        let a = t.get(k).and_then(|v| v.as_array()).ok_or_else(|| format!("{}: missing array {k}", file.display()))?;
        a.iter().map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)).ok_or_else(|| "not a number".into())).collect()
    };
    let (r, t, l) = (table("robot")?, table("task")?, table("limits")?);
    let ang = arr(r, "arm_angles")?;
    let robot = DeltaRobot::new(
        num(r, "base_radius")?,
        num(r, "platform_radius")?,
        num(r, "upper_arm")?,
        num(r, "lower_arm")?,
        [ang[0], ang[1], ang[2]],
    )?;
    let (pick, place) = (arr(t, "pick")?, arr(t, "place")?);
    let task = PickPlace::new(
        Vector3::new(pick[0], pick[1], pick[2]),
        Vector3::new(place[0], place[1], place[2]),
        num(t, "clearance_z")?,
        num(t, "transition")?,
        num(t, "vertical_accel")?,
        num(t, "horizontal_accel")?,
    )?;
    Ok(Cell { name, task, robot, velocity: num(l, "velocity")?, acceleration: num(l, "acceleration")? })
}

/// The nodes of deltaph's grid with the path and joint derivatives (as `deltaph::planners::optimal` builds
/// them: at a line/PH joint θ''' from the left is kept apart).
fn build_nodes(door: &DoorPath, robot: &DeltaRobot, s: &[f64]) -> Res<Vec<Node>> {
    let joints = door.joints();
    let eps = 1e-12 * door.length();
    let mut cur = DoorCursor::default();
    let mut out = Vec::with_capacity(s.len());
    for &si in s {
        let q = door.eval(si, &mut cur);
        let jd = robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3)?;
        let (mut d3l, mut jd3l) = (q.d3, jd.d3);
        if joints[1..joints.len() - 1].iter().any(|&j| (j - si).abs() <= eps) {
            let ql = door.eval(si - 1e-12 * door.length(), &mut DoorCursor::default());
            d3l = ql.d3;
            jd3l = robot.joint_path_derivatives(&ql.p, &ql.d1, &ql.d2, &ql.d3)?.d3;
        }
        out.push(Node { s: si, point: q, joint: jd, d3_left: d3l, joint_d3_left: jd3l, torque: None });
    }
    Ok(out)
}

/// Median wall time (ms) of `runs` calls, and the last result.
fn timed<R>(runs: usize, mut f: impl FnMut() -> Res<R>) -> Res<(f64, R)> {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let t0 = Instant::now();
        let r = black_box(f()?);
        times.push(t0.elapsed().as_secs_f64() * 1e3);
        last = Some(r);
    }
    times.sort_by(f64::total_cmp);
    Ok((times[runs / 2], last.expect("runs >= 1")))
}

/// Worst use (value/limit) of the joint velocity, acceleration and jerk limits.
#[derive(Debug, Clone, Copy, Default)]
struct Usage {
    v: f64,
    a: f64,
    j: Option<f64>,
}

/// Joint-space limits of a run.
#[derive(Debug, Clone, Copy)]
struct Limits {
    v: f64,
    a: f64,
    j: Option<f64>,
}

/// Accumulates the use of the limits from path-domain states.
struct Checker<'a> {
    door: &'a DoorPath,
    robot: &'a DeltaRobot,
    lim: Limits,
    cur: DoorCursor,
    use_: Usage,
}

impl<'a> Checker<'a> {
    fn new(door: &'a DoorPath, robot: &'a DeltaRobot, lim: Limits) -> Self {
        Checker { door, robot, lim, cur: DoorCursor::default(), use_: Usage { v: 0.0, a: 0.0, j: lim.j.map(|_| 0.0) } }
    }
    /// The state at arc length `s`: `sd = ṡ`, `sdd = s̈`, `sddd = s⃛`.
    fn at(&mut self, s: f64, sd: f64, sdd: f64, sddd: f64) -> Res<()> {
        let q = self.door.eval(s, &mut self.cur);
        let jd = self.robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3)?;
        for k in 0..3 {
            let (d1, d2, d3) = (jd.d1[k], jd.d2[k], jd.d3[k]);
            let v = d1 * sd;
            let a = d1 * sdd + d2 * sd * sd;
            let j = d3 * sd * sd * sd + 3.0 * d2 * sd * sdd + d1 * sddd;
            self.use_.v = self.use_.v.max(v.abs() / self.lim.v);
            self.use_.a = self.use_.a.max(a.abs() / self.lim.a);
            if let (Some(u), Some(jl)) = (self.use_.j.as_mut(), self.lim.j) {
                *u = u.max(j.abs() / jl);
            }
        }
        Ok(())
    }
}

/// Sub-samples per grid interval of the dense check (plus both interval ends).
const SUB: usize = 40;

/// Points strictly inside `[a, b]` (1e-9 of the width from either end, so that the path
/// derivatives are those of the segment the interval lies on) and both near-ends.
fn inner_points(a: f64, b: f64) -> impl Iterator<Item = f64> {
    let h = b - a;
    (0..=SUB).map(move |i| a + h * (1e-9 + (1.0 - 2e-9) * i as f64 / SUB as f64))
}

/// Dense check of a second-order profile `a = ṡ²` at the nodes with constant `s̈` per interval
/// (copp's TOPP2 model, and TOPP-RA's): `ṡ²` is linear in `s` over each interval.
fn check_topp2(door: &DoorPath, robot: &DeltaRobot, s: &[f64], a: &[f64], lim: Limits) -> Res<Usage> {
    let mut c = Checker::new(door, robot, lim);
    for k in 0..s.len() - 1 {
        let h = s[k + 1] - s[k];
        let u = 0.5 * (a[k + 1] - a[k]) / h;
        for si in inner_points(s[k], s[k + 1]) {
            let x = (a[k] + 2.0 * u * (si - s[k])).max(0.0);
            c.at(si, x.sqrt(), u, 0.0)?;
        }
    }
    Ok(c.use_)
}

/// Dense check of a copp TOPP3 profile with copp's interval model: on an ordinary interval
/// `c = s⃛/ṡ = db/ds` is constant, so `b = s̈` is linear and `a = ṡ²` quadratic in `s`
/// (`a' = 2b`); copp anchors the polynomial at the left node except on the last ordinary interval
/// (right node). The stationary boundary intervals are constant-jerk arcs from/to rest,
/// `s = J t³/6`, with `J` from `a = 1.5·(s − s₀)·b` at their inner node.
fn check_topp3(door: &DoorPath, robot: &DeltaRobot, s: &[f64], p: &Topp3Profile, lim: Limits) -> Res<Usage> {
    let (a, b, (h0, h1)) = (&p.a, &p.b, p.num_stationary);
    let n = s.len() - 1;
    let mut c = Checker::new(door, robot, lim);
    for k in h0..n - h1 {
        let h = s[k + 1] - s[k];
        let cc = (b[k + 1] - b[k]) / h;
        let right = k + 1 == n - h1;
        for si in inner_points(s[k], s[k + 1]) {
            let (x, u) = if right {
                let r = s[k + 1] - si;
                (a[k + 1] - 2.0 * b[k + 1] * r + cc * r * r, b[k + 1] - cc * r)
            } else {
                let l = si - s[k];
                (a[k] + 2.0 * b[k] * l + cc * l * l, b[k] + cc * l)
            };
            let sd = x.max(0.0).sqrt();
            c.at(si, sd, u, cc * sd)?;
        }
    }
    // Stationary arcs (copp's default is one interval at each end).
    if h0 > 0 {
        let (d, x1, b1) = (s[h0] - s[0], a[h0], b[h0]);
        let t1 = 3.0 * d / x1.sqrt();
        let jj = b1 / t1;
        for i in 0..=SUB {
            let t = t1 * i as f64 / SUB as f64;
            c.at(s[0] + jj * t * t * t / 6.0, 0.5 * jj * t * t, jj * t, jj)?;
        }
    }
    if h1 > 0 {
        let (d, x1, b1) = (s[n] - s[n - h1], a[n - h1], b[n - h1]);
        let t1 = 3.0 * d / x1.sqrt();
        let jj = -b1 / t1;
        for i in 0..=SUB {
            let t = t1 * i as f64 / SUB as f64;
            c.at(s[n] - jj * t * t * t / 6.0, 0.5 * jj * t * t, -jj * t, jj)?;
        }
    }
    Ok(c.use_)
}

/// An independent check of the dense check: copp's own inverse map `s(t)` (`t_to_s_topp3`) at
/// `dt`, the joint angles by inverse kinematics, and their central finite differences (velocity,
/// acceleration, jerk) over the motion: the worst use.
fn fd_check(door: &DoorPath, robot: &DeltaRobot, s: &[f64], p: &Topp3Profile, lim: Limits, dt: f64) -> Res<Usage> {
    let (_, t_s) = s_to_t_topp3(s, p.as_parts(), 0.0)?;
    let st = copp::solver::topp3_lp::t_to_s_topp3(s, p.as_parts(), &t_s, copp::InterpolationMode::UniformTimeGrid(0.0, dt, false))?;
    let mut cur = DoorCursor::default();
    let mut th: Vec<Vector3<f64>> = Vec::with_capacity(st.len());
    for &si in &st {
        th.push(robot.inverse(&door.eval(si.clamp(s[0], s[s.len() - 1]), &mut cur).p)?);
    }
    let mut u = Usage { v: 0.0, a: 0.0, j: Some(0.0) };
    for i in 2..th.len().saturating_sub(2) {
        let v = (th[i + 1] - th[i - 1]) / (2.0 * dt);
        let a = (th[i + 1] - 2.0 * th[i] + th[i - 1]) / (dt * dt);
        let j = (th[i + 2] - 2.0 * th[i + 1] + 2.0 * th[i - 1] - th[i - 2]) / (2.0 * dt * dt * dt);
        u.v = u.v.max(v.amax() / lim.v);
        u.a = u.a.max(a.amax() / lim.a);
        u.j = Some(u.j.unwrap_or(0.0).max(j.amax() / lim.j.unwrap_or(f64::INFINITY)));
    }
    Ok(u)
}

/// Joint data in copp's layout (3 × nodes), θ''' from the right at a segment joint.
struct JointMatrices {
    /// The path parameter handed to copp: `s/scale` (see [`path_scale`]).
    s: Vec<f64>,
    /// The unit of copp's path parameter (m): 1 (arc length in metres) or the path length `L`
    /// (normalised `s/L`; durations do not depend on it, clarabel's conditioning does).
    scale: f64,
    q: DMatrix<f64>,
    dq: DMatrix<f64>,
    ddq: DMatrix<f64>,
    dddq: DMatrix<f64>,
}

fn joint_matrices(nodes: &[Node], scale: f64) -> JointMatrices {
    let n = nodes.len();
    let (l1, l2, l3) = (scale, scale * scale, scale * scale * scale);
    JointMatrices {
        s: nodes.iter().map(|n| n.s / scale).collect(),
        scale,
        q: DMatrix::from_fn(3, n, |j, k| nodes[k].joint.theta[j]),
        dq: DMatrix::from_fn(3, n, |j, k| nodes[k].joint.d1[j] * l1),
        ddq: DMatrix::from_fn(3, n, |j, k| nodes[k].joint.d2[j] * l2),
        dddq: DMatrix::from_fn(3, n, |j, k| nodes[k].joint.d3[j] * l3),
    }
}

/// A copp TOPP3 profile in arc length (m): `a·scale²`, `b·scale`.
fn physical(p: &Topp3Profile, scale: f64) -> Topp3Profile {
    Topp3Profile::new(p.a.iter().map(|a| a * scale * scale).collect(), p.b.iter().map(|b| b * scale).collect(), p.num_stationary)
}

/// A copp robot (3 axes) with the symmetric joint limits on every node.
fn copp_robot(m: &JointMatrices, lim: Limits) -> Res<Robot<usize>> {
    let n = m.s.len();
    let mut robot = Robot::with_capacity(3usize, n);
    let (vmax, vmin, amax, amin) = ([lim.v; 3], [-lim.v; 3], [lim.a; 3], [-lim.a; 3]);
    let d3 = m.dddq.as_view();
    robot.with_s(m.s.as_slice())?.with_q(&m.q.as_view(), &m.dq.as_view(), &m.ddq.as_view(), lim.j.map(|_| &d3), 0)?;
    robot.with_axial_velocity((vmax.as_slice(), n), (vmin.as_slice(), n), 0)?;
    robot.with_axial_acceleration((amax.as_slice(), n), (amin.as_slice(), n), 0)?;
    if let Some(j) = lim.j {
        let (jmax, jmin) = ([j; 3], [-j; 3]);
        robot.with_axial_jerk((jmax.as_slice(), n), (jmin.as_slice(), n), 0)?;
    }
    Ok(robot)
}

/// copp TOPP2-RA: the profile `a = ṡ²` at the nodes and its duration.
fn copp_topp2(m: &JointMatrices, lim: Limits) -> Res<(Vec<f64>, f64)> {
    let robot = copp_robot(m, Limits { j: None, ..lim })?;
    let n = m.s.len();
    let problem = Topp2ProblemBuilder::new(&robot, (0, n - 1), (0.0, 0.0)).build()?;
    let a = topp2_ra(&problem, &ReachSet2OptionsBuilder::new().build()?)?;
    let (tf, _) = s_to_t_topp2(&m.s, &a, 0.0)?;
    Ok((a.iter().map(|a| a * m.scale * m.scale).collect(), tf))
}

/// Which TOPP3 backend.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Topp3Kind {
    Lp,
    Socp,
}

/// One TOPP3 SCP round: the profile, its duration and the wall time since the start (ms).
struct Round {
    profile: Topp3Profile,
    duration: f64,
    elapsed_ms: f64,
    /// Clarabel's interior-point iterations and its own solve time (ms) for this round's LP/SOCP.
    iterations: u32,
    clarabel_ms: f64,
    status: String,
}

/// Re-linearisation after the first round: copp's `GivenFeasibleAdaptive` (default) or `Direct`
/// (`COPP_LINEARIZATION=direct`).
fn adaptive() -> bool {
    std::env::var("COPP_LINEARIZATION").map(|v| v != "direct").unwrap_or(true)
}

/// Most SCP rounds; rounds stop earlier when the duration improves by less than 1e-4.
const MAX_ROUNDS: usize = 10;

/// copp TOPP3 as in copp's examples: TOPP2-RA seed, the seed as the first-order bound
/// (`amax_substitute`), then SCP rounds, each re-linearised at the previous profile
/// (`GivenFeasibleAdaptive` with its `b` after the first round, as copp's docs advise).
fn copp_topp3(m: &JointMatrices, lim: Limits, kind: Topp3Kind) -> Res<Vec<Round>> {
    let t0 = Instant::now();
    let n = m.s.len();
    let mut robot = copp_robot(m, lim)?;
    let seed = {
        let problem = Topp2ProblemBuilder::new(&robot, (0, n - 1), (0.0, 0.0)).build()?;
        topp2_ra(&problem, &ReachSet2OptionsBuilder::new().build()?)?
    };
    robot.constraints.amax_substitute(&seed, 0)?;
    let options = copp::solver::topp3_lp::ClarabelOptionsBuilder::new().allow_almost_solved(true).build()?;
    let mut rounds: Vec<Round> = Vec::new();
    // The last profile in copp's units (the next linearisation point).
    let mut last: Option<Topp3Profile> = None;
    for r in 0..MAX_ROUNDS {
        let profile = {
            let (a_lin, mode) = match &last {
                None => (seed.as_slice(), LinearizationModeTopp3::Direct),
                Some(p) if adaptive() => (p.a.as_slice(), LinearizationModeTopp3::GivenFeasibleAdaptive(p.b.as_slice())),
                Some(p) => (p.a.as_slice(), LinearizationModeTopp3::Direct),
            };
            let problem = Topp3ProblemBuilder::new(&mut robot, 0, a_lin, (0.0, 0.0), (0.0, 0.0))
                .with_linearization_mode(mode)
                .build_with_linearization()?;
            let (p, sol) = match kind {
                Topp3Kind::Lp => topp3_lp_expert(&problem, &options)?,
                Topp3Kind::Socp => topp3_socp_expert(&problem, &options)?,
            };
            let p = p.ok_or_else(|| format!("clarabel status {:?} in round {}", sol.status, r + 1))?;
            (p, sol.iterations, sol.solve_time * 1e3, format!("{:?}", sol.status))
        };
        let (profile, iterations, clarabel_ms, status) = profile;
        let (duration, _) = s_to_t_topp3(&m.s, profile.as_parts(), 0.0)?;
        let next = profile.clone();
        let prev = rounds.last().map(|p| p.duration);
        rounds.push(Round {
            profile: physical(&profile, m.scale),
            duration,
            elapsed_ms: t0.elapsed().as_secs_f64() * 1e3,
            iterations,
            clarabel_ms,
            status,
        });
        last = Some(next);
        // A round that no longer improves ends the SCP (a NaN duration ends it too).
        if prev.is_some_and(|p| duration.is_nan() || duration >= p * (1.0 - 1e-4)) {
            break;
        }
    }
    Ok(rounds)
}

/// The worst use of each order of limit in a deltaph plan (its own dense resample and exact fit).
fn deltaph_usage(plan: &optimal::OptimalPlan) -> Usage {
    let mut u = Usage { v: 0.0, a: 0.0, j: if plan.jerk_limited { Some(0.0) } else { None } };
    for l in &plan.usage {
        match l.limit.quantity {
            OptQuantity::JointVelocity => u.v = u.v.max(l.used),
            OptQuantity::JointAcceleration => u.a = u.a.max(l.used),
            OptQuantity::JointJerk => u.j = Some(u.j.unwrap_or(0.0).max(l.used)),
            _ => {}
        }
    }
    u
}

/// deltaph's jerk-stage LP (one SLP round, the form of `deltaph::planners::optimal::jerk`: variables
/// `x_i = ṡ²`, `u_i = s̈` at the interior nodes, stage equations, node rows, jerk rows at both
/// ends of every stage linearised at `xh`, the trust region, the duration gradient as objective),
/// built here from deltaph's public rows so that the same LP can go to clarabel.
fn jerk_stage_lp(s: &[f64], rows: &[Vec<Row>], right: &[Vec<JerkRow>], left: &[Vec<JerkRow>], xh: &[f64]) -> BandedLp {
    let n = s.len() - 1;
    let nv = 2 * (n - 1);
    let xv = |i: usize| 2 * (i - 1);
    let uv = |i: usize| 2 * (i - 1) + 1;
    let var_slot: Vec<usize> = (0..nv).map(|v| 3 * (v / 2) + 1 + v % 2).collect();
    let eq_slot: Vec<usize> = (0..n).map(|k| 3 * k).collect();
    let (d_start, d_end) = (s[1] - s[0], s[n] - s[n - 1]);
    let mut eq = vec![SparseRow::new(&[(uv(1), 1.0), (xv(1), -2.0 / (3.0 * d_start))], 0.0)];
    for i in 1..n - 1 {
        let d = s[i + 1] - s[i];
        eq.push(SparseRow::new(&[(xv(i + 1), 1.0 / d), (xv(i), -1.0 / d), (uv(i), -1.0), (uv(i + 1), -1.0)], 0.0));
    }
    eq.push(SparseRow::new(&[(uv(n - 1), 1.0), (xv(n - 1), 2.0 / (3.0 * d_end))], 0.0));
    let xscale = xh.iter().fold(0.0f64, |a, &b| a.max(b)).max(1e-12);
    let mut ineq = Vec::new();
    let push = |ineq: &mut Vec<SparseRow>, e: &[(usize, f64)], rhs: f64| {
        if let Some(r) = SparseRow::new(e, rhs).normalised() {
            ineq.push(r);
        }
    };
    for i in 1..n {
        push(&mut ineq, &[(xv(i), -1.0)], 0.0);
        for r in &rows[i] {
            if r.hi.is_finite() {
                push(&mut ineq, &[(uv(i), r.a), (xv(i), r.b)], r.hi);
            }
            if r.lo.is_finite() {
                push(&mut ineq, &[(uv(i), -r.a), (xv(i), -r.b)], -r.lo);
            }
        }
    }
    let jerk = |ineq: &mut Vec<SparseRow>, k: usize, g: &[(usize, f64)], j: f64| {
        let x = xh[k].max(1e-9 * xscale);
        let (slope, level) = (j * 0.5 / (x * x.sqrt()), j * 1.5 / x.sqrt());
        for sign in [1.0, -1.0] {
            let mut e: Vec<(usize, f64)> = g.iter().map(|&(v, c)| (v, sign * c)).collect();
            match e.iter_mut().find(|(v, _)| *v == xv(k)) {
                Some(entry) => entry.1 += slope,
                None => e.push((xv(k), slope)),
            }
            if let Some(r) = SparseRow::new(&e, level).normalised() {
                ineq.push(r);
            }
        }
    };
    for i in 1..n - 1 {
        let d = s[i + 1] - s[i];
        for r in &right[i] {
            jerk(&mut ineq, i, &[(uv(i + 1), r.c_du / d), (uv(i), -r.c_du / d + r.c_u), (xv(i), r.c_x)], r.limit);
        }
        for r in &left[i + 1] {
            jerk(&mut ineq, i + 1, &[(uv(i + 1), r.c_du / d + r.c_u), (uv(i), -r.c_du / d), (xv(i + 1), r.c_x)], r.limit);
        }
    }
    for (node, d) in [(1, d_start), (n - 1, d_end)] {
        let k = 2.0 / (9.0 * d * d);
        let inner = if node == 1 { &left[1] } else { &right[n - 1] };
        for r in inner {
            jerk(&mut ineq, node, &[(xv(node), r.c_du * k + r.c_x), (uv(node), r.c_u)], r.limit);
        }
        let outer = if node == 1 { &right[0] } else { &left[n] };
        for r in outer {
            jerk(&mut ineq, node, &[(xv(node), r.c_du * k)], r.limit);
        }
    }
    for i in 1..n {
        ineq.push(SparseRow::new(&[(xv(i), 1.0)], xh[i] * 1.25 + 1e-9 * xscale));
    }
    // The duration gradient at xh (weights clamped to 100× the median, as deltaph does).
    let mut c = vec![0.0; nv];
    for i in 1..n {
        let floor = 1e-6 * xscale;
        let mut g = 0.0;
        for (a, b) in [(i - 1, i), (i, i + 1)] {
            let v = xh[a].max(0.0).sqrt() + xh[b].max(0.0).sqrt();
            g += (s[b] - s[a]) / (v * v).max(floor);
        }
        c[xv(i)] = -g / xh[i].max(floor).sqrt();
    }
    let mut mags: Vec<f64> = c.iter().filter(|v| **v != 0.0).map(|v| -v).collect();
    let mid = mags.len() / 2;
    let median = *mags.select_nth_unstable_by(mid, f64::total_cmp).1;
    for v in c.iter_mut() {
        *v = v.max(-100.0 * median);
    }
    BandedLp { c, ineq, eq, var_slot, eq_slot }
}

/// Solves a [`BandedLp`] with clarabel (default settings, single thread, no warm start) in the
/// variables `z = D·z'` (`col_scale` = diag D; all ones for the LP as it is): the objective value,
/// the solver's status and its iterations.
fn clarabel_lp(lp: &BandedLp, col_scale: &[f64]) -> Res<(f64, SolverStatus, u32)> {
    let nv = lp.c.len();
    // Columns of A (equalities first, then inequalities): clarabel's `A x + s = b`, s in cones.
    let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); nv];
    let mut b = Vec::with_capacity(lp.eq.len() + lp.ineq.len());
    for (r, row) in lp.eq.iter().chain(lp.ineq.iter()).enumerate() {
        for k in 0..row.len {
            cols[row.idx[k]].push((r, row.c[k] * col_scale[row.idx[k]]));
        }
        b.push(row.rhs);
    }
    let m = b.len();
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for col in cols.iter_mut() {
        col.sort_by_key(|e| e.0);
        // Merge duplicate entries of one row.
        let mut last: Option<usize> = None;
        for &(r, v) in col.iter() {
            if last == Some(r) {
                *nzval.last_mut().expect("entry") += v;
            } else {
                rowval.push(r);
                nzval.push(v);
                last = Some(r);
            }
        }
        colptr.push(rowval.len());
    }
    let a = CscMatrix::new(m, nv, colptr, rowval, nzval);
    let p = CscMatrix::zeros((nv, nv));
    let cones = [SupportedConeT::ZeroConeT(lp.eq.len()), SupportedConeT::NonnegativeConeT(lp.ineq.len())];
    let settings = DefaultSettingsBuilder::default().verbose(false).build()?;
    let c: Vec<f64> = lp.c.iter().zip(col_scale).map(|(c, d)| c * d).collect();
    let mut solver = DefaultSolver::new(&p, &c, &a, &b, &cones, settings)?;
    solver.solve();
    Ok((solver.solution.obj_val, solver.solution.status, solver.solution.iterations))
}

/// One line of the table.
struct Line {
    cell: &'static str,
    jerk: Option<f64>,
    nodes: usize,
    solver: String,
    duration: f64,
    vs_deltaph: f64,
    vs_bound: f64,
    ms: f64,
    usage: Usage,
}

fn fmt_usage(u: Usage) -> String {
    match u.j {
        Some(j) => format!("{:.4} / {:.4} / {:.4}", u.v, u.a, j),
        None => format!("{:.4} / {:.4} / –", u.v, u.a),
    }
}

/// The `(x, u)` rows of every node under `set` (TOPP-RA's and the jerk stage's input).
fn node_rows(set: &ConstraintSet, nodes: &[Node]) -> Vec<Vec<Row>> {
    let mut buf = Vec::new();
    nodes
        .iter()
        .map(|nd| {
            set.rows(nd, &mut buf);
            buf.clone()
        })
        .collect()
}

/// Writes θ, θ', θ'', θ''' (analytic, `DeltaRobot::joint_path_derivatives`) of `cell`'s door path
/// at `m + 1` uniform arc lengths, with the index of the path piece (θ''' jumps between pieces).
fn export_path(cell: &Cell, file: &Path, m: usize) -> Res<()> {
    use std::fmt::Write as _;
    let door = DoorPath::new(&cell.task)?;
    let h = door.length() / m as f64;
    let mut cur = DoorCursor::default();
    let mut out = String::from("s,th1,th2,th3,d1_1,d1_2,d1_3,d2_1,d2_2,d2_3,d3_1,d3_2,d3_3,segment\n");
    for k in 0..=m {
        let s = k as f64 * h;
        let q = door.eval(s, &mut cur);
        let jd = cell.robot.joint_path_derivatives(&q.p, &q.d1, &q.d2, &q.d3)?;
        write!(out, "{s:.17e}")?;
        for v in [jd.theta, jd.d1, jd.d2, jd.d3] {
            for j in 0..3 {
                write!(out, ",{:.17e}", v[j])?;
            }
        }
        writeln!(out, ",{}", door.segment_at(s))?;
    }
    std::fs::create_dir_all(file.parent().unwrap_or(Path::new(".")))?;
    std::fs::write(file, out)?;
    eprintln!("wrote {}", file.display());
    Ok(())
}

fn main() -> Res<()> {
    let mut runs = 21usize;
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--runs") {
        runs = args.get(i + 1).and_then(|v| v.parse().ok()).filter(|&r| r >= 1).ok_or("--runs needs a count >= 1")?;
    }
    let root: PathBuf =
        std::env::var_os("DELTAPH_ROOT").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."));
    let cells = [
        load_cell("Case 1 (eq. 49)", &root.join("examples/case1.toml"))?,
        load_cell("Case 2 (eq. 50)", &root.join("examples/case2.toml"))?,
    ];
    if let Some(i) = args.iter().position(|a| a == "--export-paths") {
        let dir = PathBuf::from(args.get(i + 1).ok_or("--export-paths needs a directory")?);
        for (cell, file) in cells.iter().zip(["path_case1.csv", "path_case2.csv"]) {
            export_path(cell, &dir.join(file), 8000)?;
        }
        return Ok(());
    }
    let mut lines: Vec<Line> = Vec::new();
    let mut notes: Vec<String> = Vec::new();
    for cell in &cells {
        let door = DoorPath::new(&cell.task)?;
        for nodes_req in [200usize, 400] {
            let s = optimal::grid(&door, nodes_req);
            let n_nodes = s.len();
            let (ms_nodes, nodes) = timed(runs, || build_nodes(&door, &cell.robot, &s))?;
            notes.push(format!(
                "{} N = {nodes_req}: {n_nodes} grid nodes; the joint derivatives at the nodes cost {ms_nodes:.3} ms (every solver below but deltaph's full planner starts from them)",
                cell.name
            ));
            let m = joint_matrices(&nodes, 1.0);
            let opts = OptimalOptions { nodes: nodes_req, ..Default::default() };
            let base = Limits { v: cell.velocity, a: cell.acceleration, j: None };

            // Without jerk.
            let lim0 = OptimalLimits::symmetric(cell.velocity, cell.acceleration, None);
            let (ms_d0, plan0) = timed(runs, || Ok(optimal::plan_time_optimal(&cell.task, &cell.robot, &lim0, &opts)?))?;
            let bound = plan0.duration;
            let push = |lines: &mut Vec<Line>, jerk, solver: String, duration: f64, reference: f64, ms: f64, usage| {
                lines.push(Line {
                    cell: cell.name,
                    jerk,
                    nodes: nodes_req,
                    solver,
                    duration,
                    vs_deltaph: duration / reference,
                    vs_bound: duration / bound,
                    ms,
                    usage,
                })
            };
            push(&mut lines, None, "deltaph plan_time_optimal".into(), bound, bound, ms_d0, deltaph_usage(&plan0));
            let set0 = ConstraintSet::new(&lim0);
            let (ms_ra, ra) = timed(runs, || {
                let rows = node_rows(&set0, &nodes);
                reachability::reachability(&s, &rows).ok_or_else(|| "deltaph reachability: infeasible".into())
            })?;
            let u_ra = check_topp2(&door, &cell.robot, &s, &ra.x, base)?;
            push(&mut lines, None, "deltaph reachability (TOPP-RA stage alone)".into(), ra.duration, bound, ms_ra, u_ra);
            let (ms_c2, (a2, t2)) = timed(runs, || copp_topp2(&m, base))?;
            let u_c2 = check_topp2(&door, &cell.robot, &s, &a2, base)?;
            push(&mut lines, None, "copp TOPP2-RA".into(), t2, bound, ms_c2, u_c2);

            for jerk in [8000.0, 2000.0] {
                let limj = OptimalLimits::symmetric(cell.velocity, cell.acceleration, Some(jerk));
                let (ms_dj, planj) = timed(runs, || Ok(optimal::plan_time_optimal(&cell.task, &cell.robot, &limj, &opts)?))?;
                let dref = planj.duration;
                push(&mut lines, Some(jerk), "deltaph plan_time_optimal".into(), dref, dref, ms_dj, deltaph_usage(&planj));
                let lj = Limits { j: Some(jerk), ..base };
                let mut lp_seed: Option<Topp3Profile> = None;
                for (unit, scale, kind) in [
                    ("s in m", 1.0, Topp3Kind::Lp),
                    ("s in m", 1.0, Topp3Kind::Socp),
                    ("s/L", door.length(), Topp3Kind::Lp),
                    ("s/L", door.length(), Topp3Kind::Socp),
                ] {
                    let m = joint_matrices(&nodes, scale);
                    let name = format!("{} ({unit})", if kind == Topp3Kind::Lp { "TOPP3-LP" } else { "TOPP3-SOCP" });
                    // Time each round count separately: the median over runs of the elapsed time at round 1 and at the last round.
                    let mut first = Vec::with_capacity(runs);
                    let mut lastv = Vec::with_capacity(runs);
                    let mut result: Option<Vec<Round>> = None;
                    let mut failed: Option<String> = None;
                    for _ in 0..runs {
                        match copp_topp3(&m, lj, kind) {
                            Ok(r) => {
                                first.push(r[0].elapsed_ms);
                                lastv.push(r[r.len() - 1].elapsed_ms);
                                result = Some(r);
                            }
                            Err(e) => {
                                failed = Some(e.to_string());
                                break;
                            }
                        }
                    }
                    if let Some(e) = failed {
                        notes.push(format!("{} N = {nodes_req} jerk {jerk}: copp {name} failed: {e}", cell.name));
                        continue;
                    }
                    let rounds = result.expect("runs >= 1");
                    first.sort_by(f64::total_cmp);
                    lastv.sort_by(f64::total_cmp);
                    let r1 = &rounds[0];
                    // The best round (a round that no longer improves ends the SCP; it may be slightly worse).
                    let rl = rounds.iter().min_by(|a, b| a.duration.total_cmp(&b.duration)).expect("a round");
                    let u1 = check_topp3(&door, &cell.robot, &s, &r1.profile, lj)?;
                    push(&mut lines, Some(jerk), format!("copp {name}, 1 round"), r1.duration, dref, first[runs / 2], u1);
                    let ul = check_topp3(&door, &cell.robot, &s, &rl.profile, lj)?;
                    if unit == "s/L" && kind == Topp3Kind::Lp {
                        let fd = fd_check(&door, &cell.robot, &s, &rl.profile, lj, 2e-5)?;
                        notes.push(format!(
                            "{} N = {nodes_req} jerk {jerk}: copp {name} best profile, worst use v / a / j by finite differences of copp's own s(t) at 50 kHz: {} (dense check: {})",
                            cell.name,
                            fmt_usage(fd),
                            fmt_usage(ul)
                        ));
                    }
                    push(
                        &mut lines,
                        Some(jerk),
                        format!("copp {name}, best of {} rounds", rounds.len()),
                        rl.duration,
                        dref,
                        lastv[runs / 2],
                        ul,
                    );
                    notes.push(format!(
                        "{} N = {nodes_req} jerk {jerk}: copp {name} rounds (duration s / clarabel iterations / clarabel's own solve ms in the last run / status): {}",
                        cell.name,
                        rounds
                            .iter()
                            .map(|r| format!("{:.4} / {} / {:.1} / {}", r.duration, r.iterations, r.clarabel_ms, r.status))
                            .collect::<Vec<_>>()
                            .join("; ")
                    ));
                    if kind == Topp3Kind::Lp {
                        lp_seed = Some(rl.profile.clone());
                    }
                }
                // The same jerk-stage LP through deltaph's banded interior point and clarabel.
                if let Some(p) = lp_seed {
                    let setj = ConstraintSet::new(&limj);
                    let mut jbuf = Vec::new();
                    let rows = node_rows(&set0, &nodes);
                    let (mut right, mut left) = (Vec::new(), Vec::new());
                    for nd in &nodes {
                        setj.jerk_rows(nd, false, &mut jbuf);
                        right.push(jbuf.clone());
                        setj.jerk_rows(nd, true, &mut jbuf);
                        left.push(jbuf.clone());
                    }
                    // Linearise at 0.9× copp's converged TOPP3-LP profile (a point inside the jerk-limited set).
                    let xh: Vec<f64> = p.a.iter().map(|&x| 0.9 * x.max(0.0)).collect();
                    let lp = jerk_stage_lp(&s, &rows, &right, &left, &xh);
                    let nint = s.len() - 1;
                    let mut z0 = vec![0.0; 2 * (nint - 1)];
                    for i in 1..nint {
                        z0[2 * (i - 1)] = xh[i];
                        z0[2 * (i - 1) + 1] = 0.9 * p.b[i];
                    }
                    let (ms_band, sol) = timed(runs, || Ok(deltaph::planners::optimal::lp::solve(&lp, &z0, 1e-8, 200)))?;
                    let obj_band: f64 = lp.c.iter().zip(&sol.z).map(|(a, b)| a * b).sum();
                    let ones = vec![1.0; lp.c.len()];
                    let (ms_cl, (obj_cl, status, iters)) = timed(runs, || clarabel_lp(&lp, &ones))?;
                    // The same LP in the variables of s/L (x/L², u/L), as for copp above.
                    let l = door.length();
                    let dscale: Vec<f64> = (0..lp.c.len()).map(|v| if v % 2 == 0 { l * l } else { l }).collect();
                    let (ms_cs, (obj_cs, status_s, iters_s)) = timed(runs, || clarabel_lp(&lp, &dscale))?;
                    notes.push(format!(
                        "{} N = {nodes_req} jerk {jerk}: one jerk-stage LP ({} variables, {} equality + {} inequality rows): deltaph banded IPM {ms_band:.2} ms ({} iterations, converged {}, objective {obj_band:.6e}), clarabel {ms_cl:.2} ms ({iters} iterations, {status:?}, objective {obj_cl:.6e}); clarabel in the variables of s/L {ms_cs:.2} ms ({iters_s} iterations, {status_s:?}, objective {obj_cs:.6e})",
                        cell.name,
                        lp.c.len(),
                        lp.eq.len(),
                        lp.ineq.len(),
                        sol.iterations,
                        sol.converged,
                    ));
                }
            }
        }
    }
    println!(
        "| cell | jerk (rad/s³) | N | solver | duration (s) | vs deltaph | vs TOPP-RA bound | solve (ms, median of {runs}) | worst use v / a / j |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for l in &lines {
        println!(
            "| {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.3} | {} |",
            l.cell,
            l.jerk.map(|j| format!("{j:.0}")).unwrap_or_else(|| "–".into()),
            l.nodes,
            l.solver,
            l.duration,
            l.vs_deltaph,
            l.vs_bound,
            l.ms,
            fmt_usage(l.usage)
        );
    }
    println!();
    for n in &notes {
        println!("- {n}");
    }
    Ok(())
}
