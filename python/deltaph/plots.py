"""Plots in the style of the paper's Figs. 7-10 (need matplotlib: ``pip install matplotlib``, or
``pip install ".[plot]"`` from a deltaph checkout; deltaph is not on a package index)."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any

import numpy as np

from deltaph._core import DeltaRobot, Trajectory, cycle_steps
from deltaph.analysis import joint_jerk_samples, path_speed

MISSING = 'plotting needs matplotlib, which is not installed: pip install matplotlib (or pip install ".[plot]" in a deltaph checkout)'


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise ModuleNotFoundError(MISSING) from None
    return plt


#: Line style and width of joint (or axis) 1, 2, 3 in every three-line panel: solid, dashed and
#: dash-dotted, thinner in turn, so a joint drawn exactly over another (θ2 under θ3 in a
#: symmetric cell) still shows.
JOINT_STYLES = (("-", 2.2), ("--", 1.7), ("-.", 1.3))


def plot_trajectory(
    traj: Trajectory,
    robot: DeltaRobot,
    path: str | Path,
    limits: Any = None,
    rate_hz: float = 1000.0,
    title: str = "",
    dynamics: Any = None,
    cell: Any = None,
    jerk: bool | None = None,
) -> Path:
    """Writes the PNG of :func:`trajectory_figure` (same arguments) and returns the path written."""
    plt = _pyplot()
    fig = trajectory_figure(traj, robot, limits, rate_hz, title, dynamics, cell, jerk)
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def trajectory_figure(
    traj: Trajectory,
    robot: DeltaRobot,
    limits: Any = None,
    rate_hz: float = 1000.0,
    title: str = "",
    dynamics: Any = None,
    cell: Any = None,
    jerk: bool | None = None,
) -> Any:
    """The figure of a plan: Cartesian position and velocity, joint position, velocity and
    acceleration against time (phase boundaries dashed, each phase labelled A-B, B-C, ... or, in a
    cycle, each step by its name "move 1", "dwell at place 1", ...; joint limits drawn and the
    samples that break them marked in red), the joint jerk when ``jerk`` (default: when ``limits``
    has a jerk limit), the motor torques with ``dynamics`` (a ``DeltaDynamics``; its limits drawn
    when ``limits.torque`` is set), and the path in its vertical plane at equal axis scales with
    the clearance line HL, the pick and place points and the partitions of ``cell``. The title is
    ``title`` (the config's name, say) followed by the cycle time, and in a cycle the picks per
    minute. Returns the matplotlib figure."""
    plt = _pyplot()
    if jerk is None:
        jerk = limits is not None and limits.jerk is not None
    js = traj.joint_trajectory(robot, rate_hz, dynamics=dynamics, jerk=jerk)
    t = np.asarray(js.t)
    p, v, _ = traj.sample(t)
    series = [
        (p, "Cartesian position [m]", ("x", "y", "z"), None),
        (v, "Cartesian velocity [m/s]", ("vx", "vy", "vz"), None),
        (np.asarray(js.theta), "joint position [rad]", ("θ1", "θ2", "θ3"), "position"),
        (np.asarray(js.omega), "joint velocity [rad/s]", ("θ̇1", "θ̇2", "θ̇3"), "velocity"),
        (np.asarray(js.alpha), "joint acceleration [rad/s²]", ("θ̈1", "θ̈2", "θ̈3"), "acceleration"),
    ]
    if jerk:
        series.append((np.asarray(js.jerk), "joint jerk [rad/s³]", ("θ⃛1", "θ⃛2", "θ⃛3"), "jerk"))
    if dynamics is not None:
        series.append((np.asarray(js.torque), "motor torque [N·m]", ("τ1", "τ2", "τ3"), "torque"))
    steps = cycle_steps(traj) if traj.kind == "cycle" else []
    fig, axes = _panel_grid(plt, len(series) + 1)
    for a, (data, label, names, q) in zip(axes, series, strict=False):
        _time_panel(a, traj, steps, t, data, label, names, limits, q)
    _path_panel(axes[-1], traj, cell, plt)
    fig.suptitle(_plan_title(traj, steps, title))
    fig.tight_layout(rect=(0.0, 0.0, 1.0, 1.0 - 0.3 / fig.get_figheight()))  # room for the title
    return fig


def _panel_grid(plt: Any, n: int) -> tuple[Any, list[Any]]:
    """A figure of ``n`` panels in two columns, 11/3 in tall per row; with an odd ``n`` the last
    panel (the path) spans the last row."""
    rows = (n + 1) // 2
    fig = plt.figure(figsize=(12, 11 * rows / 3))
    grid = fig.add_gridspec(rows, 2)
    axes = [fig.add_subplot(grid[k // 2, k % 2]) for k in range(n - 1)]
    axes.append(fig.add_subplot(grid[rows - 1, :] if n % 2 else grid[rows - 1, 1]))
    return fig, axes


def _time_panel(a: Any, traj: Trajectory, steps: Any, t: Any, data: Any, label: str, names: Any, limits: Any, q: str | None) -> None:
    """One quantity's three components against time on axes ``a``, in :data:`JOINT_STYLES`, with
    the phase boundaries and the names of the phases or of the cycle's ``steps``
    (``cycle_steps``, empty for one move) and, when ``limits`` limits quantity ``q``, the limit
    lines and the samples that break them."""
    for k in range(3):
        ls, lw = JOINT_STYLES[k]
        a.plot(t, data[:, k], ls=ls, lw=lw, label=names[k])
    for b in [ph.start_time for ph in traj.phases[1:]]:
        a.axvline(b, color="0.7", ls="--", lw=0.8)
    limited = list(limits.quantities) if limits is not None else []
    if q in limited:
        lo, hi = limits.bounds()  # rows: the limited quantities in the order of limits.quantities
        row = limited.index(q)
        for val in sorted(set(lo[row]) | set(hi[row])):
            a.axhline(val, color="r", ls=":", lw=1.0)
        _mark_broken(a, t, data, np.asarray(lo[row], float), np.asarray(hi[row], float))
    if steps:
        _label_steps(a, steps)
    else:
        _label_phases(a, traj)
    a.set_xlabel("t [s]")
    a.set_ylabel(label)
    a.legend(loc="best", fontsize=8)
    a.grid(alpha=0.3)


def _path_panel(a: Any, traj: Trajectory, cell: Any, plt: Any) -> None:
    """The path in its vertical plane on axes ``a``: horizontal distance from the pick point
    against z at equal scales, with the clearance line HL, the pick and place points, the phase
    joins and the partitions of ``cell`` (projected onto the plane) with the carried part's
    lowest point along the path."""
    task = traj.task
    dense = np.linspace(0.0, traj.duration, 2000)
    pd, _, _ = traj.sample(dense)
    pick = np.array(task.pick)
    origin, d = _plane(task.pick, task.place)
    xi = (pd[:, :2] - origin) @ d
    a.plot(xi, pd[:, 2], "b-", label="path")
    a.axhline(task.clearance_z, color="r", ls="--", label="HL (clearance_z)")
    a.plot([0.0], [pick[2]], "go", label="pick A")
    a.plot([task.horizontal_distance], [task.place[2]], "ms", label="place G")
    for ph in traj.phases:
        q0 = (np.array(ph.start_point[:2]) - origin) @ d
        a.plot([q0], [ph.start_point[2]], "k.", ms=4)
    if cell is not None:
        _draw_cell(a, cell, pd, xi, origin, d, plt)
    a.set_xlabel("horizontal distance from A [m]")
    a.set_ylabel("z [m]")
    a.set_aspect("equal", adjustable="datalim")  # the door profile at equal scale: corners look round
    # Below the axes: inside, it covers the partitions or the path wherever it goes.
    a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=3, fontsize=8)
    a.grid(alpha=0.3)


def _draw_cell(a: Any, cell: Any, pd: Any, xi: Any, origin: Any, d: Any, plt: Any) -> None:
    """The partitions of ``cell`` as red boxes in the path's vertical plane (origin, d) and, when
    the tool carries a part, the part's lowest point along the path ``pd`` (what must clear them)."""
    for k, box in enumerate(cell.partitions):
        x0, x1, z0, z1 = _box_in_plane(box, origin, d)
        rect = plt.Rectangle((x0, z0), max(x1 - x0, 1e-5), z1 - z0, color="r", alpha=0.45, label="partition" if k == 0 else None)
        a.add_patch(rect)
    bottom = np.array([cell.part_at(tuple(q)).min[2] for q in pd[::10]])
    if np.any(np.abs(bottom - pd[::10, 2]) > 0.0):
        a.plot(xi[::10], bottom, color="orange", ls="-.", lw=1.0, label="carried part, lowest point")


def _plan_title(traj: Trajectory, steps: Any, title: str) -> str:
    """``title`` (the config's name) then the cycle time and p1 or the planner; a cycle adds its
    picks and picks per minute (its "move k" ``steps`` over the duration)."""
    timing = f"p1 = {traj.p1:g}" if traj.p1 is not None else traj.kind
    facts = f"T_all = {traj.duration:.4f} s, {timing}"
    picks = sum(st.name.startswith("move ") for st in steps)
    if picks:
        facts = f"cycle of {picks} pick(s): T = {traj.duration:.4f} s, {60.0 * picks / traj.duration:.1f} picks/min, {timing}"
    return f"{title}: {facts}" if title else facts


def _label_steps(a: Any, steps: Any) -> None:
    """Each of a cycle's ``steps`` (``cycle_steps``) by its name ("move 1", "dwell at place 1",
    ...) at the top of axes ``a``, centred on the step, the short dwells upright, and the step
    boundaries drawn darker than the phases'."""
    for st in steps:
        if st.start > 0.0:
            a.axvline(st.start, color="0.35", ls="-", lw=0.9)
        if st.duration <= 0.0:
            continue
        upright = st.motion is None
        a.text(
            st.start + 0.5 * st.duration,
            0.98,
            st.name,
            transform=a.get_xaxis_transform(),
            ha="center",
            va="top",
            fontsize=6 if upright else 7,
            color="0.25",
            rotation=90 if upright else 0,
        )


def _phase_label(name: str) -> str:
    """ "2 B-C" -> "B-C"; "return 1: 2 B-C" -> "B-C"; "dwell at pick 2" -> "dwell"; "wait" -> "wait"."""
    if name.startswith("dwell") or not name:
        return "dwell"
    if name == "wait":
        return name
    return name.split(":")[-1].strip().split(" ")[-1]


def _label_phases(a: Any, traj: Trajectory) -> None:
    """Each phase's name (A-B, B-C, ...) at the top of axes ``a``, centred on the phase."""
    phases = traj.phases
    vertical = len(phases) > 8
    for ph in phases:
        if ph.duration <= 0.0:
            continue
        a.text(
            ph.start_time + 0.5 * ph.duration,
            0.98,
            _phase_label(ph.name),
            transform=a.get_xaxis_transform(),
            ha="center",
            va="top",
            fontsize=6 if vertical else 7,
            color="0.35",
            rotation=90 if vertical else 0,
        )


def _mark_broken(a: Any, t: Any, data: Any, lo: Any, hi: Any) -> None:
    """The samples of ``data`` (N, 3) outside [lo_j, hi_j] in red, labelled once."""
    labelled = False
    for k in range(data.shape[1]):
        bad = (data[:, k] > hi[k]) | (data[:, k] < lo[k])
        if bad.any():
            a.plot(t[bad], data[bad, k], "r.", ms=3, label=None if labelled else "broken limit")
            labelled = True


# --- the cell: Section 4.3 (Figs. 14-16), 3-D and xy views --------------------------------------


def _plane(pick: Any, place: Any) -> tuple[Any, Any]:
    """The pick point's xy and the unit direction to the place point's."""
    a, g = np.asarray(pick, dtype=float), np.asarray(place, dtype=float)
    d = g[:2] - a[:2]
    return a[:2], d / np.hypot(d[0], d[1])


def _box_in_plane(box: Any, origin: Any, d: Any) -> tuple[float, float, float, float]:
    """(ξ_min, ξ_max, z_min, z_max) of a box's projection onto the vertical plane (origin, d)."""
    lo, hi = np.asarray(box.min), np.asarray(box.max)
    corners = np.array([[x, y] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    xi = (corners - origin) @ d
    return float(xi.min()), float(xi.max()), float(lo[2]), float(hi[2])


def plot_section_4_3(result: Any, path: str | Path, samples: int = 1500, zoom: float = 0.008) -> Path:
    """Figs. 14-16 of the seed paper from a :func:`deltaph.paper.compare_section_4_3` result:
    one row per method (the two baselines of ref. [4], then the door path), the entire path in its
    vertical plane on the left and a close-up of the partition on the right (``zoom`` m either side
    of it), equal axis scales, in mm. Partitions are red; the closest approach is marked with a
    cross, labelled with the minimum clearance. Returns the path written."""
    plt = _pyplot()
    origin, d = _plane(result.pick, result.place)
    boxes = [_box_in_plane(b, origin, d) for b in result.cell.partitions]
    methods = result.methods
    fig, ax = plt.subplots(len(methods), 2, figsize=(13, 3.6 * len(methods)), squeeze=False)
    for row, m in enumerate(methods):
        t = np.linspace(0.0, m.motion.duration, samples)
        p, _, _ = m.motion.sample(t)
        xi = (np.asarray(p)[:, :2] - origin) @ d
        z = np.asarray(p)[:, 2]
        closest = m.report.closest
        for col in range(2):
            a = ax[row, col]
            a.plot(1e3 * xi, 1e3 * z, "b-", lw=1.5, label="path")
            for k, (x0, x1, z0, z1) in enumerate(boxes):
                label = "partition" if k == 0 else None
                corner, width = (1e3 * x0, 1e3 * z0), 1e3 * max(x1 - x0, 1e-5)
                a.add_patch(plt.Rectangle(corner, width, 1e3 * (z1 - z0), color="r", alpha=0.6, label=label))
            a.plot([0.0], [1e3 * result.pick[2]], "go", label="pick")
            a.plot([1e3 * float((np.asarray(result.place[:2]) - origin) @ d)], [1e3 * result.place[2]], "ms", label="place")
            if closest is not None:
                q = (np.asarray(closest.point[:2]) - origin) @ d
                a.plot([1e3 * q], [1e3 * closest.point[2]], "kx", ms=8, label=f"closest: {1e3 * closest.distance:.2f} mm")
            a.set_aspect("equal", adjustable="datalim" if col == 0 else "box")
            a.grid(alpha=0.3)
            a.set_xlabel("horizontal distance from the pick point [mm]")
            a.set_ylabel("z [mm]")
        if boxes:
            x0, x1, z0, z1 = boxes[closest.partition if closest is not None else 0]
            ax[row, 1].set_xlim(1e3 * (x0 - zoom), 1e3 * (x1 + zoom))
            ax[row, 1].set_ylim(1e3 * (z0 - 0.2 * zoom), 1e3 * (z1 + 2.0 * zoom))
        hit = "collides" if m.collided_partition is not None else "clears"
        ax[row, 0].set_title(f"{m.name}\n(a) entire path: T = {m.cycle_time:.4f} s, {hit}", fontsize=9)
        ax[row, 1].set_title("(b) local path at the partition", fontsize=9)
        ax[row, 0].legend(loc="best", fontsize=7)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _box_faces(box: Any) -> list[list[tuple[float, float, float]]]:
    lo, hi = box.min, box.max
    c = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    quads = [(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)]
    return [[c[i] for i in q] for q in quads]


def _robot_lines(robot: DeltaRobot, p: Any) -> tuple[Any, Any, Any]:
    """Base joints, elbows and platform joints (each (3, 3)) of the robot with its platform at p
    (θ measured downward from the base plane, u_i of eq. 2)."""
    theta = np.asarray(robot.inverse(np.asarray(p, dtype=float)))
    phi = np.asarray(robot.arm_angles)
    radial = np.stack([np.cos(phi), np.sin(phi), np.zeros(3)], axis=1)
    base = robot.base_radius * radial
    u = np.stack([np.cos(phi) * np.cos(theta), np.sin(phi) * np.cos(theta), -np.sin(theta)], axis=1)
    elbow = base + robot.upper_arm * u
    joints = np.asarray(p, dtype=float) + robot.platform_radius * radial
    return base, elbow, joints


def plot_cell_3d(traj: Any, robot: DeltaRobot, cell: Any, path: str | Path, instants: int = 4, samples: int = 600, title: str = "") -> Path:
    """A 3-D view of a motion in its cell (equal axis scales, m): the platform path, the
    partitions as boxes, the carried part's box at the pick and place, and the robot — base,
    upper and lower arms, platform — drawn at ``instants`` evenly spaced times. ``traj`` is any
    motion with ``duration`` and ``sample(times)`` (a ``Trajectory`` or a baseline of
    :mod:`deltaph.paper.section_4_3`). Returns the path written."""
    plt = _pyplot()
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection  # type: ignore[import-untyped]

    t = np.linspace(0.0, traj.duration, samples)
    p = np.asarray(traj.sample(t)[0])
    fig = plt.figure(figsize=(9, 9))
    ax = fig.add_subplot(projection="3d")
    ax.plot(p[:, 0], p[:, 1], p[:, 2], "b-", lw=2, label="platform path")
    pts = [p, np.zeros((1, 3))]
    for k, box in enumerate(cell.partitions):
        ax.add_collection3d(Poly3DCollection(_box_faces(box), facecolor="r", edgecolor="darkred", alpha=0.35))
        pts.append(np.array([box.min, box.max]))
        if k == 0:
            ax.plot([], [], "s", color="r", alpha=0.5, label="partitions")
    for q in (p[0], p[-1]):
        part = cell.part_at(tuple(q))
        if part.size != (0.0, 0.0, 0.0):
            ax.add_collection3d(Poly3DCollection(_box_faces(part), facecolor="orange", edgecolor="k", alpha=0.5))
    tool = np.asarray(cell.tool_offset)
    phi = np.linspace(0.0, 2 * np.pi, 60)
    ax.plot(robot.base_radius * np.cos(phi), robot.base_radius * np.sin(phi), np.zeros_like(phi), "k-", lw=1)
    for i, ti in enumerate(np.linspace(0.0, traj.duration, instants)):
        q = np.asarray(traj.sample([ti])[0])[0]
        base, elbow, joints = _robot_lines(robot, q)
        shade = str(0.15 + 0.6 * i / max(instants - 1, 1))
        for j in range(3):
            ax.plot(*np.stack([base[j], elbow[j]]).T, color=shade, lw=2.5)
            ax.plot(*np.stack([elbow[j], joints[j]]).T, color=shade, lw=1.2)
        ax.plot(*np.vstack([joints, joints[:1]]).T, color=shade, lw=2)
        if np.any(tool != 0.0):
            ax.plot(*np.stack([q, q + tool]).T, color=shade, lw=1)
        pts.append(np.vstack([base, elbow, joints]))
    allp = np.vstack(pts)
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    mid, half = 0.5 * (lo + hi), 0.5 * (hi - lo).max() * 1.05
    ax.set_xlim(mid[0] - half, mid[0] + half)
    ax.set_ylim(mid[1] - half, mid[1] + half)
    ax.set_zlim(mid[2] - half, mid[2] + half)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or f"cell: T = {traj.duration:.4f} s, robot at {instants} instants")
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_cell_xy(traj: Any, cell: Any, path: str | Path, samples: int = 600, title: str = "") -> Path:
    """The cell from above, equal axis scales (m): the partitions' footprints, the platform path,
    and the carried part's footprint swept along it (drawn at the samples). Returns the path
    written."""
    plt = _pyplot()
    t = np.linspace(0.0, traj.duration, samples)
    p = np.asarray(traj.sample(t)[0])
    fig, ax = plt.subplots(figsize=(8, 6))
    for k, box in enumerate(cell.partitions):
        lo, hi = box.min, box.max
        size = (max(hi[0] - lo[0], 1e-5), max(hi[1] - lo[1], 1e-5))
        ax.add_patch(plt.Rectangle((lo[0], lo[1]), *size, color="r", alpha=0.5, label="partitions" if k == 0 else None))
        ax.annotate(f"{k}: top z = {hi[2]:.3f}", ((lo[0] + hi[0]) / 2, hi[1]), fontsize=7, ha="center", va="bottom")
    part = cell.part_at(tuple(p[0]))
    if part.size[0] > 0 or part.size[1] > 0:
        for q in p[:: max(samples // 40, 1)]:
            b = cell.part_at(tuple(q))
            ax.add_patch(plt.Rectangle((b.min[0], b.min[1]), b.size[0], b.size[1], fill=False, color="orange", lw=0.5))
    ax.plot(p[:, 0], p[:, 1], "b-", lw=2, label="platform path")
    ax.plot([p[0, 0]], [p[0, 1]], "go", label="pick")
    ax.plot([p[-1, 0]], [p[-1, 1]], "ms", label="place")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title or "cell, top view")
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def reachable_outline(robot: DeltaRobot, z: float, extent: tuple[float, float, float, float], n: int = 160) -> tuple[Any, Any, Any]:
    """A grid (X, Y, mask) over ``extent`` = (x0, x1, y0, y1) at height ``z``: mask is 1 where
    ``robot.inverse`` reaches the point, 0 where not (contour it at 0.5 for the workspace outline)."""
    x0, x1, y0, y1 = extent
    xs, ys = np.linspace(x0, x1, n), np.linspace(y0, y1, n)
    mask = np.zeros((n, n))
    for i, y in enumerate(ys):
        for j, x in enumerate(xs):
            try:
                robot.inverse((float(x), float(y), float(z)))
                mask[i, j] = 1.0
            except ValueError:
                pass
    return xs, ys, mask


def plot_cycle_time_map(result: Any, robot: DeltaRobot | None, path: str | Path, title: str = "") -> Path:
    """Writes the PNG of :func:`cycle_time_map_figure` and returns the path written."""
    plt = _pyplot()
    fig = cycle_time_map_figure(result, robot, title)
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def cycle_time_map_figure(result: Any, robot: DeltaRobot | None, title: str = "") -> Any:
    """The figure of a ``deltaph.study.CycleTimeMap`` over the workspace: left, each pick point's
    mean picks per minute over the feasible places; right, each place point's over the feasible
    picks. A grid spread over x and y is a heatmap (grey: no feasible move; with ``robot``, the
    outline of the reachable workspace at the mean height of the points); a grid along one line (x
    or y of a single value) is a line plot against the coordinate that varies, with the spread
    over the other side's points shaded, since as a heatmap it is a thin strip. The legends sit
    below the axes, off the data. Returns the matplotlib figure."""
    plt = _pyplot()
    ppm = np.asarray(result.picks_per_minute, dtype=float)
    fig, axes = plt.subplots(1, 2, figsize=(12, 5.2), constrained_layout=True)
    finite = ppm[np.isfinite(ppm)]
    vmin, vmax = (float(finite.min()), float(finite.max())) if finite.size else (0.0, 1.0)
    images, sc = [], None
    for ax, pts, axis, name in ((axes[0], result.picks, 1, "pick"), (axes[1], result.places, 0, "place")):
        pts = np.asarray(pts, dtype=float)
        other = "places" if name == "pick" else "picks"
        k = _line_coordinate(pts)
        if k is not None:
            _map_line(ax, pts, ppm, axis, k, name, other)
        else:
            sc = _map_image(ax, pts, _mean_feasible(ppm, axis), robot, vmin, vmax, name)
            images.append(ax)
    if sc is not None:
        fig.colorbar(sc, ax=images, label="picks per minute (there and back, no dwell)")
    frac = float(np.isfinite(ppm).mean()) if ppm.size else 0.0
    fig.suptitle(title or f"cycle-time map ({result.method}): {ppm.shape[0]} × {ppm.shape[1]} moves, {100 * frac:.1f}% feasible")
    return fig


def _mean_feasible(ppm: Any, axis: int) -> Any:
    """The mean of ``ppm`` over ``axis``, over its finite (feasible) entries only; NaN where none is."""
    ok = np.isfinite(ppm)
    counts = ok.sum(axis=axis)
    total = np.where(ok, ppm, 0.0).sum(axis=axis)
    return np.where(counts > 0, total / np.maximum(counts, 1), np.nan)


def _line_coordinate(pts: Any) -> int | None:
    """The coordinate (0 x, 1 y, 2 z) to plot the points against when they do not spread over x
    and y (a grid axis of length 1: a line, or a single point): the one that varies most; None for
    a grid spread over x and y (a heatmap)."""
    spread = np.ptp(pts, axis=0) if len(pts) else np.zeros(3)
    if spread[0] > 0.0 and spread[1] > 0.0:
        return None
    return int(np.argmax(spread))


def _below(ax: Any, handles: Any = None) -> None:
    """The legend of ``ax`` under its x label, where it covers no data."""
    kw = {"loc": "upper center", "bbox_to_anchor": (0.5, -0.14), "ncol": 2, "fontsize": 8}
    if handles is None:
        ax.legend(**kw)
    else:
        ax.legend(handles=handles, **kw)


def _map_line(ax: Any, pts: Any, ppm: Any, axis: int, k: int, name: str, other: str) -> None:
    """One side of a 1-D map: the mean picks per minute of each of ``pts`` over the feasible
    ``other`` points against coordinate ``k``, the min-max over them shaded, and the points with
    no feasible move marked at the bottom."""
    coord = "xyz"[k]
    order = np.argsort(pts[:, k], kind="stable")
    c = pts[order, k]
    with warnings.catch_warnings():  # a point with no feasible move: an all-NaN slice, NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        lo, hi = np.nanmin(ppm, axis=axis)[order], np.nanmax(ppm, axis=axis)[order]
    mean = _mean_feasible(ppm, axis)[order]
    ax.fill_between(c, lo, hi, color="tab:blue", alpha=0.2, label=f"min - max over the feasible {other}")
    ax.plot(c, mean, "o-", color="tab:blue", label=f"mean over the feasible {other}")
    bad = ~np.isfinite(mean)
    if bad.any():
        ax.plot(
            c[bad], np.zeros(int(bad.sum())), "x", color="0.5", transform=ax.get_xaxis_transform(), clip_on=False, label="no feasible move"
        )
    ax.set_xlabel(f"{name} {coord} [m]")
    ax.set_ylabel("picks per minute (there and back, no dwell)")
    fixed = ", ".join(f"{'xyz'[j]} = {pts[0, j]:.3f}" for j in range(3) if j != k and np.ptp(pts[:, j]) == 0.0)
    ax.set_title(f"{name} points along {coord}" + (f" ({fixed} m)" if fixed else ""))
    ax.grid(alpha=0.3)
    _below(ax)


def _map_image(ax: Any, pts: Any, mean: Any, robot: DeltaRobot | None, vmin: float, vmax: float, name: str) -> Any:
    """One side of a 2-D map: ``pts`` as squares coloured by ``mean`` (grey where NaN), with the
    reachable outline of ``robot``. Returns the coloured scatter (for the colour bar)."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    span = max(float(np.ptp(pts[:, 0])), float(np.ptp(pts[:, 1])), 0.05)
    size = 4e4 * (span / max(np.sqrt(len(pts)), 1.0)) ** 2 / span**2
    bad = ~np.isfinite(mean)
    handles: list[Any] = []
    if bad.any():
        ax.scatter(pts[bad, 0], pts[bad, 1], c="0.8", marker="s", s=size)
        handles.append(Patch(color="0.8", label="no feasible move"))
    sc = ax.scatter(pts[~bad, 0], pts[~bad, 1], c=mean[~bad], cmap="viridis", vmin=vmin, vmax=vmax, marker="s", s=size)
    if robot is not None:
        z = float(pts[:, 2].mean())
        pad = 0.6 * span + 0.1
        cx, cy = float(pts[:, 0].mean()), float(pts[:, 1].mean())
        xs, ys, mask = reachable_outline(robot, z, (cx - pad, cx + pad, cy - pad, cy + pad), 120)
        edge = 0 < mask.sum() < mask.size
        if edge:
            ax.contour(xs, ys, mask, levels=[0.5], colors="crimson", linewidths=1.2)
        where = "" if edge else " (beyond the view)"
        handles.append(Line2D([], [], color="crimson", label=f"edge of the reachable workspace at z = {z:.3f} m{where}"))
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{name} points: mean picks/min over feasible moves")
    if handles:
        _below(ax, handles)
    return sc


def plot_planners(
    trajectories: dict[str, Trajectory],
    robot: DeltaRobot,
    path: str | Path,
    rate_hz: float = 1000.0,
    jerk_limit: float | None = None,
    title: str = "",
) -> Path:
    """Writes a PNG comparing planners on one task: the path speed ṡ against the arc length s
    (:func:`path_speed`), and the largest joint jerk over the three joints against time
    (:func:`joint_jerk_samples` at ``rate_hz``, log scale; ``jerk_limit`` in rad/s³ drawn dashed).
    ``trajectories`` maps each planner's label (legend, with its cycle time) to its motion.
    Returns the path written."""
    plt = _pyplot()
    fig, ax = plt.subplots(2, 1, figsize=(10, 8))
    for label, traj in trajectories.items():
        s, sd = path_speed(traj)
        ax[0].plot(s * 1e3, sd, label=f"{label}: T = {traj.duration:.4f} s")
        tm, jerk = joint_jerk_samples(traj, robot, rate_hz)
        ax[1].semilogy(tm, np.maximum(np.abs(jerk).max(axis=1), 1e-3), label=label)
    ax[0].set_xlabel("arc length s [mm]")
    ax[0].set_ylabel("path speed ṡ [m/s]")
    ax[0].legend(loc="upper right", fontsize=9)
    ax[0].grid(alpha=0.3)
    if jerk_limit is not None:
        ax[1].axhline(jerk_limit, color="r", ls="--", lw=1.0, label=f"jerk limit {jerk_limit:g} rad/s³")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel(f"max over joints |Δθ̈/Δt| at {rate_hz:g} Hz [rad/s³]")
    ax[1].legend(loc="upper right", fontsize=9)
    ax[1].grid(alpha=0.3, which="both")
    if title:
        ax[0].set_title(title)
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def plot_line_gantt(result: Any, path: str | Path, title: str = "") -> Path:
    """A Gantt chart of a line simulation (``Line.simulate``'s result): per station its jobs
    (approach to the pick, carry to the place, release), the parts missed as marks at the time they
    were seen, and each station's picks per minute."""
    plt = _pyplot()
    n = len(result.stations)
    fig, ax = plt.subplots(figsize=(11, 1.2 + 0.6 * (n + 1)))
    colors = {"approach": "tab:blue", "carry": "tab:orange", "release": "tab:green"}
    for k, st in enumerate(result.stations):
        for j in st.jobs:
            for name, a, b in (
                ("approach", j.depart_time, j.pick_time),
                ("carry", j.pick_time, j.place_time),
                ("release", j.place_time, j.end_time),
            ):
                if b > a:
                    ax.barh(k, b - a, left=a, height=0.6, color=colors[name], label=name)
    missed = [r.part.time for r in result.parts if r.picked_by is None]
    if missed:
        ax.plot(missed, [n] * len(missed), "rx", label="missed (seen at)")
    ax.set_yticks(range(n + 1), [f"station {k}\n{s.picks_per_minute:.0f}/min" for k, s in enumerate(result.stations)] + ["missed"])
    ax.set_ylim(n + 0.6, -0.6)
    ax.set_xlim(0, result.duration)
    ax.set_xlabel("time (s)")
    handles, labels = ax.get_legend_handles_labels()
    unique = dict(zip(labels, handles, strict=True))
    ax.legend(unique.values(), unique.keys(), loc="upper center", bbox_to_anchor=(0.5, -0.25 if n < 3 else -0.12), ncol=4, fontsize=8)
    head = f"{title}: " if title else ""
    ax.set_title(f"{head}{len(result.parts)} parts, {result.picks_per_minute:.1f} picks/min, {result.missed} missed")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)


def plot_line_sweep(sweep: Any, path: str | Path, title: str = "") -> Path:
    """Misses (% of parts) against belt speed, one line per arrival rate (``study.line_sweep``)."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for j, r in enumerate(sweep.rate_per_min):
        ax.plot(sweep.belt_speed, 100 * sweep.miss_rate[:, j], "o-", label=f"{r:g} parts/min")
    ax.axhline(0.5, color="grey", lw=0.8, ls=":", label="0.5 %")
    ax.set_xlabel("belt speed (m/s)")
    ax.set_ylabel("parts missed (%)")
    ax.set_title(title or "misses against belt speed")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return Path(path)
