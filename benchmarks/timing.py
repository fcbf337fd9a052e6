"""The timer the benchmarks share: the best wall time of a few runs."""

from __future__ import annotations

import time

import numpy as np


def best_time(function, repeat: int) -> tuple[float, object]:
    """The smallest wall time of `repeat` calls of `function`, and its last result.

    Returns
    -------
    (float, object)
        Seconds of the fastest call, and what the last call returned.
    """
    best, result = np.inf, None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
    return best, result
