"""What a circuit's results mean: roles of components in a report, and what to plot.

Declared in YAML under ``report:``, checked when the file is loaded:

- ``injector: {nozzle: holes, needle: needle, ...}``: which part of the circuit is the nozzle,
  the needle, ... (the analysis layer reads them, ``injnet.analysis.injection``);
- ``plot: {columns: ["line.p[50]", valve.mdot]}``: the result columns drawn by default
  (``injnet simulate --plot``, ``injnet plot``) when none are chosen.
"""

from __future__ import annotations

from .circuit import Circuit
from .errors import CircuitError, suggest

ROLES = {"nozzle": "m", "needle": "x", "control_valve": "x", "control_volume": "p",
         "driver": None, "supply": "m", "return": "m", "control_flow": "m", "leaks": "m"}
REQUIRED = ("nozzle", "needle")
KINDS = ("injector", "plot")


def check_roles(circuit: Circuit) -> None:
    """Raise CircuitError unless the report has known kinds, every role names existing
    components and the plot columns are a list of names."""
    for kind, spec in circuit.report.items():
        if kind not in KINDS:
            raise CircuitError(f"unknown report kind '{kind}'{suggest(str(kind), KINDS)}: the "
                               f"kinds are {', '.join(KINDS)}")
        if not isinstance(spec, dict):
            raise CircuitError(f"{kind} is a mapping, e.g. "
                               + ("{nozzle: holes, needle: needle}" if kind == "injector"
                                  else "{columns: [cv.p, z.mdot]}"))
    plot = circuit.report.get("plot")
    if plot is not None:
        columns = plot.get("columns")
        if set(plot) != {"columns"} or not isinstance(columns, list) or not columns \
                or not all(isinstance(c, str) for c in columns):
            raise CircuitError("plot is {columns: [names of result columns]}, e.g. "
                               "{columns: ['line.p[50]', valve.mdot]}")
    roles = circuit.report.get("injector")
    if roles is None:
        return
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


