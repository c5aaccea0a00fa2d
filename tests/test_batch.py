"""Batch planning: plan_batch equals the one-task API for every task, cycle-time maps,
design sweeps, Dask equals local, the heatmap renders, the CLI writes a map."""

from __future__ import annotations

import pickle

import deltaph
import deltaph.paper
import numpy as np
import pytest
from deltaph import _core
from deltaph.study import CycleTimeMap, cycle_time_map, design_sweep

LIMITS = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0)
ROBOT = deltaph.DeltaRobot.paper()
WIDE = deltaph.JointLimits(position=1.2, velocity=8.0, acceleration=150.0)  # some map moves within, some not
ERRORS = {
    deltaph.InvalidTaskError: "invalid_task",
    deltaph.UnreachableError: "unreachable",
    deltaph.SingularityError: "singular",
    deltaph.InvalidInputError: "invalid_input",
}


def _mix(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A random mix of moves: most inside the workspace, some out of reach, some above the
    clearance line (invalid), with vertical accelerations from gentle to limit-breaking."""
    rng = np.random.default_rng(seed)
    picks = np.column_stack([rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, 0.2, n), rng.uniform(-0.85, -0.76, n)])
    places = np.column_stack([rng.uniform(-0.2, 0.2, n), rng.uniform(-0.2, 0.2, n), rng.uniform(-0.85, -0.76, n)])
    far = rng.random(n) < 0.15
    places[far, :2] = rng.uniform(-0.7, 0.7, (int(far.sum()), 2))
    high = rng.random(n) < 0.1
    picks[high, 2] = -0.70
    accel = rng.uniform(3.0, 60.0, n)
    return picks, places, accel


def _task(a: np.ndarray, g: np.ndarray, va: float) -> deltaph.PickPlace:
    return deltaph.PickPlace(
        pick=tuple(a), place=tuple(g), clearance_z=-0.75, transition=0.02, vertical_accel=float(va), horizontal_accel=30.0
    )


def _reason(e: Exception) -> str:
    for cls, name in ERRORS.items():
        if type(e) is cls:
            return name
    raise AssertionError(f"unexpected {type(e).__name__}: {e}")


def test_paper_batch_equals_one_task_for_every_task():
    picks, places, accel = _mix(120, 1)
    p1 = np.linspace(0.1, 1.5, len(picks))
    res = _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel, 30.0, p1=p1, limits=LIMITS)
    names = res.reason_names
    kinds = set()
    for i in range(len(picks)):
        try:
            traj = deltaph.plan(_task(picks[i], places[i], accel[i]), float(p1[i]), robot=ROBOT)
            m = traj.peak_usage(ROBOT, LIMITS)
            want = ("ok", traj.duration) if m.ok else ("limit_exceeded", np.nan)
            assert res.used[i] == m.used
            assert res.quantity_names[res.quantity[i]] == m.quantity and res.joint[i] == m.joint
        except deltaph.DeltaphError as e:
            want = (_reason(e), np.nan)
            assert str(e) == res.reason[i]
        kinds.add(want[0])
        assert names[res.reason_code[i]] == want[0], (i, res.reason[i])
        assert res.feasible[i] == (want[0] == "ok")
        np.testing.assert_equal(res.duration[i], want[1])
        assert res.p1[i] == p1[i]
        assert (res.reason[i] == "") == bool(res.feasible[i])
    np.testing.assert_allclose(res.picks_per_minute[res.feasible], 30.0 / res.duration[res.feasible], rtol=1e-14)
    # The mix really is a mix.
    assert {"ok", "limit_exceeded", "unreachable", "invalid_task"} <= kinds, kinds


def test_plan_only_batch_skips_the_robot():
    picks, places, accel = _mix(50, 2)
    res = _core.plan_batch(None, picks, places, -0.75, 0.02, accel, 30.0)
    for i in range(len(picks)):
        try:
            d = deltaph.plan(_task(picks[i], places[i], accel[i]), 0.5).duration
        except deltaph.DeltaphError as e:
            assert not res.feasible[i] and res.reason[i] == str(e)
            continue
        assert res.feasible[i] and res.duration[i] == d
    assert np.isnan(res.used).all() and (res.quantity == -1).all()


@pytest.mark.slow
def test_optimize_batch_equals_optimize_p1_bracket():
    picks, places, accel = _mix(14, 3)
    res = _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel, 30.0, method="optimize", limits=LIMITS, bounds=(0.05, 2.0))
    kinds = set()
    for i in range(len(picks)):
        try:
            opt = deltaph.optimize_p1(_task(picks[i], places[i], accel[i]), ROBOT, LIMITS, method="bracket")
        except deltaph.InfeasibleError:
            kinds.add("infeasible")
            assert not res.feasible[i] and res.reason_names[res.reason_code[i]] == "limit_exceeded" and np.isnan(res.p1[i])
            continue
        except deltaph.DeltaphError as e:
            kinds.add(_reason(e))
            assert not res.feasible[i] and res.reason_names[res.reason_code[i]] == _reason(e)
            continue
        kinds.add(opt.limited_by)
        assert res.feasible[i], res.reason[i]
        assert abs(res.p1[i] - opt.p1) <= 1e-5, (i, res.p1[i], opt.p1)
        assert abs(res.duration[i] - opt.duration) <= 1e-9 * opt.duration + 1e-7
        assert res.used[i] <= 1.0
    assert "joint limit" in kinds and len(kinds) >= 3, kinds


def test_time_optimal_batch_equals_the_single_planner_and_bad_batches_raise():
    picks, places, accel = _mix(5, 4)
    limits = deltaph.JointLimits(1.0, 8.0, 150.0)
    with pytest.raises(deltaph.InvalidInputError, match="limits"):
        _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel, 30.0, method="time-optimal")
    res = _core.plan_batch(ROBOT, picks[:3], places[:3], -0.75, 0.02, 15.0, 30.0, method="time-optimal", limits=limits)
    for i in range(3):
        try:
            task = deltaph.PickPlace(
                pick=picks[i], place=places[i], clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0
            )
            one = deltaph.plan_time_optimal(task, ROBOT, limits)
        except deltaph.DeltaphError:
            assert not res.feasible[i]
            continue
        assert res.feasible[i] and abs(res.duration[i] - one.duration) <= 1e-12 * one.duration
        assert np.isnan(res.p1[i]) and res.used[i] <= 1.0 + 1e-9
    with pytest.raises(deltaph.InvalidInputError, match="places"):
        _core.plan_batch(ROBOT, picks, places[:3], -0.75, 0.02, 15.0, 30.0)
    with pytest.raises(deltaph.InvalidInputError, match="vertical_accel"):
        _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel[:2], 30.0)
    with pytest.raises(deltaph.InvalidInputError, match="method"):
        _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, 15.0, 30.0, method="fast")
    with pytest.raises(deltaph.InvalidInputError, match="robot and limits"):
        _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, 15.0, 30.0, method="optimize")


def test_threads_give_the_same_results():
    picks, places, accel = _mix(40, 5)
    a = _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel, 30.0, limits=LIMITS, threads=1)
    b = _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, accel, 30.0, limits=LIMITS, threads=2)
    np.testing.assert_array_equal(a.duration, b.duration)
    assert a.reason == b.reason


def test_core_classes_pickle():
    dyn = deltaph.DeltaDynamics(0.02, 0.3, 0.15, 0.05, 0.1, 0.2, payload=0.5)
    lim = deltaph.JointLimits(position=(-0.5, 1.0), velocity=4.0, acceleration=[70.0, 60.0, (-50.0, 80.0)], torque=12.0)
    robot = deltaph.DeltaRobot(0.15, 0.05, 0.3, 0.8, arm_angles=(0.1, 2.2, 4.3))
    for obj in (dyn, lim, robot):
        back = pickle.loads(pickle.dumps(obj))
        assert repr(back) == repr(obj)
    assert pickle.loads(pickle.dumps(lim)) == lim


def _grid(z: float, n: int, half: float) -> np.ndarray:
    xs = np.linspace(-half, half, n)
    x, y = np.meshgrid(xs, xs, indexing="ij")
    return np.column_stack([x.ravel(), y.ravel(), np.full(x.size, z)])


def test_cycle_time_map_is_every_pick_against_every_place():
    picks, places = _grid(-0.80, 4, 0.5), _grid(-0.78, 3, 0.15)
    res = cycle_time_map(ROBOT, WIDE, picks, places, clearance_z=-0.75, transition=0.02)
    assert isinstance(res, CycleTimeMap) and res.duration.shape == (16, 9)
    for i in (0, 5, 15):
        for j in (0, 4, 8):
            try:
                t = deltaph.plan(_task(picks[i], places[j], 15.0), 0.5, robot=ROBOT)
                ok = t.peak_usage(ROBOT, WIDE).ok
            except deltaph.DeltaphError:
                ok = False
            assert res.feasible[i, j] == ok
            if ok:
                assert res.duration[i, j] == t.duration
            else:
                assert np.isnan(res.duration[i, j]) and res.reason[i, j]
    assert 0 < res.feasible_fraction < 1


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
@pytest.mark.slow
def test_dask_equals_local():
    distributed = pytest.importorskip("dask.distributed")
    picks, places = _grid(-0.80, 5, 0.3), _grid(-0.78, 4, 0.2)
    local = cycle_time_map(ROBOT, LIMITS, picks, places, method="paper")
    with (
        distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None) as cluster,
        distributed.Client(cluster) as client,
    ):
        remote = cycle_time_map(ROBOT, LIMITS, picks, places, method="paper", client=client, partition_size=37)
        # The same robot and limits scattered again by later calls (regression: shared keys were lost).
        for size in (37, 150, 1000):
            again = cycle_time_map(ROBOT, LIMITS, picks, places, method="paper", client=client, partition_size=size)
            np.testing.assert_array_equal(again.duration, local.duration)
        opt_local = cycle_time_map(ROBOT, LIMITS, picks[:3], places[:2], method="optimize")
        opt_remote = cycle_time_map(ROBOT, LIMITS, picks[:3], places[:2], method="optimize", client=client, partition_size=4)
    for a, b in ((local, remote), (opt_local, opt_remote)):
        for f in ("duration", "picks_per_minute", "p1", "used", "feasible", "reason_code"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f))
        assert (a.reason == b.reason).all()


def test_map_heatmap_renders(tmp_path):
    pytest.importorskip("matplotlib")
    from deltaph.plots import plot_cycle_time_map

    res = cycle_time_map(ROBOT, None, _grid(-0.80, 6, 0.6), _grid(-0.78, 3, 0.1))
    out = plot_cycle_time_map(res, ROBOT, tmp_path / "map.png")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000


def test_map_saves_npz_and_csv(tmp_path):
    res = cycle_time_map(ROBOT, LIMITS, _grid(-0.80, 2, 0.5), _grid(-0.78, 2, 0.1))
    z = np.load(res.save(tmp_path / "m.npz"))
    np.testing.assert_array_equal(z["duration"], res.duration)
    lines = res.save(tmp_path / "m.csv").read_text().splitlines()
    assert len(lines) == 1 + 4 * 4 and lines[0].startswith("pick_x")


def test_design_sweep_finds_the_best_robot():
    picks, places, _ = _mix(30, 6)
    ok = (picks[:, 2] < -0.75) & (np.abs(places[:, :2]) < 0.25).all(axis=1)
    picks, places = picks[ok], places[ok]
    sw = design_sweep(LIMITS, picks, places, base_radius=0.15, platform_radius=0.051, upper_arm=[0.25, 0.325, 0.4], lower_arm=0.8)
    assert len(sw.rows) == 3
    for row in sw.rows:
        res = _core.plan_batch(row.robot, picks, places, -0.75, 0.02, 15.0, 30.0, limits=LIMITS)
        assert row.feasible_fraction == res.feasible.mean()
        unreachable = np.isin(np.array(res.reason_names)[res.reason_code], ["unreachable", "singular", "invalid_task"])
        assert row.reachable_fraction == 1.0 - unreachable.mean() >= row.feasible_fraction
    best = sw.best
    full = [r for r in sw.rows if r.feasible_fraction == 1.0]
    assert (best is None) == (not full)
    if best is not None:
        assert best.picks_per_minute == max(r.picks_per_minute for r in full)
    assert "picks/min" in sw.to_text()


def test_cli_map(tmp_path, cli):
    cfg = deltaph.paper.path("case1")
    grids = ["--picks=-0.3:-0.1:3,-0.1:0.1:2,-0.78", "--places=0.1:0.3:2,0,-0.775"]  # "=": the values start with "-"
    r = cli("map", cfg, *grids, "--out", tmp_path / "m.npz", "--plot", tmp_path / "m.png")
    assert r.returncode == 0, r.stderr
    assert "moves (optimize)" in r.stdout  # case1 optimises p1 ([optimize] p1 = "auto"): so does its map
    z = np.load(tmp_path / "m.npz")
    assert z["duration"].shape == (6, 2) and (tmp_path / "m.png").exists()
    # [optimize] method = "time-optimal" with nodes: the map's moves are plan_time_optimal's on that grid.
    text = cfg.read_text().replace('method = "bracket"', 'method = "time-optimal"\nnodes = 60', 1)
    assert "nodes = 60" in text, "case1.toml's [optimize] changed"
    (tmp_path / "to.toml").write_text(text)
    r = cli("map", tmp_path / "to.toml", "--picks=-0.14,0,-0.78", "--places=0.14,0,-0.775", "--out", tmp_path / "t.npz")
    assert r.returncode == 0 and "moves (time-optimal)" in r.stdout, r.stderr
    one = deltaph.load_config(tmp_path / "to.toml")
    task = deltaph.PickPlace(**{**one.task.to_dict(), "pick": (-0.14, 0.0, -0.78), "place": (0.14, 0.0, -0.775)})
    assert np.load(tmp_path / "t.npz")["duration"][0, 0] == deltaph.plan_time_optimal(task, one.robot, one.limits, nodes=60).duration


def test_cell_gives_each_move_its_clearance():
    wall = deltaph.Box(min=(-0.02, -0.3, -0.9), max=(0.02, 0.3, -0.77))  # a partition between picks and places
    cell = deltaph.Cell([wall], margin=0.005)
    picks, places = _grid(-0.80, 2, 0.05) - [0.15, 0, 0], _grid(-0.79, 2, 0.05) + [0.15, 0, 0]
    res = cycle_time_map(ROBOT, None, picks, places, cell=cell, transition=0.02)
    for i in range(len(picks)):
        for j in range(len(places)):
            cz = cell.clearance_line(tuple(picks[i]), tuple(places[j])).clearance_z
            t = deltaph.plan(
                deltaph.PickPlace(
                    pick=tuple(picks[i]),
                    place=tuple(places[j]),
                    clearance_z=cz,
                    transition=0.02,
                    vertical_accel=15.0,
                    horizontal_accel=30.0,
                ),
                0.5,
                robot=ROBOT,
            )
            assert res.duration[i, j] == t.duration


def _autonox_moves(n, seed):
    """The Autonox cell and ``n`` random moves left to right at its task's height."""
    cfg = deltaph.paper.cell("autonox_rl5")
    t = cfg.task
    rng = np.random.default_rng(seed)
    picks = np.column_stack([rng.uniform(-0.3, -0.1, n), rng.uniform(-0.1, 0.1, n), np.full(n, t.pick[2])])
    places = np.column_stack([rng.uniform(0.1, 0.3, n), rng.uniform(-0.1, 0.1, n), np.full(n, t.place[2])])
    return cfg, t, picks, places


def test_optimize_batch_with_torque_limits_equals_optimize_p1():
    n = 5
    cfg, t, picks, places = _autonox_moves(n, 7)
    payload = np.array([0.5, 3.0, 6.0, 12.0, 25.0])
    for i in range(n):
        dyn = cfg.dynamics.with_payload(float(payload[i]))
        res = _core.plan_batch(
            cfg.robot, picks[i : i + 1], places[i : i + 1], t.clearance_z, t.transition, t.vertical_accel, t.horizontal_accel,
            method="optimize", limits=cfg.limits, dynamics=dyn,
        )  # fmt: skip
        task = deltaph.PickPlace(**{**t.to_dict(), "pick": tuple(picks[i]), "place": tuple(places[i])})
        try:
            opt = deltaph.optimize_p1(task, cfg.robot, cfg.limits, method="bracket", dynamics=dyn)
        except deltaph.InfeasibleError:
            assert not res.feasible[0] and res.reason_names[res.reason_code[0]] == "limit_exceeded"
            continue
        assert res.feasible[0] and abs(res.p1[0] - opt.p1) <= 1e-5, (i, res.p1[0], opt.p1)
    with pytest.raises(deltaph.InvalidInputError, match="dynamics"):
        _core.plan_batch(cfg.robot, picks, places, t.clearance_z, t.transition, 40.0, 60.0, method="optimize", limits=cfg.limits)


def test_time_optimal_batch_with_torque_limits_equals_the_single_planner():
    n = 4
    cfg, t, picks, places = _autonox_moves(n, 11)
    lim = cfg.limits.replace(torque=200.0)
    res = _core.plan_batch(
        cfg.robot, picks, places, t.clearance_z, t.transition, t.vertical_accel, t.horizontal_accel,
        method="time-optimal", limits=lim, dynamics=cfg.dynamics,
    )  # fmt: skip
    for i in range(n):
        task = deltaph.PickPlace(**{**t.to_dict(), "pick": tuple(picks[i]), "place": tuple(places[i])})
        one = deltaph.plan_time_optimal(task, cfg.robot, lim, dynamics=cfg.dynamics)
        assert res.feasible[i] and abs(res.duration[i] - one.duration) <= 1e-12 * one.duration
        assert one.binding.quantity == "torque" and res.used[i] <= 1.0 + 1e-9
    with pytest.raises(deltaph.InvalidInputError, match="dynamics"):
        _core.plan_batch(cfg.robot, picks, places, t.clearance_z, t.transition, 40.0, 60.0, method="time-optimal", limits=lim)


def test_the_time_optimal_grid_reaches_every_batch_and_map_and_is_checked():
    """``nodes`` is each task's ``plan_time_optimal(nodes=...)``: the batch, the map and the design
    sweep give exactly that call's durations, which differ from the default grid's (so the option
    is not dropped on the way); a bad grid, or one given to another planner, is refused."""
    lim = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0, jerk=8000.0)
    picks = np.array([[-0.12, 0.0, -0.80], [-0.05, 0.06, -0.80], [0.03, -0.07, -0.79]])
    places = np.array([[0.12, 0.02, -0.79], [0.10, -0.05, -0.80], [-0.10, 0.08, -0.80]])

    def one(a: np.ndarray, g: np.ndarray, nodes: int | None) -> float:
        task = deltaph.PickPlace(pick=a, place=g, clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)
        return deltaph.plan_time_optimal(task, ROBOT, lim, nodes=nodes).duration

    for nodes in (40, 100):
        res = _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, 15.0, 30.0, method="time-optimal", limits=lim, nodes=nodes)
        for i in range(3):
            coarse, fine = one(picks[i], places[i], nodes), one(picks[i], places[i], None)
            assert res.feasible[i] and res.duration[i] == coarse, (nodes, i)
            assert abs(coarse / fine - 1.0) > 1e-6, (nodes, i, coarse, fine)
        grid = cycle_time_map(ROBOT, lim, picks[:2], places[:2], method="time-optimal", nodes=nodes)
        for i in range(2):
            for j in range(2):
                assert grid.duration[i, j] == one(picks[i], places[j], nodes)
    sweep = design_sweep(
        lim, picks, places, base_radius=0.2, platform_radius=0.045, upper_arm=0.35, lower_arm=0.8, method="time-optimal", nodes=60
    )
    robot = sweep.rows[0].robot
    direct = _core.plan_batch(robot, picks, places, -0.75, 0.02, 15.0, 30.0, method="time-optimal", limits=lim, nodes=60)
    assert sweep.rows[0].mean_duration == pytest.approx(float(np.mean(np.asarray(direct.duration)[direct.feasible])), rel=1e-12)
    for bad, match in ((3, r"nodes must be an integer in \[8, 100000\], got 3"), (True, "nodes"), (2.5, "nodes"), (10**6, "nodes")):
        with pytest.raises((deltaph.InvalidInputError, TypeError), match=match):
            _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, 15.0, 30.0, method="time-optimal", limits=lim, nodes=bad)
    with pytest.raises(deltaph.InvalidInputError, match="nodes is the time-optimal planner's grid"):
        _core.plan_batch(ROBOT, picks, places, -0.75, 0.02, 15.0, 30.0, method="paper", nodes=100)
    with pytest.raises(deltaph.InvalidInputError, match="nodes is the time-optimal planner's grid"):
        cycle_time_map(ROBOT, lim, picks, places, method="optimize", nodes=100)
