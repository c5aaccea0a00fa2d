//! The cell as geometry: axis-aligned partitions, the carried part, the tool offset and a margin;
//! from them the clearance line HL of a door-path task, and the verified clearance of the carried
//! part along any sampled motion.
//!
//! Frames and conventions:
//! - Positions (pick, place, trajectory samples) are the **platform centre's**, as everywhere in
//!   deltaph (the planner and the kinematics work on the platform centre). The TCP is
//!   `platform + tool_offset`; the part box is given in the tool frame (relative to the TCP).
//! - A Delta platform translates and never rotates, so the carried part at platform position `p`
//!   is the axis-aligned box `part + tool_offset + p` ([`Cell::part_at`]).
//! - Distances are **signed**: positive is the Euclidean gap between the part and a partition,
//!   negative is the penetration depth (the shortest translation that separates them).
//!
//! The distance of two axis-aligned boxes `A + c` and `S` equals the signed distance of the point
//! `c` to the configuration-space box `S ⊖ A = [S.min − A.max, S.max − A.min]` (their Minkowski
//! difference, itself an axis-aligned box). The box swept by `A` along a straight segment is the
//! Minkowski sum of `A` and the segment, so its distance to `S` is the minimum over the segment of
//! that point's signed distance — a convex function of the segment parameter (the signed distance to
//! a convex set is convex), minimised here exactly in closed form ([`segment_signed_distance`]).

use crate::error::{finite, length, Error, Result};
use crate::limits::extremes::{extremes_of, Channels};
use crate::limits::{sig, Quantity};
use crate::motion::{CartesianState, Cursor, Motion};
use crate::task::pick_place::PickPlace;
use nalgebra::Vector3;

/// The least rise of the clearance line above the higher of the pick and place points when no
/// partition sets it (m): 1 mm, so that the door path still leaves the pick surface.
pub const MIN_LIFT: f64 = 1e-3;

/// An axis-aligned box `[min, max]` (m), validated: finite, `min ≤ max` on every axis. A zero
/// extent is allowed (a plate, a line or a point, e.g. the carried TCP when there is no part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    min: Vector3<f64>,
    max: Vector3<f64>,
}

impl Aabb {
    /// The box `[min, max]`; refuses non-finite corners, a coordinate beyond
    /// [`MAX_LENGTH`](crate::error::MAX_LENGTH) (10 m: millimetres given for metres) and `min > max`
    /// on any axis.
    pub fn new(min: Vector3<f64>, max: Vector3<f64>) -> Result<Self> {
        const AXES: [&str; 3] = ["x", "y", "z"];
        for k in 0..3 {
            // A coordinate beyond MAX_LENGTH is almost always millimetres: the hint says so.
            length(&format!("box min {}", AXES[k]), finite(&format!("box min {}", AXES[k]), min[k])?)?;
            length(&format!("box max {}", AXES[k]), finite(&format!("box max {}", AXES[k]), max[k])?)?;
            if !(min[k] <= max[k]) {
                return Err(Error::InvalidInput(format!(
                    "box min {a} = {} is above max {a} = {}: a box needs min <= max on every axis; swap them",
                    min[k],
                    max[k],
                    a = AXES[k]
                )));
            }
        }
        Ok(Aabb { min, max })
    }

    /// The degenerate box at one point (valid for a finite point within 10 m).
    pub fn point(p: Vector3<f64>) -> Result<Self> {
        Self::new(p, p)
    }

    /// Lower corner.
    pub fn min(&self) -> Vector3<f64> {
        self.min
    }
    /// Upper corner.
    pub fn max(&self) -> Vector3<f64> {
        self.max
    }
    /// Edge lengths `max − min`.
    pub fn size(&self) -> Vector3<f64> {
        self.max - self.min
    }
    /// The box moved by `d`.
    pub fn translated(&self, d: &Vector3<f64>) -> Aabb {
        Aabb { min: self.min + d, max: self.max + d }
    }
    /// The smallest box holding both.
    pub fn union(&self, other: &Aabb) -> Aabb {
        Aabb { min: self.min.inf(&other.min), max: self.max.sup(&other.max) }
    }

    /// The configuration-space obstacle of `moving` against `self`: the set of translations `c`
    /// for which `moving + c` meets `self`, i.e. `[self.min − moving.max, self.max − moving.min]`.
    pub fn cspace(&self, moving: &Aabb) -> Aabb {
        Aabb { min: self.min - moving.max, max: self.max - moving.min }
    }

    /// Signed distance of the point `q` to the box: the Euclidean distance outside, minus the
    /// distance to the nearest face inside.
    pub fn signed_distance_to_point(&self, q: &Vector3<f64>) -> f64 {
        point_sdf(&arr(&self.min), &arr(&self.max), &arr(q))
    }

