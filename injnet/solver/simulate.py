"""Time integration of a compiled model: the run.

A run (``Simulator.run``) starts where its start mode puts it (``start``), goes through the
segments between the inputs' corners (``segments``: each integrated with its middle ``t_seg``
as a parameter, one that fails tried again tighter) and evaluates every result column at the
instants asked for. The integrators (``idas``) solve the scaled DAE of ``scaled`` (variables by
their nominals, algebraic rows by their Jacobian at the start, the scales computed from each
run's own parameters) with exact Jacobians, from machine code where a C compiler is present
(``codegen``, kept on disk by ``cache``) or in CasADi's virtual machine; both give the same
numbers. With ``sensitivities`` (``sensitivity``) the same pass through the segments also
integrates the derivatives of chosen result columns by chosen parameters.
"""

from __future__ import annotations

import logging
import math
import re
import time as _time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..compiler.model import Model
from ..core.errors import CircuitError, NotSupported, SolverError
from ..core.results import Results
from . import cache, codegen, idas, kept_starts
from .config import RunConfig, or_environment
from .evaluate import evaluate
from .recent import Recent
from .scaled import ScaledDae
from .segments import Failure, Segment, piecewise, segments
from .sensitivity import Sensitivities
from .start import START_MODES, STARTS_KEPT, Start

DEFAULT_POINTS = 500
#: integrators kept per model (one per segment grid and tolerance; a sweep of a drive time
#: makes new grids at every point, so the oldest are dropped)
INTEGRATORS_KEPT = 64
#: output instants per evaluation of the output map (one map of this size per simulator)
OUTPUT_CHUNK = 256
PREPARED_KEPT = 64  # starts (scales, scaled start values) kept per model, by parameter values


@dataclass(frozen=True)
class Resume:
    """Where a run continues another: its instant ``t0`` and the values of every state and
    algebraic unknown there, SI, by name (``Results.final`` of the run before). A run that
    resumes starts there instead of in its start mode; its time goes on from ``t0``."""

    t0: float
    values: Mapping[str, float]


