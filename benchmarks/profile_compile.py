"""Self CPU time of every numba compilation a snippet triggers (use a fresh cache to see them).

    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/profile_compile.py "CODE" ["SETUP"]

``SETUP`` is run first and not timed (imports, inputs, numba's own start-up); ``CODE`` is run
once under numba's ``numba:compile`` and ``numba:llvm_lock`` events. Printed: the total CPU
seconds of ``CODE``, the time spent holding the LLVM lock, and for each compiled function its
own CPU seconds (nested compilations of its callees subtracted) and how many signatures were
compiled. Example, the first ``qp`` call of the paper's square::

    NUMBA_CACHE_DIR=$(mktemp -d) python benchmarks/profile_compile.py \\
        "allocate(r, r.centroid, [0.3, -0.2], 'qp')" \\
        "from cddr_opt import CableRobot, allocate; r = CableRobot.paper_square()"
"""

from __future__ import annotations

import sys
import time
from collections import defaultdict

from numba.core import event


class _Compiles(event.Listener):
    """Own CPU time per compiled function (``numba:compile`` events nest)."""

    def __init__(self) -> None:
        self.own: dict[str, float] = defaultdict(float)
        self.count: dict[str, int] = defaultdict(int)
        self.stack: list[list[float]] = []

    def on_start(self, ev: event.Event) -> None:
        self.stack.append([time.process_time(), 0.0])

    def on_end(self, ev: event.Event) -> None:
        t0, child = self.stack.pop()
        dt = time.process_time() - t0
        name = ev.data["dispatcher"].py_func.__qualname__
        self.own[name] += dt - child
        self.count[name] += 1
        if self.stack:
            self.stack[-1][1] += dt


class _Llvm(event.Listener):
    """CPU time holding the LLVM lock (outermost acquisitions only)."""

    def __init__(self) -> None:
        self.total = 0.0
        self.stack: list[float] = []

    def on_start(self, ev: event.Event) -> None:
        self.stack.append(time.process_time())

    def on_end(self, ev: event.Event) -> None:
        t0 = self.stack.pop()
        if not self.stack:
            self.total += time.process_time() - t0


def main(argv: list[str]) -> int:
    """Run ``argv[1]`` after the set-up ``argv[2]`` and print its compilations."""
    if len(argv) < 2:
        print(__doc__)
        return 2
    scope: dict = {}
    exec(argv[2] if len(argv) > 2 else "", scope)
    exec("import numba; numba.njit(lambda: 0)()", scope)  # numba's start-up, untimed
    compiles, llvm = _Compiles(), _Llvm()
    with event.install_listener("numba:compile", compiles), \
            event.install_listener("numba:llvm_lock", llvm):
        t = time.process_time()
        exec(argv[1], scope)
        total = time.process_time() - t
    print(f"total {total:.2f} s CPU, LLVM lock {llvm.total:.2f} s, "
          f"{len(compiles.own)} functions compiled")
    for name, own in sorted(compiles.own.items(), key=lambda kv: -kv[1]):
        print(f"  {own:6.2f} s  x{compiles.count[name]}  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