    /// Signed distance between two boxes: the gap, or minus the penetration depth (the length of the
    /// shortest translation that separates them).
    pub fn signed_distance(&self, other: &Aabb) -> f64 {
        self.cspace(other).signed_distance_to_point(&Vector3::zeros())
    }
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// Signed distance of `q` to the box `[lo, hi]` in `N` dimensions.
fn point_sdf<const N: usize>(lo: &[f64; N], hi: &[f64; N], q: &[f64; N]) -> f64 {
    let mut out2 = 0.0;
    let mut outside = false;
    let mut inside = f64::INFINITY;
    for i in 0..N {
        if q[i] < lo[i] {
            out2 += (lo[i] - q[i]) * (lo[i] - q[i]);
            outside = true;
        } else if q[i] > hi[i] {
            out2 += (q[i] - hi[i]) * (q[i] - hi[i]);
            outside = true;
        } else {
            inside = inside.min((q[i] - lo[i]).min(hi[i] - q[i]));
        }
    }
    if outside {
        out2.sqrt()
    } else {
        -inside
    }
}

/// The minimum of the signed distance to `[lo, hi]` over the segment `p0 + s·(p1 − p0)`,
/// `s ∈ [0, 1]`, and the `s` where it is reached (the smallest such `s` among the candidates).
///
/// Exact: the function is convex and piecewise smooth, so its minimum is at an end of the segment, a
/// point where the segment crosses a slab boundary `x_i = lo_i` or `x_i = hi_i`, the stationary point
/// of the squared distance on a piece outside the box (a quadratic in `s`), or, inside the box, where
/// two face distances are equal (there the function is the maximum of 2N linear functions). Every
/// candidate is evaluated; no iteration.
fn segment_sdf<const N: usize>(lo: &[f64; N], hi: &[f64; N], p0: &[f64; N], p1: &[f64; N]) -> (f64, f64) {
    const { assert!(N <= 3, "segment_sdf handles up to three dimensions") };
    let mut d = [0.0; N];
    for i in 0..N {
        d[i] = p1[i] - p0[i];
    }
    let at = |s: f64| -> [f64; N] {
        let mut q = [0.0; N];
        for i in 0..N {
            q[i] = p0[i] + s * d[i];
        }
        q
    };
    // Breakpoints: the ends and the slab crossings, sorted.
    let mut breaks = [0.0f64; 8];
    let mut nb = 0;
    breaks[nb] = 0.0;
    nb += 1;
    breaks[nb] = 1.0;
    nb += 1;
    for i in 0..N {
        if d[i] != 0.0 {
            for b in [lo[i], hi[i]] {
                let s = (b - p0[i]) / d[i];
                if s > 0.0 && s < 1.0 {
                    breaks[nb] = s;
                    nb += 1;
                }
            }
        }
    }
    let breaks = &mut breaks[..nb];
    breaks.sort_by(|a, b| a.total_cmp(b));

    let mut best = (point_sdf(lo, hi, p0), 0.0);
    let mut consider = |s: f64| {
        let v = point_sdf(lo, hi, &at(s));
        if v < best.0 {
            best = (v, s);
        }
    };
    for &s in breaks.iter() {
        consider(s);
    }
    // Outside pieces: the squared distance Σ (x_i(s) − bound_i)² over the axes outside is a quadratic.
    for w in breaks.windows(2) {
        let (sa, sb) = (w[0], w[1]);
        if !(sb > sa) {
            continue;
        }
        let mid = at(0.5 * (sa + sb));
        let (mut qa, mut qb) = (0.0, 0.0);
        for i in 0..N {
            let bound = if mid[i] < lo[i] {
                lo[i]
            } else if mid[i] > hi[i] {
                hi[i]
            } else {
                continue;
            };
            qa += d[i] * d[i];
            qb += 2.0 * d[i] * (p0[i] - bound);
        }
        if qa > 0.0 {
            consider((-qb / (2.0 * qa)).clamp(sa, sb));
        }
    }
    // Inside: equal face distances. Face distances are f = c + m·s.
    let mut faces = [(0.0, 0.0); 6];
    let nf = 2 * N;
    for i in 0..N {
        faces[2 * i] = (p0[i] - lo[i], d[i]);
        faces[2 * i + 1] = (hi[i] - p0[i], -d[i]);
    }
    for a in 0..nf {
        for b in (a + 1)..nf {
            let (ca, ma) = faces[a];
            let (cb, mb) = faces[b];
            if ma != mb {
                let s = (cb - ca) / (ma - mb);
                if s > 0.0 && s < 1.0 {
                    consider(s);
                }
            }
        }
    }
    best
}

/// The exact signed distance between the box `moving` swept along the straight segment `from → to`
/// (the Minkowski sum of the box and the segment) and the static box `fixed`, and the fraction
/// `s ∈ [0, 1]` of the segment where it is reached. Negative is the penetration depth of the box at
/// that point of the segment.
pub fn segment_signed_distance(moving: &Aabb, from: &Vector3<f64>, to: &Vector3<f64>, fixed: &Aabb) -> (f64, f64) {
    let c = fixed.cspace(moving);
    segment_sdf(&arr(&c.min), &arr(&c.max), &arr(from), &arr(to))
}

/// The clearance line a door-path task needs in this cell, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceLine {
    /// The height of HL for the platform centre (m), what `PickPlace::clearance_z` takes.
    pub clearance_z: f64,
    /// The partition whose top sets it, or `None` when no crossed partition rises above
    /// `max(pick z, place z) + max(margin, MIN_LIFT)` (then that sets it).
    pub set_by: Option<usize>,
    /// Every partition whose footprint the part's swept footprint crosses (or comes within the
    /// margin of), in index order.
    pub crossed: Vec<usize>,
    /// The carried part's lowest point relative to the platform centre, `tool_offset.z + part.min.z`
    /// (m; negative when the part hangs below the platform).
    pub part_bottom: f64,
    /// The cell's margin (m).
    pub margin: f64,
}

/// The closest approach of the carried part to one partition over a sampled motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartitionClearance {
    /// Index of the partition in the cell.
    pub partition: usize,
    /// The minimum signed distance of the part swept along the polyline through the samples (m;
    /// negative = penetration depth). Exact for the polyline.
    pub distance: f64,
    /// A lower bound for the true motion: `min over intervals of (distance on the chord − chord error
    /// of that interval)` (m). The signed distance is 1-Lipschitz in the part's position, so the true
    /// path, within the chord error of the chord, cannot come closer than this.
    pub lower_bound: f64,
    /// When the polyline's minimum is reached (s), interpolated linearly along its interval.
    pub time: f64,
    /// The platform position on the polyline at that time (m).
    pub position: Vector3<f64>,
}

/// Clearance of the carried part to every partition over a sampled motion.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceReport {
    /// One entry per partition, in the cell's order.
    pub partitions: Vec<PartitionClearance>,
    /// The largest chord error of any interval (m): how far the true path can leave the straight
    /// line between two samples, `h²/8 · sup|a|` over the interval (see [`Cell::clearance_of`]).
    pub chord_error: f64,
    /// The margin the check asks for (m).
    pub margin: f64,
    /// True when `sup|a|` is bounded over every interval (a [`Motion`]'s exact extremes, so every
    /// `lower_bound` is a bound for the true motion); false when it is estimated from samples of
    /// the acceleration ([`Cell::clearance`], [`Cell::clearance_with_accel`]).
    pub guaranteed: bool,
}

