"""Matplotlib figures used by the CLI and the notebooks (read results, never compute them).

Submodules: :mod:`cddr_opt.plotting.paper` (the robot, the task, Figs. 5-9) and
:mod:`cddr_opt.plotting.workspace` (workspace maps, available force sets).
"""
