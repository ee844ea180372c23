"""Timing helpers shared by the benchmarks (one process, time.perf_counter)."""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable


def interleaved(runs: dict[str, Callable[[], object]], repeat: int) -> dict[str, float]:
    """Median seconds of each callable, the callables taken in turn (A B C A B C ...) so that a
    drift of the machine's speed affects them alike, after one call each (integrators built)."""
    for run in runs.values():
        run()
    samples: dict[str, list[float]] = {name: [] for name in runs}
    for _ in range(repeat):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            samples[name].append(time.perf_counter() - start)
    return {name: statistics.median(values) for name, values in samples.items()}


def median_time(run: Callable[[], object], repeat: int = 3, warm_up: bool = False) -> float:
    """Median seconds of ``repeat`` calls of ``run``; with ``warm_up`` after one call that is
    not counted (first-call costs, such as imports inside libraries and caches, are not the
    steady state)."""
    if warm_up:
        run()
    samples = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)