impl ClearanceReport {
    /// The partition with the smallest `distance`, or `None` in a cell without partitions.
    pub fn closest(&self) -> Option<&PartitionClearance> {
        self.partitions.iter().min_by(|a, b| a.distance.total_cmp(&b.distance))
    }
    /// The smallest `distance` over all partitions (+∞ without partitions).
    pub fn min_distance(&self) -> f64 {
        self.closest().map_or(f64::INFINITY, |c| c.distance)
    }
    /// The partition with the smallest `lower_bound` below the margin, if any: the collision (or
    /// margin violation) `Cell::check` reports.
    pub fn violation(&self) -> Option<&PartitionClearance> {
        self.partitions.iter().filter(|c| c.lower_bound < self.margin).min_by(|a, b| a.lower_bound.total_cmp(&b.lower_bound))
    }
    /// True when every partition is cleared by at least the margin, chord error included.
    pub fn is_clear(&self) -> bool {
        self.violation().is_none()
    }
}

/// The robot cell: partitions (obstacles), the carried part, the tool and a safety margin.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    partitions: Vec<Aabb>,
    part: Aabb,
    tool_offset: Vector3<f64>,
    margin: f64,
}

impl Cell {
    /// A cell. `part` is the carried part's box in the tool frame (relative to the TCP); `None`
    /// carries the TCP point alone. `tool_offset` is the TCP relative to the platform centre (m);
    /// `margin` ≥ 0 the clearance every check asks for (m).
    pub fn new(partitions: Vec<Aabb>, part: Option<Aabb>, tool_offset: Vector3<f64>, margin: f64) -> Result<Self> {
        for k in 0..3 {
            length("tool_offset", finite("tool_offset", tool_offset[k])?)?;
        }
        length("margin", finite("margin", margin)?)?;
        if margin < 0.0 {
            return Err(Error::InvalidInput(format!("margin must be >= 0 m, got {margin}")));
        }
        let part = match part {
            Some(p) => p,
            None => Aabb::point(Vector3::zeros())?,
        };
        Ok(Cell { partitions, part, tool_offset, margin })
    }

    /// The partitions.
    pub fn partitions(&self) -> &[Aabb] {
        &self.partitions
    }
    /// The part in the tool frame (the zero box when the cell carries no part).
    pub fn part(&self) -> &Aabb {
        &self.part
    }
    /// TCP relative to the platform centre (m).
    pub fn tool_offset(&self) -> Vector3<f64> {
        self.tool_offset
    }
    /// The margin (m).
    pub fn margin(&self) -> f64 {
        self.margin
    }
    /// The carried part relative to the platform centre: `part + tool_offset`.
    pub fn carried(&self) -> Aabb {
        self.part.translated(&self.tool_offset)
    }
    /// The carried part with the platform centre at `p`.
    pub fn part_at(&self, p: &Vector3<f64>) -> Aabb {
        self.carried().translated(p)
    }

    fn check_point(name: &str, p: &Vector3<f64>) -> Result<()> {
        if p.iter().all(|x| x.is_finite()) {
            Ok(())
        } else {
            Err(Error::InvalidTask(format!("{name} must be finite, got ({}, {}, {})", p.x, p.y, p.z)))
        }
    }

    /// The clearance line of a door move from `pick` to `place` (platform positions).
    ///
    /// A partition is crossed when its footprint (its xy rectangle) comes within the margin of the
    /// part's footprint swept along the straight line from pick to place in the horizontal plane (the
    /// exact 2-D distance of a rectangle swept along a segment). The line must lift the part's
    /// bottom a margin above the highest crossed top:
    /// `clearance_z = max_top + margin − (tool_offset.z + part.min.z)`, and at least
    /// `max(pick z, place z) + max(margin, MIN_LIFT)`. The door path then clears every crossed
    /// partition by the margin: between B and F it stays at or above HL, and its horizontal
    /// footprint stays in the swept footprint.
    ///
    /// Then the vertical strokes A-B and F-G (the part box swept vertically from the pick or place
    /// height to `clearance_z`) must clear every partition by the margin; a partition beside the pick
    /// or place point that they hit is an `Error::Collision` naming the partition, the distance and
    /// the fix. Surfaces the part rests on at the pick or place point are not partitions: with a
    /// margin > 0 they would be reported here (and by [`Cell::check`] at t = 0).
    pub fn clearance_line(&self, pick: &Vector3<f64>, place: &Vector3<f64>) -> Result<ClearanceLine> {
        Self::check_point("pick", pick)?;
        Self::check_point("place", place)?;
        let carried = self.carried();
        let part_bottom = carried.min.z;
        let (a2, b2) = ([pick.x, pick.y], [place.x, place.y]);
        let mut crossed = Vec::new();
        let floor = pick.z.max(place.z) + self.margin.max(MIN_LIFT);
        let (mut zc, mut set_by) = (floor, None);
        for (k, s) in self.partitions.iter().enumerate() {
            let c = s.cspace(&carried);
            let (d, _) = segment_sdf(&[c.min.x, c.min.y], &[c.max.x, c.max.y], &a2, &b2);
            if d <= self.margin {
                crossed.push(k);
                let need = s.max.z + self.margin - part_bottom;
                if need > zc {
                    zc = need;
                    set_by = Some(k);
                }
            }
        }
        for (name, p) in [("pick", pick), ("place", place)] {
            let stroke = self.part_at(p).union(&self.part_at(&Vector3::new(p.x, p.y, zc)));
            for (k, s) in self.partitions.iter().enumerate() {
                let d = stroke.signed_distance(s);
                if d < self.margin {
                    let gap = {
                        let c = s.cspace(&carried);
                        point_sdf(&[c.min.x, c.min.y], &[c.max.x, c.max.y], &[p.x, p.y])
                    };
                    return Err(Error::Collision(format!(
                        "the vertical stroke at the {name} point ({}, {}, {}) — the part swept from z = {} up to clearance_z = {zc} m \
                         (platform) — {} partition {} [min ({}, {}, {}), max ({}, {}, {})] by {} m (margin {} m): move the {name} \
                         point ({name} in [task]) so that the part's footprint is at least the margin away from the partition's \
                         footprint (now {gap} m apart; {} m more), or lower or remove the partition in [cell]",
                        p.x,
                        p.y,
                        p.z,
                        p.z,
                        if d < 0.0 { "penetrates" } else { "passes within the margin of" },
                        k + 1,
                        s.min.x,
                        s.min.y,
                        s.min.z,
                        s.max.x,
                        s.max.y,
                        s.max.z,
                        d.abs(),
                        self.margin,
                        self.margin - gap
                    )));
                }
            }
        }
        Ok(ClearanceLine { clearance_z: zc, set_by, crossed, part_bottom, margin: self.margin })
    }

