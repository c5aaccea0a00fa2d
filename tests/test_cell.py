"""The cell through Python: boxes, clearance in closed form, the clearance line, CollisionError, the
paper's Section 4.3 outcome and the plots."""

import math

import deltaph
import numpy as np
import pytest
from deltaph.paper.section_4_3 import PAPER_PARTITION, PhCornerMotion, SuperpositionMotion, compare_section_4_3
from hypothesis import given, settings
from hypothesis import strategies as st

PICK = (-0.140, 0.0, -0.780)
PLACE = (0.140, 0.0, -0.780)


class Line:
    """A motion at constant velocity from p0 to p1 in `duration`, sampled only where asked."""

    def __init__(self, p0, p1, duration=1.0):
        self.p0, self.p1, self.duration = np.asarray(p0, float), np.asarray(p1, float), duration

    def sample(self, times):
        t = np.clip(np.asarray(times, float) / self.duration, 0.0, 1.0)[:, None]
        p = self.p0 + t * (self.p1 - self.p0)
        v = np.tile((self.p1 - self.p0) / self.duration, (len(t), 1))
        return p, v, np.zeros_like(p)


def unit_cube():
    return deltaph.Box(min=(0.0, 0.0, 0.0), max=(1.0, 1.0, 1.0))


def test_box_is_validated():
    with pytest.raises(deltaph.InvalidInputError, match="min z"):
        deltaph.Box(min=(0, 0, 1), max=(1, 1, 0))
    with pytest.raises(deltaph.InvalidInputError):
        deltaph.Box(min=(math.nan, 0, 0), max=(1, 1, 1))
    with pytest.raises(deltaph.InvalidInputError, match="margin"):
        deltaph.Cell([], margin=-0.1)
    b = deltaph.Box(min=(0, 0, 0), max=(0, 1, 2))  # a plate is allowed
    assert b.size == (0.0, 1.0, 2.0)
    assert b == deltaph.Box(min=(0, 0, 0), max=(0, 1, 2))


@pytest.mark.parametrize(
    ("other", "expected"),
    [
        (((0.2, 0.2, 1.5), (0.8, 0.8, 2.0)), 0.5),  # above
        (((1.25, 0.0, 0.0), (2.0, 1.0, 1.0)), 0.25),  # beside
        (((1.1, 1.2, 1.2), (2.0, 2.0, 2.0)), 0.3),  # corner to corner: √(0.1² + 0.2² + 0.2²)
        (((0.9, 0.2, 0.2), (1.5, 0.8, 0.8)), -0.1),  # overlapping by 0.1 in x
    ],
)
def test_static_box_distances(other, expected):
    b = deltaph.Box(min=other[0], max=other[1])
    assert unit_cube().signed_distance(b) == pytest.approx(expected, abs=1e-12)


def test_clearance_of_a_box_passing_over_a_box():
    # A part 0.2 tall hanging from the TCP, which is 0.1 below the platform: the part's bottom is
    # 0.3 below the platform. The platform at z = 1.5 passes over the cube (top 1.0): gap 0.2.
    part = deltaph.Box(min=(-0.1, -0.1, -0.2), max=(0.1, 0.1, 0.0))
    cell = deltaph.Cell([unit_cube()], part=part, tool_offset=(0, 0, -0.1))
    r = cell.clearance(Line((-2, 0.5, 1.5), (3, 0.5, 1.5)), rate_hz=10)
    assert r.min_distance == pytest.approx(0.2, abs=1e-12)
    assert r.is_clear and r.violation is None
    assert r.chord_error == 0.0


def test_crossing_between_two_far_samples_is_found():
    # Two samples, 20 apart, on either side of the cube: the chord passes through it.
    part = deltaph.Box(min=(-0.5, -0.5, -0.5), max=(0.5, 0.5, 0.5))
    cube = deltaph.Box(min=(-1, -1, -1), max=(1, 1, 1))
    cell = deltaph.Cell([cube], part=part)
    r = cell.clearance_of_samples([0.0, 2.0], [(-10, 0, 0), (10, 0, 0)])
    c = r.partitions[0]
    assert c.distance == pytest.approx(-1.5, abs=1e-12)  # the depth at the centre
    assert 0.95 <= c.time <= 1.05
    assert abs(c.point[0]) <= 0.5 + 1e-12
    # Beside the cube, corner to corner in y and z: √(0.5² + 0.5²).
    r = cell.clearance_of_samples([0.0, 2.0], [(-10, 2, 2), (10, 2, 2)])
    assert r.min_distance == pytest.approx(math.sqrt(0.5), abs=1e-12)


