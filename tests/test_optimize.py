"""Cycle-time optimisation of p1 under joint limits (Section 3.3, eq. 43-47, 49-50)."""

import math

import deltaph
import numpy as np
import pytest
from deltaph import paper


@pytest.fixture
def cells():
    """The paper cells by name as (robot, task, limits); "case1" is eq. (2)'s mounting (infeasible)."""
    out = {name: (c.robot, c.task, c.limits) for name, c in paper.cells().items()}
    out["case1"] = out["case1_eq2_mounting"]
    return out


def test_duration_falls_monotonically_with_p1(case1, case2):
    """dT_all/dp1 = −8/15 · l_PH/((7 + 8p1)/15)² / V_B < 0 (eq. 44/47): check the sign and the value."""
    ps = np.linspace(0.0, 3.0, 301)
    for task in (case1, case2):
        T = np.array([deltaph.plan(task, p).duration for p in ps])
        assert np.all(np.diff(T) < 0)
        tr = deltaph.plan(task, 0.8)
        vb = tr.speeds.v_b
        lph = tr.phases[1].length
        analytic = -8 / 15 * lph / ((7 + 8 * 0.8) / 15) ** 2 / vb  # p1 term only (p2 fixed)
        h = 1e-6
        fd = (deltaph.plan(task, 0.8 + h, 0.8).duration - deltaph.plan(task, 0.8 - h, 0.8).duration) / (2 * h)
        assert fd == pytest.approx(analytic, rel=1e-6)


def test_both_methods_agree_on_case2(cells):
    robot, task, limits = cells["case2"]
    br = deltaph.optimize_p1(task, robot, limits, method="bracket")
    ip = deltaph.optimize_p1(task, robot, limits, method="interior-point")
    assert abs(br.p1 - ip.p1) < 1e-3
    assert br.limited_by == "joint limit"
    assert br.binding.quantity == "acceleration" and br.binding.used == pytest.approx(1.0, abs=1e-5)
    assert br.duration == pytest.approx(deltaph.plan(task, br.p1).duration)
    # The optimum is the largest feasible p1: a hair above it breaks a limit.
    above = deltaph.margins(deltaph.plan(task, br.p1 + 1e-4), robot, limits)
    assert above[0].used > 1.0
    assert all(m.used <= 1.0 + 1e-9 for m in br.margins)


def test_both_methods_agree_on_a_feasible_case1_mounting(cells):
    _, task, limits = cells["case1"]
    robot = deltaph.DeltaRobot(0.15, 0.051, 0.325, 0.8, (math.pi / 2, math.pi / 2 + 2 * math.pi / 3, math.pi / 2 + 4 * math.pi / 3))
    br = deltaph.optimize_p1(task, robot, limits, method="bracket")
    ip = deltaph.optimize_p1(task, robot, limits, method="interior-point")
    assert abs(br.p1 - ip.p1) < 1e-3
    assert br.binding.phase in ("2 B-C", "5 E-F")


@pytest.mark.slow
def test_paper_case1_is_infeasible_and_says_why(cells):
    robot, task, limits = cells["case1"]
    for method in ("bracket", "interior-point"):
        with pytest.raises(deltaph.InfeasibleError) as info:
            deltaph.optimize_p1(task, robot, limits, method=method)
        e = info.value
        msg = str(e)
        assert "joint 1 velocity" in msg and "4.13" in msg and ("phase 3 C-D" in msg or "phase 4 D-E" in msg)
        assert e.parameter == "horizontal_accel" and e.suggested is not None and e.suggested < 30.0
        assert f"{e.suggested:g}" in msg
    # The suggested value does make it feasible, and a little more does not.
    fixed = deltaph.PickPlace(**(task.to_dict() | {"horizontal_accel": e.suggested}))
    res = deltaph.optimize_p1(fixed, robot, limits, method="bracket")
    assert res.binding.used <= 1.0 + 1e-9
    worse = deltaph.PickPlace(**(task.to_dict() | {"horizontal_accel": e.suggested * 1.05}))
    with pytest.raises(deltaph.InfeasibleError):
        deltaph.optimize_p1(worse, robot, limits, method="bracket")


def test_position_limit_infeasibility_names_the_geometry(case2, robot):
    limits = deltaph.JointLimits(position=0.2, velocity=30.0, acceleration=5000.0)
    with pytest.raises(deltaph.InfeasibleError, match="position.*pick, place or clearance_z") as info:
        deltaph.optimize_p1(case2, robot, limits, method="bracket")
    assert info.value.suggested is None and info.value.margin.quantity == "position"