    /// The door-path task from `pick` to `place` with the clearance line this cell needs
    /// ([`Cell::clearance_line`]) and the given corner legs and accelerations.
    pub fn task(
        &self,
        pick: &Vector3<f64>,
        place: &Vector3<f64>,
        transition: f64,
        vertical_accel: f64,
        horizontal_accel: f64,
    ) -> Result<PickPlace> {
        let line = self.clearance_line(pick, place)?;
        PickPlace::new(*pick, *place, line.clearance_z, transition, vertical_accel, horizontal_accel)
    }

    /// Clearance of the carried part to every partition along the motion sampled at `times`
    /// (nondecreasing) with platform `positions`, the accelerations estimated from the positions by
    /// divided differences (see [`Cell::clearance_with_accel`]).
    pub fn clearance(&self, positions: &[Vector3<f64>], times: &[f64]) -> Result<ClearanceReport> {
        self.report(positions, None, times)
    }

    /// Clearance of the carried part to every partition along a sampled motion.
    ///
    /// Between two samples the path is taken as the chord; the part swept along the chord is the
    /// Minkowski sum of its box and the segment, whose exact signed distance to each partition is
    /// [`segment_signed_distance`]. So `distance` is exact for the polyline through the samples.
    ///
    /// Assumption for the true motion: it is C² between samples. Then on an interval of length `h`
    /// it leaves the chord by at most `h²/8 · sup|a|`; the report uses `e = h²/8 · max(|a_k|,
    /// |a_k+1|)`, which is that bound when |a| peaks at a sample and is exact to first order in `h`
    /// otherwise (the neglected term is `h³/16 · sup|jerk|`). Since the signed distance is
    /// 1-Lipschitz in the part's position, `lower_bound = min (distance_k − e_k)` bounds the true
    /// clearance from below. At 1 kHz and 30 m/s², e ≈ 4 µm.
    pub fn clearance_with_accel(
        &self,
        positions: &[Vector3<f64>],
        accelerations: &[Vector3<f64>],
        times: &[f64],
    ) -> Result<ClearanceReport> {
        if accelerations.len() != positions.len() {
            return Err(Error::InvalidInput(format!(
                "accelerations has {} rows but positions has {}: give one acceleration per sample",
                accelerations.len(),
                positions.len()
            )));
        }
        self.report(positions, Some(accelerations), times)
    }

    /// Like [`Cell::clearance`], but an `Error::Collision` naming the partition, the time, the
    /// platform position and the depth when any partition's `lower_bound` is below the margin.
    pub fn check(&self, positions: &[Vector3<f64>], times: &[f64]) -> Result<ClearanceReport> {
        let r = self.clearance(positions, times)?;
        self.verdict(r)
    }

    /// [`Cell::check`] with the given accelerations.
    pub fn check_with_accel(&self, positions: &[Vector3<f64>], accelerations: &[Vector3<f64>], times: &[f64]) -> Result<ClearanceReport> {
        let r = self.clearance_with_accel(positions, accelerations, times)?;
        self.verdict(r)
    }

    /// `Ok(report)` when it is clear, else the `Error::Collision` describing its worst violation:
    /// where, and as a person measures it, how far below the top of the partition the part passes
    /// and how far the path must rise to clear it by the margin, with the config keys that change
    /// that (`clearance_z` in [task], the partition's `max` in [cell]).
    pub fn verdict(&self, report: ClearanceReport) -> Result<ClearanceReport> {
        match report.violation() {
            None => Ok(report),
            Some(v) => {
                let s = &self.partitions[v.partition];
                let bottom = v.position.z + self.carried().min.z;
                // How far the part's bottom is below the partition's top there (negative: above),
                // and the rise that clears the top by the margin.
                let below = s.max.z - bottom;
                let rise = (below + report.margin).max(0.0);
                let what = if v.lower_bound < 0.0 {
                    // Counted from 1 in messages, as the joints are (the first [[cell.partitions]] is 1).
                    format!("penetrates partition {}", v.partition + 1)
                } else {
                    format!("comes within {} of partition {} (margin {})", mm(v.lower_bound), v.partition + 1, mm(report.margin))
                };
                let height = if below >= 0.0 { format!("{} below", mm(below)) } else { format!("{} above", mm(-below)) };
                // The depth of the sampled path (the bound adds the chord error, micrometres).
                let depth = if v.distance < 0.0 { -v.distance } else { -v.lower_bound };
                let way_out = if v.lower_bound < 0.0 { format!("the shortest way out of it is {}; ", mm(depth)) } else { String::new() };
                Err(Error::Collision(format!(
                    "the carried part {what} [min ({}, {}, {}), max ({}, {}, {})] at t = {:.6} s, platform at ({:.6}, {:.6}, {:.6}) m: \
                     its bottom passes {height} the partition's top ({way_out}chord error {:.3e} m); the path must rise {} there \
                     to clear the top by the margin {}: raise clearance_z in [task] by that or more (clearance_z = {} m, the \
                     partition's top plus the margin for the part's bottom, clears it wherever the door path crosses it), or lower \
                     the partition (its max z in [cell], now {} m) to at most {} m, or move the partition out of the way",
                    s.min.x,
                    s.min.y,
                    s.min.z,
                    s.max.x,
                    s.max.y,
                    s.max.z,
                    v.time,
                    v.position.x,
                    v.position.y,
                    v.position.z,
                    report.chord_error,
                    mm(rise),
                    mm(report.margin),
                    sig(s.max.z + report.margin - self.carried().min.z, 6),
                    s.max.z,
                    sig(s.max.z - rise, 6)
                )))
            }
        }
    }

