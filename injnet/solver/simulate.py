"""Time integration with CasADi's IDAS: the only place in injnet that builds an integrator.

Exact Jacobians come from the SX expressions. Absolute tolerances are rtol times each
variable's nominal magnitude, so one rtol serves pressures of 1e8 Pa and lifts of 1e-5 m.
Time tables have corners; the integration restarts at each one (a breakpoint) instead of
stepping across the kink.
"""

from __future__ import annotations

import contextlib
import io
import math
import re
import time as _time

import casadi as ca
import numpy as np

from ..compiler.dae import Model
from ..core.errors import SolverError
from .results import Results

DEFAULT_POINTS = 500


class Simulator:
    """Integrators for one compiled model, built once per output grid and reused."""

    def __init__(self, model: Model) -> None:
        self.model = m = model
        # IDAS needs a state: a purely algebraic circuit gets one that never moves
        x, ode, x0 = (m.x, m.ode, m.x0) if m.x.numel() else (ca.SX.sym("static"), ca.SX(0),
                                                              ca.SX(0))
        self._x_nominal = m.x_nominal if m.x.numel() else np.ones(1)
        self._dae = {"x": x, "z": m.z, "p": m.p, "t": m.t, "ode": ode, "alg": m.alg}
        self._x0 = ca.Function("x0", [m.p], [x0])
        self._z0 = ca.Function("z0", [m.p], [m.z_guess])
        self._y = ca.Function("y", [m.t, x, m.z, m.p], [m.y])
        self._y_mapped: dict[int, ca.Function] = {}
        self._cache: dict[tuple, ca.Function] = {}

    def _integrator(self, t0: float, grid: np.ndarray, rtol: float, x_nominal: np.ndarray,
                    max_step: float) -> ca.Function:
        key = (t0, tuple(grid), rtol, tuple(x_nominal), max_step)
        if key not in self._cache:
            abstol = rtol * np.concatenate([x_nominal, self.model.z_nominal])
            opts = {"reltol": rtol, "abstolv": list(abstol), "max_num_steps": 200000,
                    "calc_ic": True, "disable_internal_warnings": True}
            if max_step > 0:
                opts["max_step_size"] = max_step
            self._cache[key] = ca.integrator("sim", "idas", self._dae, t0, list(grid), opts)
        return self._cache[key]

    def run(self, t_end: float, dt: float | None = None, rtol: float = 1e-6,
            parameters: dict[str, float] | None = None, max_step: float = 0.0) -> Results:
        """Integrate from 0 to ``t_end``; outputs every ``dt`` (default: 500 intervals)."""
        if not t_end > 0:
            raise SolverError(f"t_end must be > 0, got {t_end:g} s")
        m = self.model
        p = m.parameter_values(parameters)
        n = DEFAULT_POINTS if not dt else max(1, math.ceil(t_end / dt - 1e-9))
        grid = np.linspace(0.0, t_end, n + 1)
        corners = [b for b in m.breakpoint_times(p) if 0 < b < t_end]
        edges = [0.0, *corners, t_end]
        x = np.array(self._x0(p)).ravel()
        z = np.array(self._z0(p)).ravel()
        x_nominal = np.where(self._x_nominal > 0, self._x_nominal, np.maximum(np.abs(x), 1e-12))
        tol = 1e-9 * t_end
        times: list[float] = []
        xs: list[np.ndarray] = []
        zs: list[np.ndarray] = []
        started = _time.perf_counter()
        counts = {"nsteps": 0, "nfevals": 0, "njevals": 0, "netfails": 0, "nncfails": 0}
        for k, (t0, t1) in enumerate(zip(edges, edges[1:])):
            inner = grid[(grid > t0 + tol) & (grid < t1 - tol)]
            # the first output is t0 itself: IDAS reports the consistent algebraic values there
            seg = np.concatenate([[t0] if k == 0 else [], inner, [t1]])
            on_grid = np.abs(grid - t1) <= tol
            reported = np.concatenate([[0.0] if k == 0 else [], inner,
                                       grid[on_grid][:1] if on_grid.any() else [np.nan]])
            F = self._integrator(t0, seg, rtol, x_nominal, max_step)
            said = io.StringIO()
            try:
                out = _quiet(F, said, x0=x, z0=z, p=p)
            except RuntimeError as err:
                raise self._failure(F, err, said.getvalue(), t0, seg, x, z, p, rtol,
                                    x_nominal, max_step) from None
            stats = F.stats()
            for key in counts:
                counts[key] += stats.get(key, 0) if key != "njevals" else stats.get("n_call_jacF", 0)
            xf, zf = np.array(out["xf"]), np.array(out["zf"])
            keep = np.isfinite(reported)
            times += list(reported[keep])
            xs += list(xf.T[keep])
            zs += list(zf.T[keep])
            x, z = xf[:, -1], zf[:, -1]
        wall = _time.perf_counter() - started
        T = np.array(times)
        X, Z = np.array(xs).T, np.array(zs).T
        N = len(T)
        if N not in self._y_mapped:
            self._y_mapped[N] = self._y.map(N)
        Y = np.array(self._y_mapped[N](T.reshape(1, -1), X, Z if Z.size else np.zeros((0, N)),
                                       np.tile(p.reshape(-1, 1), (1, N))))
        finite = np.isfinite(Y)
        if not finite.all():
            first = int(np.argmax(~finite.all(axis=0)))
            bad = [m.y_names[i] for i in np.where(~finite[:, first])[0][:5]]
            raise SolverError(f"results are not finite from t = {T[first]:.6g} s on: "
                              f"{', '.join(bad)} (outside the range of the fluid or component "
                              "laws; check the parameters)")
        columns = {name: Y[i] for i, name in enumerate(m.y_names)}
        units = dict(zip(m.y_names, m.y_units))
        return Results(T, columns, units, stats={"wall_time": wall, **counts})

    def _failure(self, F: ca.Function, err: RuntimeError, said: str, t0: float,
                 seg: np.ndarray, x: np.ndarray, z: np.ndarray, p: np.ndarray, rtol: float,
                 x_nominal: np.ndarray, max_step: float) -> SolverError:
        """Say when the integrator stopped, why, and which states moved fastest just before."""
        text = str(err)
        reason = text.split("returned", 1)[-1].split(".")[0].strip(' "') if "returned" in text \
            else text.splitlines()[-1]
        where = re.search(r"At t = ([-+0-9.eE]+)(?:,| and h = [-+0-9.eE]+,)? *(.*)", said)
        if where:
            t_fail = float(where.group(1))
            detail = where.group(2).strip().rstrip(".").lstrip(", ")
            reason = f"{reason}: {detail}" if detail else reason
        else:
            try:
                t_fail = float(F.stats().get("tcur", t0))
            except RuntimeError:
                t_fail = t0
        good = seg[(seg < t_fail) & (seg > t0)]
        x_last, z_last, t_last = x, z, t0
        if len(good):
            try:
                out = _quiet(self._integrator(t0, good, rtol, x_nominal, max_step), io.StringIO(),
                             x0=x, z0=z, p=p)
                x_last, z_last = np.array(out["xf"])[:, -1], np.array(out["zf"])[:, -1]
                t_last = float(good[-1])
            except RuntimeError:
                pass
        names = self.model.x_names
        culprits = ""
        if names:
            d = self._dae
            rhs = ca.Function("rhs", [d["t"], d["x"], d["z"], d["p"]], [d["ode"]])
            rate = np.array(rhs(t_last, x_last, z_last, p)).ravel()
            bad = [i for i in range(len(names)) if not np.isfinite(x_last[i] + rate[i])]
            order = bad or list(np.argsort(-np.abs(rate) / x_nominal)[:3])
            culprits = f"; fastest-changing states at t = {t_last:.6g} s: " + ", ".join(
                f"{names[i]} = {x_last[i]:.4g} (d/dt {rate[i]:.3g})" for i in order)
        return SolverError(f"IDAS failed at t = {t_fail:.6g} s ({reason}){culprits}")


def _quiet(F: ca.Function, sink: io.StringIO, **inputs: object) -> dict:
    """Call an integrator with SUNDIALS' and CasADi's own messages caught in ``sink`` (they
    reach the user through the SolverError instead)."""
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        return F(**inputs)
