"""Roles of components in a report: which part of a circuit is the nozzle, the needle, ...

Declared in YAML as ``report: injector: {nozzle: holes, needle: needle, ...}``; the analysis
layer reads them (``injnet.analysis.injection``). Checked when the file is loaded.
"""

from __future__ import annotations

from .circuit import Circuit
from .errors import CircuitError, suggest

ROLES = {"nozzle": "m", "needle": "x", "control_valve": "x", "control_volume": "p",
         "driver": None, "supply": "m", "return": "m", "control_flow": "m", "leaks": "m"}
REQUIRED = ("nozzle", "needle")


def check_roles(circuit: Circuit, path: str = "") -> None:
    """Raise CircuitError unless every role of the report of instance ``path`` ("" the
    circuit itself) names an existing component that has the result the role reads."""
    report = circuit.reports.get(path, {})
    roles = report.get("injector")
    if roles is None:
        raise CircuitError(f"unknown report kind(s) {', '.join(report)}: the one kind is "
                           "'injector'")
    for role, names in roles.items():
        if role not in ROLES:
            raise CircuitError(f"unknown injector role '{role}'{suggest(role, ROLES)}")
        for name in names if isinstance(names, list) else [names]:
            comp = circuit.components.get(name)
            if comp is None:
                raise CircuitError(f"role {role}: no component '{name}'"
                                   f"{suggest(str(name), circuit.components)}")
            needed = ROLES[role]
            declared = {**comp.states, **comp.variables, **comp.unknowns}
            if needed is not None and needed not in declared:
                raise CircuitError(f"role {role}: '{name}' ({comp.type_name}) has no result "
                                   f"'{needed}'; the role needs a component that has one")
    missing = [r for r in REQUIRED if r not in roles]
    if missing:
        raise CircuitError(f"an injector report needs the role(s) {', '.join(missing)}")
