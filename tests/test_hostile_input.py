"""Hostile input: every bad request is a clear, typed error naming the value and the fix, never a
panic, an abort, a hang, a NaN or a traceback (the adversarial review's items 8 and 9).

Memory tests run the request in a subprocess under an address-space limit (``RLIMIT_AS``, as
``ulimit -v``) so that this process is not capped; CLI tests call ``deltaph.cli.main`` in-process.
"""

import os
import resource
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import deltaph
import numpy as np
import pytest
from deltaph import _core
from deltaph.cli import main

# --- shared ------------------------------------------------------------------------------------

PICK, PLACE = (-0.14, 0.0, -0.78), (0.14, 0.0, -0.775)
CELL = """\
[robot]
base_radius = 0.150
platform_radius = 0.051
upper_arm = 0.325
lower_arm = 0.800

[task]
pick = [-0.140, 0.0, -0.780]
place = [0.140, 0.0, -0.775]
clearance_z = -0.750
transition = 0.020
vertical_accel = 15.0
horizontal_accel = 30.0

[optimize]
p1 = 0.5
"""


@pytest.fixture
def task():
    return deltaph.PickPlace(pick=PICK, place=PLACE, clearance_z=-0.75, transition=0.02, vertical_accel=15.0, horizontal_accel=30.0)


@pytest.fixture
def traj(task):
    return deltaph.plan(task, 0.5)


@pytest.fixture
def limits():
    return deltaph.JointLimits(position=1.2, velocity=8.0, acceleration=150.0)


@pytest.fixture
def cfg(tmp_path):
    path = tmp_path / "cell.toml"
    path.write_text(CELL)
    return path


def run_capped(code: str, limit: int = 4_000_000_000, timeout: float = 120.0) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter whose address space is capped at ``limit`` bytes."""

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], preexec_fn=cap, capture_output=True, text=True, timeout=timeout)


def one_line_error(capsys) -> str:
    """The CLI's stderr: exactly one line, no traceback."""
    err = capsys.readouterr().err
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    return lines[0]


# --- item 8: crashes and unbounded work --------------------------------------------------------


