"""The Python API: load, compile, simulate, with parameter overrides that need no file edit."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

from .compiler.dae import Model, compile_circuit
from .core.circuit import Circuit
from .core.declarations import Table
from .core.errors import CircuitError, InjnetError, suggest
from .io.yaml_loader import load_circuit
from .solver.results import Results
from .solver.simulate import Simulator

__all__ = ["compile_circuit", "load_circuit", "simulate", "split_overrides"]


def split_overrides(circuit: Circuit, overrides: Mapping[str, object]) -> dict[str, object]:
    """Validate {"comp.param": value} against the declarations; return SI values by name."""
    converted: dict[str, object] = {}
    for key, raw in overrides.items():
        comp_name, _, param = key.partition(".")
        if comp_name == "fluid":
            declared = circuit.fluid.parameters
            owner = f"fluid '{circuit.fluid.model_name}'"
        elif comp_name in circuit.components:
            declared = circuit.components[comp_name].parameters
            owner = f"component '{comp_name}' ({circuit.components[comp_name].type_name})"
        else:
            raise CircuitError(f"--set {key}: no component '{comp_name}'"
                               f"{suggest(comp_name, [*circuit.components, 'fluid'])}")
        if param not in declared:
            raise CircuitError(f"--set {key}: {owner} has no parameter '{param}'"
                               f"{suggest(param, declared)}")
        try:
            converted[key] = declared[param].convert(raw)
        except InjnetError as err:
            raise CircuitError(f"--set {key}: {err.message}") from None
    return converted


def simulate(circuit: Circuit | Model | Simulator | str | Path, t_end: float | None = None,
             dt: float | None = None, rtol: float | None = None,
             overrides: Mapping[str, object] | None = None) -> Results:
    """Simulate a circuit (object, file path, compiled model or simulator).

    ``overrides`` {"comp.param": value} change parameters without editing the file. Values
    that bind to parameters already in the compiled DAE are passed as numbers to the same
    integrator; others (an optional parameter that was left out, a time table) recompile.
    """
    if isinstance(circuit, (str, Path)):
        circuit = load_circuit(circuit)
    overrides = dict(overrides or {})
    numeric: dict[str, float] = {}
    if isinstance(circuit, Circuit):
        values = split_overrides(circuit, overrides)
        model_circuit = circuit
        structural = {k: v for k, v in values.items() if isinstance(v, Table)
                      or k.split(".", 1)[0] != "fluid"
                      and k.split(".", 1)[1] not in circuit.components[k.split(".", 1)[0]].values}
        if structural:
            model_circuit = circuit.with_overrides(structural)
        numeric = {k: float(v) for k, v in values.items() if k not in structural}  # type: ignore[arg-type]
        simulator = Simulator(compile_circuit(model_circuit))
    elif isinstance(circuit, Model):
        simulator = Simulator(circuit)
        numeric = {k: float(v) for k, v in overrides.items()}  # type: ignore[arg-type]
    else:
        simulator = circuit
        numeric = {k: float(v) for k, v in overrides.items()}  # type: ignore[arg-type]
    settings = simulator.model.settings
    t_end = t_end if t_end is not None else settings.get("t_end")
    if t_end is None:
        raise CircuitError("no end time: pass t_end (CLI --t-end) or write simulation: {t_end: ...}")
    return simulator.run(
        t_end,
        dt=dt if dt is not None else settings.get("dt"),
        rtol=rtol if rtol is not None else settings.get("rtol", 1e-6),
        parameters=numeric,
        max_step=settings.get("max_step", 0.0),
    )
