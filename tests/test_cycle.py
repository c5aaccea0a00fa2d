"""The production cycle: continuity at every join and dwell, picks per minute, streaming and
extending a stream, the cell check, the 25/305/25 mm benchmark."""

from pathlib import Path

import deltaph
import numpy as np
import pytest

A = (-0.10, 0.0, -0.80)
B = (0.10, 0.0, -0.80)
C = (0.0, 0.10, -0.79)
D = (0.05, -0.08, -0.80)


def two_picks(robot, **kw):
    args = {"clearance_z": -0.77, "dwell": 0.05}
    args.update(kw)
    return deltaph.plan_cycle(robot, moves=[(A, B), (C, D)], **args)


def test_segments_tile_the_time_base(robot):
    r = two_picks(robot)
    kinds = [s.kind for s in r.segments]
    # dwell pick, move, dwell place, return, dwell pick, move, dwell place, return (to the first pick)
    assert kinds == ["dwell", "move", "dwell", "move", "dwell", "move", "dwell", "move"]
    names = [s.name for s in r.segments]
    assert names[1] == "move 1" and names[3] == "return 1" and names[7] == "return 2"
    t = 0.0
    for s in r.segments:
        assert s.start == pytest.approx(t, abs=1e-12)
        t += s.duration
        if s.kind == "dwell":
            assert s.duration == pytest.approx(0.05) and s.task is None and s.p1 is None
        else:
            assert s.p1 == pytest.approx(0.5)
    assert t == pytest.approx(r.duration, abs=1e-12)
    # the returning cycle ends where it started, at rest
    p0, v0, _ = r.trajectory.at_time(0.0)
    p1, v1, a1 = r.trajectory.at_time(r.duration)
    np.testing.assert_allclose(p0, A, atol=1e-12)
    np.testing.assert_allclose(p1, A, atol=1e-9)
    assert np.linalg.norm(v1) == 0 and np.linalg.norm(a1) == 0
    assert r.trajectory.kind == "cycle"
    assert len(r.trajectory.phases) == r.trajectory.phase_index(r.duration) + 1


def test_moves_are_their_own_plans_shifted(robot):
    r = two_picks(robot)
    for s in r.segments:
        if s.kind != "move":
            continue
        alone = deltaph.plan(s.task, s.p1)
        assert alone.duration == pytest.approx(s.duration, rel=1e-14)
        ts = np.linspace(0.0, s.duration, 101)
        np.testing.assert_allclose(r.trajectory.sample(ts + s.start)[0], alone.sample(ts)[0], atol=1e-9)


def test_continuous_at_every_join_and_dwell(robot):
    """p, v, a continuous across every segment boundary and every phase boundary; dense finite
    differences of p and v match v and a everywhere."""
    r = two_picks(robot)
    traj = r.trajectory
    eps = 1e-7
    for ph in traj.phases[1:]:
        t = ph.start_time
        (pl, vl, al), (pr, vr, ar) = traj.at_time(t - eps), traj.at_time(t + eps)
        np.testing.assert_allclose(pr - pl, (vl + vr) * eps, atol=1e-10, err_msg=ph.name)
        np.testing.assert_allclose(vl, vr, atol=1e-4, err_msg=ph.name)
        np.testing.assert_allclose(al, ar, atol=1e-2, err_msg=ph.name)
    h = 2e-5
    ts = np.arange(0.0, traj.duration, h)
    p, v, a = traj.sample(ts)
    fd_v = (p[2:] - p[:-2]) / (2 * h)
    fd_a = (v[2:] - v[:-2]) / (2 * h)
    assert np.max(np.abs(fd_v - v[1:-1])) < 1e-4
    assert np.max(np.abs(fd_a - a[1:-1])) < 0.1
    # in every dwell the platform rests
    for s in r.segments:
        if s.kind == "dwell":
            tt = np.linspace(s.start, s.start + s.duration, 11)
            pp, vv, aa = traj.sample(tt)
            assert np.all(vv == 0) and np.all(aa == 0) and np.ptp(pp, axis=0).max() == 0


def test_picks_per_minute(robot):
    r = two_picks(robot)
    assert r.moves == 2
    assert r.picks_per_minute == pytest.approx(60.0 / (r.duration / 2), rel=1e-15)
    moves = sum(s.duration for s in r.segments if s.kind == "move")
    assert r.duration == pytest.approx(moves + 4 * 0.05, rel=1e-14)
    opened = two_picks(robot, returning=False)
    assert [s.kind for s in opened.segments][-1] == "dwell"
    assert opened.duration < r.duration
    np.testing.assert_allclose(opened.trajectory.at_time(opened.duration)[0], D, atol=1e-9)


