"""Joint and TCP limits and margins.

``JointLimits``, ``CartesianLimits`` and ``Margin`` are the Rust core's (``deltaph._core``), where
the one rule for how much of a limit is used lives: ``used`` is the fraction of the limit on the
value's side, measured from zero (from the middle of a range that does not hold zero), never
negative, so ``used ≤ 1`` is within the limit and a motion slowed uniformly by ``used^(1/order)``
meets it. Every check accepts ``used ≤ 1 + LIMIT_TOL`` (``Margin.ok``). Joints are numbered 1-3 in
everything a person reads (``Margin.joint``, messages); array columns count from 0.
"""

from __future__ import annotations

from deltaph._core import LIMIT_TOL, SINGULARITY_TOL, CartesianLimits, DeltaDynamics, DeltaRobot, JointLimits, Margin, Trajectory

__all__ = ["LIMIT_TOL", "SINGULARITY_TOL", "CartesianLimits", "JointLimits", "Margin", "broken", "margins"]


def margins(
    traj: Trajectory,
    robot: DeltaRobot,
    limits: JointLimits,
    rate_hz: float = 1000.0,
    dynamics: DeltaDynamics | None = None,
    tcp: CartesianLimits | None = None,
) -> list[Margin]:
    """Every limit's margin (each limited joint quantity × 3 joints × 2 sides, each TCP limit),
    most used first; torque limits need ``dynamics``.

    The extremes are exact (within 1e-6 relative of the true extreme over the whole cycle, whatever
    the phase durations), so ``used <= 1`` for every margin means the cycle meets the limits.

    Args:
        traj: the ``Trajectory``.
        robot: the ``DeltaRobot``.
        limits: the ``JointLimits``.
        rate_hz: the controller rate (Hz); each phase is also sampled at least 64 times.
        dynamics: a ``DeltaDynamics``, needed when ``limits.torque`` is set.
        tcp: a ``CartesianLimits`` for the TCP, or None.

    Returns:
        A list of ``Margin`` (quantity, joint 1-3, side, value, limit, used, time, phase), most used first.

    Raises:
        InvalidInputError: torque limits without ``dynamics``; UnreachableError for a tick outside the workspace.

    Examples:
        >>> import deltaph.paper
        >>> cfg = deltaph.paper.cell("case2")
        >>> traj = deltaph.plan(cfg.task, 0.5)
        >>> worst = deltaph.margins(traj, cfg.robot, cfg.limits)[0]
        >>> worst.quantity, worst.joint, worst.ok
        ('acceleration', 1, False)
    """
    return sorted(traj.margins(robot, limits, rate_hz, dynamics, tcp), key=lambda m: -m.used)


def broken(ms: list[Margin]) -> list[Margin]:
    """The margins of ``ms`` whose limit is broken (``not Margin.ok``), in their order."""
    return [m for m in ms if not m.ok]