def test_check_raises_collision_error_naming_partition_time_and_depth():
    cell = deltaph.Cell([deltaph.Box(min=(0, -1, -1), max=(0.002, 1, 1)), unit_cube()])
    with pytest.raises(deltaph.CollisionError, match=r"partition 1.*t = 0\.5") as e:
        cell.check(Line((-1, 0, 0), (1, 0, 0), duration=1.0), rate_hz=4)
    assert isinstance(e.value, deltaph.DeltaphError)
    assert "0.001" in str(e.value)  # depth: half the wall's thickness
    assert cell.check(Line((-1, 0, 3), (1, 0, 3))).is_clear


def test_motion_interface_is_checked():
    cell = deltaph.Cell([unit_cube()])
    with pytest.raises(deltaph.InvalidInputError, match="duration"):
        cell.clearance(object())
    with pytest.raises(deltaph.InvalidInputError, match="rate_hz"):
        cell.clearance(Line((0, 0, 0), (1, 0, 0)), rate_hz=0)


def test_task_derives_clearance_z_and_names_the_partition():
    wall = deltaph.Box(min=(-0.001, -0.1, -0.8), max=(0.001, 0.1, -0.74))
    beside = deltaph.Box(min=(-0.001, 0.3, -0.8), max=(0.001, 0.4, -0.5))  # off the move
    part = deltaph.Box(min=(-0.01, -0.01, -0.03), max=(0.01, 0.01, 0.0))
    cell = deltaph.Cell([beside, wall], part=part, tool_offset=(0, 0, -0.02), margin=0.005)
    line = cell.clearance_line(PICK, PLACE)
    assert line.set_by == 1 and line.crossed == [1]
    assert line.part_bottom == pytest.approx(-0.05)
    assert line.clearance_z == pytest.approx(-0.74 + 0.005 + 0.05)
    task = cell.task(PICK, PLACE, transition=0.02, vertical_accel=15, horizontal_accel=30)
    assert isinstance(task, deltaph.PickPlace)
    assert task.clearance_z == line.clearance_z
    traj = deltaph.plan(task)
    report = cell.check(traj)
    assert report.partitions[1].distance >= 0.005 - 1e-9
    # No partition in the way: 1 mm (or the margin) above the higher end.
    free = deltaph.Cell([beside])
    assert free.clearance_line(PICK, (0.14, 0, -0.77)).set_by is None
    assert free.clearance_line(PICK, (0.14, 0, -0.77)).clearance_z == pytest.approx(-0.769)


def test_a_stroke_beside_a_partition_raises():
    wall = deltaph.Box(min=(-0.137, -0.1, -0.8), max=(-0.135, 0.1, -0.74))  # 3 mm from the pick point
    part = deltaph.Box(min=(-0.005, -0.005, -0.02), max=(0.005, 0.005, 0.0))  # 5 mm half width
    with pytest.raises(deltaph.CollisionError, match="pick.*partition 1"):
        deltaph.Cell([wall], part=part).task(PICK, PLACE, transition=0.02, vertical_accel=15, horizontal_accel=30)


def test_section_4_3_outcome():
    r = compare_section_4_3()
    assert r.ph_corners.collided_partition == 0
    assert r.superposition.collided_partition == 0
    assert r.door_path.collided_partition is None
    assert r.ph_corners.min_clearance < 0 and r.superposition.min_clearance < 0
    # Over the wall, the baselines pass below its top, the door path above it.
    assert r.ph_corners.vertical_gap < 0 and r.superposition.vertical_gap < 0 and r.door_path.vertical_gap > 0
    # The door path passes the wall at the horizontal distance 0.9 mm of the stroke.
    assert r.door_path.min_clearance == pytest.approx(0.0009, abs=1e-6)
    # All three paths top out at h1 above the pick point.
    for m in r.methods:
        t = np.linspace(0, m.motion.duration, 4001)
        p, _, _ = m.motion.sample(t)
        assert p[:, 2].max() == pytest.approx(PICK[2] + 0.05, abs=1e-6), m.name
        assert np.allclose(p[0], PICK, atol=1e-12) and np.allclose(p[-1], PLACE, atol=1e-9)
    with pytest.raises(deltaph.CollisionError):
        r.cell.check(r.ph_corners.motion)
    assert "collides" in r.table()
    lo, hi = PAPER_PARTITION
    assert hi[2] - lo[2] == pytest.approx(0.040) and lo[0] == pytest.approx(-0.1391)


