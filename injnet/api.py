"""The Python API: load, compile, simulate, with parameter overrides that need no file edit."""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Mapping
from pathlib import Path

from .compiler.dae import Model, compile_circuit
from .core.circuit import Circuit
from .core.declarations import Parameter, Ref, Table
from .core.errors import CircuitError, InjnetError, suggest
from .core.units import to_si
from .io.results_file import run_metadata
from .io.yaml_loader import load_circuit
from .solver.results import Results
from .solver.simulate import Simulator

__all__ = ["compile_circuit", "load_circuit", "parameter_declaration", "simulate",
           "simulator_for", "split_overrides"]


def parameter_declaration(circuit: Circuit, key: str, flag: str = "--set") -> Parameter:
    """The declaration of "comp.param" (or "fluid.param"); a clear error naming the nearest
    names when there is none."""
    comp_name, _, param = key.partition(".")
    if comp_name == "fluid":
        declared = circuit.fluid.parameters
        owner = f"fluid '{circuit.fluid.model_name}'"
    elif comp_name in circuit.components:
        declared = circuit.components[comp_name].parameters
        owner = f"component '{comp_name}' ({circuit.components[comp_name].type_name})"
    else:
        raise CircuitError(f"{flag} {key}: no component '{comp_name}'"
                           f"{suggest(comp_name, [*circuit.components, 'fluid'])}")
    if param not in declared:
        raise CircuitError(f"{flag} {key}: {owner} has no parameter '{param}'"
                           f"{suggest(param, declared)}")
    return declared[param]


def split_overrides(circuit: Circuit, overrides: Mapping[str, object],
                    flag: str = "--set") -> dict[str, object]:
    """Validate {"comp.param": value} against the declarations; return SI values by name."""
    converted: dict[str, object] = {}
    for key, raw in overrides.items():
        declaration = parameter_declaration(circuit, key, flag)
        try:
            converted[key] = declaration.convert(raw)
        except InjnetError as err:
            raise CircuitError(f"{flag} {key}: {err.message}") from None
    return converted


_CACHE_SIZE = 16
_SIMULATORS: OrderedDict[tuple, Simulator] = OrderedDict()


def _structure(circuit: Circuit) -> tuple:
    """What a compiled DAE depends on beyond the numbers bound late: types, which parameters are
    given, time tables (compiled in as constants), connections, fluid model."""
    parts = []
    for name, comp in circuit.components.items():
        given = []
        for key, value in sorted(comp.values.items()):
            if isinstance(value, Table):
                given.append((key, (tuple(value.times), tuple(value.values))))
            elif isinstance(value, Ref):
                given.append((key, value.target))
            else:
                given.append((key, value if comp.parameters[key].structural else None))
        parts.append((name, comp.type_name, tuple(given)))
    return (circuit.name, circuit.fluid.model_name, tuple(parts), tuple(circuit.connections))


def simulator_for(circuit: Circuit) -> Simulator:
    """The Simulator of this circuit's structure, compiled once and reused while only
    parameter values change (they are passed as numbers at run time)."""
    key = _structure(circuit)
    if key in _SIMULATORS:
        _SIMULATORS.move_to_end(key)
        return _SIMULATORS[key]
    simulator = Simulator(compile_circuit(circuit))
    _SIMULATORS[key] = simulator
    if len(_SIMULATORS) > _CACHE_SIZE:
        _SIMULATORS.popitem(last=False)
    return simulator


def _values(circuit: Circuit) -> dict[str, float]:
    values = {f"fluid.{k}": v for k, v in circuit.fluid.values.items()}
    for name, comp in circuit.components.items():
        values.update({f"{name}.{k}": float(v) for k, v in comp.values.items()
                       if not isinstance(v, (Table, Ref)) and not comp.parameters[k].structural})
    return values


def _times(**settings: object) -> list[float | None]:
    """Run settings given as numbers (SI) or unit strings ("3 ms") as SI floats, in the order
    given (``rtol`` is dimensionless); a clear error names the setting that is wrong."""
    out: list[float | None] = []
    for name, value in settings.items():
        try:
            out.append(None if value is None else to_si(value, "1" if name == "rtol" else "s"))
        except InjnetError as err:
            raise CircuitError(f"{name}: {err.message}") from None
    return out


def simulate(circuit: Circuit | Model | Simulator | str | Path, t_end: float | str | None = None,
             dt: float | str | None = None, rtol: float | str | None = None,
             overrides: Mapping[str, object] | None = None,
             max_step: float | str | None = None) -> Results:
    """Simulate a circuit (object, file path, compiled model or simulator).

    ``t_end``, ``dt`` (output interval) and ``max_step`` are seconds or unit strings ("3 ms");
    ``overrides`` {"comp.param": value} change parameters without editing the file. A circuit
    is compiled once per structure: new numbers for parameters of the compiled DAE are passed
    to the same integrator; a change of structure (an optional parameter that was left out, a
    time table, a structural parameter) compiles anew.
    """
    t_end, dt, rtol, max_step = _times(t_end=t_end, dt=dt, rtol=rtol, max_step=max_step)
    if isinstance(circuit, (str, Path)):
        circuit = load_circuit(circuit)
    overrides = dict(overrides or {})
    if isinstance(circuit, Circuit):
        if overrides:
            # the components are built again with the new values, so every check of theirs
            # holds; a change of numbers only keeps the structure and its compiled model
            circuit = circuit.with_overrides(split_overrides(circuit, overrides))
        simulator = simulator_for(circuit)
        numeric = _values(circuit)
        settings = circuit.settings
    else:
        simulator = circuit if isinstance(circuit, Simulator) else Simulator(circuit)
        bad = [k for k, v in overrides.items() if not isinstance(v, (int, float))]
        if bad:
            raise CircuitError(f"overrides of a compiled model are SI numbers; {', '.join(bad)} "
                               "is not (pass the Circuit to convert unit strings)")
        numeric = {k: float(v) for k, v in overrides.items()}  # type: ignore[arg-type]
        settings = simulator.model.settings
    t_end = t_end if t_end is not None else settings.get("t_end")
    if t_end is None:
        raise CircuitError("no end time: pass t_end (CLI --t-end) or write simulation: {t_end: ...}")
    used = {"t_end": t_end, "dt": dt if dt is not None else settings.get("dt"),
            "rtol": rtol if rtol is not None else settings.get("rtol", 1e-6),
            "max_step": max_step if max_step is not None else settings.get("max_step", 0.0),
            "initialize": str(settings.get("initialize", "given"))}
    results = simulator.run(used.pop("t_end"), parameters=numeric, **used)  # type: ignore[arg-type]
    results.metadata = run_metadata(circuit, simulator.model, numeric, overrides,
                                    {"t_end": t_end, **used})
    return results