    /// Clearance of the carried part to every partition along `motion`, a bound that holds between
    /// the samples.
    ///
    /// Each piece of the motion (inside which it is smooth) is sampled on its own, at `rate_hz` and
    /// at least [`MIN_CLEARANCE_SAMPLES`] times, both ends included, and the exact signed distance
    /// of the part swept along every chord is taken ([`segment_signed_distance`]). On an interval
    /// of length `h` the motion leaves its chord by at most `h²/8 · sup|a|` (the chord's error
    /// `e(t)` has `e'' = a` and vanishes at both ends), with `sup|a|` the exact maximum of `|p̈|`
    /// over the piece ([`crate::limits::extremes`], within 1e-6); the signed distance is
    /// 1-Lipschitz in the part's position, so `lower_bound = min (distance_k − e_k)` bounds the
    /// true clearance from below, however short the piece (a PH corner of 0.1 mm) or sharp its peak.
    pub fn clearance_of<M: Motion + ?Sized>(&self, motion: &M, rate_hz: f64) -> Result<ClearanceReport> {
        crate::motion::tick_count(motion.duration(), rate_hz)?;
        let (mut times, mut positions, mut bound) = (Vec::new(), Vec::new(), Vec::new());
        let mut cur = Cursor::default();
        for piece in 0..motion.piece_count() {
            let (a, b) = (motion.piece_start(piece), motion.piece_end(piece));
            if !(b > a) {
                continue;
            }
            let n = (((b - a) * rate_hz).ceil() as usize).clamp(MIN_CLEARANCE_SAMPLES, MAX_CLEARANCE_SAMPLES);
            let peak = peak_acceleration(motion, piece, rate_hz)?;
            let first = if times.is_empty() { 0 } else { 1 };
            for k in first..=n {
                let t = if k == n { b } else { a + (b - a) * k as f64 / n as f64 };
                times.push(t);
                positions.push(motion.at_time_with(t, &mut cur)?.p);
                // The bound of the interval that ends at this sample.
                bound.push(peak);
            }
        }
        if times.is_empty() {
            let p = motion.at_time(0.0)?.p;
            times.push(0.0);
            positions.push(p);
            bound.push(0.0);
        }
        let mut r = self.report_with(&positions, &times, |k| bound[k + 1])?;
        r.guaranteed = true;
        Ok(r)
    }

    /// [`Cell::clearance_of`], then the verdict of [`Cell::check`].
    pub fn check_motion<M: Motion + ?Sized>(&self, motion: &M, rate_hz: f64) -> Result<ClearanceReport> {
        let r = self.clearance_of(motion, rate_hz)?;
        self.verdict(r)
    }

    fn report(&self, positions: &[Vector3<f64>], accelerations: Option<&[Vector3<f64>]>, times: &[f64]) -> Result<ClearanceReport> {
        let n = positions.len();
        if n == 0 {
            return Err(Error::InvalidInput("the motion has no samples: give at least one position and time".into()));
        }
        if times.len() != n {
            return Err(Error::InvalidInput(format!("times has {} entries but positions has {n}: give one time per sample", times.len())));
        }
        for k in 0..n {
            if !positions[k].iter().all(|x| x.is_finite()) {
                return Err(Error::InvalidInput(format!("position {k} is not finite: {:?}", positions[k].as_slice())));
            }
            if let Some(a) = accelerations {
                if !a[k].iter().all(|x| x.is_finite()) {
                    return Err(Error::InvalidInput(format!("acceleration {k} is not finite: {:?}", a[k].as_slice())));
                }
            }
            finite(&format!("time {k}"), times[k])?;
            if k > 0 && times[k] < times[k - 1] {
                return Err(Error::InvalidInput(format!(
                    "times must be nondecreasing, but time {k} = {} < time {} = {}",
                    times[k],
                    k - 1,
                    times[k - 1]
                )));
            }
        }
        // |a| per sample: given, or by divided differences of the positions (the neighbour's
        // value at the ends and across repeated times).
        let accel_norm = |k: usize| -> f64 {
            if let Some(a) = accelerations {
                return a[k].norm();
            }
            let fd = |k: usize| -> Option<f64> {
                if k == 0 || k + 1 >= n {
                    return None;
                }
                let (h0, h1) = (times[k] - times[k - 1], times[k + 1] - times[k]);
                if !(h0 > 0.0 && h1 > 0.0) {
                    return None;
                }
                let d = (positions[k + 1] - positions[k]) / h1 - (positions[k] - positions[k - 1]) / h0;
                Some(2.0 * d.norm() / (h0 + h1))
            };
            fd(k).or_else(|| if k > 0 { fd(k - 1) } else { None }).or_else(|| fd(k + 1)).unwrap_or(0.0)
        };
        let norms: Vec<f64> = (0..n).map(accel_norm).collect();
        self.report_with(positions, times, |k| norms[k].max(norms[k + 1]))
    }

    /// The report of the polyline through `positions` at `times`, with `sup_accel(k)` the bound on
    /// `|a|` over the interval from sample `k` to `k + 1`.
    fn report_with(&self, positions: &[Vector3<f64>], times: &[f64], sup_accel: impl Fn(usize) -> f64) -> Result<ClearanceReport> {
        let n = positions.len();
        let carried = self.carried();
        let cs: Vec<Aabb> = self.partitions.iter().map(|s| s.cspace(&carried)).collect();
        let mut out: Vec<PartitionClearance> = cs
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let d = c.signed_distance_to_point(&positions[0]);
                PartitionClearance { partition: j, distance: d, lower_bound: d, time: times[0], position: positions[0] }
            })
            .collect();
        let mut chord_error: f64 = 0.0;
        for k in 0..n.saturating_sub(1) {
            let h = times[k + 1] - times[k];
            let e = h * h / 8.0 * sup_accel(k);
            chord_error = chord_error.max(e);
            let (p0, p1) = (arr(&positions[k]), arr(&positions[k + 1]));
            for (c, o) in cs.iter().zip(out.iter_mut()) {
                let (d, s) = segment_sdf(&arr(&c.min), &arr(&c.max), &p0, &p1);
                if d < o.distance {
                    o.distance = d;
                    o.time = times[k] + s * h;
                    o.position = positions[k] + s * (positions[k + 1] - positions[k]);
                }
                o.lower_bound = o.lower_bound.min(d - e);
            }
        }
        Ok(ClearanceReport { partitions: out, chord_error, margin: self.margin, guaranteed: false })
    }
}

