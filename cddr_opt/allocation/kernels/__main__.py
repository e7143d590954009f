"""``python -m cddr_opt.allocation.kernels [m ...]``: compile (warm the cache of) the kernels.

The allocation kernels only; ``python -m cddr_opt.warm`` (:mod:`cddr_opt.warm`, what CI runs)
warms these and every other compiled kernel of the package.
"""

from __future__ import annotations

import sys
import time

from . import pose, warm


def main(argv: list[str]) -> int:
    """Warm the kernels for the wrench dimensions given (default all) and print the time.

    Also the robot drivers of ``allocate`` (:func:`.pose.warm`: ``m`` = 2, 3, 6, the motion
    patterns').
    """
    ms: list[int | None] = [int(a) for a in argv] or [None]
    t0 = time.perf_counter()
    for m in ms:
        warm(m)
        pose.warm(m)
    print(f"cddr_opt kernels ready ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
