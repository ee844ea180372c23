"""What a component sees while it writes its equations: its symbols, by name.

Reading an attribute gives a CasADi symbol; assigning one records a definition. The compiler
collects the records of every component into one flat equation system.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import casadi as ca

from ..core.errors import CircuitError

if TYPE_CHECKING:
    from ..core.component import Component
    from ..core.fluid import Fluid


@dataclass
class Definition:
    symbol: ca.SX
    expr: ca.SX
    origin: str


@dataclass
class Storage:
    """Storage a component puts on a node: fluid volume, or mass (with an extra force)."""

    component: str
    port: str
    amounts: dict[str, Any]


@dataclass
class Records:
    """Everything the components said, for the compiler to assemble."""

    definitions: dict[str, Definition] = field(default_factory=dict)
    residuals: list[tuple[ca.SX, str]] = field(default_factory=list)
    derivatives: dict[str, Definition] = field(default_factory=dict)
    storages: list[Storage] = field(default_factory=list)
    #: instants where inputs have corners: numbers (tables) or expressions of parameters
    breakpoints: list[ca.SX] = field(default_factory=list)
    conflicts: list[str] = field(default_factory=list)
    #: states and variables a component creates while writing its equations (indexed ones)
    new_states: list[tuple[ca.SX, ca.SX, float, str]] = field(default_factory=list)
    new_variables: list[tuple[ca.SX, float, str, ca.SX]] = field(default_factory=list)

    def define(self, symbol: ca.SX, expr: Any, origin: str) -> None:
        key = symbol.name()
        if key in self.definitions:
            first = self.definitions[key].origin
            self.conflicts.append(f"'{key}' is set twice: by {first} and by {origin}")
            return
        self.definitions[key] = Definition(symbol, ca.densify(ca.SX(expr)), origin)


class PortSymbols:
    """``s.<port>``: the port's across variables (shared by its node) and its through variable."""

    def __init__(self, owner: str, port: str, symbols: dict[str, ca.SX], records: Records,
                 fixed: dict[str, float] | None = None) -> None:
        object.__setattr__(self, "_owner", owner)
        object.__setattr__(self, "_port", port)
        object.__setattr__(self, "_symbols", symbols)
        object.__setattr__(self, "_records", records)
        object.__setattr__(self, "_fixed", fixed)  # set for an unconnected optional port

    @property
    def connected(self) -> bool:
        return self._fixed is None

    def __getattr__(self, name: str) -> ca.SX:
        if self._fixed is not None and name in self._fixed:
            return ca.SX(self._fixed[name])
        if name not in self._symbols:
            raise AttributeError(f"port '{self._port}' has no variable '{name}'")
        return self._symbols[name]

    def __setattr__(self, name: str, expr: Any) -> None:
        if self._fixed is not None:
            return  # an unconnected optional port: its through variable is zero by definition
        if name not in self._symbols:
            raise AttributeError(f"port '{self._port}' has no variable '{name}'")
        self._records.define(self._symbols[name], expr, f"{self._owner}.{self._port}.{name}")


class DerivativeSymbols:
    """``s.der``: assign ``s.der.<state> = expr``."""

    def __init__(self, owner: str, states: dict[str, ca.SX], records: Records) -> None:
        object.__setattr__(self, "_owner", owner)
        object.__setattr__(self, "_states", states)
        object.__setattr__(self, "_records", records)

    def __setattr__(self, name: str, expr: Any) -> None:
        if name not in self._states:
            raise AttributeError(f"{self._owner} has no state '{name}'")
        self._records.derivatives[f"{self._owner}.{name}"] = Definition(
            self._states[name], ca.densify(ca.SX(expr)), f"{self._owner}.der.{name}")


class ComponentSymbols:
    """The namespace ``s`` handed to ``Component.equations``."""

    def __init__(self, component: Component, *, parameters: dict[str, Any],
                 ports: dict[str, PortSymbols], states: dict[str, ca.SX],
                 variables: dict[str, ca.SX], time: ca.SX, fluid: Fluid,
                 records: Records) -> None:
        fields = {"_component": component, "_parameters": parameters, "_ports": ports,
                  "_states": states, "_variables": variables, "time": time, "fluid": fluid,
                  "_records": records,
                  "der": DerivativeSymbols(component.name, states, records)}
        for key, value in fields.items():
            object.__setattr__(self, key, value)

    def __getattr__(self, name: str) -> Any:
        for table in (self._parameters, self._ports, self._states, self._variables):
            if name in table:
                return table[name]
        raise AttributeError(f"{self._component.type_name} has no parameter, port, state or "
                             f"variable '{name}'")

    def __setattr__(self, name: str, expr: Any) -> None:
        if name not in self._variables:
            raise AttributeError(f"{self._component.type_name}: '{name}' is not a declared "
                                 "variable (states take s.der.<name> = ...)")
        self._records.define(self._variables[name], expr, f"{self._component.name}.{name}")

    def add_state(self, name: str, unit: str, nominal: float, start: Any) -> ca.SX:
        """A state created in ``equations`` (for indexed parts such as pipe cells); its
        derivative is set with ``s.set_derivative(state, expr)``."""
        sym = ca.SX.sym(f"{self._component.name}.{name}")
        self._records.new_states.append((sym, ca.SX(start), nominal, unit))
        return sym

    def add_variable(self, name: str, unit: str, nominal: float = 1.0,
                     start: Any = 0.0) -> ca.SX:
        """A result variable created in ``equations``; define it with ``s.let(var, expr)`` or
        leave it an algebraic unknown fixed by residuals (``start`` guesses it)."""
        sym = ca.SX.sym(f"{self._component.name}.{name}")
        self._records.new_variables.append((sym, nominal, unit, ca.SX(start)))
        return sym

    def let(self, variable: ca.SX, expr: Any) -> None:
        self._records.define(variable, expr, variable.name())

    def set_derivative(self, state: ca.SX, expr: Any) -> None:
        self._records.derivatives[state.name()] = Definition(state, ca.densify(ca.SX(expr)),
                                                             f"{state.name()}.der")

    def breakpoint(self, instant: Any) -> None:
        """Declare a corner of an input at ``instant`` (an expression of parameters): the
        integration restarts there instead of stepping across the kink."""
        self._records.breakpoints.append(ca.densify(ca.SX(instant)))

    def residual(self, expr: Any) -> None:
        """Add the implicit equation 0 = expr."""
        self._records.residuals.append((ca.densify(ca.SX(expr)), self._component.name))

    def store(self, port: PortSymbols, **amounts: Any) -> None:
        """Put storage on the node of ``port``.

        hydraulic: ``volume`` [m^3] (may depend on positions and pressure), ``p0`` [Pa] initial
        pressure or None to take the node's, ``mdot`` [kg/s] a flow the component draws from the
        node besides its storage (a pipe's first segment); mechanical: ``mass`` [kg],
        ``force`` [N] extra force on the mass in +x (e.g. end stops), ``x0`` [m], ``v0`` [m/s].
        """
        if not port.connected:
            raise CircuitError(f"{self._component.name}: storage on an unconnected port")
        self._records.storages.append(Storage(self._component.name, port._port, amounts))
