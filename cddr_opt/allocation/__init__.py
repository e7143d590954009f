"""Pluggable cable-tension allocation (paper section 4.2 and the literature's methods)."""

from .core import (
    Allocation,
    AllocationProblem,
    MethodInfo,
    MethodOutput,
    Status,
    allocate,
    available_methods,
    build_problem,
    method_info,
    register_method,
    verify_tensions,
)
from .trajectory import TrajectoryAllocation, allocate_trajectory

__all__ = [
    "Allocation",
    "AllocationProblem",
    "MethodInfo",
    "MethodOutput",
    "Status",
    "TrajectoryAllocation",
    "allocate",
    "allocate_trajectory",
    "available_methods",
    "build_problem",
    "method_info",
    "register_method",
    "verify_tensions",
]
