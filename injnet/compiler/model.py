"""What the compiler hands the solver: the flat DAE of a circuit (``Model``) and its connection
sets (``Node``).

These are kept apart from the compiler that builds them (``dae``) so that a process that loads a
built model from the cache (``injnet.solver.built``) needs neither the compiler nor the graph
and sparse-matrix libraries it uses.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import casadi as ca
import numpy as np

from ..core.errors import CircuitError
from ..core.ports import Domain

PortRef = tuple[str, str]  # (component name, port name)


@dataclass
class Node:
    """One connection set: its ports, its domain, and a readable name (its first port)."""

    index: int
    domain: Domain
    ports: list[PortRef]

    @property
    def name(self) -> str:
        return ".".join(self.ports[0])

    def describe(self) -> str:
        return "[" + ", ".join(".".join(p) for p in self.ports) + "]"



@dataclass
class Model:
    """The compiled DAE. Symbols are CasADi SX column vectors; names follow their order.

    Expressions may depend on ``t_seg``, the middle of the integration segment (inputs are
    selected piece by piece with it): evaluate them with the segment's middle, or with the time
    itself away from input corners.
    """

    name: str
    t: ca.SX
    t_seg: ca.SX
    x: ca.SX
    z: ca.SX
    p: ca.SX
    ode: ca.SX
    alg: ca.SX
    y: ca.SX
    x_names: list[str]
    z_names: list[str]
    p_names: list[str]
    y_names: list[str]
    y_units: list[str]
    x0: ca.SX  # initial states as expressions of p
    z_guess: ca.SX  # guesses for the algebraic unknowns, expressions of p
    x_nominal: np.ndarray
    z_nominal: np.ndarray
    p_default: np.ndarray
    breakpoints: ca.SX  # instants of input corners, expressions of p
    settings: dict[str, Any] = field(default_factory=dict)
    nodes: list[Node] = field(default_factory=list)
    #: start values as expressions of the states and p (storage follows positions)
    start_of_x: ca.SX | None = None
    #: (position, velocity) state indices of every mass-carrying node
    mechanical: list[tuple[int, int]] = field(default_factory=list)
    #: state indices of the fluid mass of every node with a volume
    storage: list[int] = field(default_factory=list)
    #: state indices of electric and magnetic storage (capacitor voltages, coil fluxes):
    #: a static start brings them to rest with the inputs at t = 0
    electric: list[int] = field(default_factory=list)
    #: what the index reduction made dependent, one line each
    eliminated: list[str] = field(default_factory=list)
    _breakpoint_function: ca.Function | None = field(default=None, repr=False)

    def breakpoint_times(self, p: np.ndarray) -> list[float]:
        """The sorted instants of input corners for parameter values ``p``."""
        if not self.breakpoints.numel():
            return []
        if self._breakpoint_function is None:
            self._breakpoint_function = ca.Function("bp", [self.p], [self.breakpoints])
        values = np.array(self._breakpoint_function(p)).ravel()
        return sorted(set(float(v) for v in values if np.isfinite(v)))

    def parameter_values(self, overrides: dict[str, float] | None = None) -> np.ndarray:
        """Defaults with ``overrides`` {"comp.param": SI value}; unknown names raise."""
        values = self.p_default.copy()
        index = {name: i for i, name in enumerate(self.p_names)}
        for key, value in (overrides or {}).items():
            if key not in index:
                raise CircuitError(f"'{key}' is not a parameter of this compiled circuit")
            values[index[key]] = value
        return values
