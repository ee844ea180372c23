"""A run's time line: the segments between input corners, and what is tried when one fails.

Time tables and drive commands have corners; a run restarts the integration at each one (a
breakpoint) instead of stepping across the kink, and every segment is integrated with the
segment time ``t_seg`` (its middle) as a parameter, so that each input is one smooth piece
over the segment, ends included. The instants to report (an output grid, or measurement
times) are shared out among the segments: each is reported by the segment it falls in, an
instant on a corner (within 1e-9 of the run) by the segment that ends there.

A segment that fails goes on from the last instant it reported before the failure
(``piecewise``): the part up to there is integrated again, as it was, and the integration
restarts there with a fresh step history, which is often all a stiff, non-smooth system
(contacts, valves closing) needs. Where it fails again before its next instant, that stretch
alone is tried at a tenth, then a hundredth of the tolerance, and the run's tolerance takes over
after it. One that ran out of steps fails at once: it would only take more.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

#: tolerances a failed segment is tried again at, as fractions of the run's
TIGHTER = (10, 100)
#: two instants closer than this fraction of the run are one (a grid point on a corner)
SAME_INSTANT = 1e-9

R = TypeVar("R")


@dataclass(frozen=True)
class Segment:
    """One integration between corners: from ``t0`` to ``t1``, with output instants ``grid``
    (``t0`` itself first: IDAS reports the consistent algebraic values there, which the
    sensitivities start from; then the instants inside, then ``t1``);
    ``reported`` are the indices of the run's instants this segment reports, ``rows`` where
    each of them is in ``grid``."""

    t0: float
    t1: float
    grid: np.ndarray
    reported: np.ndarray
    rows: np.ndarray

    @property
    def t_seg(self) -> float:
        """The middle of the segment: the inputs' piece it integrates."""
        return 0.5 * (self.t0 + self.t1)


def segments(times: np.ndarray, corners: Sequence[float], t0: float = 0.0) -> list[Segment]:
    """The segments of a run from ``t0`` to ``times[-1]`` that reports at ``times``
    (increasing, from ``t0`` on), restarted at ``corners``."""
    t_end = float(times[-1])
    tol = SAME_INSTANT * t_end
    edges = [t0, *(b for b in corners if t0 + tol < b < t_end - tol), t_end]
    out = []
    for k, (t0, t1) in enumerate(zip(edges, edges[1:])):
        inside = np.where((times > t0 + tol) & (times < t1 - tol))[0]
        at_start = np.where(np.abs(times - t0) <= tol)[0][:1] if k == 0 else inside[:0]
        at_end = np.where(np.abs(times - t1) <= tol)[0][:1]
        grid = np.concatenate([[t0], times[inside], [t1]])
        rows = np.concatenate([np.zeros(len(at_start), dtype=int), 1 + np.arange(len(inside)),
                               np.full(len(at_end), len(grid) - 1)])
        out.append(Segment(t0, t1, grid, np.concatenate([at_start, inside, at_end]), rows))
    return out


def out_of_steps(err: Exception) -> bool:
    """Whether IDAS stopped for want of steps (its step limit reached)."""
    return "IDA_TOO_MUCH_WORK" in str(err)


def with_retries(attempt: Callable[[float], R], rtol: float, first: bool = True
                 ) -> tuple[R, int]:
    """``attempt(rtol)`` (unless not ``first``), and when it fails (a RuntimeError) but not for
    want of steps, ``attempt`` at each of the ``TIGHTER`` tolerances in turn: the first result
    and how many retries it took (0 or 1). When every attempt fails, the first failure is
    raised."""
    failure: RuntimeError | None = None
    if first:
        try:
            return attempt(rtol), 0
        except RuntimeError as err:
            if out_of_steps(err):
                raise
            failure = err
    for factor in TIGHTER:
        try:
            return attempt(rtol / factor), 1
        except RuntimeError as err:
            failure = failure or err
    assert failure is not None
    raise failure


class Failure(RuntimeError):
    """An integration that stopped: the integrator's error ``cause``, the instant ``t`` it
    stopped at (None when it did not say), why (``reason``, in the integrator's words) and
    where the attempt started (``t0``, ``x``, ``z``), so that the failure can be told from
    there."""

    def __init__(self, cause: RuntimeError, t: float | None, t0: float, x: np.ndarray,
                 z: np.ndarray, reason: str = "") -> None:
        super().__init__(str(cause))
        self.cause, self.t, self.t0, self.x, self.z, self.reason = cause, t, t0, x, z, reason


Attempt = Callable[[np.ndarray, float, np.ndarray, np.ndarray],
                   tuple[np.ndarray, np.ndarray, dict]]


def piecewise(attempt: Attempt, grid: np.ndarray, x: np.ndarray, z: np.ndarray, rtol: float
              ) -> tuple[np.ndarray, np.ndarray, dict[str, float], int]:
    """The states and algebraic values at every instant of ``grid`` (one row each) from
    ``attempt(instants, rtol, x0, z0)``, which integrates from ``instants[0]`` (where the
    values are ``x0``, ``z0``) and reports at each instant, or raises a ``Failure``.
    A failure goes on from the last instant reported before it; where there is none, the
    stretch to the next instant is tried at the ``TIGHTER`` tolerances (the last failure is
    raised when they fail too). Returns the rows, the integrator's counters summed over the
    attempts and how many attempts were repeated."""
    tolerances = [rtol, *(rtol / factor for factor in TIGHTER)]
    xs: list[np.ndarray] = []
    zs: list[np.ndarray] = []
    counts: dict[str, float] = {}
    retries = start = level = 0
    last = len(grid) - 1
    while start < last:
        end = last if level == 0 else start + 1
        try:
            xf, zf, stats = attempt(grid[start:end + 1], tolerances[level], x, z)
        except Failure as failure:
            if out_of_steps(failure.cause):
                raise
            retries += 1
            good = _reported_before(grid, start, end, failure.t)
            if good is not None:
                try:
                    xf, zf, stats = attempt(grid[start:good + 1], tolerances[level], x, z)
                    end = good
                except Failure:
                    good = None
            if good is None:
                level += 1
                if level == len(tolerances):
                    raise
                continue
        for key, value in stats.items():
            if isinstance(value, (int, float)):
                counts[key] = counts.get(key, 0) + value
        first = 0 if not xs else 1  # a piece's first row is the one before's last
        xs.append(xf[first:])
        zs.append(zf[first:])
        x, z = xf[-1], zf[-1]
        start, level = end, 0
    return np.vstack(xs), np.vstack(zs), counts, retries


def _reported_before(grid: np.ndarray, start: int, end: int, t: float | None) -> int | None:
    """The index of the last instant of ``grid`` after ``grid[start]`` and before ``t``
    (within ``grid[start:end + 1]``), None when there is none."""
    if t is None:
        return None
    k = start + int(np.searchsorted(grid[start + 1:end + 1], t, side="left"))
    return k if k > start and k < end else None
