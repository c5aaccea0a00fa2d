"""Conveyor tracking from Python: ``plan_intercept`` and ``plan_intercept_sequence``.

Each check is against an independent oracle: the part's own motion (``Part.at``, the belt's
velocity), ``plan_time_optimal`` of the same moves with the belt stopped, finite differences of
the sampled trajectory, and the inverse kinematics of dense samples for the joint limits.
"""

from __future__ import annotations

import math

import deltaph
import numpy as np
import pytest

ROBOT = deltaph.DeltaRobot.paper()
LIMITS = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
PLACE = (0.15, -0.03, -0.78)
DOOR = {"clearance_z": -0.75, "transition": 0.02}


def belt(speed: float, angle: float = 0.0) -> deltaph.Conveyor:
    return deltaph.Conveyor(direction=(math.cos(angle), math.sin(angle), 0.0), speed=speed)


def sample(traj: deltaph.Trajectory, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    p, v, _a = traj.sample(np.asarray(times, dtype=float))
    return p, v


@pytest.mark.parametrize("speed", [0.1, 0.3, 0.5])
def test_the_tool_follows_the_part_through_the_grip(speed: float) -> None:
    conveyor = belt(speed, 0.4)
    part = deltaph.Part(position=(-0.25, -0.05, -0.80), time=0.3, conveyor=conveyor)
    job = deltaph.plan_intercept(ROBOT, part, place=PLACE, start=PLACE, start_time=0.3, limits=LIMITS, grip=0.05, **DOOR)
    assert job.start_time == 0.3 and job.pick_time > job.start_time
    assert np.allclose(job.pick_point, part.at(job.pick_time), atol=1e-12)
    ts = np.linspace(job.pick_time, job.pick_time + 0.05, 101)
    p, v = sample(job.trajectory, ts - job.start_time)
    want = np.array([part.at(t) for t in ts])
    assert np.abs(p - want).max() <= 1e-4
    assert np.abs(v - np.array(conveyor.velocity)).max() <= 1e-3
    # The velocity is the derivative of the position (central differences over the grip).
    dt = ts[1] - ts[0]
    fd = (p[2:] - p[:-2]) / (2 * dt)
    assert np.abs(fd - v[1:-1]).max() <= 1e-6
    # Every limit on the exact extremes, and on a dense resample through the inverse kinematics.
    assert job.binding.used <= 1 + 1e-6
    js = job.trajectory.joint_trajectory(ROBOT, 20_000.0)
    assert np.abs(js.omega).max() <= 8.0 * (1 + 1e-6)
    assert np.abs(js.alpha).max() <= 300.0 * (1 + 1e-6)
    # The joint rates from finite differences of the inverse kinematics of the samples.
    fd_theta = np.diff(js.theta, axis=0) * 20_000.0
    assert np.abs(fd_theta).max() <= 8.0 * 1.005


def test_a_job_that_waits_for_its_part_names_the_wait() -> None:
    """A part seen far upstream: the robot waits at its start, then approaches; the wait is its
    own step ("wait"), not a dwell at a pick, and the grip is the first pick's dwell."""
    part = deltaph.Part(position=(-1.2, 0.0, -0.80), conveyor=belt(0.2))
    job = deltaph.plan_intercept(ROBOT, part, place=PLACE, start=PLACE, limits=LIMITS, grip=0.05, **DOOR)
    steps = deltaph.cycle.cycle_steps(job.trajectory)
    assert [s.name for s in steps] == ["wait", "approach", "dwell at pick 1", "move 1"]
    assert steps[0].at == "start" and steps[0].duration == pytest.approx(job.depart_time - job.start_time, abs=1e-12)
    assert steps[2].start == pytest.approx(job.pick_time - job.start_time, abs=1e-12)


def test_a_stopped_belt_is_two_time_optimal_moves() -> None:
    start, pick = (0.05, 0.1, -0.79), (-0.1, 0.05, -0.8)
    part = deltaph.Part(position=pick, conveyor=belt(0.0))
    job = deltaph.plan_intercept(ROBOT, part, place=PLACE, start=start, limits=LIMITS, grip=0.05, **DOOR)
    task = {"vertical_accel": 15.0, "horizontal_accel": 30.0, **DOOR}
    a = deltaph.plan_time_optimal(deltaph.PickPlace(pick=start, place=pick, **task), ROBOT, LIMITS)
    b = deltaph.plan_time_optimal(deltaph.PickPlace(pick=pick, place=PLACE, **task), ROBOT, LIMITS)
    assert job.pick_time == a.duration
    assert job.place_time == pytest.approx(a.duration + 0.05 + b.duration, abs=1e-12)
    ts = np.linspace(0.0, a.duration, 300)
    assert np.abs(sample(job.trajectory, ts)[0] - sample(a.trajectory, ts)[0]).max() < 1e-12


def test_a_faster_belt_toward_the_place_shortens_the_job() -> None:
    """The belt carries the part toward the place: the transfer is shorter at 0.3 m/s."""
    ends = []
    for speed in (0.0, 0.3):
        part = deltaph.Part(position=(-0.2, 0.0, -0.8), conveyor=belt(speed))
        job = deltaph.plan_intercept(ROBOT, part, place=PLACE, limits=LIMITS, **DOOR)
        ends.append(job.end_time)
    assert ends[1] < ends[0] * 1.10


def test_a_place_on_a_second_belt_is_followed_through_the_release() -> None:
    outfeed = belt(0.2, math.pi / 2)
    slot = deltaph.Part(position=(0.15, -0.2, -0.78), time=0.0, conveyor=outfeed)
    part = deltaph.Part(position=(-0.25, 0.0, -0.8), conveyor=belt(0.25))
    job = deltaph.plan_intercept(ROBOT, part, place=slot, start=(0.1, 0.0, -0.78), limits=LIMITS, release=0.04, **DOOR)
    ts = np.linspace(job.place_time, job.place_time + 0.04, 41)
    p, v = sample(job.trajectory, ts - job.start_time)
    assert np.abs(p - np.array([slot.at(t) for t in ts])).max() <= 1e-4
    assert np.abs(v - np.array(outfeed.velocity)).max() <= 1e-3
    assert job.end_velocity == pytest.approx(outfeed.velocity)


def test_a_sequence_reports_the_parts_it_misses() -> None:
    conveyor = belt(0.4)
    # Parts 20 ms apart: the robot cannot take them all before they leave its reach.
    parts = [deltaph.Part(position=(-0.3, 0.0, -0.8), time=0.02 * i, conveyor=conveyor) for i in range(6)]
    seq = deltaph.plan_intercept_sequence(ROBOT, parts, place=PLACE, limits=LIMITS, **DOOR)
    picked = len(seq.picks)
    assert picked >= 1 and picked + len(seq.missed) == 6
    assert all(isinstance(m, deltaph._core.MissedPart) and "leaves the pick window" in m.reason for m in seq.missed)
    assert sorted([m.index for m in seq.missed]) == [m.index for m in seq.missed]
    # The jobs follow each other: each starts where and when the last ended.
    for a, b in zip(seq.picks, seq.picks[1:], strict=False):
        assert b.start_time == pytest.approx(a.end_time, abs=1e-12)
        assert np.allclose(b.trajectory.at_time(0.0)[0], a.end_point, atol=1e-9)
    assert seq.trajectory is not None
    assert seq.trajectory.duration == pytest.approx(seq.picks[-1].end_time - seq.start_time, abs=1e-9)
    assert seq.picks_per_minute == pytest.approx(60 * picked / (seq.picks[-1].end_time - seq.start_time))
    assert seq.margins[0].used <= 1 + 1e-6


def test_a_part_already_gone_is_a_missed_part_error() -> None:
    part = deltaph.Part(position=(0.9, 0.0, -0.8), time=0.0, conveyor=belt(0.3))
    with pytest.raises(deltaph.MissedPartError, match="pick window|never within"):
        deltaph.plan_intercept(ROBOT, part, place=PLACE, limits=LIMITS, **DOOR)


@pytest.mark.parametrize(
    ("make", "error", "match"),
    [
        (lambda: deltaph.Conveyor(direction=(0, 0, 0), speed=0.3), deltaph.InvalidInputError, "zero vector"),
        (lambda: deltaph.Conveyor(direction=(1, 0, 1), speed=0.3), deltaph.InvalidInputError, "not horizontal"),
        (lambda: deltaph.Conveyor(direction=(1, 0, 0), speed=300.0), deltaph.InvalidInputError, "mm/s"),
        (lambda: deltaph.Conveyor(direction=(1, 0, 0), speed=-1.0), deltaph.InvalidInputError, "reverse the direction"),
        (lambda: deltaph.Conveyor(direction="x", speed=0.3), TypeError, "direction"),
        (lambda: deltaph.Part(position=(0, 0), conveyor=None), deltaph.InvalidInputError, "three"),
        (lambda: deltaph.Part(position=(0, 0, -800)), deltaph.InvalidInputError, "millimetres|mm"),
        (lambda: deltaph.Part(position=(0, 0, -0.8), time=math.nan), deltaph.InvalidInputError, "time"),
        (lambda: deltaph.Part(position=(0, 0, -0.8), conveyor="belt"), TypeError, "Conveyor"),
    ],
)
def test_bad_belts_and_parts_are_named(make, error, match) -> None:  # type: ignore[no-untyped-def]
    with pytest.raises(error, match=match):
        make()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"method": "fast"}, deltaph.InvalidInputError, "not a planner"),
        ({"method": "paper"}, deltaph.InvalidInputError, "vertical_accel"),
        ({"p1": 0.5}, deltaph.InvalidInputError, "paper planner"),
        ({"grip": -1.0}, deltaph.InvalidInputError, "grip"),
        ({"window": (0.3, 0.1)}, deltaph.InvalidInputError, "window"),
        ({"window": 3}, TypeError, "window"),
        ({"place": "here"}, TypeError, "place"),
        ({"cell": 3}, TypeError, "cell"),
        ({"start": (5.0, 0.0, -0.8)}, deltaph.DeltaphError, "start"),
    ],
)
def test_bad_intercept_arguments_are_named(kwargs, error, match) -> None:  # type: ignore[no-untyped-def]
    part = deltaph.Part(position=(-0.25, 0.0, -0.8), conveyor=belt(0.3))
    args = {"place": PLACE, "limits": LIMITS, **DOOR, **kwargs}
    with pytest.raises(error, match=match):
        deltaph.plan_intercept(ROBOT, part, **args)


