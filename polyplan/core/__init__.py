"""The core every planner stands on, shared by polyplan and gridbridge.

The result and its status (:class:`PlanResult`, :class:`Status` and the kernels' status
codes), the planner protocol and query template (:class:`Planner`, :class:`PlannerBase`,
:class:`Plan`), registries, option and argument checks with one wording, and the per-goal
cache. Nothing here knows a map type or compiles code; this is the layer for writing a new
planner base, documented for planner authors.
"""

from __future__ import annotations

from polyplan.core.cache import GoalCache
from polyplan.core.planner import Plan, Planner, PlannerBase
from polyplan.core.registry import Registry
from polyplan.core.result import (
    BUDGET_CODE,
    GROW_CODE,
    NO_PATH_CODE,
    SOLVED_CODE,
    BuildStats,
    PlanResult,
    SearchStats,
    Status,
    path_length,
)
from polyplan.core.validation import (
    as_xy,
    check_budget,
    check_choice,
    check_flag,
    check_int,
    check_number,
    check_pair,
    check_points,
    check_type,
    check_xy,
    option_error,
)

__all__ = [
    "BUDGET_CODE",
    "GROW_CODE",
    "NO_PATH_CODE",
    "SOLVED_CODE",
    "BuildStats",
    "GoalCache",
    "Plan",
    "PlanResult",
    "Planner",
    "PlannerBase",
    "Registry",
    "SearchStats",
    "Status",
    "as_xy",
    "check_budget",
    "check_choice",
    "check_flag",
    "check_int",
    "check_number",
    "check_pair",
    "check_points",
    "check_type",
    "check_xy",
    "option_error",
    "path_length",
]