def test_upper_bound_binds_when_limits_are_loose(case2, robot):
    limits = deltaph.JointLimits(position=1.5, velocity=100.0, acceleration=1e5)
    res = deltaph.optimize_p1(case2, robot, limits, bounds=(0.1, 1.3), method="bracket")
    assert res.p1 == 1.3 and res.limited_by == "bound"
    ip = deltaph.optimize_p1(case2, robot, limits, bounds=(0.1, 1.3), method="interior-point")
    assert ip.p1 == pytest.approx(1.3, abs=1e-3)


def test_joint_limits_forms():
    a = deltaph.JointLimits(position=0.6, velocity=(-4.0, 5.0), acceleration=[70.0, 60.0, (-50.0, 80.0)])
    assert a.position == ((-0.6, 0.6),) * 3
    assert a.velocity == ((-4.0, 5.0),) * 3
    assert a.acceleration == ((-70.0, 70.0), (-60.0, 60.0), (-50.0, 80.0))
    lo, hi = a.bounds()
    assert lo.shape == (3, 3) and hi[2, 2] == 80.0
    for bad in (
        dict(velocity=0.0),
        dict(velocity=(1.0, 2.0)),
        dict(position=(0.5, 0.1)),
        dict(position=[1, 2, 3, 4]),
    ):
        args = dict(position=0.6, velocity=4.0, acceleration=70.0) | bad
        with pytest.raises(deltaph.InvalidInputError):
            deltaph.JointLimits(**args)
    # A string where a limit goes is a wrong type, as the docstring says.
    with pytest.raises(TypeError, match="acceleration"):
        deltaph.JointLimits(position=0.6, velocity=4.0, acceleration="x")


def test_margins_are_used_fractions(case2, robot):
    tr = deltaph.plan(case2, 0.5)
    limits = deltaph.JointLimits(position=(-0.2, 0.6), velocity=3.0, acceleration=70.0)
    ms = deltaph.margins(tr, robot, limits)
    assert len(ms) == 18 and ms == sorted(ms, key=lambda m: -m.used)
    ex = tr.joint_extremes(robot)
    vel = next(m for m in ms if m.joint == 2 and m.quantity == "velocity" and m.side == "max")
    assert vel.used == pytest.approx(ex.max[1, 1] / 3.0)
    pos = next(m for m in ms if m.joint == 1 and m.quantity == "position" and m.side == "max")
    # The range holds zero: the fraction of the upper side from zero.
    assert pos.used == pytest.approx(max(ex.max[0, 0], 0.0) / 0.6)


def test_bad_arguments(case2, robot):
    limits = deltaph.JointLimits(0.4, 3.0, 70.0)
    with pytest.raises(deltaph.InvalidInputError, match="method"):
        deltaph.optimize_p1(case2, robot, limits, method="newton")
    with pytest.raises(deltaph.InvalidInputError, match="bounds"):
        deltaph.optimize_p1(case2, robot, limits, bounds=(-0.5, 1.0))


def test_sweep_reproduces_the_table_layout(case1, robot):
    limits = deltaph.JointLimits(0.6, 4.0, 70.0)
    res = deltaph.sweep_p1(case1, robot, [0.5, 0.9], limits)
    assert len(res.rows) == 2
    assert res.rows[0].duration > res.rows[1].duration  # T_all falls with p1 (Table I)
    assert res.rows[0].joint_travel < res.rows[1].joint_travel  # and F_joint grows (Table I)
    assert not res.rows[0].feasible and any(m.quantity == "velocity" for m in res.rows[0].violations)
    assert res.as_array().shape == (2, 9)
    assert "BREAKS" in res.to_text()


def test_batch_usage_grid_matches_single_plans(case2, robot):
    from deltaph._core import peak_usage_grid

    limits = deltaph.JointLimits(0.4, 3.0, 70.0)
    ps = np.linspace(0.0, 2.0, 41)
    grid = peak_usage_grid(case2, robot, ps, limits, 1000.0)
    single = [deltaph.plan(case2, p).peak_usage(robot, limits, 1000.0).used for p in ps]
    assert np.array_equal(grid, single)
    worst = max(deltaph.margins(deltaph.plan(case2, 0.7), robot, limits), key=lambda m: m.used)
    assert grid[14] == pytest.approx(worst.used, rel=1e-12)
    with pytest.raises(deltaph.InvalidTaskError, match="p1"):
        peak_usage_grid(case2, robot, [0.5, -1.0], limits)
    with pytest.raises(TypeError):
        peak_usage_grid(case2, robot, [0.5], (0.4, 3.0, 70.0))