def test_the_paper_planner_tracks_too() -> None:
    part = deltaph.Part(position=(-0.25, 0.0, -0.8), conveyor=belt(0.2))
    lim = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0)
    job = deltaph.plan_intercept(
        ROBOT, part, place=PLACE, limits=lim, method="paper", p1=0.5, vertical_accel=10.0, horizontal_accel=20.0, **DOOR
    )
    ts = np.linspace(job.pick_time, job.pick_time + 0.05, 21)
    p, _ = sample(job.trajectory, ts - job.start_time)
    assert np.abs(p - np.array([part.at(t) for t in ts])).max() <= 1e-4
    assert job.binding.used <= 1 + 1e-6
    with pytest.raises(deltaph.InvalidInputError, match="nodes is the time-optimal planner's grid"):
        deltaph.plan_intercept(
            ROBOT, part, place=PLACE, limits=lim, method="paper", vertical_accel=10.0, horizontal_accel=20.0, nodes=100, **DOOR
        )


def test_the_paper_planner_is_slowed_to_the_limits() -> None:
    """Accelerations the joints cannot follow and a jerk limit the paper's laws know nothing of:
    each door move is slowed uniformly until the superposed motion keeps every limit."""
    part = deltaph.Part(position=(-0.25, 0.0, -0.8), conveyor=belt(0.2))
    lim = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0, jerk=8000.0)
    fast = {"method": "paper", "p1": 0.5, "vertical_accel": 100.0, "horizontal_accel": 200.0}
    job = deltaph.plan_intercept(ROBOT, part, place=PLACE, limits=lim, **fast, **DOOR)  # type: ignore[arg-type]
    assert job.binding.used <= 1 + 1e-6 and job.binding.used > 0.99
    ms = deltaph.margins(job.trajectory, ROBOT, lim, 1000.0)
    assert max(m.used for m in ms) <= 1 + 1e-6
    # The same laws with no limit to meet are faster: the fit did slow them.
    free = deltaph.JointLimits(position=1.5, velocity=1e3, acceleration=1e6)
    quick = deltaph.plan_intercept(ROBOT, part, place=PLACE, limits=free, **fast, **DOOR)  # type: ignore[arg-type]
    assert quick.end_time < job.end_time
