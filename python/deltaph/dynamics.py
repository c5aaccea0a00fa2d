"""The lumped dynamic model's parameters named once, and the joint servo loop tuned on it.

``DeltaDynamics`` is the Rust core's (Codourey's lumped model: the motor torques of a planned
motion). Its nine parameters are named here and nowhere else in Python: the TOML ``[dynamics]``
table, the copies with one parameter changed (``replace``) and the tests read ``PARAMETERS``.
The default joint loop of the physics check (``deltaph sim``, ``examples/07_physics_check.py``) is
``pd_gains``: critically damped at ``PD_BANDWIDTH_HZ`` on the lumped arm inertia.
"""

from __future__ import annotations

import math

from deltaph._core import DeltaDynamics, DeltaRobot

__all__ = ["OPTIONAL", "PARAMETERS", "PD_BANDWIDTH_HZ", "REQUIRED", "parameters", "pd_gains", "replace"]

#: The parameters of ``DeltaDynamics(...)`` in its positional order (kg·m², kg, m, kg, kg, kg, kg,
#: share, m/s²): the order of ``DeltaDynamics.__reduce__``, so a pickle and a keyword call agree.
PARAMETERS = (
    "arm_inertia",
    "arm_mass",
    "arm_com",
    "elbow_mass",
    "forearm_mass",
    "platform_mass",
    "payload",
    "forearm_split",
    "gravity",
)
#: The parameters without a default: a ``[dynamics]`` table must give each of them.
REQUIRED = PARAMETERS[:6]
#: The parameters with a default (payload 0 kg, forearm_split 2/3, gravity 9.81 m/s²).
OPTIONAL = PARAMETERS[6:]


def parameters(dyn: DeltaDynamics) -> dict[str, float]:
    """Every parameter of ``dyn`` by name (``PARAMETERS`` order), defaults included.

    Examples:
        >>> dyn = deltaph.DeltaDynamics(arm_inertia=0.025, arm_mass=0.5, arm_com=0.14, elbow_mass=0.05,
        ...                             forearm_mass=0.2, platform_mass=0.3)
        >>> deltaph.dynamics.parameters(dyn)["gravity"]
        9.81
    """
    return {name: float(getattr(dyn, name)) for name in PARAMETERS}


def replace(dyn: DeltaDynamics, **changes: float) -> DeltaDynamics:
    """A copy of ``dyn`` with the ``changes`` (e.g. ``forearm_split=0.5``), validated as any new one.

    Raises:
        TypeError: a name that is not one of ``PARAMETERS``.
        InvalidInputError: a value ``DeltaDynamics`` refuses (named).
    """
    unknown = sorted(set(changes) - set(PARAMETERS))
    if unknown:
        raise TypeError(f"DeltaDynamics has no parameter {', '.join(unknown)}; the parameters are {', '.join(PARAMETERS)}")
    return DeltaDynamics(**{**parameters(dyn), **changes})


#: The bandwidth (Hz) of the default joint loop of the physics check.
PD_BANDWIDTH_HZ = 10.0


def pd_gains(robot: DeltaRobot, dyn: DeltaDynamics, bandwidth_hz: float = PD_BANDWIDTH_HZ) -> tuple[float, float]:
    """PD gains (kp in N·m/rad, kd in N·m·s/rad) of a critically damped joint loop at ``bandwidth_hz``
    on the lumped arm inertia I_b of ``dyn``: kp = I_b·ω², kd = 2·I_b·ω with ω = 2π·bandwidth_hz."""
    w = 2 * math.pi * bandwidth_hz
    inertia = dyn.arm_lumped_inertia(robot)
    return inertia * w * w, 2 * inertia * w
