"""The operating point of a circuit: where every state's derivative is zero with the inputs
held at their values at t = 0.

The unknowns are the scaled states and algebraic unknowns of ``ScaledDae``; the equations are
its rows, F = [ode; alg] = 0. The method is Newton's on F, globalised by pseudo-transient
continuation (Kelley & Keyes, "Convergence analysis of pseudo-transient continuation", SIAM J.
Numer. Anal. 35, 1998): each step solves

    (M / delta - J) dy = F,   M = I on the state rows, 0 on the algebraic ones,

an implicit Euler step of the circuit's own dynamics of length delta with the inputs frozen,
and delta grows as the residual falls (switched evolution relaxation: delta times the ratio of
the last two residuals), so that the steps become Newton's as the point is approached. Far from
it the circuit relaxes as it would physically, which is what finds the right branch of the
non-smooth laws (contacts, valves, cavitation) from a start that is far away; a quantity the
circuit conserves (the fluid shut in a closed volume, the charge of an isolated capacitor) keeps
its start value, because M / delta keeps the step's matrix regular along it. Plain Newton with a
backtracking line search is tried first: from a good guess it is done in a few steps.

States that no equation reads (the mass a tank has delivered, a flow meter's total) are not
unknowns: they count what passes, and keep their start values. Where the circuit has no such
point (an unbalanced force on a mass, a current into a capacitor), the row that cannot come to
zero is named (``Point.worst``); a row that an input still moves at t = 0 (a cam, a ramp) has
no steady point although it has an equilibrium of the frozen inputs (``Point.moving``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from types import ModuleType
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

if TYPE_CHECKING:  # scipy's sparse matrices are imported by the first solve (``_sparse``):
    import scipy.sparse as sparse  # a run whose start is kept on disk never needs them

from ..core.errors import SolverError
from .evaluate import evaluate
from .scaled import ScaledDae

#: a row is at rest when its residual, over the sum of its Jacobian row's magnitudes (the
#: change of the scaled unknowns that would cancel it), is below this
TOLERANCE = 1e-12
NEWTON_STEPS = 30
CONTINUATION_STEPS = 3000
#: continuation gives up after this many steps in which the lowest residual so far fell by
#: less than ``PROGRESS`` (a circuit with no steady point: a current into a capacitor)
STALLED, PROGRESS = 100, 0.01
#: the first pseudo-time step, over the fastest time constant of the rows
FIRST_STEP = 10.0
GROWTH = 10.0  # at most per step
#: the longest pseudo-time step [s]: beyond it the conserved quantities would drift on the
#: round-off of the other rows
LONGEST = 1e4
#: a time derivative of a row smaller than this (relative to its Jacobian row) is round-off
STILL = 1e-9
#: an input that moves the equilibrium by less than this (scaled units) over the first
#: millisecond leaves it steady for the run's purpose
MOVED = 1e-8
#: [s] the middle of a segment just after t = 0: the inputs' pieces there
MOVING_AFTER = 1e-9


@dataclass
class Point:
    """The result of a solve: the scaled states and algebraic values, whether every row came
    to rest, and if not the index of the row farthest from it (in [ode; alg]) with its
    residual (scaled); ``moving``: rows an input still moves at t = 0."""

    x: np.ndarray
    z: np.ndarray
    converged: bool
    worst: int | None = None
    residual: float = 0.0
    moving: list[int] | None = None


class OperatingPoint:
    """The steady-point solver of one scaled DAE (its Functions built once)."""

    def __init__(self, dae: ScaledDae) -> None:
        self.dae = dae
        self.nx, self.nz = dae.nx, dae.nz

    @functools.cached_property
    def equations(self) -> tuple[ca.SX, ca.SX, ca.SX]:
        """What a solve evaluates, as expressions of (t, [x; z], q): the rows F = [ode; alg]
        and their first two time derivatives (the drift of ``Point.moving``); the Jacobian
        of F follows from F."""
        F = ca.vertcat(self.dae.ode, self.dae.alg)
        rates = ca.jacobian(F, self.dae.t)
        return F, ca.densify(rates), ca.densify(ca.jacobian(rates, self.dae.t))

    @functools.cached_property
    def _functions(self) -> tuple[ca.Function, ca.Function, tuple[np.ndarray, np.ndarray]]:
        dae = self.dae
        y = ca.vertcat(dae.x, dae.z)
        F, rates, second = self.equations
        J = ca.jacobian(F, y)
        residual = ca.Function("steady_F", [dae.t, y, dae.p], [F, J])
        moving = ca.Function("steady_dFdt", [dae.t, y, dae.p], [rates, second])
        pattern = J.sparsity()
        return residual, moving, (np.array(pattern.row(), dtype=int),
                                  np.array(pattern.colind(), dtype=int))

    @functools.cached_property
    def counters(self) -> np.ndarray:
        """Indices of the states that count what passes (a tank's delivered mass, a flow
        meter's total): no equation reads them but those of other counters, and they are no
        physical storage (a fluid's mass, a body, an electric or magnetic state, which must
        rest even where nothing reads them: a capacitor on a current source)."""
        _, _, (rows, colind) = self._functions
        m = self.dae.model
        physical = {*m.storage, *m.electric, *(k for pair in m.mechanical for k in pair)}
        n = self.nx + self.nz
        readers = [set(rows[colind[j]:colind[j + 1]].tolist()) for j in range(n)]
        out: set[int] = set()
        while True:
            found = {j for j in range(self.nx) if j not in out and j not in physical
                     and not (readers[j] - out - {j}) and j not in readers[j]}
            if not found:
                return np.array(sorted(out), dtype=int)
            out |= found

    def _evaluate(self, y: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, sparse.csc_matrix]:
        residual, _, (rows, colind) = self._functions
        (F, values), _ = evaluate(residual, [0.0, y, q], [0, 1])
        n = len(y)
        J = _sparse().csc_matrix((values.ravel(), rows, colind), shape=(n, n))
        return F.ravel(), J

    def solve(self, x: np.ndarray, z: np.ndarray, q: np.ndarray,
              free: np.ndarray | None = None) -> Point:
        """The point where the rows of the states ``free`` (indices; default: every state but
        the counters) and every algebraic row are zero, the other states held at ``x``; from
        ``x``, ``z`` (scaled) with the scaled DAE's parameters ``q`` (``ScaledDae.pack``)."""
        nx = self.nx
        free = self.free_states(free)
        unknowns = np.concatenate([free, nx + np.arange(self.nz)])
        mass = np.concatenate([np.ones(len(free)), np.zeros(self.nz)])
        y0 = np.concatenate([x, z]).astype(float)
        solver = _Search(self._evaluate, q, unknowns, mass)
        y, converged = solver.newton(y0)
        if not converged:
            y, converged = solver.continuation(y0)
        F, J = self._evaluate(y, q)
        sub = J[unknowns][:, unknowns]
        distance = _distances(F[unknowns], sub)
        k = int(np.argmax(np.where(np.isfinite(distance), distance, np.inf)))
        point = Point(y[:nx].copy(), y[nx:].copy(), converged, int(unknowns[k]),
                      float(F[unknowns[k]]))
        if converged:
            point.moving = self._moving(y, q, unknowns, sub)
        return point

    def drift_inputs(self, q: np.ndarray) -> list[np.ndarray]:
        """The parameters the drift of a solved point is taken with (``Point.moving``): ``q``
        with the inputs' pieces just before and just after t = 0 (segment times 0 and
        ``MOVING_AFTER``)."""
        out = []
        for t_seg in (0.0, MOVING_AFTER):
            qq = q.copy()
            qq[self.dae.np] = t_seg
            out.append(qq)
        return out

    def _moving(self, y: np.ndarray, q: np.ndarray, unknowns: np.ndarray,
                J: sparse.csc_matrix) -> list[int]:
        """The states an input moves at t = 0 (the first two time derivatives of the rows, at
        the inputs' pieces just before and just after t = 0), largest first."""
        _, moving, _ = self._functions
        found: dict[int, float] = {}
        scale = np.asarray(abs(J).sum(axis=1)).ravel() + 1.0
        for qq in self.drift_inputs(q):
            (first, second), _ = evaluate(moving, [0.0, y, qq], [0, 1])
            # the shift of the equilibrium over a millisecond: -J^-1 (F_t t + F_tt t^2 / 2)
            drift = (first.ravel() * 1e-3 + second.ravel() * 0.5e-6)[unknowns]
            if not np.any(np.abs(drift) > STILL * scale):
                continue
            try:
                shift = -_solve(J, drift)
            except RuntimeError:  # a singular point: the rows' own drift, per their scale
                shift = drift / scale
            for k in np.where(np.abs(shift) > MOVED)[0]:
                j = int(unknowns[k])
                if j < self.nx:
                    found[j] = max(found.get(j, 0.0), float(abs(shift[k])))
        return sorted(found, key=lambda j: -found[j])

    @functools.cached_property
    def _by_parameters(self) -> ca.Function:
        dae = self.dae
        F = ca.vertcat(dae.ode, dae.alg)
        return ca.Function("steady_Fq", [dae.t, ca.vertcat(dae.x, dae.z), dae.p],
                           [ca.densify(ca.jacobian(F, dae.p))])

    def free_states(self, free: np.ndarray | None) -> np.ndarray:
        """The states a solve settles: ``free``, or every state but the counters."""
        if free is None:
            return np.setdiff1d(np.arange(self.nx), self.counters)
        return np.asarray(free, dtype=int)

    def moved(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, free: np.ndarray | None,
              sx: np.ndarray, sq: np.ndarray) -> np.ndarray:
        """The sensitivities of the states at a point where the rows of ``free`` and the
        algebraic rows are zero (``solve``), from those of the held states (the rows of ``sx``,
        one column per direction) and of ``q`` (``sq``): the implicit-function theorem,
        J_u dy_u = -(J_h s_h + F_q sq)."""
        nx = self.nx
        free = self.free_states(free)
        unknowns = np.concatenate([free, nx + np.arange(self.nz)])
        held = np.setdiff1d(np.arange(nx), free)
        y = np.concatenate([x, z])
        _, J = self._evaluate(y, q)
        (Fq,), _ = evaluate(self._by_parameters, [0.0, y, q], [0])
        Fq = Fq.T  # rows of F, columns of q
        rhs = -(Fq[unknowns] @ sq + J[unknowns][:, held] @ sx[held])
        try:
            solved = np.column_stack([_solve(J[unknowns][:, unknowns].tocsc(), rhs[:, k])
                                      for k in range(rhs.shape[1])]) if rhs.shape[1] else rhs
        except RuntimeError:
            raise SolverError("the sensitivities of the steady point are not defined: its "
                              "Jacobian is singular there (a quantity the circuit conserves)"
                              ) from None
        out = sx.copy()
        out[free] = solved[:len(free)]
        return out


def _distances(F: np.ndarray, J: sparse.spmatrix) -> np.ndarray:
    """|F_i| over the sum of the magnitudes of row i of J: how far (scaled units) the unknowns
    are from cancelling each row (inf for a residual that nothing it depends on can cancel)."""
    weight = np.asarray(abs(J).sum(axis=1)).ravel()
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.abs(F) / weight
    out[(np.abs(F) == 0)] = 0.0
    out[~np.isfinite(F)] = np.inf
    return out


class _Search:
    """Newton and pseudo-transient continuation on the rows and unknowns ``unknowns`` of
    F(y) = 0 (the others held), ``mass`` 1 on the states' rows, 0 on the algebraic ones."""

    def __init__(self, evaluate_F, q: np.ndarray, unknowns: np.ndarray, mass: np.ndarray
                 ) -> None:
        self.evaluate_F, self.q, self.unknowns, self.mass = evaluate_F, q, unknowns, mass
        self.weight: np.ndarray | None = None
        self._all: bool | None = None  # whether the unknowns are every row (no slicing)

    def _norm(self, F: np.ndarray) -> float:
        """The merit of a point: |F| with each row over the magnitude of its Jacobian row at
        the start (rates per second and algebraic residuals made comparable: each is the
        change of the scaled unknowns that would cancel it)."""
        return float(np.linalg.norm(F * self.weight))

    def _start(self, y: np.ndarray) -> tuple[np.ndarray, sparse.csc_matrix]:
        F, J = self._at(y)
        row = np.asarray(abs(J).sum(axis=1)).ravel()
        self.weight = np.where(np.isfinite(row) & (row > 0), 1 / np.where(row > 0, row, 1), 1.0)
        return F, J

    def _at(self, y: np.ndarray) -> tuple[np.ndarray, sparse.csc_matrix]:
        with np.errstate(all="ignore"):
            F, J = self.evaluate_F(y, self.q)
        u = self.unknowns
        if self._all is None:
            self._all = len(u) == len(F) and bool(np.all(u == np.arange(len(F))))
        if self._all:
            return F, J
        return F[u], J[u][:, u].tocsc()

    def _rested(self, F: np.ndarray, J: sparse.csc_matrix) -> bool:
        return bool(np.all(np.isfinite(F)) and np.max(_distances(F, J), initial=0.0) < TOLERANCE)

    def _step(self, y: np.ndarray, step: np.ndarray, norm: float
              ) -> tuple[np.ndarray, np.ndarray, sparse.csc_matrix, float] | None:
        """The point along ``step`` from ``y`` with the lowest |F|: the full step when it at
        least halves |F|, else the best of it and its halves (a law like sign(dp) sqrt|dp|,
        across which a full Newton step only flips the sign, is then crossed at its root);
        None when none of them lowers |F|."""
        best = None
        for fraction in (1.0, 0.5, 0.25, 0.125, 0.0625):
            trial = y.copy()
            trial[self.unknowns] += fraction * step
            F, J = self._at(trial)
            new = self._norm(F)
            if np.isfinite(new) and new < (best[3] if best else norm):
                best = (trial, F, J, new)
            elif best is not None:
                break
            if best is not None and fraction == 1.0 and new < 0.5 * norm:
                break
        return best

    def newton(self, y: np.ndarray) -> tuple[np.ndarray, bool]:
        """Newton's method with a line search on |F| (``_step``); gives up (False) at a
        singular matrix or a step that does not lower the residual."""
        y = y.copy()
        F, J = self._start(y)
        for _ in range(NEWTON_STEPS):
            if self._rested(F, J):
                return y, True
            try:
                step = _solve(J, -F)
            except RuntimeError:
                return y, False
            taken = self._step(y, step, self._norm(F))
            if taken is None:
                return y, False
            y, F, J, _ = taken
        return y, self._rested(F, J)

    def continuation(self, y: np.ndarray) -> tuple[np.ndarray, bool]:
        """Pseudo-transient continuation (switched evolution relaxation) from ``y``: steps of
        implicit Euler in pseudo-time delta, the longer the more the residual falls; a step
        that lowers nothing is taken as it is (the circuit's own transient) and the next one
        is shorter, down to the first; it gives up after ``STALLED`` steps without progress."""
        y = y.copy()
        F, J = self._start(y)
        if not np.all(np.isfinite(F)):
            return y, False
        speed = np.asarray(abs(J).sum(axis=1)).ravel()[self.mass > 0]
        shortest = delta = FIRST_STEP / max(float(np.max(speed, initial=0.0)), 1.0)
        mass = _sparse().diags(self.mass)
        norm = best = self._norm(F)
        since_best = 0
        for _ in range(CONTINUATION_STEPS):
            if self._rested(F, J):
                return y, True
            if norm < (1 - PROGRESS) * best:
                best, since_best = norm, 0
            else:
                since_best += 1
                if since_best > STALLED:
                    break
            try:
                step = _solve((mass / delta - J).tocsc(), F)
            except RuntimeError:
                step = None
            taken = None if step is None else self._step(y, step, norm)
            if taken is None and step is not None:  # the transient itself, if it stays finite
                trial = y.copy()
                trial[self.unknowns] += step
                F_new, J_new = self._at(trial)
                new = self._norm(F_new)
                if np.isfinite(new) and new < 10 * norm:
                    taken = (trial, F_new, J_new, new)
            if taken is None:
                if delta <= shortest:
                    break
                delta = max(delta / 4, shortest)
                continue
            y, F, J, new = taken
            ratio = norm / new if new > 0 else GROWTH
            delta = min(delta * min(GROWTH, ratio), LONGEST) if ratio > 1.0 \
                else max(delta / 2, shortest)
            norm = new
        return y, self._rested(F, J)


def _solve(A: sparse.csc_matrix, b: np.ndarray) -> np.ndarray:
    """A x = b by sparse LU; RuntimeError when A is singular or the solution is not finite."""
    if A.shape[0] == 0:
        return np.zeros(0)
    out = _sparse().linalg.splu(A).solve(b)
    if not np.all(np.isfinite(out)):
        raise RuntimeError("singular")
    return out


def _sparse() -> ModuleType:
    """scipy.sparse with its linalg, imported when first needed (a sixth of a warm run's
    start-up)."""
    import scipy.sparse.linalg

    return scipy.sparse
