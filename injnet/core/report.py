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


def check_roles(circuit: Circuit) -> None:
    """Raise CircuitError unless every role names existing components."""
    roles = circuit.report.get("injector")
    if roles is None:
        kinds = ", ".join(circuit.report)
        raise CircuitError(f"unknown report kind(s) {kinds}: the one kind is 'injector'")
    for role, names in roles.items():
        if role not in ROLES:
            raise CircuitError(f"unknown injector role '{role}'{suggest(role, ROLES)}")
        for name in names if isinstance(names, list) else [names]:
            if name not in circuit.components:
                raise CircuitError(f"role {role}: no component '{name}'"
                                   f"{suggest(str(name), circuit.components)}")
    missing = [r for r in REQUIRED if r not in roles]
    if missing:
        raise CircuitError(f"an injector report needs the role(s) {', '.join(missing)}")


