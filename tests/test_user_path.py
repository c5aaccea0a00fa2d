"""What a user meets on the way from a config to a running line: a stream that is extended for as
long as the line runs, unit slips refused with the likely fix, errors that name the point or the
partition at fault, and usage fractions that say what they are a fraction of."""

import math

import deltaph
import numpy as np
import pytest

A = (-0.1, 0.0, -0.8)
B = (0.1, 0.0, -0.8)
FAR = (0.9, 0.0, -0.8)  # out of reach of the paper's robot (arm 2)


@pytest.fixture(scope="module")
def robot():
    return deltaph.DeltaRobot.paper()


def move(pick, place, clearance_z=-0.77):
    return deltaph.plan(
        deltaph.PickPlace(pick=pick, place=place, clearance_z=clearance_z, transition=0.02, vertical_accel=15, horizontal_accel=30)
    )


LIMITS = dict(velocity=4.0, acceleration=70.0)


# --- A. extending a stream costs the move appended, not the moves streamed ----------------------


def stream_extended(robot, moves, dwell, dt):
    """Streams `moves` by extending a stream of the first one shortly before each end."""
    s = moves[0].stream(robot, dt)
    rows = []
    for m in moves[1:]:
        while s.remaining > 2:
            rows.append(next(s))
        s.extend(m, dwell=dwell)
    rows.extend(s)
    return s, rows


def test_an_extended_stream_streams_the_cycle_bit_for_bit(robot):
    ab, ba = move(A, B), move(B, A)
    moves = [ab, ba] * 3  # ends on a return move: the cycle has no dwell after it
    whole = deltaph.cycle_of(moves, 0.05, lead_dwell=0.0)
    expected = list(whole.stream(robot, 0.001))
    _, rows = stream_extended(robot, moves, 0.05, 0.001)
    assert len(rows) == len(expected) == whole.tick_count(1000.0)
    assert rows == expected  # every float identical
    # And the ticks lie on one time base: tick k at k·dt exactly.
    assert [r[0] for r in rows] == [k * 0.001 for k in range(len(rows))]


def test_a_stream_extended_10000_times_holds_only_the_moves_ahead(robot):
    # The stream lets go of every move it streamed past: what it holds stays bounded (and so the
    # cost of an extend, which copies nothing held), however long the line runs.
    ab, ba = move(A, B), move(B, A)
    s = ab.stream(robot, 0.05)
    buf = np.zeros(10)
    held = []
    for k in range(10_000):
        while s.remaining > 2:
            assert s.next_into(buf)
        s.extend(ba if k % 2 == 0 else ab, dwell=0.05)
        held.append(s.held)
    assert max(held) <= 4, max(held)
    assert held[-1] == held[10]
    while s.next_into(buf):
        pass
    assert buf[0] == pytest.approx(s.duration, abs=0.05)
    with pytest.raises(deltaph.InvalidInputError, match="cannot go back to the start"):
        s.reset()


def test_a_stream_that_never_let_go_still_resets(robot):
    ab, ba = move(A, B), move(B, A)
    s = ab.stream(robot, 0.001)
    first = [next(s) for _ in range(10)]
    s.extend(ba, dwell=0.05)  # still in the first move: nothing let go
    s.reset()
    assert [next(s) for _ in range(10)] == first


# --- B. unit slips -------------------------------------------------------------------------------


@pytest.mark.parametrize("position", [(-30, 85), 400.0, (-0.5, 7.0)])
def test_a_position_limit_in_degrees_is_refused_with_the_radians(position):
    with pytest.raises(deltaph.InvalidInputError, match="looks like degrees") as e:
        deltaph.JointLimits(position=position, **LIMITS)
    if position == (-30, 85):
        assert "(-0.5236, 1.484) rad" in str(e.value) and "joint 1" in str(e.value)


def test_a_position_limit_in_radians_is_accepted():
    assert deltaph.JointLimits(position=(-0.5, 1.4), **LIMITS).position[0] == (-0.5, 1.4)
    deltaph.JointLimits(position=2 * math.pi, **LIMITS)


def test_a_partition_in_millimetres_is_refused_with_the_metres():
    with pytest.raises(deltaph.InvalidInputError, match=r"box min y = -200 m .*did you mean millimetres \(-0\.2 m\)"):
        deltaph.Box(min=(-5, -200, -850), max=(5, 200, -780))
    with pytest.raises(deltaph.InvalidInputError, match="tool_offset .*millimetres"):
        deltaph.Cell([], tool_offset=(0, 0, -50))
    deltaph.Box(min=(-0.005, -0.2, -0.85), max=(0.005, 0.2, -0.78))


@pytest.mark.parametrize("dt", [1, 0.5, 4.0])
def test_a_stream_period_in_milliseconds_is_refused(robot, dt):
    with pytest.raises(deltaph.InvalidInputError, match=r"did you mean milliseconds \(dt = "):
        move(A, B).stream(robot, dt=dt)