def test_stream_equals_joint_trajectory(robot):
    traj = two_picks(robot).trajectory
    js = traj.joint_trajectory(robot, 1000.0)
    got = np.array([th for _, th, _, _ in traj.stream(robot, 0.001)])
    assert got.shape == js.theta.shape
    np.testing.assert_allclose(got, js.theta, atol=1e-12)


def test_extended_stream_has_no_repeated_or_missing_tick(robot):
    first = deltaph.plan(deltaph.PickPlace(pick=A, place=B, clearance_z=-0.77, transition=0.02, vertical_accel=15, horizontal_accel=30))
    back = deltaph.plan(deltaph.PickPlace(pick=B, place=C, clearance_z=-0.77, transition=0.02, vertical_accel=15, horizontal_accel=30))
    whole = deltaph.cycle_of([first, back], 0.05, lead_dwell=0.0)
    s = first.stream(robot, 0.001)
    rows = []
    for _ in range(int(first.duration * 500)):  # half-way through the first move
        rows.append(next(s))
    s.extend(back, dwell=0.05)
    assert s.duration == pytest.approx(whole.duration, rel=1e-14)
    rows.extend(s)
    t = np.array([r[0] for r in rows])
    np.testing.assert_allclose(np.diff(t), 0.001, rtol=1e-9)
    assert len(rows) == whole.tick_count(1000.0)
    js = whole.joint_trajectory(robot, 1000.0)
    np.testing.assert_allclose(np.array([r[1] for r in rows]), js.theta, atol=1e-12)


def test_extend_after_the_end_is_refused(robot):
    traj = deltaph.plan(deltaph.PickPlace(pick=A, place=B, clearance_z=-0.77, transition=0.02, vertical_accel=15, horizontal_accel=30))
    back = deltaph.plan(deltaph.PickPlace(pick=B, place=A, clearance_z=-0.77, transition=0.02, vertical_accel=15, horizontal_accel=30))
    s = traj.stream(robot, 0.001)
    n = len(s)
    for _ in s:
        pass
    with pytest.raises(deltaph.InvalidInputError, match="before it reaches the end"):
        s.extend(back)
    assert len(s) == n
    s.extend(back, dwell=0.01)  # the sent ticks lie in the dwell: fine
    assert len(s) > n
    with pytest.raises(deltaph.InvalidInputError, match="starts at"):
        s.extend(back)  # the stream now ends at A; back starts at B: a gap


def test_gap_and_bad_input(robot):
    t1 = deltaph.plan(deltaph.PickPlace(pick=A, place=B, clearance_z=-0.77, transition=0.02, vertical_accel=15, horizontal_accel=30))
    with pytest.raises(deltaph.InvalidInputError, match="starts at"):
        deltaph.cycle_of([t1, t1], 0.0)
    with pytest.raises(TypeError, match=r"moves\[1\]"):
        deltaph.cycle_of([t1, 3], 0.0)
    with pytest.raises(deltaph.InvalidInputError, match="dwell"):
        deltaph.cycle_of([t1], -1.0)
    with pytest.raises(deltaph.InvalidInputError, match="needs limits"):
        deltaph.plan_cycle(robot, moves=[(A, B)], clearance_z=-0.77, method="time-optimal")
    with pytest.raises(deltaph.InvalidInputError, match="clearance_z"):
        deltaph.plan_cycle(robot, moves=[(A, B)])


def test_a_move_that_fails_is_named(robot):
    """An error of one move of a cycle names it as the cycle's steps do ("move 2", "return 1"), with
    its points: when its planner refuses it (under limits) and when the whole cycle's reachability
    check does (the paper's laws at p1 = 0.5 check nothing per move)."""
    far = (0.9, 0.0, -0.8)
    lim = deltaph.JointLimits(position=1.5, velocity=8.0, acceleration=300.0)
    for moves, name in (([(A, B), (C, far)], "move 2"), ([(A, B), (far, D)], "return 1")):
        with pytest.raises(deltaph.UnreachableError) as info:
            deltaph.plan_cycle(robot, moves=moves, clearance_z=-0.77, limits=lim)
        assert str(info.value).startswith(f"{name} of the cycle, ") and "0.9000" in str(info.value), str(info.value)
        with pytest.raises(deltaph.UnreachableError, match=f"point of {name} is out of reach"):
            deltaph.plan_cycle(robot, moves=moves, clearance_z=-0.77)


def test_limits_optimise_each_move(robot):
    lim = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0)
    r = deltaph.plan_cycle(robot, moves=[(A, B)], clearance_z=-0.77, limits=lim, dwell=0.0)
    for m in r.trajectory.margins(robot, lim):
        assert m.ok, m.describe()
    slow = deltaph.plan_cycle(robot, moves=[(A, B)], clearance_z=-0.77, dwell=0.0)
    assert all(s.p1 != 0.5 for s in r.segments if s.kind == "move")
    assert r.duration != slow.duration