/// A length for a message: metres with the millimetres after, e.g. "0.021 m (21.0 mm)".
fn mm(x: f64) -> String {
    format!("{} m ({:.1} mm)", sig(x, 4), x * 1e3)
}

/// Fewest samples of a piece in [`Cell::clearance_of`].
pub const MIN_CLEARANCE_SAMPLES: usize = 16;
/// Most samples of a piece in [`Cell::clearance_of`].
pub const MAX_CLEARANCE_SAMPLES: usize = 1 << 16;

/// The exact maximum of `|p̈|` over piece `piece` of `motion` ([`crate::limits::extremes`] on the
/// piece alone).
fn peak_acceleration<M: Motion + ?Sized>(motion: &M, piece: usize, rate_hz: f64) -> Result<f64> {
    let window = PieceWindow { motion, piece, start: motion.piece_start(piece), end: motion.piece_end(piece) };
    let mut present = [false; Quantity::COUNT];
    present[Quantity::TcpAcceleration.index()] = true;
    let eval = |t: f64, cur: &mut Cursor| -> Result<Channels> {
        let mut ch = [[0.0; 3]; Quantity::COUNT];
        ch[Quantity::TcpAcceleration.index()][0] = window.at_time_with(t, cur)?.a.norm();
        Ok(ch)
    };
    let ex = extremes_of(&window, rate_hz, present, eval, true)?;
    Ok(ex.max(Quantity::TcpAcceleration, 0).map_or(0.0, |e| e.value))
}

/// One piece of a motion as a motion of its own (time from the piece's start; its end seen from
/// inside), for searches per piece.
struct PieceWindow<'a, M: ?Sized> {
    motion: &'a M,
    piece: usize,
    start: f64,
    end: f64,
}

impl<M: Motion + ?Sized> Motion for PieceWindow<'_, M> {
    fn task(&self) -> &PickPlace {
        self.motion.task()
    }
    fn duration(&self) -> f64 {
        self.end - self.start
    }
    fn path_length(&self) -> f64 {
        self.motion.path_length()
    }
    fn piece_count(&self) -> usize {
        1
    }
    fn piece_start(&self, _i: usize) -> f64 {
        0.0
    }
    fn piece_name(&self, _i: usize) -> &str {
        self.motion.piece_name(self.piece)
    }
    fn start_point(&self) -> Vector3<f64> {
        self.motion.at_time(self.start).map_or(self.motion.start_point(), |s| s.p)
    }
    fn end_point(&self) -> Vector3<f64> {
        self.motion.at_time(before(self.end)).map_or(self.motion.end_point(), |s| s.p)
    }
    fn state_within(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        self.at_piece(t, cursor)
    }
    fn at_time_with(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        self.at_piece(t, cursor)
    }
}

impl<M: Motion + ?Sized> PieceWindow<'_, M> {
    /// The state at `t` from the piece's start, inside the piece: its end is the next piece's
    /// start, where the acceleration may jump, so it is seen from inside.
    fn at_piece(&self, t: f64, cursor: &mut Cursor) -> Result<CartesianState> {
        let inside = (self.start + t).min(before(self.end)).max(self.start);
        self.motion.at_time_with(inside, cursor)
    }
}