def test_interior_point_options_reach_scipy(cells):
    robot, task, limits = cells["case2"]
    tuned = deltaph.optimize_p1(task, robot, limits, method="interior-point")
    short = deltaph.optimize_p1(task, robot, limits, options=deltaph.OptimizeOptions(solver_options={"maxiter": 2}))
    assert short.details["nit"] <= 2 < tuned.details["nit"]
    as_dict = deltaph.optimize_p1(task, robot, limits, method="interior-point", options={"maxiter": 2})  # the older spelling
    assert as_dict.details["nit"] == short.details["nit"]


def test_options_are_the_arguments(cells):
    """``options=OptimizeOptions(...)`` gives what the same arguments one by one give."""
    robot, task, limits = cells["case2"]
    one_by_one = deltaph.optimize_p1(task, robot, limits, bounds=(0.1, 1.5), method="bracket", rate_hz=500.0)
    options = deltaph.OptimizeOptions(bounds=(0.1, 1.5), method="bracket", rate_hz=500.0)
    res = deltaph.optimize_p1(task, robot, limits, options=options)
    assert res.p1 == one_by_one.p1 and res.method == "bracket"


def test_options_refuse_what_optimize_p1_refuses(cells):
    """Options valid for the TOML but not for ``optimize_p1`` are refused with a typed error
    naming the value; so are options given twice, and options of the wrong type."""
    robot, task, limits = cells["case2"]
    with pytest.raises(deltaph.InvalidInputError, match="'time-optimal'"):
        deltaph.optimize_p1(task, robot, limits, options=deltaph.OptimizeOptions(method="time-optimal"))
    with pytest.raises(deltaph.InvalidInputError, match="'time-optimal'"):
        deltaph.optimize_p1(task, robot, limits, method="time-optimal")
    with pytest.raises(deltaph.InvalidInputError, match="bounds, method"):
        deltaph.optimize_p1(task, robot, limits, bounds=(0.1, 1.0), method="bracket", options=deltaph.OptimizeOptions())
    with pytest.raises(TypeError, match="OptimizeOptions"):
        deltaph.optimize_p1(task, robot, limits, options=("bracket",))
    with pytest.raises(deltaph.InvalidInputError, match="'newton'"):
        deltaph.OptimizeOptions(method="newton")


def test_one_home_for_the_p1_bounds():
    """The (0.05, 2.0) default of every Python caller is ``deltaph.optimize.P1_BOUNDS``, the Rust
    bindings' own default."""
    import inspect

    from deltaph import _core
    from deltaph.optimize import P1_BOUNDS

    assert P1_BOUNDS == _core.DEFAULT_P1_BOUNDS == (0.05, 2.0)
    assert deltaph.OptimizeOptions().bounds == P1_BOUNDS
    for f in (deltaph.study.cycle_time_map, deltaph.study.design_sweep):
        assert inspect.signature(f).parameters["bounds"].default == P1_BOUNDS


def test_joint_limits_replace_changes_only_what_it_names():
    base = deltaph.JointLimits(position=(-0.5, 1.4), velocity=[4.0, 3.0, (-2.0, 5.0)], acceleration=70.0)
    j = base.replace(jerk=8000.0)
    assert j.jerk == ((-8000.0, 8000.0),) * 3 and base.jerk is None
    assert (j.position, j.velocity, j.acceleration, j.torque) == (base.position, base.velocity, base.acceleration, None)
    t = j.replace(torque=(-20.0, 35.0), acceleration=[60.0, 60.0, 50.0])
    assert t.torque == ((-20.0, 35.0),) * 3 and t.acceleration[2] == (-50.0, 50.0) and t.jerk == j.jerk
    assert t.replace(jerk=None, torque=None) == base.replace(acceleration=[60.0, 60.0, 50.0])
    assert base.replace() == base
    with pytest.raises(TypeError, match="unexpected keyword argument 'speed'"):
        base.replace(speed=3.0)
    with pytest.raises(deltaph.InvalidInputError, match="velocity"):
        base.replace(velocity=None)  # a required limit cannot be removed
    with pytest.raises(deltaph.InvalidInputError, match="jerk"):
        base.replace(jerk=-1.0)


