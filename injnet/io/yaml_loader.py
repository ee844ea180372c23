"""Read a circuit from YAML (safe loading only), with file:line in every error.

Format::

    circuit: control_volume
    fluid: {model: iso4113, temperature: 40 degC}
    components:
      rail: {type: pressure_source, p: 140 MPa}
      ...
    connections:
      - [rail.port, z.a]
      - [z.b, cv.port, a.a]      # one node: every listed port joined
    simulation: {t_end: 5 ms, dt: 10 us, rtol: 1e-6}
    report:                    # optional: roles for the injection summary, columns to plot
      plot: {columns: [cv.p, z.mdot]}
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from ..core.circuit import Circuit
from ..core.errors import CircuitError, InjnetError, suggest
from ..core.fluid import make_fluid
from ..core.report import check_roles
from ..core.units import to_si

_TOP = {"circuit": "name of the circuit", "description": "free text",
        "fluid": "the working fluid", "components": "the components by name",
        "connections": "lists of ports joined into one node", "simulation": "run settings",
        "report": "what the results mean: roles of components for summaries"}
SIMULATION_KEYS = {"t_end": "s", "dt": "s", "rtol": "1", "max_step": "s", "initialize": ""}


class _Map(dict):
    """A YAML mapping that remembers the line of each key."""

    line: int = 0
    lines: dict[str, int]


class _Seq(list):
    line: int = 0


class _Loader(getattr(yaml, "CSafeLoader", yaml.SafeLoader)):  # C parser where available
    pass


def _mapping(loader: _Loader, node: yaml.MappingNode) -> _Map:
    result = _Map()
    result.line = node.start_mark.line + 1
    result.lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise CircuitError(f"key '{key}' appears twice", f"line {key_node.start_mark.line + 1}")
        result[key] = loader.construct_object(value_node, deep=True)
        result.lines[str(key)] = key_node.start_mark.line + 1
    return result


def _sequence(loader: _Loader, node: yaml.SequenceNode) -> _Seq:
    result = _Seq(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    return result


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _sequence)


def _line_of(data: Any, key: str, default: int) -> int:
    return getattr(data, "lines", {}).get(key, default)


def parse_circuit(text: str, source: str = "<string>") -> Circuit:
    """Build a Circuit from YAML text; errors read "source:line: ..."."""
    try:
        data = yaml.load(text, Loader=_Loader)  # noqa: S506  (a SafeLoader: no object tags)
    except yaml.MarkedYAMLError as err:
        mark = err.problem_mark or err.context_mark
        line = f":{mark.line + 1}" if mark else ""
        raise CircuitError(f"YAML syntax error: {err.problem or err.context}",
                           f"{source}{line}") from None
    except CircuitError as err:
        raise CircuitError(err.message, f"{source}:{(err.where or '').split()[-1]}") from None
    except yaml.YAMLError as err:
        raise CircuitError(f"YAML error: {err}", source) from None

    def at(line: int) -> str:
        return f"{source}:{line}"

    if not isinstance(data, dict):
        raise CircuitError("a circuit file is a mapping with 'components' and 'connections'",
                           at(getattr(data, "line", 1)))
    for key in data:
        if key not in _TOP:
            raise CircuitError(f"unknown top-level key '{key}'{suggest(str(key), _TOP)}",
                               at(_line_of(data, key, 1)))
    for key in ("components", "connections"):
        if key not in data:
            raise CircuitError(f"missing top-level key '{key}' ({_TOP[key]})", at(1))
    circuit = Circuit(str(data.get("circuit", Path(source).stem)), source=source)
    try:
        circuit.fluid = _fluid(data.get("fluid", {"model": "iso4113"}))
    except InjnetError as err:
        raise CircuitError(err.message, at(_line_of(data, "fluid", 1))) from None

    components = data["components"]
    if not isinstance(components, dict) or not components:
        raise CircuitError("'components' must map names to {type: ..., parameters}",
                           at(_line_of(data, "components", 1)))
    for name, spec in components.items():
        line = _line_of(components, name, components.line)
        if not isinstance(spec, dict) or "type" not in spec:
            raise CircuitError(f"component '{name}' needs a mapping with a 'type'", at(line))
        params = {k: v for k, v in spec.items() if k != "type"}
        try:
            circuit.add(str(name), str(spec["type"]), **params)
        except InjnetError as err:
            bad = _param_named(err.message)
            message = f"{err.where}: {err.message}" if err.where else err.message
            raise CircuitError(message, at(_line_of(spec, bad, line) if bad else line)) from None
        circuit.where[f"components.{name}"] = at(line)

    connections = data["connections"]
    if not isinstance(connections, list):
        raise CircuitError("'connections' is a list of port lists, e.g. - [rail.port, z.a]",
                           at(_line_of(data, "connections", 1)))
    for k, entry in enumerate(connections):
        line = getattr(entry, "line", connections.line + k)
        if not isinstance(entry, list) or not all(isinstance(p, str) for p in entry):
            raise CircuitError("each connection is a list of ports 'component.port'", at(line))
        try:
            circuit.connect(*entry)
        except InjnetError as err:
            raise CircuitError(err.message, at(line)) from None
        circuit.where[f"connections.{len(circuit.connections) - 1}"] = at(line)

    report = data.get("report") or {}
    if report:
        try:
            circuit.report = {k: dict(v) if isinstance(v, dict) else v for k, v in report.items()}
            check_roles(circuit)
        except (InjnetError, TypeError, ValueError, AttributeError) as err:
            message = err.message if isinstance(err, InjnetError) else str(err)
            raise CircuitError(f"report: {message}", at(_line_of(data, "report", 1))) from None

    simulation = data.get("simulation") or {}
    if not isinstance(simulation, dict):
        raise CircuitError("'simulation' is a mapping, e.g. {t_end: 5 ms}",
                           at(_line_of(data, "simulation", 1)))
    for key, value in simulation.items():
        line = _line_of(simulation, key, simulation.line)
        if key not in SIMULATION_KEYS:
            raise CircuitError(f"unknown simulation setting '{key}'{suggest(str(key), SIMULATION_KEYS)}",
                               at(line))
        if key == "initialize":
            if value not in ("given", "static"):
                raise CircuitError(f"simulation.initialize is 'given' (masses start at x0) or "
                                   f"'static' (at rest in equilibrium), got {value!r}", at(line))
            circuit.settings[key] = value
            continue
        try:
            circuit.settings[key] = to_si(value, SIMULATION_KEYS[key])
        except InjnetError as err:
            raise CircuitError(f"simulation.{key}: {err.message}", at(line)) from None
    return circuit


def _param_named(message: str) -> str | None:
    """The parameter an error message is about ("parameter 'd': ..."), if any."""
    for marker in ("parameter '", "no parameter '"):
        if marker in message:
            return message.split(marker, 1)[1].split("'", 1)[0]
    return None


def _fluid(spec: Any):
    if isinstance(spec, str):
        return make_fluid(spec)
    if not isinstance(spec, dict) or "model" not in spec:
        raise CircuitError("fluid is {model: iso4113 | constant, ...parameters}")
    return make_fluid(str(spec["model"]), **{k: v for k, v in spec.items() if k != "model"})


def load_circuit(path: str | Path) -> Circuit:
    """Read a circuit file. Errors name the file and line."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise CircuitError(f"cannot read circuit file: {err.strerror}", str(path)) from None
    return parse_circuit(text, str(path))
