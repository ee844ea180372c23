"""Time integration with CasADi's IDAS: the only place in injnet that builds an integrator.

Exact Jacobians come from the SX expressions. The integrator works on scaled variables,
x / x_nominal and z / z_nominal, with every algebraic residual divided by the largest entry
of its Jacobian row at the start: an injector mixes pressures of 1e8 Pa, masses of 1e-10 kg
and lifts of 1e-5 m, and unscaled Newton matrices of such a system are too ill-conditioned
to solve. One rtol then serves every variable (absolute tolerance rtol in scaled units).
Time tables and drive commands have corners; the integration restarts at each one (a
breakpoint) instead of stepping across the kink, and every segment is integrated with the
segment time ``t_seg`` (its middle) as a parameter, so that each input is one smooth piece
over the segment, ends included. A segment that fails is tried again at a
tenth, then a hundredth of the tolerance (``stats["retries"]`` counts the segments that
needed it) before the failure is reported.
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
# sparse LU on the scaled system: twice as fast as CasADi's default QR on an injector
LINEAR_SOLVER = "csparse"
_RELAX_RATE = 2e4  # [1/s] artificial damping of the static initialisation


def _quiet(F: ca.Function, sink: io.StringIO, **inputs: object) -> dict:
    """Call an integrator with SUNDIALS' and CasADi's own messages caught in ``sink`` (they
    reach the user through the SolverError instead)."""
    with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
        return F(**inputs)


class Simulator:
    """Integrators for one compiled model, built once per output grid and reused."""

    def __init__(self, model: Model) -> None:
        self.model = m = model
        p0 = m.p_default
        # IDAS needs a state: a purely algebraic circuit gets one that never moves
        if m.x.numel():
            x, ode, x0, nominal = m.x, m.ode, m.x0, m.x_nominal
        else:
            x, ode, x0, nominal = ca.SX.sym("static"), ca.SX(0), ca.SX(0), np.ones(1)
        x0_default = np.array(ca.Function("x0", [m.p], [x0])(p0)).ravel()
        z0_default = np.array(ca.Function("z0", [m.p], [m.z_guess])(p0)).ravel()
        self._xn = np.where(nominal > 0, nominal, np.maximum(np.abs(x0_default), 1e-12))
        self._zn = np.where(m.z_nominal > 0, m.z_nominal, np.maximum(np.abs(z0_default), 1e-12))
        nx, nz = x.numel(), m.z.numel()
        pp = ca.vertcat(m.p, m.t_seg)  # the integrator's parameters: p and the segment time
        xt, zt = ca.SX.sym("xs", nx), ca.SX.sym("zs", nz)
        scale_x, scale_z = ca.DM(self._xn), ca.DM(self._zn)

        def scaled(expr: ca.SX) -> ca.SX:
            return ca.substitute(expr, ca.vertcat(x, m.z), ca.vertcat(scale_x * xt, scale_z * zt))

        alg = scaled(m.alg)
        if nz:
            # row equilibration: each residual divided by its largest Jacobian entry at start
            jac = ca.Function("row_jacobian", [xt, zt, pp, m.t], [ca.jacobian(alg, ca.vertcat(xt, zt))])
            rows = np.abs(np.array(jac(x0_default / self._xn, z0_default / self._zn,
                                       np.append(p0, 0.0), 0.0)))
            row_scale = np.max(np.where(np.isfinite(rows), rows, 0), axis=1)
            alg = alg / ca.DM(np.where(row_scale > 0, row_scale, 1.0))
        self._dae = {"x": xt, "z": zt, "p": pp, "t": m.t, "ode": scaled(ode) / scale_x,
                     "alg": alg}
        self._x0 = ca.Function("x0", [m.p], [x0 / scale_x])
        self._z0 = ca.Function("z0", [m.p], [m.z_guess / scale_z])
        self._y = ca.Function("y", [m.t, xt, zt, pp], [scaled(m.y)])
        self._start_of_x = None if m.start_of_x is None else scaled(m.start_of_x) / scale_x
        self._y_mapped: dict[int, ca.Function] = {}
        self._cache: dict[tuple, ca.Function] = {}

    def _integrator(self, t0: float, grid: np.ndarray, rtol: float, max_step: float
                    ) -> ca.Function:
        key = (t0, tuple(grid), rtol, max_step)
        if key not in self._cache:
            opts = {"reltol": rtol, "abstol": rtol, "max_num_steps": 200000,
                    "calc_ic": True, "disable_internal_warnings": True,
                    "linear_solver": LINEAR_SOLVER}
            if max_step > 0:
                opts["max_step_size"] = max_step
            self._cache[key] = ca.integrator("sim", "idas", self._dae, t0, list(grid), opts)
        return self._cache[key]

    def run(self, t_end: float, dt: float | None = None, rtol: float = 1e-6,
            parameters: dict[str, float] | None = None, max_step: float = 0.0,
            initialize: str = "given") -> Results:
        """Integrate from 0 to ``t_end``; outputs every ``dt`` (default: 500 intervals).

        ``initialize="static"`` starts every mass at rest in static equilibrium under the
        loads at t = 0 (see ``_static_start``) instead of at its given x0.
        """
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
        if initialize == "static":
            x, z = self._static_start(x, z, p)
        tol = 1e-9 * t_end
        times: list[float] = []
        segment_times: list[float] = []
        xs: list[np.ndarray] = []
        zs: list[np.ndarray] = []
        started = _time.perf_counter()
        counts = {"nsteps": 0, "nfevals": 0, "njevals": 0, "netfails": 0, "nncfails": 0}
        retries = 0
        for k, (t0, t1) in enumerate(zip(edges, edges[1:])):
            inner = grid[(grid > t0 + tol) & (grid < t1 - tol)]
            # the first output is t0 itself: IDAS reports the consistent algebraic values there
            seg = np.concatenate([[t0] if k == 0 else [], inner, [t1]])
            on_grid = np.abs(grid - t1) <= tol
            reported = np.concatenate([[0.0] if k == 0 else [], inner,
                                       grid[on_grid][:1] if on_grid.any() else [np.nan]])
            F = self._integrator(t0, seg, rtol, max_step)
            said = io.StringIO()
            pp = np.append(p, 0.5 * (t0 + t1))
            try:
                out = _quiet(F, said, x0=x, z0=z, p=pp)
            except RuntimeError as err:
                # retries of the segment at a tenth, then a hundredth of the tolerance: the
                # corrector of a stiff, non-smooth system (contacts, valves closing) often
                # passes then
                for tighter in (rtol / 10, rtol / 100):
                    retry = self._integrator(t0, seg, tighter, max_step)
                    try:
                        out = _quiet(retry, io.StringIO(), x0=x, z0=z, p=pp)
                        F, retries = retry, retries + 1
                        break
                    except RuntimeError:
                        continue
                else:
                    raise self._failure(F, err, said.getvalue(), t0, seg, x, z, pp, rtol,
                                        max_step) from None
            stats = F.stats()
            for key in counts:
                counts[key] += stats.get(key, 0) if key != "njevals" else stats.get("n_call_jacF", 0)
            xf, zf = np.array(out["xf"]), np.array(out["zf"])
            keep = np.isfinite(reported)
            times += list(reported[keep])
            segment_times += [pp[-1]] * int(keep.sum())
            xs += list(xf.T[keep])
            zs += list(zf.T[keep])
            x, z = xf[:, -1], zf[:, -1]
        wall = _time.perf_counter() - started
        T = np.array(times)
        X, Z = np.array(xs).T, np.array(zs).T
        N = len(T)
        if m.storage:
            masses = X[m.storage] * self._xn[m.storage, None]
            if np.any(masses < 0):
                row, col = np.unravel_index(int(np.argmin(masses)), masses.shape)
                first = int(np.argmax(np.any(masses < 0, axis=0)))
                raise SolverError(
                    f"the fluid of {m.x_names[m.storage[row]]} ran out at t = {T[first]:.6g} s "
                    "(its mass went negative: more is drawn from the volume than it holds)")
        if N not in self._y_mapped:
            self._y_mapped[N] = self._y.map(N)
        Y = np.array(self._y_mapped[N](T.reshape(1, -1), X, Z if Z.size else np.zeros((0, N)),
                                       np.vstack([np.tile(p.reshape(-1, 1), (1, N)),
                                                  np.array(segment_times).reshape(1, -1)])))
        finite = np.isfinite(Y)
        if not finite.all():
            first = int(np.argmax(~finite.all(axis=0)))
            bad = [m.y_names[i] for i in np.where(~finite[:, first])[0][:5]]
            raise SolverError(f"results are not finite from t = {T[first]:.6g} s on: "
                              f"{', '.join(bad)} (outside the range of the fluid or component "
                              "laws; check the parameters)")
        columns = {name: Y[i] for i, name in enumerate(m.y_names)}
        units = dict(zip(m.y_names, m.y_units))
        final = dict(zip(m.x_names, (x * self._xn).tolist()))
        final |= dict(zip(m.z_names, (z * self._zn).tolist()))
        return Results(T, columns, units, stats={"wall_time": wall, **counts, "retries": retries},
                       final=final)

    def _static_start(self, x: np.ndarray, z: np.ndarray, p: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Positions of static equilibrium at t = 0, by dynamic relaxation (scaled states).

        The masses move under the forces at t = 0 with a strong artificial damping while every
        other state keeps its start value for the current positions (a chamber keeps its
        initial pressure as a piston settles into it); the inputs are frozen at t = 0. The end
        state is the start of the simulation.
        """
        m = self.model
        if not m.mechanical or self._start_of_x is None:
            return x, z
        if "static" not in self._cache:
            xs, t = self._dae["x"], ca.vertcat(m.t, m.t_seg)  # inputs frozen at t = 0
            start = ca.substitute(self._start_of_x, t, ca.DM.zeros(2))
            ode = ca.substitute(self._dae["ode"], t, ca.DM.zeros(2))
            positions = sorted(i for i, _ in m.mechanical)
            velocities = {j for _, j in m.mechanical}
            moving = ca.vertcat(*[xs[i] for i in positions])
            speeds = ca.vertcat(*[ode[i] for i in positions])
            # other states keep their start value for the current positions, exactly
            follow = ca.mtimes(ca.jacobian(start, moving), speeds)
            rates = []
            for i in range(xs.numel()):
                if i in positions:
                    rates.append(ode[i])
                elif i in velocities:
                    rates.append(ode[i] - _RELAX_RATE * xs[i])
                else:
                    rates.append(follow[i])
            dae = {"x": xs, "z": self._dae["z"], "p": m.p, "ode": ca.vertcat(*rates),
                   "alg": ca.substitute(self._dae["alg"], t, ca.DM.zeros(2))}
            self._cache["static"] = ca.integrator(
                "relax", "idas", dae, 0.0, [0.03],
                {"reltol": 1e-8, "abstol": 1e-8, "max_num_steps": 20000,
                 "disable_internal_warnings": True, "linear_solver": LINEAR_SOLVER})
        try:
            out = _quiet(self._cache["static"], io.StringIO(), x0=x, z0=z, p=p)
        except RuntimeError as err:
            code = re.search(r"IDA_[A-Z_]+", str(err))
            raise SolverError("static initialisation failed: the masses found no equilibrium at "
                              f"t = 0 ({code.group(0) if code else 'IDAS failed'}; are the "
                              "loads on some mass unbalanced or beyond its stops?)") from None
        x_eq, z_eq = np.array(out["xf"]).ravel(), np.array(out["zf"]).ravel()
        speeds = [abs(x_eq[j] * self._xn[j]) for _, j in m.mechanical]
        if max(speeds) > 1e-6:
            worst = m.x_names[m.mechanical[int(np.argmax(speeds))][1]]
            raise SolverError(f"static initialisation did not settle: {worst} still moves at "
                              f"{max(speeds):.3g} m/s (an unstable or unsupported mass?)")
        for _, j in m.mechanical:
            x_eq[j] = 0.0
        return x_eq, z_eq

    def _failure(self, F: ca.Function, err: RuntimeError, said: str, t0: float,
                 seg: np.ndarray, x: np.ndarray, z: np.ndarray, p: np.ndarray, rtol: float,
                 max_step: float) -> SolverError:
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
                out = _quiet(self._integrator(t0, good, rtol, max_step), io.StringIO(),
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
            rate = np.array(rhs(t_last, x_last, z_last, p)).ravel()  # scaled: per nominal
            bad = [i for i in range(len(names)) if not np.isfinite(x_last[i] + rate[i])]
            order = bad or list(np.argsort(-np.abs(rate))[:3])
            culprits = f"; fastest-changing states at t = {t_last:.6g} s: " + ", ".join(
                f"{names[i]} = {x_last[i] * self._xn[i]:.4g} (d/dt {rate[i] * self._xn[i]:.3g})"
                for i in order)
        return SolverError(f"IDAS failed at t = {t_fail:.6g} s ({reason}){culprits}")
