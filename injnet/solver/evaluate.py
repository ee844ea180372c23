"""Numeric evaluation of CasADi Functions straight into numpy arrays.

CasADi's buffer interface reads the inputs from and writes the outputs into numpy memory;
the usual call converts every input and output to and from DM, which costs a tenth of an
injector event (the states on a fine output grid) and most of a small circuit's run.
"""

from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np


class EvaluationFailed(RuntimeError):
    """A Function (an integrator) that failed, with its counters at that point."""

    def __init__(self, message: str, stats: dict) -> None:
        super().__init__(message)
        self.stats = stats


def evaluate(F: ca.Function, inputs: Sequence[np.ndarray | float], wanted: Sequence[int]
             ) -> tuple[list[np.ndarray], dict]:
    """The outputs ``wanted`` (by index) of ``F`` at ``inputs``, and ``F``'s counters (an
    integrator's steps, residual and Jacobian calls).

    Inputs are given, and dense outputs come back, transposed: a C-ordered array of shape
    (columns, rows) is the column-major storage of a CasADi (rows, columns) matrix (a column
    vector comes back as one row). A sparse output comes back as its nonzeros, in CasADi's
    order.
    """
    sizes, shapes = _layout(F)
    buffer, call = F.buffer()
    args = [np.ascontiguousarray(value, dtype=float).reshape(-1) for value in inputs]
    results = [np.zeros(shapes[i]) for i in wanted]
    for i, value in enumerate(args):
        if value.size != sizes[i]:  # the buffer would read past the array
            raise ValueError(f"{F.name()}: input {F.name_in(i)} takes {sizes[i]} numbers, "
                             f"got {value.size}")
        if value.size:
            buffer.set_arg(i, memoryview(value))
    for i, value in zip(wanted, results):
        if value.size:
            buffer.set_res(i, memoryview(value.reshape(-1)))
    try:
        call()
    except RuntimeError as err:
        raise EvaluationFailed(str(err), _stats(buffer)) from None
    return results, _stats(buffer)


def _layout(F: ca.Function) -> tuple[list[int], list[tuple[int, ...]]]:
    """The numbers each input of ``F`` takes and the shape of each output as ``evaluate``
    returns it; kept on ``F`` (asking CasADi costs more than a small Function's evaluation)."""
    known = getattr(F, "_injnet_layout", None)
    if known is None:
        sizes = [F.nnz_in(i) for i in range(F.n_in())]
        shapes = [F.size_out(i)[::-1] if F.sparsity_out(i).is_dense() else (F.nnz_out(i),)
                  for i in range(F.n_out())]
        known = F._injnet_layout = (sizes, shapes)
    return known


def _stats(buffer: ca.FunctionBuffer) -> dict:
    """The counters of the evaluation ({} for Functions that keep none, such as externals)."""
    try:
        return buffer.stats()
    except RuntimeError:
        return {}
