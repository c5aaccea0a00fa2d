"""deltaph: pick-and-place trajectories for 3-DOF Delta robots.

PH-curve door paths under a clearance line, polynomial motion laws per phase, analytic Delta
kinematics, cycle-time optimisation under joint limits. SI units everywhere (m, s, rad).

The real-time work (kinematics, PH arc-length inversion, sampling, streaming) runs in the Rust
core ``deltaph._core``; this package adds configuration, optimisation, the CLI, plots and export.

The names below (``__all__``) are what a user builds (robot, task, limits, dynamics, cell,
options), the verbs (plan, optimise, check), the I/O and the errors. The rest is in modules:
``deltaph.types`` (the result types), ``deltaph.io`` (config, template, export, drives),
``deltaph.study`` (payload tables, cycle-time maps, design sweeps), ``deltaph.paper`` (the paper's
cells and its Section 4.3), ``deltaph.sim`` (the MuJoCo physics check), ``deltaph.plots``,
``deltaph.cycle``, ``deltaph.dynamics``, ``deltaph.limits``, ``deltaph.optimize`` and
``deltaph.cli``. ``deltaph.study``, ``deltaph.paper``, ``deltaph.sim`` and ``deltaph.plots`` are
attributes of ``deltaph`` imported on first use (``sim`` needs mujoco, ``plots`` matplotlib).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from deltaph import types as types
from deltaph._core import (
    Box,
    Cell,
    CollisionError,
    Conveyor,
    DeltaDynamics,
    DeltaphError,
    DeltaRobot,
    InvalidInputError,
    InvalidTaskError,
    JointLimits,
    MissedPartError,
    Part,
    PickPlace,
    ResourceError,
    SingularityError,
    UnreachableError,
    cycle_of,
    plan,
    plan_batch,
    plan_intercept,
    plan_intercept_sequence,
)
from deltaph._core import __version__ as __version__

# Also here, outside __all__ (their home is deltaph.analysis): the paper's joint-travel measures.
from deltaph.analysis import joint_travel as joint_travel
from deltaph.analysis import peak_joint_rates as peak_joint_rates
from deltaph.cycle import plan_cycle, standard_cycle
from deltaph.io.config import Config, ConfigError, load_config
from deltaph.io.export import plan_summary, to_joint_trajectory_msg, write_csv, write_json
from deltaph.limits import CartesianLimits, margins
from deltaph.line import Line, Station, arrivals
from deltaph.optimize import InfeasibleError, OptimizeOptions, optimize_p1, plan_time_optimal, sweep_p1

if TYPE_CHECKING:
    from deltaph import cli, dynamics, paper, plots, sim, study, view  # noqa: F401  (lazy attributes, for type checkers)


__all__ = [
    # what a user builds
    "Box",
    "CartesianLimits",
    "Cell",
    "Conveyor",
    "DeltaDynamics",
    "DeltaRobot",
    "JointLimits",
    "Line",
    "OptimizeOptions",
    "Part",
    "PickPlace",
    "Station",
    # the verbs
    "arrivals",
    "cycle_of",
    "margins",
    "optimize_p1",
    "plan",
    "plan_batch",
    "plan_cycle",
    "plan_intercept",
    "plan_intercept_sequence",
    "plan_time_optimal",
    "standard_cycle",
    "sweep_p1",
    # I/O
    "Config",
    "load_config",
    "plan_summary",
    "to_joint_trajectory_msg",
    "write_csv",
    "write_json",
    # errors
    "CollisionError",
    "ConfigError",
    "DeltaphError",
    "InfeasibleError",
    "InvalidInputError",
    "InvalidTaskError",
    "MissedPartError",
    "ResourceError",
    "SingularityError",
    "UnreachableError",
]

#: Submodules that are attributes of ``deltaph`` but imported only when first used: ``sim`` imports
#: mujoco, ``plots`` matplotlib, ``study`` may reach for dask, ``cli`` builds the parser.
_LAZY = frozenset({"cli", "dynamics", "paper", "plots", "sim", "study", "view"})


#: The native result types (``deltaph.types``): pyo3 gives every native class the module name
#: "deltaph", so their reprs, pickles and the docs' inspection look them up here, by that name.
_NATIVE_TYPES = frozenset(n for n in types.__all__ if getattr(getattr(types, n), "__module__", None) == "deltaph")


def __getattr__(name: str) -> Any:
    """``deltaph.study``, ``deltaph.paper``, ``deltaph.sim``, ... imported on first access; the
    native result types found where their ``__module__`` says (import them from ``deltaph.types``)."""
    if name in _LAZY:
        return importlib.import_module(f"deltaph.{name}")
    if name in _NATIVE_TYPES:
        return getattr(types, name)
    raise AttributeError(f"module 'deltaph' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names and the native result types; the lazy submodules only once imported, so
    that listing ``deltaph`` (a completer, the docs' inspection) does not import mujoco."""
    return sorted(set(globals()) | _NATIVE_TYPES)