def test_plan_batch_too_large_for_memory_is_a_resource_error_not_an_abort():
    r = run_capped(
        """
        import numpy as np, deltaph
        n = 50_000_000
        picks = np.broadcast_to(np.array([-0.14, 0.0, -0.78]), (n, 3))
        places = np.broadcast_to(np.array([0.14, 0.0, -0.775]), (n, 3))
        try:
            deltaph._core.plan_batch(None, picks, places, -0.75, 0.02, 15.0, 30.0)
        except deltaph.ResourceError as e:
            print("ResourceError:", e)
        """
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "ResourceError:" in r.stdout and "50000000 tasks" in r.stdout and "GB" in r.stdout and "chunks" in r.stdout, r.stdout


def test_cycle_time_map_too_large_for_memory_is_a_resource_error_not_an_abort():
    r = run_capped(
        """
        import numpy as np, deltaph
        from deltaph.study import cycle_time_map
        picks = np.column_stack([np.linspace(-0.3, -0.1, 10_000), np.zeros(10_000), np.full(10_000, -0.80)])
        places = np.column_stack([np.linspace(0.1, 0.3, 10_000), np.zeros(10_000), np.full(10_000, -0.78)])
        try:
            cycle_time_map(None, None, picks, places)
        except deltaph.ResourceError as e:
            print("ResourceError:", e)
        """
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "ResourceError:" in r.stdout and "100000000 moves" in r.stdout and "GB" in r.stdout, r.stdout


def test_a_grid_too_fine_for_memory_is_a_resource_error_not_an_abort():
    # 100 000 nodes with a jerk limit: about 1.5 GB at the plan's peak, refused before any of it is
    # allocated (an allocation failing inside the planner would abort the process); the batch
    # reports it per task; the default grid still plans in the same capped process.
    r = run_capped(
        """
        import deltaph
        cfg = deltaph.paper.cell("case1")
        lim = deltaph.JointLimits(position=1.2, velocity=4.0, acceleration=70.0, jerk=8000.0)
        try:
            deltaph.plan_time_optimal(cfg.task, cfg.robot, lim, nodes=100_000)
        except deltaph.ResourceError as e:
            print("ResourceError:", e)
        t = cfg.task
        b = deltaph._core.plan_batch(cfg.robot, [t.pick], [t.place], t.clearance_z, t.transition, t.vertical_accel,
                                     t.horizontal_accel, method="time-optimal", limits=lim, nodes=100_000)
        print("batch:", bool(b.feasible[0]), b.reason[0])
        print("default:", deltaph.plan_time_optimal(cfg.task, cfg.robot, lim).duration)
        """,
        limit=1_500_000_000,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    out = r.stdout
    refused = "ResourceError: the rows and passes of a time-optimal plan on 100000 nodes with a jerk limit need"
    assert refused in out and "fewer nodes" in out, out
    assert "batch: False" in out and "100000 nodes" in out.split("batch:")[1], out
    assert "default: 0.33" in out, out


def test_a_failed_numpy_allocation_in_a_study_is_a_resource_error():
    # numpy's MemoryError (an allocation the estimate let through) becomes a ResourceError.
    r = run_capped(
        """
        import deltaph
        from deltaph._resources import allocating
        import numpy as np
        try:
            allocating(lambda: np.empty(10**10), "a test array", "ask for less")
        except deltaph.ResourceError as e:
            print("ResourceError:", e)
        """,
        limit=1_500_000_000,
    )
    assert r.returncode == 0, r.stderr[-2000:]
    assert "ResourceError: a test array: not enough memory" in r.stdout and "ask for less" in r.stdout, r.stdout


def _threads() -> int:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("Threads:"))


@pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="counts threads through /proc")
def test_threads_are_clamped_to_the_cores():
    # A watcher counts the process's threads while the batch runs (the GIL is released): asking for
    # 20000 threads must start no more than one per core. No timing threshold: the count decides.
    stop, seen = threading.Event(), []

    def watch():
        while not stop.is_set():
            seen.append(_threads())
            time.sleep(1e-4)

    watcher = threading.Thread(target=watch)
    watcher.start()
    while not seen:
        time.sleep(1e-3)
    base = max(seen)
    n = 20_000
    try:
        res = _core.plan_batch(None, [PICK] * n, [PLACE] * n, -0.75, 0.02, 15.0, 30.0, threads=20000)
    finally:
        stop.set()
        watcher.join()
    assert max(seen) <= base + (os.cpu_count() or 1), (base, max(seen))
    res = _core.plan_batch(None, [PICK] * 8, [PLACE] * 8, -0.75, 0.02, 15.0, 30.0, threads=20000)
    assert res.feasible.all()
    ref = _core.plan_batch(None, [PICK] * 8, [PLACE] * 8, -0.75, 0.02, 15.0, 30.0)
    assert np.array_equal(res.duration, ref.duration)
    # Any int >= 1 is clamped, 10**400 too.
    assert _core.plan_batch(None, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, threads=10**400).feasible[0]


@pytest.mark.parametrize("threads", [0, -5, -(10**400)])
def test_threads_below_one_are_refused(threads):
    with pytest.raises(deltaph.InvalidInputError, match="threads"):
        _core.plan_batch(None, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, threads=threads)


@pytest.mark.parametrize("threads", [True, 2.0, "2"])
def test_threads_of_the_wrong_type_are_refused(threads):
    with pytest.raises(TypeError, match="threads"):
        _core.plan_batch(None, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, threads=threads)


RATE_CALLS = {
    "check_reachable": lambda tr, r, lim: tr.check_reachable(r, 2e6),
    "singularity_margin": lambda tr, r, lim: tr.singularity_margin(r, 2e6),
    "joint_trajectory": lambda tr, r, lim: tr.joint_trajectory(r, 2e6),
    "joint_trajectory_into": lambda tr, r, lim: tr.joint_trajectory_into(r, np.zeros((10, 10)), 2e6),
    "joint_extremes": lambda tr, r, lim: tr.joint_extremes(r, 2e6),
    "margins": lambda tr, r, lim: tr.margins(r, lim, 2e6),
    "peak_usage": lambda tr, r, lim: tr.peak_usage(r, lim, 2e6),
    "tick_count": lambda tr, r, lim: tr.tick_count(2e6),
    "clearance": lambda tr, r, lim: tr.clearance(deltaph.Cell(), 2e6),
    "cell.check": lambda tr, r, lim: deltaph.Cell().check(tr, 2e6),
    "peak_usage_grid": lambda tr, r, lim: _core.peak_usage_grid(tr.task, r, [0.5], lim, 2e6),
    "plan_batch": lambda tr, r, lim: _core.plan_batch(r, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, rate_hz=2e6),
}


@pytest.mark.parametrize("name", sorted(RATE_CALLS))
def test_rates_above_one_megahertz_are_refused(name, traj, robot, limits):
    with pytest.raises(deltaph.InvalidInputError, match="rate_hz"):
        RATE_CALLS[name](traj, robot, limits)


def test_a_huge_rate_is_refused_before_any_work(traj, robot):
    # Refused by validation, so it returns at once (no timing threshold here: the machines are shared).
    for call in (traj.check_reachable, traj.singularity_margin, traj.joint_extremes):
        with pytest.raises(deltaph.InvalidInputError, match=r"\(0, 1e6\] Hz"):
            call(robot, rate_hz=1e9)


@pytest.mark.parametrize("dt", [1e-9, 5e-7])
def test_a_stream_period_below_a_microsecond_is_refused(traj, robot, dt):
    with pytest.raises(deltaph.InvalidInputError, match="dt must be"):
        traj.stream(robot, dt=dt)
    assert len(traj.stream(robot, dt=1e-6)) > 0


def test_one_pass_over_a_motion_takes_at_most_the_stated_samples(traj, robot):
    long = deltaph.cycle_of([traj], 20.0)  # a 20 s dwell: 2e7 ticks at 1 MHz
    assert _core.MAX_TICKS == 10_000_000 and _core.MAX_RATE_HZ == 1e6
    with pytest.raises(deltaph.InvalidInputError, match="at most 1e7 samples"):
        long.tick_count(1e6)
    for call in (long.check_reachable, long.singularity_margin, long.joint_trajectory):
        with pytest.raises(deltaph.InvalidInputError, match="at most 1e7 samples"):
            call(robot, 1e6)
    with pytest.raises(deltaph.InvalidInputError, match="at most 1e7 samples"):
        deltaph.Cell().clearance(long, 1e6)
    assert long.tick_count(1e5) > 0  # the same motion at 100 kHz is fine


# --- item 9: the CLI --------------------------------------------------------------------------


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_plan_outputs_are_all_or_nothing(cfg, tmp_path, capsys):
    csv = tmp_path / "x.csv"
    assert main(["plan", str(cfg), "--csv", str(csv), "--json", "/dev/full"]) == 2
    assert "--json /dev/full" in one_line_error(capsys)
    assert not csv.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell.toml"]  # no temporary file left either


def test_plan_outputs_replace_existing_files_whole(cfg, tmp_path, capsys):
    csv, js = tmp_path / "x.csv", tmp_path / "x.json"
    csv.write_text("old")
    os.chmod(csv, 0o640)
    assert main(["plan", str(cfg), "--csv", str(csv), "--json", str(js)]) == 0
    assert csv.read_text().startswith("# units:") and js.read_text().startswith("{")
    assert (csv.stat().st_mode & 0o777) == 0o640  # the file's mode is kept
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cell.toml", "x.csv", "x.json"]
    capsys.readouterr()


@pytest.mark.parametrize(
    "args",
    [
        ["plan", "{cfg}", "--csv", "{cfg}"],
        ["plan", "{cfg}", "--json", "{cfg}"],
        ["plan", "{cfg}", "--plot", "{alias}"],
        ["plan", "{cfg}", "--csv", "{out}", "--json", "{out}"],
        ["cycle", "{cfg}", "--csv", "{cfg}"],
        ["map", "{cfg}", "--picks=-0.1,0,-0.78", "--places=0.1,0,-0.78", "--out", "{cfg}"],
        ["sim", "{cfg}", "--json", "{cfg}"],
    ],
)
def test_an_output_may_not_be_the_config_or_another_output(cfg, tmp_path, capsys, args):
    alias = tmp_path / "sub" / ".." / "cell.toml"
    (tmp_path / "sub").mkdir()
    argv = [a.format(cfg=cfg, alias=alias, out=tmp_path / "o.csv") for a in args]
    assert main(argv) == 2
    line = one_line_error(capsys)
    assert "config file itself" in line or "same file" in line, line
    assert cfg.read_text() == CELL
    assert not (tmp_path / "o.csv").exists()


def test_a_deeply_nested_config_is_one_config_error(tmp_path, capsys):
    path = tmp_path / "deep.toml"
    path.write_text(CELL + "[limits]\nposition = " + "[" * 20000 + "]" * 20000 + "\n")
    with pytest.raises(deltaph.ConfigError, match="nested too deeply"):
        deltaph.load_config(path)
    assert main(["check", str(path)]) == 2
    assert "nested too deeply" in one_line_error(capsys)


def test_a_config_that_is_not_a_file_of_text_is_refused(capsys):
    if not Path("/dev/zero").exists():
        pytest.skip("needs /dev/zero")
    with pytest.raises(deltaph.ConfigError, match="larger than"):
        deltaph.load_config("/dev/zero")


@pytest.mark.parametrize(
    "picks, why",
    [
        ("-0.15:-0.05:inf,0,-0.78", "finite"),
        ("-0.15:inf:5,0,-0.78", "finite"),
        ("nan,0,-0.78", "finite"),
        ("-0.15:-0.05:1e300,0,-0.78", "at most"),
        ("-0.15:-0.05:5000,-0.1:0.1:5000,-0.78", "at most"),
        ("-0.15:-0.05:2.5,0,-0.78", "integer COUNT"),
    ],
)
def test_map_grids_are_validated(cfg, capsys, picks, why):
    assert main(["map", str(cfg), f"--picks={picks}", "--places=0.1,0,-0.78"]) == 2
    assert why in one_line_error(capsys)


def test_a_map_too_large_is_refused_before_planning(cfg, capsys):
    assert main(["map", str(cfg), "--picks=-0.15:-0.05:4000,0,-0.78", "--places=0.05:0.15:4000,0,-0.78"]) == 2
    assert "at most 1e+07" in one_line_error(capsys)


def test_payload_steps_are_capped(tmp_path, capsys):
    path = tmp_path / "payload.toml"
    path.write_text(
        CELL
        + "\n[limits]\nposition = 1.2\nvelocity = 8.0\nacceleration = 150.0\ntorque = 20.0\n"
        + "\n[dynamics]\narm_inertia = 0.02\narm_mass = 0.3\narm_com = 0.15\nelbow_mass = 0.05\nforearm_mass = 0.1\nplatform_mass = 0.2\n"
    )
    assert main(["payload", str(path), "--steps", str(10**12)]) == 2
    assert "--steps an integer in [1, 1000]" in one_line_error(capsys)


def test_a_sweep_step_below_the_float_range_is_one_line(cfg, capsys):
    assert main(["sweep", str(cfg), "--p1", "0:1:1e-320"]) == 2
    assert "at most 10000" in one_line_error(capsys)


# --- item 9: the API --------------------------------------------------------------------------


def test_a_move_that_is_not_a_pair_is_refused(robot):
    with pytest.raises(deltaph.InvalidInputError, match=r"moves\[0\] must be a \(pick, place\) pair"):
        deltaph.plan_cycle(robot, moves=[PICK], clearance_z=-0.75)
    with pytest.raises(TypeError, match=r"moves\[0\] must be a \(pick, place\) pair"):
        deltaph.plan_cycle(robot, moves=[1.0], clearance_z=-0.75)


@pytest.mark.parametrize("tcp", [{"speed": 0.5}, {}, 0.5, (0.5, None, None)])
def test_tcp_must_be_cartesian_limits(task, robot, limits, tcp):
    with pytest.raises(TypeError, match=r"tcp must be a deltaph.CartesianLimits.*CartesianLimits\(speed="):
        deltaph.plan_time_optimal(task, robot, limits, tcp=tcp)


@pytest.mark.parametrize(
    "make, name",
    [
        (lambda: deltaph.Box(min=(0, 0), max=(1, 1, 1)), "min"),
        (lambda: deltaph.Box(min=(0, 0, 0), max=(1, 1, 1, 1)), "max"),
        (lambda: deltaph.Cell(tool_offset=(0, 0)), "tool_offset"),
        (lambda: deltaph.Cell().part_at((0, 0)), "p"),
        (lambda: deltaph.Cell().clearance_line((0, 0), (0.1, 0, -0.8)), "pick"),
        (lambda: deltaph.Box(min=(0, 0, 0), max=(1, 1, 1)).translated((1, 2)), "d"),
        (lambda: deltaph.PickPlace(pick=(0, 0, -0.8, 1), place=PLACE, clearance_z=-0.75, transition=0.02,
                                   vertical_accel=15, horizontal_accel=30), "pick"),
        (lambda: deltaph.DeltaRobot(0.15, 0.05, 0.3, 0.8, (0.0, 1.0)), "arm_angles"),
    ],
)  # fmt: skip
def test_a_point_of_the_wrong_length_names_the_argument_and_the_length(make, name):
    with pytest.raises(deltaph.InvalidInputError, match=rf"{name} must be three real numbers") as info:
        make()
    assert not isinstance(info.value, TypeError)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda t, r, lim: deltaph.plan_time_optimal(t, r, lim, nodes=-5), "nodes"),
        (lambda t, r, lim: deltaph.plan_time_optimal(t, r, lim, nodes=10**400), "nodes"),
        (lambda t, r, lim: deltaph.plan(t, 10**400), "p1"),
        (lambda t, r, lim: deltaph.plan(t).joint_trajectory(r, 10**400), "rate_hz"),
        (lambda t, r, lim: deltaph.plan(t).stream(r, dt=-(10**400)), "dt"),
        (lambda t, r, lim: deltaph.plan(t).at_time(10**400), "t"),
        (lambda t, r, lim: deltaph.DeltaRobot(10**400, 0.05, 0.3, 0.8), "base_radius"),
        (lambda t, r, lim: deltaph.JointLimits(position=10**400, velocity=1, acceleration=1), "position"),
        (lambda t, r, lim: deltaph.DeltaDynamics(10**400, 0.3, 0.15, 0.05, 0.1, 0.2), "arm_inertia"),
        (lambda t, r, lim: deltaph.Cell(margin=10**400), "margin"),
        (lambda t, r, lim: _core.plan_batch(None, [PICK], [PLACE], 10**400, 0.02, 15.0, 30.0), "clearance_z"),
        (lambda t, r, lim: deltaph.plan_time_optimal(t, r, lim, tcp=deltaph.CartesianLimits(speed=10**400)), "speed"),
    ],
)
def test_numbers_out_of_range_are_invalid_input_naming_the_argument(task, robot, limits, call, name):
    with pytest.raises(deltaph.InvalidInputError, match=name):
        call(task, robot, limits)


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda t, r, lim: deltaph.plan_cycle(r, moves="abc", clearance_z=-0.75), "moves"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], limits="x", clearance_z=-0.75), "limits"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], cell="x", clearance_z=-0.75), "cell"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], dynamics="x", clearance_z=-0.75), "dynamics"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], clearance_z="x"), "clearance_z"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], clearance_z=-0.75, dwell=True), "dwell"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], clearance_z=-0.75, returning="no"), "returning"),
        (lambda t, r, lim: deltaph.plan_cycle(r, moves=[(PICK, PLACE)], clearance_z=-0.75, returning=1), "returning"),
        (lambda t, r, lim: deltaph.standard_cycle(r, height="x"), "height"),
        (lambda t, r, lim: deltaph.sweep_p1("abc", r, [0.5]), "task"),
        (lambda t, r, lim: deltaph.sweep_p1(t, "abc", [0.5]), "robot"),
        (lambda t, r, lim: deltaph.sweep_p1(t, r, "abc"), "p1_values"),
        (lambda t, r, lim: deltaph.sweep_p1(t, r, [0.5], limits="x"), "limits"),
        (lambda t, r, lim: deltaph.plan_time_optimal(t, r, lim, dynamics="x"), "dynamics"),
        (lambda t, r, lim: deltaph.plan_time_optimal(t, r, lim, nodes=300.0), "nodes"),
        (lambda t, r, lim: deltaph.optimize_p1(t, r, lim, bounds=(True, 2.0)), "bounds"),
        (lambda t, r, lim: deltaph.DeltaDynamics(True, 0.3, 0.15, 0.05, 0.1, 0.2), "arm_inertia"),
        (lambda t, r, lim: deltaph.DeltaDynamics(0.02, 0.3, 0.15, 0.05, 0.1, 0.2, payload=True), "payload"),
        (lambda t, r, lim: deltaph.DeltaDynamics(0.02, 0.3, 0.15, 0.05, 0.1, 0.2).with_payload(True), "payload"),
        (lambda t, r, lim: deltaph.DeltaDynamics(0.02, 0.3, 0.15, 0.05, 0.1, 0.2).torques("x", PICK, PICK, PICK), "robot"),
        (lambda t, r, lim: deltaph.Cell(margin=True), "margin"),
        (lambda t, r, lim: deltaph.Cell(tool_offset=(0, 0, True)), "tool_offset[2]"),
        (lambda t, r, lim: deltaph.Cell(["x"]), "partitions[0]"),
        (lambda t, r, lim: deltaph.Cell(part="x"), "part"),
        (lambda t, r, lim: deltaph.Box(min=(0, 0, True), max=(1, 1, 1)), "min[2]"),
        (lambda t, r, lim: deltaph.Box(min=(0, 0, 0), max=(1, 1, 1)).signed_distance(3), "other"),
        (lambda t, r, lim: deltaph.Cell().task(PICK, PLACE, transition=True, vertical_accel=15, horizontal_accel=30), "transition"),
        (lambda t, r, lim: deltaph.Cell().clearance(deltaph.plan(t), True), "rate_hz"),
        (lambda t, r, lim: deltaph.plan(t).clearance("x"), "cell"),
        (lambda t, r, lim: deltaph.plan(t).joint_extremes(r, jerk="no"), "jerk"),
        (lambda t, r, lim: deltaph.plan(t).stream(r).extend("x"), "move"),
        (lambda t, r, lim: deltaph.cycle.cycle_steps("x"), "trajectory"),
        (lambda t, r, lim: deltaph.cycle_of("abc", 0.1), "moves"),
        (lambda t, r, lim: _core.peak_usage_grid(t, r, [0.5], lim, refine="no"), "refine"),
        (lambda t, r, lim: _core.plan_batch(r, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, check_reachable="no"), "check_reachable"),
        (lambda t, r, lim: _core.plan_batch(r, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, method=3), "method"),
        (lambda t, r, lim: _core.plan_batch(r, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, p1=np.array(True)), "p1"),
        (lambda t, r, lim: _core.plan_batch(r, [PICK], [PLACE], -0.75, 0.02, 15.0, 30.0, method="optimize", limits=lim,
                                            bounds=(True, 2.0)), "bounds[0]"),
        (lambda t, r, lim: deltaph.CartesianLimits(speed=True), "speed"),
        (lambda t, r, lim: deltaph.JointLimits(position="abc", velocity=1.0, acceleration=1.0), "position"),
        (lambda t, r, lim: deltaph.JointLimits(position=True, velocity=1.0, acceleration=1.0), "position"),
        (lambda t, r, lim: deltaph.JointLimits(position=[0.5, True, 0.5], velocity=1.0, acceleration=1.0), "position[1]"),
        (lambda t, r, lim: deltaph.study.cycle_time_map(r, "x", [PICK], [PLACE]), "limits"),
        (lambda t, r, lim: deltaph.study.cycle_time_map(r, None, "abc", [PLACE]), "picks"),
        (lambda t, r, lim: deltaph.study.cycle_time_map(r, None, [PICK], [PLACE], method=3), "method"),
        (lambda t, r, lim: deltaph.study.design_sweep(None, [PICK], [PLACE], base_radius=True, platform_radius=0.05,
                                                      upper_arm=0.3, lower_arm=0.8), "base_radius"),
        (lambda t, r, lim: deltaph.study.payload_table(t, r, "x", lim, [0.0]), "dynamics"),
    ],
)  # fmt: skip
def test_wrong_types_are_a_type_error_naming_the_argument(task, robot, limits, call, name):
    import deltaph.study  # noqa: F401

    with pytest.raises(TypeError) as info:
        call(task, robot, limits)
    assert name in str(info.value), str(info.value)


