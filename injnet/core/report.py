"""Roles of components in a report: which part of a circuit is the nozzle, the needle, ...

Declared in YAML as ``report: injector: {nozzle: holes, needle: needle, ...}`` (one injector)
or ``report: system: {rail: sensor, pump: outlet_valve, supply: feed, return: tank}`` (a
system whose injectors are subcircuits with their own reports); the analysis layer reads them
(``injnet.analysis.injection``, ``injnet.analysis.system``). Checked when the file is loaded.
"""

from __future__ import annotations

from .circuit import Circuit
from .errors import CircuitError, suggest

ROLES = {"nozzle": "m", "needle": "x", "control_valve": "x", "control_volume": "p",
         "driver": None, "supply": "m", "return": "m", "control_flow": "m", "leaks": "m"}
REQUIRED = ("nozzle", "needle")
#: system roles: the rail pressure (a chamber or sensor), the pump's delivery (flow paths),
#: what enters and leaves the circuit (sources and tanks: their m is the mass delivered)
SYSTEM_ROLES = {"rail": "p", "pump": "m", "supply": "m", "return": "m"}
KINDS = {"injector": (ROLES, REQUIRED), "system": (SYSTEM_ROLES, ("rail",))}


def check_roles(circuit: Circuit, path: str = "") -> None:
    """Raise CircuitError unless every role of the report of instance ``path`` ("" the
    circuit itself) names an existing component that has the result the role reads."""
    report = circuit.reports.get(path, {})
    unknown = [k for k in report if k not in KINDS]
    if unknown:
        raise CircuitError(f"unknown report kind(s) {', '.join(map(str, unknown))}: the kinds are "
                           f"{', '.join(KINDS)}")
    for kind, roles in report.items():
        known, required = KINDS[kind]
        for role, names in roles.items():
            if role not in known:
                raise CircuitError(f"unknown {kind} role '{role}'{suggest(str(role), known)}")
            for name in names if isinstance(names, list) else [names]:
                comp = circuit.components.get(name)
                if comp is None:
                    raise CircuitError(f"role {role}: no component '{name}'"
                                       f"{suggest(str(name), circuit.components)}")
                needed = known[role]
                declared = {**comp.states, **comp.variables, **comp.unknowns}
                if needed is not None and needed not in declared:
                    raise CircuitError(f"role {role}: '{name}' ({comp.type_name}) has no result "
                                       f"'{needed}'; the role needs a component that has one")
        missing = [r for r in required if r not in roles]
        if missing:
            raise CircuitError(f"a{'n' if kind[0] in 'aeiou' else ''} {kind} report needs the "
                               f"role(s) {', '.join(missing)}")
