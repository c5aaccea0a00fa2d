"""TOML cell configuration: ``[robot]`` and ``[task]``, and the optional ``[limits]``,
``[optimize]``, ``[dynamics]``, ``[tcp_limits]``, ``[cell]``, ``[drive]``, ``[cycle]``,
``[conveyor]``, ``[line]`` and ``[arrivals]`` tables, SI units.

Example (the paper's Case 1 cell; see ``examples/*.toml``)::

    [robot]                      # m, rad; arm_angles optional (default eq. 2: arm 1 along +x)
    base_radius = 0.150
    platform_radius = 0.051
    upper_arm = 0.325
    lower_arm = 0.800
    arm_angles = [0.0, 2.0943951023931953, 4.1887902047863905]

    [task]                       # m, m/s²
    pick = [-0.140, 0.0, -0.780]
    place = [0.140, 0.0, -0.775]
    clearance_z = -0.750
    transition = 0.020
    vertical_accel = 15.0
    horizontal_accel = 30.0

    [limits]                     # optional; rad, rad/s, rad/s²: x, [lo, hi], or three of either
    position = 0.6
    velocity = 4.0
    acceleration = 70.0

    [dynamics]                   # optional; kg, kg·m², m (deltaph.DeltaDynamics parameters)
    arm_inertia = 0.025          # also arm_mass, arm_com, elbow_mass, forearm_mass, platform_mass,
                                 # and optionally payload, forearm_split, gravity

    [optimize]                   # optional; defaults from deltaph.OptimizeOptions
    p1 = "auto"                  # or a number in [0, 1e6]
    p2 = 0.5                     # optional, default p2 = p1 (not allowed with p1 = "auto")
    bounds = [0.05, 2.0]
    method = "interior-point"    # or "bracket" (both the paper planner), or "time-optimal"
    rate_hz = 1000.0             # (0, 1e6] Hz
    nodes = 300                  # optional; the time-optimal planner's grid (8 to 100000), wherever it plans

    [tcp_limits]                 # optional; the tool point's speed (m/s), acceleration (m/s²), jerk (m/s³)
    speed = 2.0

    [cell]                       # optional; m. The CLI plan/check then verify the clearance
    tool_offset = [0.0, 0.0, -0.02]   # the tool frame from the platform centre
    margin = 0.005
    [[cell.partitions]]          # one table per partition (axis-aligned box)
    min = [-0.15, -0.2, -0.85]
    max = [-0.13, 0.2, -0.76]
    [cell.part]                  # the carried part in the tool frame
    min = [-0.01, -0.01, -0.02]
    max = [0.01, 0.01, 0.0]

    [drive]                      # optional; how the drives count (deltaph.io.DriveConvention)
    offset = [0.0, 0.0, 0.0]     # rad: theta_drive = direction*theta + offset
    direction = [1, 1, 1]        # +1 or -1 per joint
    joint_names = ["j1", "j2", "j3"]   # names in the ROS JointTrajectory

    [cycle]                      # optional; `deltaph cycle`: a sequence of picks (deltaph.plan_cycle)
    dwell = 0.05                 # s at each pick and place
    returning = true             # back to the first pick, ready to repeat
    method = "paper"            # default: "time-optimal" when [optimize] method is, else "paper"
    [[cycle.moves]]              # transition, accelerations (and clearance_z without [cell]) from [task]
    pick = [-0.1, 0.0, -0.8]
    place = [0.1, 0.0, -0.8]

    [conveyor]                   # optional; `deltaph intercept`: parts on a moving belt
    direction = [1.0, 0.0, 0.0]  # horizontal, normalised
    speed = 0.3                  # m/s
    grip = 0.05                  # s the tool follows the part (and release: the place)
    method = "time-optimal"      # or "paper" (with [optimize] p1 and [task] accelerations)
    detections = "parts.csv"     # a camera's CSV (time, x, y, z), relative to this file; or
    [[conveyor.parts]]           # one table per part: where and when it was seen
    position = [-0.3, 0.02, -0.8]
    time = 0.0

    [line]                       # optional; `deltaph line`: stations along the [conveyor] belt
    strategy = "first-come"      # or "nearest", "share" (with shares = [...] per station)
    duration = 60.0              # s simulated
    link_clearance = 0.05        # m kept between two stations' link centrelines (radii + margin)
    avoid_collisions = true      # a station does not take a part it would reach for into another's way
    [[line.stations]]            # the config's robot, limits and door at origin (line coordinates)
    origin = [0.0, 0.0, 0.0]
    place = [0.15, -0.12, -0.78] # line coordinates (default: [task] place + origin)

    [arrivals]                   # optional; random parts for `deltaph line` (else the belt's parts)
    rate_per_min = 150.0
    start = [-0.6, 0.0, -0.8]    # where the camera sees them (line coordinates)
    lateral = [-0.08, 0.08]      # m across the belt
    seed = 5

A top-level ``version = 1`` is accepted (the schema version); nothing else outside the tables.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from deltaph._core import (
    Box,
    Cell,
    Conveyor,
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    JointLimits,
    Part,
    PickPlace,
    Trajectory,
)
from deltaph.dynamics import OPTIONAL as DYNAMICS_OPTIONAL
from deltaph.dynamics import REQUIRED as DYNAMICS_REQUIRED
from deltaph.io.drive import DriveConvention
from deltaph.limits import CartesianLimits, Margin, margins
from deltaph.optimize import OptimizeOptions

if TYPE_CHECKING:
    from deltaph.cycle import CycleResult

SCHEMA_VERSION = 1

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib


class ConfigError(InvalidInputError):
    """A configuration file that cannot be used; the message names the file, the key and the fix."""


@dataclass(frozen=True)
class Config:
    """A validated cell: the robot, the task, the limits (or None) and the optimiser options."""

    robot: DeltaRobot
    task: PickPlace
    limits: JointLimits | None
    optimize: OptimizeOptions
    path: Path
    dynamics: DeltaDynamics | None = None
    cell: Cell | None = None
    drive: DriveConvention | None = None
    cycle: CycleSpec | None = None
    tcp: CartesianLimits | None = None
    conveyor: ConveyorSpec | None = None
    line: LineSpec | None = None
    arrivals: ArrivalsSpec | None = None

    def margins(self, traj: Trajectory, rate_hz: float | None = None) -> list[Margin]:
        """Every margin of this config's limits (joint, torque with ``dynamics``, TCP) on ``traj`` at
        ``rate_hz`` (default ``optimize.rate_hz``), most used first; none without ``[limits]``."""
        if self.limits is None:
            return []
        rate = self.optimize.rate_hz if rate_hz is None else rate_hz
        return margins(traj, self.robot, self.limits, rate, self.dynamics, self.tcp)

    def plan_cycle(self, rate_hz: float | None = None) -> CycleResult:
        """The ``[cycle]`` planned as ``deltaph cycle`` plans it (``deltaph.plan_cycle`` with this
        config's robot, cell, limits, dynamics, TCP limits and ``[task]`` transition and
        accelerations; with ``method = "paper"`` and a fixed ``optimize.p1``, every move at that
        p1 and ``optimize.p2`` instead of p1 optimised under the limits), checked for reachability
        and clearance at ``rate_hz`` (default ``optimize.rate_hz``).

        Raises:
            ConfigError: the config has no ``[cycle]`` table.
            CollisionError: the carried part hits a partition of ``[cell]``.
        """
        from deltaph.cycle import plan_cycle

        if self.cycle is None:
            raise ConfigError(f"{self.path}: planning a cycle needs a [cycle] table with [[cycle.moves]] (pick, place)")
        t, spec = self.task, self.cycle
        # The paper's laws at [optimize] p1 when it is fixed; else p1 optimised under [limits]
        # (the time-optimal planner always plans under them).
        fixed = float(self.optimize.p1) if spec.method == "paper" and self.optimize.p1 != "auto" else None
        return plan_cycle(
            self.robot,
            spec.moves,  # type: ignore[arg-type]
            cell=self.cell,
            limits=None if fixed is not None else self.limits,
            p1=fixed,
            p2=self.optimize.p2 if fixed is not None else None,
            transition=t.transition,
            dwell=spec.dwell,
            method=spec.method,
            returning=spec.returning,
            vertical_accel=t.vertical_accel,
            horizontal_accel=t.horizontal_accel,
            clearance_z=None if self.cell is not None else t.clearance_z,
            dynamics=self.dynamics,
            rate_hz=self.optimize.rate_hz if rate_hz is None else rate_hz,
            tcp=self.tcp,
            nodes=self.optimize.nodes if spec.method == "time-optimal" else None,
        )


@dataclass(frozen=True)
class CycleSpec:
    """The ``[cycle]`` table: the (pick, place) pairs of ``[[cycle.moves]]`` and the
    ``plan_cycle`` options."""

    moves: list[tuple[tuple[float, ...], tuple[float, ...]]]
    dwell: float = 0.05
    returning: bool = True
    method: str = "paper"


@dataclass(frozen=True)
class ConveyorSpec:
    """The ``[conveyor]`` table: the belt, its parts (from ``[[conveyor.parts]]`` or the
    ``detections`` CSV), the grip and release times and the planner of each move."""

    belt: Conveyor
    parts: list[Part]
    grip: float = 0.05
    release: float = 0.0
    method: str = "time-optimal"


@dataclass(frozen=True)
class StationSpec:
    """One ``[[line.stations]]`` table (line coordinates, m)."""

    origin: tuple[float, ...]
    place: tuple[float, ...] | None = None


@dataclass(frozen=True)
class LineSpec:
    """The ``[line]`` table: the stations, how they share the parts, the simulated time."""

    stations: list[StationSpec]
    strategy: str = "first-come"
    shares: tuple[float, ...] | None = None
    duration: float | None = None
    link_clearance: float | None = None
    avoid_collisions: bool = True


@dataclass(frozen=True)
class ArrivalsSpec:
    """The ``[arrivals]`` table: Poisson arrivals (``deltaph.arrivals``)."""

    rate_per_min: float
    start: tuple[float, ...]
    lateral: tuple[float, ...] = (0.0, 0.0)
    duration: float | None = None
    seed: int | None = None


_REQUIRED = {
    "robot": ("base_radius", "platform_radius", "upper_arm", "lower_arm"),
    "task": ("pick", "place", "clearance_z", "transition", "vertical_accel", "horizontal_accel"),
    "limits": ("position", "velocity", "acceleration"),
    "optimize": (),
    "dynamics": DYNAMICS_REQUIRED,
    "cell": (),
    "drive": (),
    "cycle": ("moves",),
    "tcp_limits": (),
    "conveyor": ("direction", "speed"),
    "line": ("stations",),
    "arrivals": ("rate_per_min", "start"),
}
_OPTIONAL = {
    "robot": ("arm_angles",),
    "task": (),
    "limits": ("jerk", "torque"),
    "optimize": ("p1", "p2", "bounds", "method", "rate_hz", "nodes"),
    "dynamics": DYNAMICS_OPTIONAL,
    "cell": ("partitions", "part", "tool_offset", "margin"),
    "drive": ("offset", "direction", "joint_names"),
    "cycle": ("dwell", "returning", "method"),
    "tcp_limits": ("speed", "acceleration", "jerk"),
    "conveyor": ("grip", "release", "method", "parts", "detections"),
    "line": ("strategy", "shares", "duration", "link_clearance", "avoid_collisions"),
    "arrivals": ("lateral", "duration", "seed"),
}


def _show(v: Any, limit: int = 60) -> str:
    """``repr(v)`` for a message, shortened (a deeply nested or long value is not pasted whole)."""
    try:
        r = repr(v)
    except (RecursionError, ValueError):
        return f"a {type(v).__name__}"
    return r if len(r) <= limit else f"{r[: limit - 20]}… ({len(r)} characters)"


def _number(path: Path, key: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ConfigError(f"{path}: {key} must be a finite number, got {_show(v)}")
    return float(v)


def _vector(path: Path, key: str, v: Any, n: int) -> tuple[float, ...]:
    if not isinstance(v, list) or len(v) != n:
        raise ConfigError(f"{path}: {key} must be a list of {n} numbers, got {_show(v)}")
    return tuple(_number(path, f"{key}[{i}]", x) for i, x in enumerate(v))


def _limit(path: Path, key: str, v: Any) -> Any:
    """A limit: a number, [lo, hi], or a list of three numbers or pairs (validated by JointLimits)."""
    if isinstance(v, list):
        return [_limit(path, f"{key}[{i}]", x) if isinstance(x, list) else _number(path, f"{key}[{i}]", x) for i, x in enumerate(v)]
    return _number(path, key, v)


#: Largest config file read (bytes): a cell's TOML is a few kB; more is not a config (or /dev/zero).
MAX_CONFIG_BYTES = 16 * 1024 * 1024


def _read(path: Path) -> dict[str, Any]:
    try:
        with path.open("rb") as f:
            data = f.read(MAX_CONFIG_BYTES + 1)
        if len(data) > MAX_CONFIG_BYTES:
            raise ConfigError(f"{path}: larger than {MAX_CONFIG_BYTES // (1024 * 1024)} MB, which no cell config is; give the TOML file")
        return tomllib.loads(data.decode("utf-8"))
    except ConfigError:
        raise
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"{path}: is a folder, not a TOML file") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read it ({e.strerror})") from None
    except UnicodeDecodeError as e:
        raise ConfigError(f"{path}: not UTF-8 text (byte {e.start}); save the file as UTF-8") from None
    except tomllib.TOMLDecodeError as e:
        raise ConfigError(f"{path}: not valid TOML ({e})") from None
    except RecursionError:
        raise ConfigError(f"{path}: nested too deeply to read (arrays or tables inside each other hundreds of levels deep)") from None
    except (MemoryError, ValueError) as e:
        raise ConfigError(f"{path}: cannot be read as TOML ({type(e).__name__}: {e})") from None


def _tables(path: Path, raw: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """The known tables, each checked for unknown and missing keys."""
    version = raw.pop("version", SCHEMA_VERSION)
    if version != SCHEMA_VERSION or isinstance(version, bool):
        raise ConfigError(f"{path}: version = {_show(version)} is not supported; this deltaph reads version = {SCHEMA_VERSION}")
    for table in raw:
        if table not in _REQUIRED:
            what = f"table [{table}]" if isinstance(raw[table], dict) else f"top-level key {_show(table)}"
            raise ConfigError(
                f"{path}: unknown {what}; expected version and the tables [robot], [task], [limits], [optimize], [dynamics], "
                "[cell], [drive], [cycle], [tcp_limits], [conveyor], [line] and [arrivals]"
            )
    tables: dict[str, dict[str, Any]] = {}
    for table in _REQUIRED:
        t = raw.get(table)
        if t is None:
            if table in ("robot", "task"):
                raise ConfigError(f"{path}: missing table [{table}] with keys {', '.join(_REQUIRED[table])}")
            continue
        if not isinstance(t, dict):
            raise ConfigError(f"{path}: {table} must be a table ([{table}]), got {_show(t)}")
        allowed = _REQUIRED[table] + _OPTIONAL[table]
        for key in t:
            if key not in allowed:
                raise ConfigError(f"{path}: unknown key {table}.{key}; [{table}] takes {', '.join(allowed)}")
        for key in _REQUIRED[table]:
            if key not in t:
                raise ConfigError(f"{path}: missing key {table}.{key}")
        tables[table] = t
    return tables


def _robot(path: Path, r: dict[str, Any]) -> DeltaRobot:
    args: dict[str, Any] = {k: _number(path, f"robot.{k}", r[k]) for k in _REQUIRED["robot"]}
    if "arm_angles" in r:
        args["arm_angles"] = _vector(path, "robot.arm_angles", r["arm_angles"], 3)
    try:
        return DeltaRobot(**args)
    except DeltaphError as e:
        raise ConfigError(f"{path}: [robot]: {e}") from None


def _task(path: Path, t: dict[str, Any]) -> PickPlace:
    args: dict[str, Any] = {"pick": _vector(path, "task.pick", t["pick"], 3), "place": _vector(path, "task.place", t["place"], 3)}
    for k in ("clearance_z", "transition", "vertical_accel", "horizontal_accel"):
        args[k] = _number(path, f"task.{k}", t[k])
    try:
        return PickPlace(**args)
    except DeltaphError as e:
        raise ConfigError(f"{path}: [task]: {e}") from None


def _limits(path: Path, lt: dict[str, Any]) -> JointLimits:
    try:
        return JointLimits(**{k: _limit(path, f"limits.{k}", v) for k, v in lt.items()})
    except ConfigError:
        raise
    except DeltaphError as e:
        raise ConfigError(f"{path}: limits.{e}") from None
    except TypeError as e:
        raise ConfigError(f"{path}: [limits]: {e}") from None


def _dynamics(path: Path, d: dict[str, Any]) -> DeltaDynamics:
    try:
        return DeltaDynamics(**{k: _number(path, f"dynamics.{k}", v) for k, v in d.items()})
    except DeltaphError as e:
        raise ConfigError(f"{path}: [dynamics]: {e}") from None


def _optimize(path: Path, o: dict[str, Any]) -> OptimizeOptions:
    """The [optimize] table, validated by ``OptimizeOptions`` (the one home of its rules)."""
    args: dict[str, Any] = {}
    for key, v in o.items():
        if key == "bounds":
            args[key] = _vector(path, "optimize.bounds", v, 2)
        elif key in ("method", "nodes") or (key == "p1" and v == "auto"):
            args[key] = v
        else:
            args[key] = _number(path, f"optimize.{key}", v)
    try:
        return OptimizeOptions(**args)
    except DeltaphError as e:
        raise ConfigError(f"{path}: optimize.{e}") from None


def _box(path: Path, key: str, b: Any) -> Box:
    if not isinstance(b, dict) or set(b) != {"min", "max"}:
        raise ConfigError(f"{path}: {key} must be a table with exactly min = [x, y, z] and max = [x, y, z] (m), got {_show(b)}")
    try:
        return Box(min=_vector(path, f"{key}.min", b["min"], 3), max=_vector(path, f"{key}.max", b["max"], 3))
    except DeltaphError as e:
        raise ConfigError(f"{path}: {key}: {e}") from None


def _cell(path: Path, c: dict[str, Any]) -> Cell:
    parts = c.get("partitions", [])
    if not isinstance(parts, list):
        raise ConfigError(f"{path}: cell.partitions must be an array of tables ([[cell.partitions]] with min and max), got {_show(parts)}")
    boxes = [_box(path, f"cell.partitions[{i}]", b) for i, b in enumerate(parts)]
    part = _box(path, "cell.part", c["part"]) if "part" in c else None
    tx, ty, tz = _vector(path, "cell.tool_offset", c["tool_offset"], 3) if "tool_offset" in c else (0.0, 0.0, 0.0)
    tool = (tx, ty, tz)
    margin = _number(path, "cell.margin", c["margin"]) if "margin" in c else 0.0
    try:
        return Cell(boxes, part=part, tool_offset=tool, margin=margin)
    except DeltaphError as e:
        raise ConfigError(f"{path}: [cell]: {e}") from None


def _drive(path: Path, d: dict[str, Any]) -> DriveConvention:
    args: dict[str, Any] = {}
    if "offset" in d:
        args["offset"] = _vector(path, "drive.offset", d["offset"], 3)
    if "direction" in d:
        v = d["direction"]
        if not isinstance(v, list) or len(v) != 3 or not all(x in (1, -1) and not isinstance(x, bool) for x in v):
            raise ConfigError(f"{path}: drive.direction must be a list of three of 1 or -1, got {_show(v)}")
        args["direction"] = tuple(int(x) for x in v)
    if "joint_names" in d:
        v = d["joint_names"]
        if not isinstance(v, list) or len(v) != 3 or not all(isinstance(x, str) for x in v):
            raise ConfigError(f"{path}: drive.joint_names must be a list of three strings, got {_show(v)}")
        args["joint_names"] = tuple(v)
    try:
        return DriveConvention(**args)
    except DeltaphError as e:
        raise ConfigError(f"{path}: [drive]: {e}") from None


def _cycle(path: Path, c: dict[str, Any], optimize: OptimizeOptions) -> CycleSpec:
    moves = c["moves"]
    if not isinstance(moves, list) or not moves:
        raise ConfigError(f"{path}: cycle.moves must be one or more [[cycle.moves]] tables with pick and place")
    pairs = []
    for i, m in enumerate(moves):
        if not isinstance(m, dict) or set(m) != {"pick", "place"}:
            raise ConfigError(f"{path}: cycle.moves[{i}] must have exactly pick = [x, y, z] and place = [x, y, z] (m), got {_show(m)}")
        pairs.append((_vector(path, f"cycle.moves[{i}].pick", m["pick"], 3), _vector(path, f"cycle.moves[{i}].place", m["place"], 3)))
    dwell = _number(path, "cycle.dwell", c["dwell"]) if "dwell" in c else 0.05
    returning = c.get("returning", True)
    if not isinstance(returning, bool):
        raise ConfigError(f"{path}: cycle.returning must be true or false, got {_show(returning)}")
    # Without its own method the cycle plans as [optimize] says: the time-optimal planner there
    # plans the cycle's moves too.
    method = c.get("method", "time-optimal" if optimize.method == "time-optimal" else "paper")
    if method not in ("paper", "time-optimal"):
        raise ConfigError(f'{path}: cycle.method must be "paper" or "time-optimal", got {_show(method)}')
    return CycleSpec(pairs, dwell, returning, method)


def _conveyor(path: Path, c: dict[str, Any]) -> ConveyorSpec:
    from deltaph.line import read_detections

    try:
        belt = Conveyor(direction=_vector(path, "conveyor.direction", c["direction"], 3), speed=_number(path, "conveyor.speed", c["speed"]))
    except DeltaphError as e:
        raise ConfigError(f"{path}: [conveyor]: {e}") from None
    if "parts" in c and "detections" in c:
        raise ConfigError(f"{path}: [conveyor] takes parts ([[conveyor.parts]]) or detections (a CSV), not both")
    parts: list[Part] = []
    if "detections" in c:
        if not isinstance(c["detections"], str):
            raise ConfigError(f"{path}: conveyor.detections must be a file name (a CSV of time, x, y, z), got {_show(c['detections'])}")
        csv_path = (path.parent / c["detections"]).resolve()
        try:
            parts = read_detections(csv_path, belt)
        except OSError as e:
            raise ConfigError(f"{path}: conveyor.detections: cannot read {csv_path} ({e.strerror or e})") from None
        except DeltaphError as e:
            raise ConfigError(f"{path}: conveyor.detections: {e}") from None
    for i, p in enumerate(c.get("parts", [])):
        if not isinstance(p, dict) or not set(p) <= {"position", "time"} or "position" not in p:
            raise ConfigError(f"{path}: conveyor.parts[{i}] must have position = [x, y, z] (m) and time (s), got {_show(p)}")
        try:
            pos = _vector(path, f"conveyor.parts[{i}].position", p["position"], 3)
            parts.append(Part(position=pos, time=_number(path, f"conveyor.parts[{i}].time", p.get("time", 0.0)), conveyor=belt))
        except DeltaphError as e:
            raise ConfigError(f"{path}: conveyor.parts[{i}]: {e}") from None
    method = c.get("method", "time-optimal")
    if method not in ("paper", "time-optimal"):
        raise ConfigError(f'{path}: conveyor.method must be "time-optimal" or "paper", got {_show(method)}')
    grip = _number(path, "conveyor.grip", c["grip"]) if "grip" in c else 0.05
    release = _number(path, "conveyor.release", c["release"]) if "release" in c else 0.0
    return ConveyorSpec(belt, parts, grip, release, method)


def _line(path: Path, c: dict[str, Any]) -> LineSpec:
    from deltaph.line import STRATEGIES

    stations = c["stations"]
    if not isinstance(stations, list) or not stations:
        raise ConfigError(f"{path}: line.stations must be one or more [[line.stations]] tables with origin (and place)")
    specs = []
    for i, st in enumerate(stations):
        if not isinstance(st, dict) or "origin" not in st or not set(st) <= {"origin", "place"}:
            raise ConfigError(
                f"{path}: line.stations[{i}] must have origin = [x, y, z] and optionally place = [x, y, z] (m), got {_show(st)}"
            )
        place = _vector(path, f"line.stations[{i}].place", st["place"], 3) if "place" in st else None
        specs.append(StationSpec(_vector(path, f"line.stations[{i}].origin", st["origin"], 3), place))
    strategy = c.get("strategy", "first-come")
    if strategy not in STRATEGIES:
        raise ConfigError(f"{path}: line.strategy must be one of {', '.join(STRATEGIES)}, got {_show(strategy)}")
    shares = _vector(path, "line.shares", c["shares"], len(specs)) if "shares" in c else None
    duration = _number(path, "line.duration", c["duration"]) if "duration" in c else None
    clearance = _number(path, "line.link_clearance", c["link_clearance"]) if "link_clearance" in c else None
    avoid = c.get("avoid_collisions", True)
    if not isinstance(avoid, bool):
        raise ConfigError(f"{path}: line.avoid_collisions must be true or false, got {_show(avoid)}")
    return LineSpec(specs, strategy, shares, duration, clearance, avoid)


def _arrivals(path: Path, a: dict[str, Any]) -> ArrivalsSpec:
    seed = a.get("seed")
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ConfigError(f"{path}: arrivals.seed must be an integer >= 0, got {_show(seed)}")
    return ArrivalsSpec(
        rate_per_min=_number(path, "arrivals.rate_per_min", a["rate_per_min"]),
        start=_vector(path, "arrivals.start", a["start"], 3),
        lateral=_vector(path, "arrivals.lateral", a["lateral"], 2) if "lateral" in a else (0.0, 0.0),
        duration=_number(path, "arrivals.duration", a["duration"]) if "duration" in a else None,
        seed=seed,
    )


def load_config(path: str | Path) -> Config:
    """Reads and validates a cell configuration; every problem is a ``ConfigError`` naming the
    file, the key and the expected form.

    The schema is in this module's docstring and on the docs' "TOML schema" page; ``deltaph init``
    writes a commented template.

    Args:
        path: the TOML file.

    Returns:
        A ``Config``: ``robot``, ``task``, ``limits``, ``optimize``, ``path``, and for each optional
        table its value or None: ``dynamics``, ``cell`` (a ``Cell``), ``drive``, ``cycle`` (a
        ``CycleSpec``: ``moves``, ``dwell``, ``returning``, ``method``, the arguments of
        ``plan_cycle``), ``tcp`` (``[tcp_limits]``), ``conveyor``, ``line``, ``arrivals``.

    Raises:
        ConfigError: a missing file, invalid TOML, an unknown table or key, a missing key, a value of
            the wrong form, or values the robot, task, limits or optimiser refuse.

    Examples:
        >>> import deltaph.paper
        >>> from pathlib import Path
        >>> _ = Path("cell.toml").write_text(deltaph.paper.path("case2").read_text())
        >>> cfg = deltaph.load_config("cell.toml")
        >>> cfg.task.case, cfg.optimize.p1
        (2, 'auto')
    """
    path = Path(path)
    try:
        return _load(path)
    except RecursionError:
        raise ConfigError(
            f"{path}: a value nested too deeply (lists inside lists hundreds of levels deep); give plain numbers and lists"
        ) from None


def _load(path: Path) -> Config:
    """``load_config`` on ``path``."""
    tables = _tables(path, _read(path))
    robot = _robot(path, tables["robot"])
    task = _task(path, tables["task"])
    limits = _limits(path, tables["limits"]) if "limits" in tables else None
    opt = _optimize(path, tables["optimize"]) if "optimize" in tables else OptimizeOptions()
    if opt.p1 == "auto" and limits is None:
        raise ConfigError(
            f'{path}: optimize.p1 = "auto" (the default) needs a [limits] table with position, velocity and acceleration; '
            "add one or set optimize.p1 to a number"
        )
    dynamics = _dynamics(path, tables["dynamics"]) if "dynamics" in tables else None
    if limits is not None and limits.torque is not None and dynamics is None:
        raise ConfigError(f"{path}: limits.torque needs a [dynamics] table (the masses and inertias the torques come from)")
    cell = _cell(path, tables["cell"]) if "cell" in tables else None
    drive = _drive(path, tables["drive"]) if "drive" in tables else None
    cycle = _cycle(path, tables["cycle"], opt) if "cycle" in tables else None
    tcp = None
    if "tcp_limits" in tables:
        try:
            tcp = CartesianLimits(**{k: _number(path, f"tcp_limits.{k}", v) for k, v in tables["tcp_limits"].items()})
        except DeltaphError as e:
            raise ConfigError(f"{path}: [tcp_limits]: {e}") from None
    conveyor = _conveyor(path, tables["conveyor"]) if "conveyor" in tables else None
    line = _line(path, tables["line"]) if "line" in tables else None
    arrivals = _arrivals(path, tables["arrivals"]) if "arrivals" in tables else None
    if (line is not None or arrivals is not None) and conveyor is None:
        raise ConfigError(f"{path}: [line] and [arrivals] need a [conveyor] table (the infeed belt: direction, speed)")
    return Config(robot, task, limits, opt, path, dynamics, cell, drive, cycle, tcp, conveyor, line, arrivals)