def test_a_fixed_p1_times_every_move(robot):
    r = two_picks(robot, p1=0.3, p2=0.7)
    moves = [s for s in r.segments if s.kind == "move"]
    assert len(moves) == 4
    for s in moves:
        alone = deltaph.plan(s.task, 0.3, 0.7)
        assert s.p1 == 0.3 and alone.duration == pytest.approx(s.duration, rel=1e-14)
    assert two_picks(robot, p1=0.3).duration != r.duration
    lim = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0)
    for kw, match in [
        ({"p1": 0.3, "limits": lim}, "p1 or limits"),
        ({"p1": 0.3, "limits": lim, "method": "time-optimal"}, "method"),
        ({"p2": 0.3}, "p2 needs p1"),
        ({"p1": -1.0}, "p1 must be a number in"),
        ({"p1": float("nan")}, "p1 must be a number in"),
        ({"p1": 0.3, "p2": 2e6}, "p2 must be a number in"),
    ]:
        with pytest.raises(deltaph.InvalidInputError, match=match):
            two_picks(robot, **kw)
    with pytest.raises(TypeError, match="p1"):
        two_picks(robot, p1="0.3")


def test_a_config_cycle_keeps_its_fixed_p1(tmp_path):
    """`deltaph cycle` and `deltaph check` on a config with a fixed [optimize] p1 plan every move
    of its [cycle] at that p1, as `deltaph plan` plans its [task]."""
    text = (Path(__file__).parents[1] / "examples" / "cycle_two_picks.toml").read_text()
    path = tmp_path / "cell.toml"
    path.write_text(text.replace('p1 = "auto"', "p1 = 0.45"))
    r = deltaph.load_config(path).plan_cycle()
    assert {s.p1 for s in r.segments if s.kind == "move"} == {0.45}
    # A time-optimal [cycle] plans under [limits] whatever p1 is (it needed p1 = "auto").
    path.write_text(text.replace('p1 = "auto"', "p1 = 0.45").replace('method = "paper"', 'method = "time-optimal"'))
    cfg = deltaph.load_config(path)
    r = cfg.plan_cycle()
    assert r.trajectory.kind == "cycle" and max(m.used for m in cfg.margins(r.trajectory)) <= 1 + 1e-6


def test_cell_sets_the_clearance_and_checks_the_cycle(robot):
    wall = deltaph.Box(min=(-0.01, -0.2, -0.85), max=(0.01, 0.2, -0.78))
    cell = deltaph.Cell([wall], part=deltaph.Box(min=(-0.01, -0.01, -0.02), max=(0.01, 0.01, 0.0)), margin=0.002)
    r = deltaph.plan_cycle(robot, moves=[(A, B)], cell=cell, dwell=0.02)
    for s in r.segments:
        if s.kind == "move":
            assert s.task.clearance_z == pytest.approx(-0.78 + 0.002 + 0.02)
    assert cell.clearance(r.trajectory).is_clear


def test_standard_cycle(robot):
    r = deltaph.standard_cycle(robot)
    assert r.moves == 1 and len([s for s in r.segments if s.kind == "move"]) == 2
    move = r.segments[0]
    assert move.task.horizontal_distance == pytest.approx(0.305)
    p, _, _ = r.trajectory.sample(np.linspace(0, r.duration, 2001))
    assert p[:, 2].max() == pytest.approx(-0.8 + 0.025, abs=1e-9)
    assert r.picks_per_minute == pytest.approx(60.0 / r.duration)
    assert 30 < r.picks_per_minute < 1000


def test_a_cycle_plans_its_moves_on_the_grid_it_is_given():
    """``plan_cycle(nodes=...)`` plans every move as ``plan_time_optimal(nodes=...)`` does (and not
    as the default grid does); ``nodes`` with the paper planner is refused."""
    robot = deltaph.DeltaRobot.paper()
    lim = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0, jerk=8000.0)
    moves = [((-0.1, 0.0, -0.8), (0.1, 0.05, -0.8))]
    coarse = deltaph.plan_cycle(robot, moves, limits=lim, method="time-optimal", clearance_z=-0.75, nodes=60)
    fine = deltaph.plan_cycle(robot, moves, limits=lim, method="time-optimal", clearance_z=-0.75)
    task = deltaph.PickPlace(
        pick=moves[0][0], place=moves[0][1], clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0
    )
    first = [s for s in coarse.segments if s.kind == "move"][0]
    assert first.duration == pytest.approx(deltaph.plan_time_optimal(task, robot, lim, nodes=60).duration, rel=1e-12)
    assert abs(coarse.duration / fine.duration - 1.0) > 1e-6
    with pytest.raises(deltaph.InvalidInputError, match="nodes is the time-optimal planner's grid"):
        deltaph.plan_cycle(robot, moves, limits=lim, clearance_z=-0.75, nodes=60)