def test_a_bool_where_a_number_goes_is_refused_everywhere_a_number_is_taken(task, robot):
    dyn = [0.02, 0.3, 0.15, 0.05, 0.1, 0.2]
    for k in range(6):
        args = list(dyn)
        args[k] = True
        with pytest.raises(TypeError, match="bool"):
            deltaph.DeltaDynamics(*args)
    assert deltaph.DeltaDynamics(*dyn).payload == 0.0  # the defaults still apply
    assert deltaph.Cell().margin == 0.0 and deltaph.Cell().tool_offset == (0.0, 0.0, 0.0)


def test_the_payload_table_checks_its_payloads(robot):
    import deltaph.paper
    import deltaph.study

    cfg = deltaph.paper.cell("case2")
    dyn = deltaph.DeltaDynamics(0.02, 0.3, 0.15, 0.05, 0.1, 0.2)
    with pytest.raises(deltaph.InvalidInputError, match=r"payloads\[0\]"):
        deltaph.study.payload_table(cfg.task, robot, dyn, cfg.limits, [float("nan")])
    with pytest.raises(TypeError, match=r"payloads\[1\]"):
        deltaph.study.payload_table(cfg.task, robot, dyn, cfg.limits, [0.0, True])
    with pytest.raises(deltaph.InvalidInputError, match="at most"):
        deltaph.study.payload_table(cfg.task, robot, dyn, cfg.limits, np.zeros(10**6))
