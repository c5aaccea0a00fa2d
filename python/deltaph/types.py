"""The result types: what deltaph's functions return and a user reads, but does not build.

``plan`` returns a ``Trajectory`` (its ``Phase`` list, its ``Speeds``, sampled as a
``JointTrajectory`` or streamed as a ``JointStream``, with ``JointExtremes`` and a
``SingularityMargin``); ``margins`` a list of ``Margin``; ``optimize_p1`` an ``OptimizeResult``;
``plan_time_optimal`` a ``TimeOptimalResult``; ``sweep_p1`` a ``SweepResult``; ``plan_batch`` a
``BatchResult``; ``plan_cycle`` a ``CycleResult`` of ``CycleSegment`` (``deltaph.cycle.cycle_steps`` a
list of ``CycleStep``);
``Cell.check`` a ``ClearanceReport`` (its ``PartitionClearance`` rows, its ``ClearanceLine``);
``DeltaRobot.singularity_measures`` the ``SingularityMeasures``; ``deltaph.paper.compare_section_4_3`` a
``ComparisonResult`` of ``MethodResult``; ``plan_intercept`` an ``InterceptResult``,
``plan_intercept_sequence`` an ``InterceptSequence`` (its misses as ``MissedPart``);
``Line.simulate`` a ``LineResult`` of ``PartResult``, ``StationResult`` and ``StationClearance``.
Import them from here for annotations and ``isinstance``.
"""

from deltaph._core import (
    BatchResult,
    ClearanceLine,
    ClearanceReport,
    CycleStep,
    InterceptResult,
    InterceptSequence,
    JointExtremes,
    JointStream,
    JointTrajectory,
    Margin,
    MissedPart,
    PartitionClearance,
    Phase,
    SingularityMargin,
    SingularityMeasures,
    Speeds,
    TimeOptimalResult,
    Trajectory,
)
from deltaph.cycle import CycleResult, CycleSegment
from deltaph.line import LineResult, PartResult, StationClearance, StationResult
from deltaph.optimize import OptimizeResult, SweepResult, SweepRow
from deltaph.paper.section_4_3 import ComparisonResult, MethodResult

__all__ = [
    "BatchResult",
    "ClearanceLine",
    "ClearanceReport",
    "ComparisonResult",
    "CycleResult",
    "CycleSegment",
    "CycleStep",
    "InterceptResult",
    "InterceptSequence",
    "JointExtremes",
    "JointStream",
    "JointTrajectory",
    "LineResult",
    "Margin",
    "MethodResult",
    "MissedPart",
    "OptimizeResult",
    "PartResult",
    "PartitionClearance",
    "Phase",
    "SingularityMargin",
    "SingularityMeasures",
    "Speeds",
    "SweepResult",
    "StationClearance",
    "StationResult",
    "SweepRow",
    "TimeOptimalResult",
    "Trajectory",
]
