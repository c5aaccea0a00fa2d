"""The paper's cells, from the one source: the TOML files shipped in ``deltaph/paper/cells``
(linked from ``examples/``), its assumed masses, and its Section 4.3 comparison rebuilt
(:mod:`deltaph.paper.section_4_3`, ``compare_section_4_3``).

- ``case1``: Section 4.1 Case 1 on the Section 4.2 robot under the limits of eq. (49), mounted as
  the paper evidently ran it (arm 1 perpendicular to the motion): feasible, p1* ≈ 0.46.
- ``case1_eq2_mounting``: the same with eq. (2)'s arm angles (arm 1 along the motion): infeasible,
  the example of the infeasibility diagnosis.
- ``case2``: Case 2 under eq. (50).

The paper gives no masses. ``assumed_dynamics`` and ``ASSUMED_TORQUE`` are invented but plausible
ones for its robot (stated below), so that the dynamics, the payload study and the physics check
can run on the paper's cells; figures from them are illustrations, not the paper's.
"""

from __future__ import annotations

from pathlib import Path

from deltaph._core import DeltaDynamics
from deltaph.io.config import Config, load_config
from deltaph.paper.section_4_3 import ComparisonResult, MethodResult, compare_section_4_3

CELLS_DIR = Path(__file__).with_name("cells")
__all__ = [
    "ASSUMED_TORQUE",
    "CELLS_DIR",
    "NAMES",
    "OTHER",
    "ComparisonResult",
    "MethodResult",
    "assumed_dynamics",
    "cell",
    "cells",
    "compare_section_4_3",
    "path",
]
NAMES = ("case1", "case1_eq2_mounting", "case2")
#: Shipped cells that are not the paper's: ``autonox_rl5``, an industrial Delta with public dynamic
#: parameters on the 25/305/25 mm cycle.
OTHER = ("autonox_rl5",)


def path(name: str) -> Path:
    """The TOML file of the shipped cell ``name`` (one of ``NAMES`` or ``OTHER``)."""
    if name not in NAMES + OTHER:
        raise ValueError(f"no shipped cell {name!r}; the cells are {', '.join(NAMES + OTHER)}")
    return CELLS_DIR / f"{name}.toml"


def cell(name: str) -> Config:
    """The shipped cell ``name`` (robot, task, limits, optimiser options, dynamics)."""
    return load_config(path(name))


def cells() -> dict[str, Config]:
    """Every paper cell (``NAMES``) by name."""
    return {n: cell(n) for n in NAMES}


#: An ASSUMED motor torque limit for the paper's robot (N·m at the arm, per joint, symmetric): a
#: 200 W class servo with 0.64 N·m peak torque through a 20:1 gearbox at 90 % efficiency,
#: 0.64 × 20 × 0.9 = 11.5 N·m.
ASSUMED_TORQUE = 11.5


def assumed_dynamics(payload: float = 0.1) -> DeltaDynamics:
    """INVENTED but plausible masses for the paper's robot (r_f = 0.325 m, r_e = 0.800 m): a 0.5 kg
    aluminium upper arm with its centre of mass at 0.14 m, a motor rotor of 1.6e-5 kg·m² behind a
    20:1 gearbox (20²·1.6e-5 = 0.0064 kg·m²) plus the arm's own m·L²/3 = 0.0176 kg·m², rounded to
    0.025 kg·m²; 0.05 kg elbow joints; two 0.1 kg carbon rods per leg; a 0.3 kg platform; and
    ``payload`` kg (0.1 by default)."""
    return DeltaDynamics(
        arm_inertia=0.025, arm_mass=0.5, arm_com=0.14, elbow_mass=0.05, forearm_mass=0.2, platform_mass=0.3, payload=payload
    )
