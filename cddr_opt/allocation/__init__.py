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

__all__ = [
    "Allocation",
    "AllocationProblem",
    "MethodInfo",
    "MethodOutput",
    "Status",
    "allocate",
    "available_methods",
    "build_problem",
    "method_info",
    "register_method",
    "verify_tensions",
]
