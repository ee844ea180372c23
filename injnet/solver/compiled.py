"""A circuit compiled once, run for many parameter values (bound late).

    compiled = injnet.compile(circuit)
    for p in ("80 MPa", "140 MPa"):
        compiled.simulate(overrides={"rail.p": p})

``CompiledCircuit`` is what the rest of injnet runs a circuit through: simulation, forward
sensitivities (``sensitivities``, a fit's Jacobian), the runs of a linear analysis, and the
scaled DAE an FMU carries (``fixed_scaled_dae``). It keeps the DAE, its integrators and the
circuit it was made from. Where a C compiler is present, the equations also become machine
code, compiled once per model and kept on disk (``RunConfig.machine_code`` False keeps them in
CasADi's virtual machine; see ``codegen``); the built model is kept on disk too, by the
circuit's structure, and loaded by a later process (``built``). A run with other parameter values rebuilds the
components with them (so every check holds for the new values) and passes the numbers to the
same integrators; a change that alters the equations (a time table, an optional parameter, a
structural number such as a pipe's cells) needs a new compile, and says so.

``CompiledCircuits`` is a cache of them by structure, owned by whoever runs circuits again
with other numbers (``injnet.simulate``, each worker of a study, a fit).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ..compiler.model import Model
from ..core.circuit import Circuit
from ..core.errors import CircuitError, InjnetError, RunSettingError
from ..core.results import Results
from ..core.units import to_si
from ..core.views import html_table
from . import built
from .config import RunConfig, or_environment
from .recent import Recent
from .record import run_record
from .scaled import FixedScaledDae
from .sensitivity import Sensitivities
from .simulate import Resume, Simulator
from .steady import OperatingPoint

#: run settings: SI unit of each (unit strings are accepted wherever a number is)
RUN_SETTINGS = {"t_end": "s", "dt": "s", "rtol": "1", "max_step": "s"}
#: the result column of the crank angle [deg], where the circuit gives an engine speed
CRANK_ANGLE = "crank_angle"


#: limits of a run: the output grid (points, and values in memory) and the tolerance
MAX_POINTS = 2_000_000
MAX_VALUES = 100_000_000  # 800 MB of results
RTOL_RANGE = (1e-12, 1e-2)


def run_setting(name: str, value: object) -> float:
    """A run setting as an SI float ("3 ms" -> 0.003), with a clear error."""
    try:
        number = to_si(value, RUN_SETTINGS[name])
    except CircuitError as err:
        raise CircuitError(f"{name}: {err.message}") from None
    if not math.isfinite(number):
        raise CircuitError(f"{name}: {value!r} is not a finite number")
    return number


def check_run(t_end: float, dt: float | None, rtol: float, max_step: float,
              columns: int) -> None:
    """Refuse run settings that cannot give a result: a clear error with the limit."""
    if t_end <= 0:
        raise RunSettingError(f"t_end must be > 0 s, got {t_end:g} s", settings=("t_end",))
    if dt is not None and dt <= 0:
        raise RunSettingError(f"dt (the output interval) must be > 0 s, got {dt:g} s",
                              settings=("dt",))
    if max_step < 0:
        raise RunSettingError(f"max_step must be >= 0 s (0: no limit), got {max_step:g} s",
                              settings=("max_step",))
    if not RTOL_RANGE[0] <= rtol <= RTOL_RANGE[1]:
        raise RunSettingError(f"rtol {rtol:g} is out of range: IDAS needs {RTOL_RANGE[0]:g} <= "
                              f"rtol <= {RTOL_RANGE[1]:g}", settings=("rtol",))
    points = t_end / dt if dt else 0.0
    if points > MAX_POINTS or points * max(columns, 1) > MAX_VALUES:
        raise RunSettingError(
            f"the output grid t_end / dt = {t_end:g} s / {dt:g} s = {points:.3g} points of "
            f"{columns} columns is too fine (at most {MAX_POINTS:,} points and "
            f"{MAX_VALUES:,} values): raise dt or lower t_end", settings=("t_end", "dt"))


class CompiledCircuit:
    """The DAE of a circuit and the integrators built from it, run with ``config``
    (``RunConfig``; by default the environment's)."""

    def __init__(self, circuit: Circuit, config: RunConfig | None = None) -> None:
        self.circuit = circuit
        self.config = or_environment(config)
        self.model: Model = built.model(circuit, self.config)
        self.simulator = Simulator(self.model, self.config)
        self._structure = circuit.structure()

    @property
    def parameters(self) -> dict[str, float]:
        """The late-bound parameters by key, with the values compiled in as defaults."""
        return dict(zip(self.model.p_names, self.model.p_default.tolist()))

    @functools.cached_property
    def counting_states(self) -> list[str]:
        """The states that count what passes (a tank's delivered mass, the mass through a
        valve's seat): no equation reads them, so they grow from one engine cycle to the next
        by what passes instead of coming back (``steady.OperatingPoint.counters``)."""
        counters = OperatingPoint(self.simulator.dae).counters
        return [self.model.x_names[i] for i in counters] if self.model.x.numel() else []

    def state_scales(self, circuit: Circuit) -> dict[str, float]:
        """The magnitude of every state [SI] with ``circuit``'s parameter values: the scale
        the integrator's error control judges it by."""
        return self.simulator.state_scales(circuit.late_bound_values())

    def bind(self, overrides: Mapping[str, object] | None = None) -> Circuit:
        """The circuit with ``overrides`` {"comp.param": value} applied and checked; a clear
        error when they change the structure this object was compiled for."""
        if not overrides:
            return self.circuit
        circuit = self.circuit.with_overrides(overrides)
        if circuit.structure() != self._structure:
            changed = [k for k in overrides if k not in self.model.p_names]
            raise CircuitError(
                f"{', '.join(changed) or 'these values'}: not a late-bound parameter of this "
                "compiled circuit (a time table, an optional or structural parameter, or one "
                "that follows another); compile the changed circuit (injnet.compile), or use "
                "injnet.simulate, which compiles when it must")
        return circuit

    def _figures(self) -> list[tuple[str, object]]:
        model = self.model
        return [("states", len(model.x_names)), ("algebraic unknowns", len(model.z_names)),
                ("late-bound parameters", len(model.p_names)),
                ("result columns", len(model.y_names)),
                ("runs in", "machine code" if self.simulator.machine_code
                 else "CasADi's virtual machine")]

    def __repr__(self) -> str:
        return (f"<CompiledCircuit {self.circuit.name}: "
                + ", ".join(f"{v} {k}" if k != "runs in" else f"{k} {v}" for k, v in self._figures())
                + "; .simulate(t_end=..., overrides={...})>")

    def _repr_html_(self) -> str:
        return html_table(self._figures(), caption=f"CompiledCircuit {self.circuit.name}")

    def sensitivities(self, parameters: Sequence[str], outputs: Sequence[str]) -> Sensitivities:
        """The derivatives of the result columns ``outputs`` by the late-bound parameters
        ``parameters`` that a run given them integrates (``simulate(..., sensitivities=)``;
        ``Results.sensitivities[column][parameter]``, SI per SI)."""
        return self.simulator.sensitivities(parameters, outputs)

    def fixed_scaled_dae(self) -> FixedScaledDae:
        """The scaled DAE with the scales of the values compiled in, as numbers: what an FMU
        carries (its equations cannot take the scales as inputs)."""
        return self.simulator.dae.fixed(np.asarray(self.model.p_default, dtype=float).ravel())

    def simulate(self, t_end: object = None, dt: object = None, rtol: object = None,
                 max_step: object = None, initialize: str | None = None,
                 overrides: Mapping[str, object] | None = None,
                 times: Sequence[float] | np.ndarray | None = None,
                 sensitivities: Sensitivities | None = None, resume: Resume | None = None
                 ) -> Results:
        """Integrate from 0 to ``t_end`` (default: the circuit's ``simulation:`` settings), or
        report at the instants ``times`` (SI seconds, increasing; the run ends at the last).
        With ``resume`` (``Resume``: an instant and the final values of a run before), from
        there on: ``t_end`` is then an instant after it.

        Times and ``overrides`` take numbers in SI or unit strings ("3 ms", "120 MPa"). With
        ``simulation: engine_speed`` the results have a ``crank_angle`` column [deg]
        (0 at t = 0).
        """
        return self.run(self.bind(overrides), t_end, dt, rtol, max_step, initialize, overrides,
                        times, sensitivities, resume)

    def run(self, circuit: Circuit, t_end: object = None, dt: object = None, rtol: object = None,
            max_step: object = None, initialize: str | None = None,
            overrides: Mapping[str, object] | None = None,
            times: Sequence[float] | np.ndarray | None = None,
            sensitivities: Sensitivities | None = None, resume: Resume | None = None
            ) -> Results:
        """Integrate ``circuit``, which must have this object's structure (``bind`` makes one);
        ``overrides`` as given go into the results' record of the run."""
        settings = circuit.settings

        def setting(name: str, given: object, default: float | None) -> float | None:
            value = given if given is not None else settings.get(name, default)
            return None if value is None else run_setting(name, value)

        if times is not None:
            instants = np.asarray(times, dtype=float)
            end = float(instants[-1]) if instants.size else 0.0
            if t_end is not None and setting("t_end", t_end, None) != end:
                raise CircuitError("give t_end or the instants to report, not both")
            grid = {"times": instants}
        else:
            end = setting("t_end", t_end, None)  # type: ignore[assignment]
            if end is None:
                raise CircuitError("no end time: pass t_end (CLI --t-end) or write "
                                   "simulation: {t_end: ...}")
            grid = {"dt": setting("dt", dt, None)}
        used = {"rtol": setting("rtol", rtol, 1e-6), "max_step": setting("max_step", max_step, 0.0),
                "initialize": str(initialize or settings.get("initialize", "given"))}
        t0 = 0.0 if resume is None else float(resume.t0)
        if end <= t0:
            raise RunSettingError(f"t_end must be after the instant the run resumes at, "
                                  f"{t0:g} s; got {end:g} s", settings=("t_end",))
        check_run(end - t0, grid.get("dt"), used["rtol"], used["max_step"],  # type: ignore[arg-type]
                  len(self.model.y_names))
        try:
            speed = circuit.engine_speed()
            results = self.simulator.run(
                None if times is not None else end, overrides=circuit.late_bound_values(),
                sensitivities=sensitivities, resume=resume, **grid, **used)  # type: ignore[arg-type]
        except InjnetError as err:
            raise circuit.locate(err) from None
        if speed is not None:
            results.columns[CRANK_ANGLE] = np.degrees(speed * results.time)
            results.units[CRANK_ANGLE] = "deg"
        record = {"t_end": end, **({"dt": grid["dt"]} if times is None else {}), **used,
                  **({"resumed_at": t0} if resume is not None else {}),
                  **({"engine_speed": speed} if speed is not None else {})}
        results.metadata = run_record(circuit, overrides or {}, record)
        results.circuit = circuit
        return results


class CompiledCircuits:
    """Compiled circuits by structure and run configuration, the ``size`` most recently used
    kept: a structure is compiled once, from the first circuit of it asked for (or from
    ``source``), and runs any late-bound values after that."""

    def __init__(self, size: int = 8) -> None:
        self._kept: Recent[tuple, CompiledCircuit] = Recent(size)

    def compiled(self, circuit: Circuit, config: RunConfig,
                 source: Callable[[], Circuit] | None = None) -> CompiledCircuit:
        """The compiled circuit of ``circuit``'s structure, made with ``config``; compiled from
        ``source()`` (default: ``circuit`` itself) when there is none yet."""
        key = (circuit.structure(), config)
        found = self._kept.get(key)
        if found is None:
            found = CompiledCircuit(circuit if source is None else source(), config)
            self._kept.put(key, found)
        return found

    def clear(self) -> None:
        self._kept.clear()

    def __len__(self) -> int:
        return len(self._kept)