def test_baseline_a_at_the_wall_is_below_the_partition_top():
    # The PH corner leaving A vertically is only ~34 mm up when it has gone 0.9 mm across.
    m = PhCornerMotion(PICK, PLACE)
    t = np.linspace(0, m.duration, 200001)
    p, _, _ = m.sample(t)
    k = np.argmax(p[:, 0] >= -0.1391)
    assert p[k, 2] < -0.740


@pytest.mark.parametrize("motion", [PhCornerMotion(PICK, PLACE), SuperpositionMotion(PICK, PLACE)])
def test_baselines_are_consistent_timed_motions(motion):
    # v and a are the time derivatives of p and v (central differences), rest at both ends.
    t = np.linspace(0, motion.duration, 20001)
    h = t[1] - t[0]
    p, v, a = motion.sample(t)
    assert np.abs(np.gradient(p, h, axis=0) - v)[1:-1].max() < 1e-5
    assert np.abs(np.gradient(v, h, axis=0) - a)[2:-2].max() < 1e-2 * np.abs(a).max()
    assert np.abs(v[[0, -1]]).max() < 1e-12


@settings(max_examples=40, deadline=None)
@given(
    st.tuples(*[st.floats(-1, 1)] * 3),
    st.tuples(*[st.floats(0.0, 0.5)] * 3),
    st.tuples(*[st.floats(-2, 2)] * 3),
    st.tuples(*[st.floats(-2, 2)] * 3),
)
def test_two_sample_clearance_matches_fine_subdivision(c, h, p0, p1):
    cube = deltaph.Box(min=(-0.3, -0.3, -0.3), max=(0.3, 0.3, 0.3))
    part = deltaph.Box(min=tuple(-x for x in h), max=h)
    cell = deltaph.Cell([cube.translated(c)], part=part)
    exact = cell.clearance_of_samples([0.0, 1.0], [p0, p1]).min_distance
    s = np.linspace(0, 1, 2001)
    pts = np.asarray(p0) + s[:, None] * (np.asarray(p1) - np.asarray(p0))
    # The same segment given as 2000 pieces has the same exact minimum.
    pieces = cell.clearance_of_samples(list(s), pts).min_distance
    fine = min(cell.part_at(tuple(q)).signed_distance(cell.partitions[0]) for q in pts)
    step = np.linalg.norm(np.subtract(p1, p0)) / 2000
    assert exact <= fine + 1e-12
    assert exact >= fine - 0.5 * step - 1e-12
    assert pieces == pytest.approx(exact, abs=1e-12)


@pytest.mark.slow
def test_plots_write_pngs(tmp_path):
    pytest.importorskip("matplotlib")
    from deltaph import plots

    r = compare_section_4_3()
    assert plots.plot_section_4_3(r, tmp_path / "s43.png").stat().st_size > 10_000
    robot = deltaph.DeltaRobot.paper()
    part = deltaph.Box(min=(-0.01, -0.01, -0.02), max=(0.01, 0.01, 0.0))
    cell = deltaph.Cell([deltaph.Box(min=(-0.05, -0.1, -0.8), max=(0.0, 0.1, -0.74))], part=part, tool_offset=(0, 0, -0.02))
    traj = deltaph.plan(cell.task(PICK, (0.14, -0.03, -0.78), transition=0.02, vertical_accel=15, horizontal_accel=30))
    assert plots.plot_cell_3d(traj, robot, cell, tmp_path / "c3d.png").stat().st_size > 10_000
    assert plots.plot_cell_3d(r.superposition.motion, robot, r.cell, tmp_path / "b3d.png").stat().st_size > 10_000
    assert plots.plot_cell_xy(traj, cell, tmp_path / "cxy.png").stat().st_size > 10_000