def test_the_bracket_finds_a_window_narrower_than_its_grid(case2, robot):
    """The TCP acceleration of Case 2 falls and then rises with p1 (the corners' tangential and then
    centripetal part); limited to 1.0001 of its least value, only a window of p1 about 0.01 wide is
    feasible, between two points of the bracket's 65-point grid. The bracket finds it, and its p1
    agrees with the interior-point method's to 1e-3."""
    from scipy.optimize import minimize_scalar

    loose = deltaph.JointLimits(position=3.0, velocity=100.0, acceleration=1e5)

    def tcp_accel(p1: float) -> float:
        ms = deltaph.plan(case2, p1).margins(robot, loose, tcp=deltaph.CartesianLimits(acceleration=1e5))
        return next(m.value for m in ms if m.quantity == "tcp_acceleration")

    best = minimize_scalar(tcp_accel, bounds=(0.3, 0.6), method="bounded", options={"xatol": 1e-7})
    tcp = deltaph.CartesianLimits(acceleration=best.fun * 1.0001)
    grid = np.linspace(0.05, 2.0, 65)
    assert all(tcp_accel(p) > tcp.acceleration for p in grid)  # no grid point is feasible
    b = deltaph.optimize_p1(case2, robot, loose, method="bracket", tcp=tcp)
    assert all(m.ok for m in b.margins) and b.binding.quantity == "tcp_acceleration"
    assert abs(b.p1 - best.x) < 0.01 and tcp_accel(b.p1 + 0.01) > tcp.acceleration
    ip = deltaph.optimize_p1(case2, robot, loose, method="interior-point", tcp=tcp)
    assert abs(b.p1 - ip.p1) < 1e-3, (b.p1, ip.p1)


def test_interior_point_on_an_infeasible_task_diagnoses_inside_the_bounds(monkeypatch):
    """A user's cell (tests/test_payload_cli.py's, with the task's accelerations raised to 15/30 m/s²)
    at 4 kg: no p1 meets the 25 N·m torque limit. trust-constr's step left the bounds, down to
    p1 = -0.167, and the plan there raised InvalidTaskError ("p1 = -0.167... is not allowed")
    instead of the InfeasibleError with its diagnosis."""
    # The config's arm angles to the last digit: the solver's path (and the step out of the bounds) hangs on them.
    robot = deltaph.DeltaRobot(0.2, 0.05, 0.35, 0.9, (1.5707963267948966, 3.6651914291880923, 5.759586531581288))
    task = deltaph.PickPlace(
        pick=(-0.15, 0.0, -0.85),
        place=(0.15, 0.0, -0.85),
        clearance_z=-0.82,
        transition=0.02,
        vertical_accel=15.0,
        horizontal_accel=30.0,
    )
    limits = deltaph.JointLimits(position=(-0.6, 1.4), velocity=6.0, acceleration=120.0, jerk=5000.0, torque=25.0)
    dyn = deltaph.DeltaDynamics(0.05, 1.0, 0.175, 0.1, 0.3, 0.6, payload=4.0, forearm_split=2 / 3, gravity=9.81)
    lo, hi = deltaph.optimize.P1_BOUNDS
    planned = []
    trajectory = deltaph.optimize._Problem.trajectory
    monkeypatch.setattr(deltaph.optimize._Problem, "trajectory", lambda self, p1: planned.append(p1) or trajectory(self, p1))
    with pytest.raises(deltaph.InfeasibleError) as info:
        deltaph.optimize_p1(task, robot, limits, method="interior-point", dynamics=dyn)
    e = info.value
    assert lo <= min(planned) and max(planned) <= hi and lo <= e.p1 <= hi
    assert e.margin.quantity == "torque" and e.margin.used > 1.0
    msg = str(e)
    assert f"no p1 in [{lo:g}, {hi:g}] meets every joint limit" in msg and "torque" in msg
    # What would fix it: a lighter payload, or the time-optimal planner (which plans this task).
    assert "a lighter payload than 4 kg" in msg
    assert e.time_optimal is not None and "time-optimal" in msg
    # The same diagnosis as the bracket method's.
    with pytest.raises(deltaph.InfeasibleError) as br:
        deltaph.optimize_p1(task, robot, limits, method="bracket", dynamics=dyn)
    assert str(br.value) == msg