class Simulator:
    """Integrators for one compiled model, built once per output grid and reused.

    ``config.machine_code`` (``RunConfig``; by default the environment's): True builds the
    integrators from machine code (``codegen``), False from CasADi's virtual machine, None
    decides by the size of the model (``codegen.wanted``): a small model starts in the VM, or
    from its library when one was compiled before, and is compiled once its runs in the VM have
    taken ``codegen.DEFERRED_BUDGET`` (``_spent``). Both give the same numbers;
    ``self.machine_code`` says which one runs.
    """

    def __init__(self, model: Model, config: RunConfig | None = None) -> None:
        self.model = model
        self.config = config = or_environment(config)
        self.dae = ScaledDae(model)
        self._size = size = self.dae.residual_code.n_instructions()
        self._prepared: Recent[bytes, _Prepared] = Recent(PREPARED_KEPT)
        self._starts: dict[str, Start] = {}
        #: seconds of runs in the VM left before a small circuit is compiled (None: never)
        self._budget: float | None = None
        self._library: codegen.Library | None = None
        built = None
        if codegen.wanted(config.machine_code, size):
            built = self._machine_code()
        elif config.machine_code is None and self._library_of().command is not None:
            if self._library_of().ready():  # compiled before, by this or another process
                built = self._machine_code()  # None, said on the log, if it does not load
            else:
                self._budget = codegen.DEFERRED_BUDGET
        self._use(built)

    def _library_of(self) -> codegen.Library:
        """The model's library in the cache (its key is worked out once)."""
        if self._library is None:
            self._library = codegen.Library(self.dae.identity(), codegen.levels(self._size),
                                            self.model.name, self.config)
        return self._library

    def _machine_code(self) -> dict[str, ca.Function] | None:
        """The model's compiled Functions, compiled first if they are not in the cache."""
        return self._library_of().load({"residual": "dae", "jacobian": "jacF", "outputs": "y"},
                                       self.dae.machine_code)

    def _use(self, built: dict[str, ca.Function] | None) -> None:
        """Run from the compiled library ``built``, or in the VM (None)."""
        dae = self.dae
        self.machine_code = built is not None
        if built is not None:
            self._jacobian, self._outputs, self._oracle = (
                built["jacobian"], built["outputs"], built["residual"])
        else:
            self._jacobian, self._outputs = dae.jacobian, dae.outputs
            # an integrator derives its own Jacobian from an SX residual: cheap for a small
            # circuit, which is then spared the MX call around every evaluation; a large one
            # shares ``jacobian`` through MX
            self._oracle = dae.residual_code if self._size < codegen.MIN_INSTRUCTIONS \
                else _wrapped(dae.residual)
        # integrators and the output map are built from what runs: anew after a switch
        self._y_map: ca.Function | None = None
        self._cache: Recent[tuple, ca.Function] = Recent(INTEGRATORS_KEPT)

    def _spent(self, seconds: float) -> None:
        """Count a run's time in the VM; compile the model once the budget is spent, or take
        its library as soon as another process has compiled it (a sweep's workers)."""
        if self._budget is None:
            return
        self._budget -= seconds
        if self._budget <= 0 or self._library_of().ready():
            self._budget = None  # one attempt: a failed compile stays in the VM, said on the log
            built = self._machine_code()
            if built is not None:
                self._use(built)

    def _integrator(self, t0: float, grid: np.ndarray, rtol: float, max_step: float
                    ) -> ca.Function:
        key = (t0, tuple(grid), rtol, max_step)
        found = self._cache.get(key)
        if found is None:
            found = idas.integrator("sim", self._oracle, t0, grid, rtol, max_step)
            self._cache.put(key, found)
        return found

    def _start(self, mode: str) -> Start:
        """The start mode ``mode`` of this model (made once)."""
        if mode not in self._starts:
            if mode not in START_MODES:
                raise CircuitError(f"initialize: '{mode}' is not a start mode (one of "
                                   f"{', '.join(START_MODES)})")
            config = self.config
            kept = kept_starts.on_disk(self.dae, mode, STARTS_KEPT, cache.usable(config.cache),
                                       logging.getLogger(config.log))
            self._starts[mode] = START_MODES[mode](self.dae, kept)
        return self._starts[mode]

    def sensitivities(self, parameters: Sequence[str], outputs: Sequence[str]) -> Sensitivities:
        """What ``run(..., sensitivities=...)`` integrates for the derivatives of the result
        columns ``outputs`` by the late-bound parameters ``parameters``."""
        return Sensitivities(self.dae, parameters, outputs)

    def run(self, t_end: float | None = None, dt: float | None = None, rtol: float = 1e-6,
            overrides: Mapping[str, float] | None = None, max_step: float = 0.0,
            initialize: str = "given", times: Sequence[float] | np.ndarray | None = None,
            sensitivities: Sensitivities | None = None, resume: Resume | None = None
            ) -> Results:
        """Integrate from 0 to ``t_end``; outputs every ``dt`` (default: 500 intervals), or at
        the instants ``times`` (increasing, from t >= 0; the run ends at the last).
        With ``resume``, from its instant and values on instead (``initialize`` is not used;
        ``t_end`` and ``times`` are instants after it; no sensitivities).

        ``overrides`` {"comp.param": SI number} for the late-bound parameters;
        ``initialize`` the start mode (``start.START_MODES``: "static" starts every mass at
        rest in static equilibrium under the loads at t = 0). With ``sensitivities``
        (``self.sensitivities(...)``), ``Results.sensitivities`` holds the derivatives of its
        outputs by its parameters at every instant.
        """
        t0 = 0.0 if resume is None else float(resume.t0)
        instants = _instants(t_end, dt, times, t0)
        sens = sensitivities
        if sens is not None and sens.dae is not self.dae:
            raise SolverError("these sensitivities were made for another simulator")
        if sens is not None and resume is not None:
            raise NotSupported("sensitivities of a run that continues another (resume)")
        began, machine_code = _time.perf_counter(), self.machine_code
        m, dae = self.model, self.dae
        p = m.parameter_values(dict(overrides) if overrides else None)
        ready = self._prepare(p)
        xn, zn, _ = ready.scales
        if resume is None:
            start = self._start(initialize)
            q0 = dae.pack(p, 0.0, ready.scales)
            x, z = start.states(ready.x, ready.z, q0)
        else:
            x, z = self._resumed(resume, xn, zn)
        if sens is not None:
            theta, seed_q, seed_p = sens.seeds(p)
            sx = start.sensitivities(ready.x, ready.z, q0, sens.start(p, xn, theta), seed_q)
            sxs: list[np.ndarray] = []
            szs: list[np.ndarray] = []
        reported: list[np.ndarray] = []
        segment_times: list[np.ndarray] = []
        xs: list[np.ndarray] = []
        zs: list[np.ndarray] = []
        started = _time.perf_counter()
        counts = {"nsteps": 0, "nfevals": 0, "njevals": 0, "netfails": 0, "nncfails": 0}
        retries = 0
        for seg in segments(instants, m.breakpoint_times(p), t0):
            q, pp = ready.segment(seg.t_seg)
            xf, zf, stats, retried = self._segment(seg, x, z, q, pp, rtol, max_step, xn)
            retries += retried
            for key in counts:
                counts[key] += stats.get("nlinsetups" if key == "njevals" else key, 0)
            reported.append(seg.reported)
            segment_times.append(np.full(len(seg.rows), seg.t_seg))
            xs.append(xf[seg.rows])
            zs.append(zf[seg.rows])
            if sens is not None:
                sxf, szf = sens.segment(seg, x, zf[0], q, sx, seed_q, rtol, max_step)
                sxs.append(sxf[:, :, seg.rows])
                szs.append(szf[:, :, seg.rows])
                sx = sxf[:, :, -1]
            x, z = xf[-1], zf[-1]
        wall = _time.perf_counter() - started
        T = instants[np.concatenate(reported)]
        X, Z = np.vstack(xs) * xn, np.vstack(zs) * zn  # one row per output time
        if not m.x.numel():
            X = np.zeros((len(T), 0))  # the state IDAS was given is none of the model's
        if m.storage:
            masses = X[:, m.storage].T
            if np.any(masses < 0):
                row, col = np.unravel_index(int(np.argmin(masses)), masses.shape)
                first = int(np.argmax(np.any(masses < 0, axis=0)))
                raise SolverError(
                    f"the fluid of {m.x_names[m.storage[row]]} ran out at t = {T[first]:.6g} s "
                    "(its mass went negative: more is drawn from the volume than it holds)")
        t_segs = np.concatenate(segment_times)
        Y = self._columns(T, X, Z, ready.output_parameters, t_segs)
        finite = np.isfinite(Y)
        if not finite.all():
            first = int(np.argmax(~finite.all(axis=0)))
            bad = [m.y_names[i] for i in np.where(~finite[:, first])[0][:5]]
            raise SolverError(f"results are not finite from t = {T[first]:.6g} s on: "
                              f"{', '.join(bad)} (outside the range of the fluid or component "
                              "laws; check the parameters)")
        columns = {name: Y[i] for i, name in enumerate(m.y_names)}
        units = dict(zip(m.y_names, m.y_units))
        final = dict(zip(m.x_names, X[-1].tolist()))
        final |= dict(zip(m.z_names, Z[-1].tolist()))
        results = Results(T, columns, units, final=final, stats={
            "wall_time": wall, **counts, "retries": retries, "machine_code": float(machine_code)})
        if sens is not None:
            dX = np.concatenate(sxs, axis=2) * xn[:, None, None]
            dZ = np.concatenate(szs, axis=2) * zn[:, None, None]
            results.sensitivities = sens.outputs_derivatives(
                T, X, Z, p, t_segs, dX[:m.x.numel()], dZ, seed_p, theta)
        if not machine_code:
            self._spent(_time.perf_counter() - began)
        return results

    def _columns(self, T: np.ndarray, X: np.ndarray, Z: np.ndarray, parameters: np.ndarray,
                 t_segs: np.ndarray) -> np.ndarray:
        """Every result column (one row each) at the instants ``T`` with the states ``X``, the
        algebraic values ``Z`` (one row per instant, SI) and the output parameters.

        The outputs are evaluated ``OUTPUT_CHUNK`` instants at a time by one map of that size,
        built once (a map's build grows faster than its size: a new one for every length of
        run cost more than the evaluation); the last chunk is padded with its final instant.
        Each instant is the same call of the outputs as in a map of all of them: the same bits.
        """
        if self._y_map is None:  # the parameters are one column shared by every instant
            self._y_map = self._outputs.map("y_map", "serial", OUTPUT_CHUNK, [3], [])
        n = len(T)
        rows = np.empty((n, self._y_map.size1_out(0)))
        for first in range(0, n, OUTPUT_CHUNK):
            last = min(first + OUTPUT_CHUNK, n)
            chunk = slice(first, last) if last - first == OUTPUT_CHUNK else \
                np.minimum(np.arange(first, first + OUTPUT_CHUNK), n - 1)
            (values,), _ = evaluate(self._y_map, [T[chunk], X[chunk], Z[chunk], parameters,
                                                  t_segs[chunk]], [0])
            rows[first:last] = values[:last - first]
        return np.ascontiguousarray(rows.T)

    def state_scales(self, overrides: Mapping[str, float] | None = None) -> dict[str, float]:
        """The scale of every state [SI] with the parameter values ``overrides``: the magnitude
        the integrator's error control judges it by."""
        m = self.model
        if not m.x.numel():
            return {}
        ready = self._prepare(m.parameter_values(dict(overrides) if overrides else None))
        return dict(zip(m.x_names, ready.scales[0].tolist()))

    def _resumed(self, resume: Resume, x_scale: np.ndarray, z_scale: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The scaled states and algebraic guesses of ``resume``; a clear error for a value it
        does not hold (the results of another circuit)."""
        m = self.model
        missing = [n for n in (*m.x_names, *m.z_names) if n not in resume.values]
        if missing:
            raise SolverError(f"cannot resume at t = {resume.t0:g} s: no value of "
                              f"{', '.join(missing[:3])} (the final values of another circuit?)")
        x = np.array([resume.values[n] for n in m.x_names], dtype=float)
        z = np.array([resume.values[n] for n in m.z_names], dtype=float)
        if not m.x.numel():
            x = np.zeros(1)  # the state IDAS is given, which never moves
        return x / x_scale, z / z_scale

    def _segment(self, seg: Segment, x: np.ndarray, z: np.ndarray, q: np.ndarray,
                 pp: np.ndarray, rtol: float, max_step: float, x_scale: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, dict, int]:
        """One segment's states and algebraic values at its grid (one row per instant), IDAS's
        counters and how many attempts were repeated (``segments.piecewise``); a failure is
        a SolverError saying when and which states moved fastest."""

        def attempt(grid: np.ndarray, tolerance: float, x0: np.ndarray, z0: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, dict]:
            F = self._integrator(float(grid[0]), grid, tolerance, max_step)
            with idas.quiet() as sink:
                try:
                    (xf, zf), stats = evaluate(F, [x0, z0, pp], [0, 1])
                except RuntimeError as err:
                    raise _failed(err, sink.getvalue(), float(grid[0]), x0, z0) from err
            return xf, zf, stats

        try:
            return piecewise(attempt, seg.grid, x, z, rtol)
        except Failure as failure:
            raise self._failure(failure, seg, q, rtol, max_step, x_scale) from None

    def _prepare(self, p: np.ndarray) -> _Prepared:
        """What a run with parameter values ``p`` starts from (worked out once per values)."""
        key = p.tobytes()
        ready = self._prepared.get(key)
        if ready is None:
            dae = self.dae
            x0, z0 = dae.start(p)
            scales = dae.scales(p, x0, z0, self._jacobian)
            ready = _Prepared(dae, p, scales, x0 / scales[0], z0 / scales[1],
                              dae.output_parameters(p))
            self._prepared.put(key, ready)
        return ready

    def _failure(self, failure: Failure, seg: Segment, q: np.ndarray, rtol: float,
                 max_step: float, x_scale: np.ndarray) -> SolverError:
        """Say when the integrator stopped, why, and which states moved fastest just before."""
        t0, x, z = failure.t0, failure.x, failure.z
        t_fail = t0 if failure.t is None else failure.t
        good = seg.grid[(seg.grid < t_fail) & (seg.grid > t0)]
        x_last, z_last, t_last = x, z, t0
        if len(good):
            try:
                with idas.quiet():
                    (xf, zf), _ = evaluate(self._integrator(t0, good, rtol, max_step),
                                           [x, z, self.dae.integrator_parameters(q)], [0, 1])
                x_last, z_last = xf[-1], zf[-1]
                t_last = float(good[-1])
            except RuntimeError:
                pass
        names = self.model.x_names
        culprits = ""
        if names:
            rate = self.dae.rates(t_last, x_last, z_last, q)  # scaled: per nominal
            bad = [i for i in range(len(names)) if not np.isfinite(x_last[i] + rate[i])]
            order = bad or list(np.argsort(-np.abs(rate))[:3])
            culprits = f"; fastest-changing states at t = {t_last:.6g} s: " + ", ".join(
                f"{names[i]} = {x_last[i] * x_scale[i]:.4g} (d/dt {rate[i] * x_scale[i]:.3g})"
                for i in order)
        return SolverError(f"IDAS failed at t = {t_fail:.6g} s ({failure.reason}){culprits}")


def _failed(err: RuntimeError, said: str, t0: float, x: np.ndarray, z: np.ndarray) -> Failure:
    """The failure of an attempt from ``t0`` (values ``x``, ``z``): when it stopped and why,
    from IDAS's message ``said`` and the error."""
    text = str(err)
    reason = text.split("returned", 1)[-1].split(".")[0].strip(' "') if "returned" in text \
        else text.splitlines()[-1]
    where = re.search(r"At t = ([-+0-9.eE]+)(?:,| and h = [-+0-9.eE]+,)? *(.*)", said)
    t_fail: float | None = None
    if where:
        t_fail = float(where.group(1))
        detail = where.group(2).strip().rstrip(".").lstrip(", ")
        reason = f"{reason}: {detail}" if detail else reason
    else:
        try:
            t_fail = float(getattr(err, "stats", {}).get("tcur", t0))
        except (TypeError, ValueError):
            pass
    return Failure(err, t_fail, t0, x, z, reason)


def _instants(t_end: float | None, dt: float | None,
              times: Sequence[float] | np.ndarray | None, t0: float = 0.0) -> np.ndarray:
    """The instants a run from ``t0`` reports: ``times`` as given (checked), else the grid
    from ``t0`` to ``t_end`` every ``dt`` (default: ``DEFAULT_POINTS`` intervals)."""
    if times is not None:
        out = np.asarray(times, dtype=float)
        if out.ndim != 1 or not len(out) or out[0] < t0 or np.any(np.diff(out) <= 0):
            raise SolverError(f"the instants must increase strictly, from t >= {t0:g} s")
        if not out[-1] > t0:
            raise SolverError(f"the last instant must be after t = {t0:g} s")
        if t_end is not None and t_end != out[-1]:
            raise SolverError(f"t_end {t_end:g} s is not the last instant, {out[-1]:g} s: give "
                              "one or the other")
        return out
    if t_end is None or not t_end > t0:
        raise SolverError(f"t_end must be > {t0:g} s, got "
                          f"{t_end if t_end is None else f'{t_end:g}'} s")
    span = t_end - t0
    n = DEFAULT_POINTS if not dt else max(1, math.ceil(span / dt - 1e-9))
    return np.linspace(t0, t_end, n + 1)


class _Prepared:
    """The start of the runs with one set of parameter values: the scales, the scaled start
    values, the output map's parameters and each segment's residual parameters (by ``t_seg``).
    Its arrays are never written to: a run copies what it changes."""

    def __init__(self, dae: ScaledDae, p: np.ndarray, scales: tuple[np.ndarray, ...],
                 x: np.ndarray, z: np.ndarray, output_parameters: np.ndarray) -> None:
        self.dae, self.p, self.scales = dae, p, scales
        self.x, self.z, self.output_parameters = x, z, output_parameters
        self._segments: Recent[float, tuple[np.ndarray, np.ndarray]] = Recent(INTEGRATORS_KEPT)

    def segment(self, t_seg: float) -> tuple[np.ndarray, np.ndarray]:
        """``q`` (``ScaledDae.pack``) of the segment whose middle is ``t_seg``, and the
        residual's parameters made from it."""
        found = self._segments.get(t_seg)
        if found is None:
            q = self.dae.pack(self.p, t_seg, self.scales)
            found = (q, self.dae.integrator_parameters(q))
            self._segments.put(t_seg, found)
        return found


def _wrapped(residual: ca.Function) -> ca.Function:
    """The residual behind an MX call: the integrators built from it share its Jacobian (its
    ``custom_jacobian``) instead of deriving their own, as they do from a compiled library."""
    args = [ca.MX.sym(name, residual.sparsity_in(i)) for i, name in enumerate(residual.name_in())]
    outputs = [ca.densify(value) for value in residual.call(args)]  # IDAS takes dense outputs
    return ca.Function("dae", args, outputs, residual.name_in(), residual.name_out())