def test_a_slow_but_plausible_stream_period_is_accepted(robot):
    assert len(move(A, B).stream(robot, dt=0.25)) >= 2


# --- C. errors that name what is at fault --------------------------------------------------------


def test_a_place_point_out_of_reach_is_named(robot):
    far = move(A, FAR)
    with pytest.raises(
        deltaph.UnreachableError, match=r"the place point is out of reach.*\(0\.9, 0, -0\.8\).*arm \d \(φ = [0-9.]+ rad\) cannot reach it"
    ):
        far.check_reachable(robot)
    with pytest.raises(deltaph.UnreachableError, match="the place point is out of reach"):
        deltaph.margins(far, robot, deltaph.JointLimits(position=1.5, **LIMITS))
    with pytest.raises(deltaph.UnreachableError, match="the place point is out of reach"):
        deltaph.plan_time_optimal(far.task, robot, deltaph.JointLimits(position=(-0.5, 1.5), **LIMITS))


def test_a_pick_point_out_of_reach_is_named(robot):
    with pytest.raises(deltaph.UnreachableError, match=r"the pick point is out of reach.*\(0\.9, 0, -0\.8\)"):
        move(FAR, A).check_reachable(robot)
    with pytest.raises(deltaph.UnreachableError, match="the pick point is out of reach"):
        deltaph.plan_time_optimal(move(FAR, A).task, robot, deltaph.JointLimits(position=1.5, **LIMITS))


def test_a_place_point_beyond_a_position_limit_is_named(robot):
    task = move(A, B).task
    theta = robot.inverse(B)
    lo = float(max(theta)) - 0.05  # the place point needs more than this on one joint
    with pytest.raises(deltaph.InvalidTaskError, match=r"the (pick|place) point .* needs joint \d at θ = .* outside its position limit"):
        deltaph.plan_time_optimal(task, robot, deltaph.JointLimits(position=(-0.5, lo), **LIMITS))


def test_a_collision_reports_the_height_below_the_top_and_the_config_keys(robot):
    # A thin wall whose top is 21 mm above the path's top leg (clearance_z + transition = -0.76):
    # the part (none here: the TCP) overlaps the 10 mm wall by at most 5 mm sideways, which is not
    # what a person measures.
    wall = deltaph.Box(min=(-0.005, -0.2, -0.85), max=(0.005, 0.2, -0.739))
    cell = deltaph.Cell([wall], margin=0.001)
    traj = move(A, B, clearance_z=-0.8 + 0.02)  # clearance_z = -0.78
    with pytest.raises(deltaph.CollisionError) as e:
        cell.check(traj)
    msg = str(e.value)
    assert "penetrates partition 1" in msg, msg
    # The path crosses the wall on its top leg, at clearance_z + transition = -0.76 m or below.
    below = -0.739 - traj.sample(np.array([traj.duration / 2]))[0][0, 2]
    assert below == pytest.approx(0.021, abs=1e-9)
    assert "the shortest way out of it is 0.005 m (5.0 mm)" in msg, msg
    assert f"passes {deltaph_sig(below)} m" in msg and "below the partition's top" in msg, msg
    assert "must rise 0.022 m (22.0 mm) there" in msg and "raise clearance_z in [task] by that or more" in msg, msg
    assert "(clearance_z = -0.738 m, the partition's top plus the margin" in msg and "max z in [cell]" in msg, msg
    assert "cell.task" not in msg


def deltaph_sig(x):
    """`x` to 4 significant digits, as the core's messages print lengths."""
    return f"{x:.4g}"


# --- D. usage fractions that say what they are ---------------------------------------------------


def test_usage_is_never_negative_and_says_what_it_is_a_fraction_of(robot):
    traj = move((-0.2, 0.0, -0.85), (0.2, 0.1, -0.8))
    lim = deltaph.JointLimits(position=(-0.5, 1.5), **LIMITS)
    ms = [m for m in deltaph.margins(traj, robot, lim) if m.quantity == "position"]
    assert len(ms) == 6
    for m in ms:
        assert m.used >= 0.0
        # The range holds 0: each side is the fraction of the way from 0 to that side's limit.
        expected = max(m.value / m.limit, 0.0)
        assert m.used == pytest.approx(expected, rel=1e-12), m.describe()
        assert "% used: the fraction of the way from 0 rad to the limit)" in m.describe(), m.describe()
        assert "-" not in m.describe().split("(")[-1].split("%")[0]
    # A range without 0 is measured from its middle, each side on its own half.
    mid = deltaph.JointLimits(position=(0.1, 1.5), **LIMITS)
    for m in deltaph.margins(traj, robot, mid):
        if m.quantity == "position":
            assert m.used >= 0.0
            assert m.used == pytest.approx(max((m.value - 0.8) / (m.limit - 0.8), 0.0), rel=1e-9, abs=1e-15)
            assert "from the middle of the range, 0.8 rad, to the limit" in m.describe(), m.describe()