/// The largest float below `x > 0`.
fn before(x: f64) -> f64 {
    if x > 0.0 {
        f64::from_bits(x.to_bits() - 1)
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::Motion;

    fn b(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb::new(Vector3::from(min), Vector3::from(max)).unwrap()
    }
    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }
    const TOL: f64 = 1e-12;

    #[test]
    fn box_validation() {
        assert!(Aabb::new(v(0.0, 0.0, 1.0), v(1.0, 1.0, 0.0)).is_err());
        assert!(Aabb::new(v(f64::NAN, 0.0, 0.0), v(1.0, 1.0, 1.0)).is_err());
        assert!(Aabb::new(v(0.0, 0.0, 0.0), v(0.0, 1.0, 1.0)).is_ok());
        assert!(Cell::new(vec![], None, v(0.0, 0.0, 0.0), -1.0).is_err());
        assert!(Cell::new(vec![], None, v(f64::INFINITY, 0.0, 0.0), 0.0).is_err());
        // Millimetres given for metres: refused with the metres.
        let e = Aabb::new(v(-5.0, -200.0, -850.0), v(5.0, 200.0, -780.0)).unwrap_err();
        assert!(e.message().contains("box min x = -5 m") || e.message().contains("box min y = -200 m"), "{e}");
        assert!(Aabb::new(v(-0.005, -200.0, -0.85), v(0.005, 0.2, -0.78)).unwrap_err().message().contains("millimetres (-0.2 m)"));
        assert!(Cell::new(vec![], None, v(0.0, 0.0, -50.0), 0.0).unwrap_err().message().contains("millimetres"));
        assert!(Aabb::new(v(-10.0, 0.0, 0.0), v(10.0, 1.0, 1.0)).is_ok());
    }

    #[test]
    fn a_collision_says_how_far_below_the_top_the_part_passes() {
        // A 10 mm wall whose top is 21 mm above a straight path: the part (the TCP) overlaps it by
        // 5 mm sideways, but a person measures 21 mm down from the top, and 22 mm to rise with a
        // 1 mm margin.
        let wall = b([-0.005, -0.2, -0.85], [0.005, 0.2, -0.759]);
        let cell = Cell::new(vec![wall], None, v(0.0, 0.0, 0.0), 0.001).unwrap();
        let e = cell.check(&[v(-0.1, 0.0, -0.78), v(0.1, 0.0, -0.78)], &[0.0, 1.0]).unwrap_err();
        let m = e.message();
        assert!(matches!(e, Error::Collision(_)), "{m}");
        assert!(m.contains("penetrates partition 1") && m.contains("passes 0.021 m (21.0 mm) below the partition's top"), "{m}");
        assert!(m.contains("the shortest way out of it is 0.005 m (5.0 mm)"), "{m}");
        assert!(m.contains("must rise 0.022 m (22.0 mm)") && m.contains("raise clearance_z in [task] by that or more"), "{m}");
        assert!(m.contains("(clearance_z = -0.758 m, the partition's top plus the margin"), "{m}");
        assert!(m.contains("max z in [cell], now -0.759 m) to at most -0.781 m"), "{m}");
    }

    #[test]
    fn static_box_distances_in_closed_form() {
        let s = b([0.0, 0.0, 0.0], [1.0, 1.0, 1.0]);
        // Above: a gap of 0.5 in z.
        assert!((s.signed_distance(&b([0.2, 0.2, 1.5], [0.8, 0.8, 2.0])) - 0.5).abs() < TOL);
        // Beside: a gap of 0.25 in x.
        assert!((s.signed_distance(&b([1.25, 0.0, 0.0], [2.0, 1.0, 1.0])) - 0.25).abs() < TOL);
        // Corner to corner: gaps (0.1, 0.2, 0.2) → 0.3.
        assert!((s.signed_distance(&b([1.1, 1.2, 1.2], [2.0, 2.0, 2.0])) - 0.3).abs() < TOL);
        // Touching faces: 0.
        assert!(s.signed_distance(&b([1.0, 0.0, 0.0], [2.0, 1.0, 1.0])).abs() < TOL);
        // Overlap 0.1 in x, deeper in y and z: penetration 0.1.
        assert!((s.signed_distance(&b([0.9, 0.2, 0.2], [1.5, 0.8, 0.8])) + 0.1).abs() < TOL);
        // Symmetric.
        let a = b([1.1, 1.2, 1.2], [2.0, 2.0, 2.0]);
        assert!((s.signed_distance(&a) - a.signed_distance(&s)).abs() < TOL);
    }

    #[test]
    fn moving_box_crossing_between_two_far_samples() {
        let part = b([-0.5, -0.5, -0.5], [0.5, 0.5, 0.5]);
        let wall = b([-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]);
        // Both ends far outside (9.5 away), the centre passes through the box: depth 1.5 at x = 0.
        let (d, s) = segment_signed_distance(&part, &v(-10.0, 0.0, 0.0), &v(10.0, 0.0, 0.0), &wall);
        assert!((d + 1.5).abs() < TOL, "{d}");
        assert!((-10.0 + 20.0 * s).abs() <= 0.5 + TOL, "{s}");
        // Offset by 1 in y: the shallowest axis is y, 1.5 − 1 = 0.5 deep.
        let (d, _) = segment_signed_distance(&part, &v(-10.0, 1.0, 0.0), &v(10.0, 1.0, 0.0), &wall);
        assert!((d + 0.5).abs() < TOL, "{d}");
        // Offset by 2 in y and 2 in z: passes the edge at √(0.5² + 0.5²).
        let (d, s) = segment_signed_distance(&part, &v(-10.0, 2.0, 2.0), &v(10.0, 2.0, 2.0), &wall);
        assert!((d - 0.5f64.hypot(0.5)).abs() < TOL, "{d}");
        assert!((-10.0 + 20.0 * s).abs() <= 1.5 + TOL);
        // A diagonal past a corner: from (3, 0) to (0, 3) at z = 0; the C-space box is [-1.5, 1.5]²;
        // the segment x + y = 3 is at (3 − 3)/√2 ... its closest point to the corner (1.5, 1.5) is
        // (1.5, 1.5) itself: touching.
        let (d, s) = segment_signed_distance(&part, &v(3.0, 0.0, 0.0), &v(0.0, 3.0, 0.0), &wall);
        assert!(d.abs() < TOL && (s - 0.5).abs() < 1e-9, "{d} {s}");
        // x + y = 4: distance (4 − 3)/√2 from the corner.
        let (d, _) = segment_signed_distance(&part, &v(4.0, 0.0, 0.0), &v(0.0, 4.0, 0.0), &wall);
        assert!((d - 1.0 / 2f64.sqrt()).abs() < TOL, "{d}");
        // Only two samples, the polyline report sees the crossing.
        let cell = Cell::new(vec![wall], Some(part), v(0.0, 0.0, 0.0), 0.0).unwrap();
        let r = cell.clearance(&[v(-10.0, 0.0, 0.0), v(10.0, 0.0, 0.0)], &[0.0, 2.0]).unwrap();
        let c = r.partitions[0];
        assert!((c.distance + 1.5).abs() < TOL);
        assert!(c.time >= 0.95 && c.time <= 1.05, "{}", c.time);
        assert!(matches!(cell.check(&[v(-10.0, 0.0, 0.0), v(10.0, 0.0, 0.0)], &[0.0, 2.0]), Err(Error::Collision(_))));
    }

    #[test]
    fn tool_offset_and_part_shift_the_swept_box() {
        // A part hanging 0.1 below a TCP that is 0.2 below the platform: its bottom is 0.3 below.
        let part = b([-0.05, -0.05, -0.1], [0.05, 0.05, 0.0]);
        let floor = b([-1.0, -1.0, -2.0], [1.0, 1.0, -1.0]);
        let cell = Cell::new(vec![floor], Some(part), v(0.0, 0.0, -0.2), 0.0).unwrap();
        let r = cell.clearance(&[v(0.0, 0.0, -0.5), v(0.5, 0.0, -0.5)], &[0.0, 1.0]).unwrap();
        assert!((r.partitions[0].distance - 0.2).abs() < TOL);
    }

    #[test]
    fn clearance_line_in_closed_form() {
        // Pick and place at z = -0.78; a wall between them, top -0.74; a part 0.03 below the TCP,
        // the TCP 0.02 below the platform, margin 0.005: HL = -0.74 + 0.005 + 0.05.
        let wall = b([-0.001, -0.1, -0.8], [0.001, 0.1, -0.74]);
        let beside = b([-0.001, 0.3, -0.8], [0.001, 0.4, -0.5]); // off the path: not crossed
        let part = b([-0.01, -0.01, -0.03], [0.01, 0.01, 0.0]);
        let cell = Cell::new(vec![beside, wall], Some(part), v(0.0, 0.0, -0.02), 0.005).unwrap();
        let l = cell.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78)).unwrap();
        assert!((l.clearance_z - (-0.74 + 0.005 + 0.05)).abs() < TOL, "{}", l.clearance_z);
        assert_eq!(l.set_by, Some(1));
        assert_eq!(l.crossed, vec![1]);
        // The swept footprint, not the centre line: a partition 0.012 beside the centre line is
        // within the part's half width 0.01 plus the margin.
        let side = b([-0.001, 0.012, -0.8], [0.001, 0.1, -0.7]);
        let cell2 = Cell::new(vec![wall, side], Some(part), v(0.0, 0.0, -0.02), 0.005).unwrap();
        let l2 = cell2.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78)).unwrap();
        assert_eq!(l2.set_by, Some(1));
        assert!((l2.clearance_z - (-0.7 + 0.005 + 0.05)).abs() < TOL);
        // No partition in the way: the higher end plus max(margin, MIN_LIFT).
        let cell3 = Cell::new(vec![beside], None, v(0.0, 0.0, 0.0), 0.0).unwrap();
        let l3 = cell3.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.77)).unwrap();
        assert_eq!(l3.set_by, None);
        assert!((l3.clearance_z - (-0.77 + MIN_LIFT)).abs() < TOL);
        // The task takes it.
        let t = cell.task(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78), 0.02, 15.0, 30.0).unwrap();
        assert_eq!(t.clearance_z, l.clearance_z);
    }

    #[test]
    fn a_stroke_beside_a_partition_is_a_collision() {
        // Wall 3 mm from the pick point's TCP, the part 10 mm wide: the stroke penetrates by 2 mm.
        let wall = b([-0.097, -0.1, -0.8], [-0.095, 0.1, -0.74]);
        let part = b([-0.005, -0.005, -0.02], [0.005, 0.005, 0.0]);
        let cell = Cell::new(vec![wall], Some(part), v(0.0, 0.0, 0.0), 0.0).unwrap();
        match cell.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78)) {
            Err(Error::Collision(m)) => assert!(m.contains("partition 1") && m.contains("pick"), "{m}"),
            other => panic!("{other:?}"),
        }
        // A point part passes 3 mm beside it; a 5 mm margin does not.
        let ok = Cell::new(vec![wall], None, v(0.0, 0.0, 0.0), 0.0).unwrap();
        assert!(ok.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78)).is_ok());
        let strict = Cell::new(vec![wall], None, v(0.0, 0.0, 0.0), 0.005).unwrap();
        assert!(matches!(strict.clearance_line(&v(-0.1, 0.0, -0.78), &v(0.1, 0.0, -0.78)), Err(Error::Collision(_))));
    }

    #[test]
    fn the_door_path_of_a_derived_task_clears_by_the_margin() {
        use crate::planners::paper::Trajectory;
        let wall = b([-0.02, -0.1, -0.8], [0.0, 0.1, -0.745]);
        let part = b([-0.01, -0.01, -0.03], [0.01, 0.01, 0.0]);
        let cell = Cell::new(vec![wall], Some(part), v(0.0, 0.0, -0.02), 0.005).unwrap();
        let task = cell.task(&v(-0.14, 0.0, -0.78), &v(0.14, 0.0, -0.78), 0.02, 15.0, 30.0).unwrap();
        let traj = Trajectory::plan(&task, 0.5, 0.5).unwrap();
        let n = (traj.duration() * 1000.0).ceil() as usize + 1;
        let ts: Vec<f64> = (0..n).map(|k| (k as f64 / 1000.0).min(traj.duration())).collect();
        let st: Vec<_> = ts.iter().map(|&t| traj.at_time(t).unwrap()).collect();
        let ps: Vec<_> = st.iter().map(|s| s.p).collect();
        let acc: Vec<_> = st.iter().map(|s| s.a).collect();
        let r = cell.check_with_accel(&ps, &acc, &ts).unwrap();
        assert!(r.partitions[0].distance >= 0.005 - 1e-9, "{:?}", r);
        assert!(r.chord_error < 1e-4, "{}", r.chord_error);
        // Lowered by 3 cm the same move collides, and check names the partition.
        let low = PickPlace::new(task.pick, task.place, task.clearance_z - 0.03, 0.02, 15.0, 30.0).unwrap();
        let traj = Trajectory::plan(&low, 0.5, 0.5).unwrap();
        let ps: Vec<_> = ts.iter().map(|&t| traj.at_time(t.min(traj.duration())).unwrap().p).collect();
        match cell.check(&ps, &ts) {
            Err(Error::Collision(m)) => assert!(m.contains("partition 1") && m.contains("t = "), "{m}"),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn section_4_3_door_path_passes_the_wall_at_its_distance() {
        use crate::planners::paper::Trajectory;
        // The paper's partition (a 1 mm wall 0.9 mm from the pick point, 40 mm tall), a point part:
        // HL is the wall's top and the door path's closest approach is the stroke's 0.9 mm.
        let wall = b([-0.1391, -0.1, -0.78], [-0.1381, 0.1, -0.74]);
        let cell = Cell::new(vec![wall], None, v(0.0, 0.0, 0.0), 0.0).unwrap();
        let task = cell.task(&v(-0.14, 0.0, -0.78), &v(0.14, 0.0, -0.78), 0.01, 15.0, 30.0).unwrap();
        assert!((task.clearance_z + 0.74).abs() < TOL);
        let traj = Trajectory::plan(&task, 0.5, 0.5).unwrap();
        let ts: Vec<f64> = (0..=2000).map(|k| k as f64 / 2000.0 * traj.duration()).collect();
        let ps: Vec<_> = ts.iter().map(|&t| traj.at_time(t).unwrap().p).collect();
        let r = cell.check(&ps, &ts).unwrap();
        assert!((r.partitions[0].distance - 0.0009).abs() < 1e-6, "{:?}", r.partitions[0]);
    }

    #[test]
    fn report_input_is_validated() {
        let cell = Cell::new(vec![b([0.0; 3], [1.0; 3])], None, v(0.0, 0.0, 0.0), 0.0).unwrap();
        assert!(cell.clearance(&[], &[]).is_err());
        assert!(cell.clearance(&[v(0.0, 0.0, 2.0)], &[0.0, 1.0]).is_err());
        assert!(cell.clearance(&[v(0.0, 0.0, 2.0), v(0.0, 0.0, 3.0)], &[1.0, 0.0]).is_err());
        assert!(cell.clearance(&[v(f64::NAN, 0.0, 2.0)], &[0.0]).is_err());
        let one = cell.clearance(&[v(0.5, 0.5, 2.0)], &[0.0]).unwrap();
        assert!((one.min_distance() - 1.0).abs() < TOL);
    }
}
