"""The component contract: what ``Component.equations(s)`` is given, and all it may do.

``s`` is an ``Equations``. Reading gives CasADi symbols (or numbers):

- ``s.<parameter>``: a symbol bound late; a number for a structural parameter; a function of
  its abscissa for a curve; ``None`` for an optional parameter that was left out;
- ``s.<port>.<variable>``: ``s.a.p``, ``s.flange.x``, ``s.flange.F`` (sign conventions in
  ``injnet.core.ports``);
- ``s.<state>``, ``s.<variable>``, ``s.<unknown>``: the component's own declared symbols; an
  indexed family gives ``s.p[k]`` (``len``, iteration over its indices);
- ``s.time`` the time, ``s.fluid`` the circuit's fluid (``rho(p)``, ``E(p)``, ``nu(p)``, ...).

Writing defines:

- ``s.<variable> = expr`` (variables must be assigned; unknowns may be), ``s.p[k] = expr``,
  ``s.<port>.<variable> = expr`` (``s.a.mdot = s.mdot``);
- ``s.der.<state> = expr`` (``s.der.m[k] = expr``): the one way to give a state its derivative;
- ``s.residual(expr)``: the implicit equation 0 = expr;
- ``s.initial(state, expr)``: a start value computed from parameters (else the declared one);
- ``s.at_start(expr)``: the value expr takes at t = 0, a constant of the run (a spring's
  preload from the force it has at the start positions);
- ``s.mark("electric", state)``: tag electric or magnetic storage (a capacitor's voltage, a
  coil's flux) for the solver's static start;
- ``s.store(port, **amounts)``: storage on the port's node; the port's domain says which amounts
  it takes (``injnet.core.domains``);
- ``s.after(instant)``: 0 before ``instant`` and 1 after it, constant over each integration
  segment (the integration restarts at the instant); ``s.breakpoint(instant)`` declares a corner
  without a switch; ``s.at_segment(expr)`` is an expression of time taken at the middle of the
  integration segment, to choose the piece of an input whose corners are breakpoints (a table
  over crank angle).

The compiler implements ``Sink`` and collects what every component said; components never see
it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING, Any, Protocol

import casadi as ca
import numpy as np

from .declarations import State, Table, Unknown, Variable, _Unknown
from .errors import CircuitError

if TYPE_CHECKING:
    from .component import Component
    from .fluid import Fluid
    from .ports import Port


class Sink(Protocol):
    """Where the equations of a component go (implemented by the compiler)."""

    #: the middle of the integration segment being integrated (constant within a segment)
    segment_time: ca.SX

    def define(self, symbol: ca.SX, expr: ca.SX, origin: str) -> None: ...

    def residual(self, expr: ca.SX, origin: str) -> None: ...

    def derivative(self, state: ca.SX, expr: ca.SX, origin: str) -> None: ...

    def store(self, component: str, port: Port, amounts: dict[str, Any]) -> None: ...

    def breakpoint(self, instant: ca.SX) -> None: ...

    def initial(self, state: ca.SX, expr: ca.SX) -> None: ...

    def at_start(self, expr: ca.SX, origin: str) -> ca.SX: ...

    def mark(self, role: str, *states: ca.SX) -> None: ...


def as_sx(value: Any) -> ca.SX:
    """A dense SX of ``value`` (copying only what is not one already)."""
    if isinstance(value, ca.SX) and value.is_dense():
        return value
    return ca.densify(ca.SX(value))


def fourth_root(x: ca.SX) -> ca.SX:
    """x^(1/4) as two square roots: a hardware instruction each, a tenth of the cost of the
    pow() that x ** 0.25 becomes in the residual (Blasius' Re^-0.25 in every flow path)."""
    return ca.sqrt(ca.sqrt(x))


def smooth_max(a: ca.SX, b: ca.SX, delta: float) -> ca.SX:
    """max(a, b) of two quantities >= 0, rounded where they are within about delta of each
    other (relative): exact when either is 0, 2 (1 + delta) / (1 + sqrt(1 + delta^2)) a where
    a = b (1.049 a for delta = 0.05), and with no corner where a + b > 0, so that an integrator
    passing from one law to the other does not have to restart its order."""
    return (a + b + ca.sqrt((a - b)**2 + delta**2 * (a + b)**2)) / (1 + math.sqrt(1 + delta**2))


def piecewise_linear(x: ca.SX, table: Table, select: ca.SX | None = None) -> ca.SX:
    """The table's value at ``x``: linear between its rows, held constant outside.

    ``select`` chooses the piece (default ``x`` itself). A time table selects by the middle of
    the integration segment, which never lies on a row (the integration restarts at each row),
    so within a segment the value is exactly one linear piece and its derivative is that
    piece's slope, also at the segment's ends.
    """
    select = x if select is None else select
    slopes = np.diff(table.values) / np.diff(table.times)
    changes = np.diff(np.concatenate(([0.0], slopes, [0.0])))
    expr = ca.SX(float(table.values[0]))
    for x_k, dslope in zip(table.times, changes):
        if dslope != 0.0:
            expr = expr + dslope * ca.if_else(select > float(x_k), x - float(x_k), 0)
    return expr


class PortView:
    """``s.<port>``: the port's across variables (shared by its node) and its through
    variable. An unconnected optional port reads its defaults and ignores assignments (its
    through variable is zero by definition)."""

    def __init__(self, owner: str, port: Port, symbols: dict[str, ca.SX], sink: Sink,
                 fixed: dict[str, float] | None = None) -> None:
        object.__setattr__(self, "_owner", owner)
        object.__setattr__(self, "_port", port)
        object.__setattr__(self, "_symbols", symbols)
        object.__setattr__(self, "_sink", sink)
        object.__setattr__(self, "_fixed", fixed)

    @property
    def connected(self) -> bool:
        return self._fixed is None

    def __getattr__(self, name: str) -> ca.SX:
        if self._fixed is not None and name in self._fixed:
            return ca.SX(self._fixed[name])
        if name not in self._symbols:
            raise AttributeError(f"port '{self._port.name}' has no variable '{name}'")
        return self._symbols[name]

    def __setattr__(self, name: str, expr: Any) -> None:
        if self._fixed is not None:
            return
        if name not in self._symbols:
            raise AttributeError(f"port '{self._port.name}' has no variable '{name}'")
        self._sink.define(self._symbols[name], as_sx(expr), f"{self._owner}.{self._port.name}.{name}")


class Family:
    """An indexed family of symbols (``s.p[k]``) of one declaration."""

    def __init__(self, owner: str, decl: _Unknown, symbols: dict[int, ca.SX],
                 assign: Callable[[str, ca.SX, Any], None] | None = None) -> None:
        self._owner, self._decl, self._symbols = owner, decl, symbols
        self._assign = assign

    def __getitem__(self, k: int) -> ca.SX:
        if k not in self._symbols:
            raise IndexError(f"{self._owner}.{self._decl.name}[{k}] is out of its range "
                             f"{self._decl.indices}")
        return self._symbols[k]

    def __setitem__(self, k: int, expr: Any) -> None:
        if self._assign is None or isinstance(self._decl, State):
            raise TypeError(f"{self._owner}.{self._decl.name}[{k}] is a state: set its "
                            f"derivative with s.der.{self._decl.name}[{k}] = ...")
        self._assign(self._decl.column(k), self[k], expr)

    def __len__(self) -> int:
        return len(self._symbols)

    def __iter__(self) -> Iterator[ca.SX]:
        return iter(self._symbols.values())

    @property
    def indices(self) -> list[int]:
        return list(self._symbols)


class _DerivativeFamily:
    """``s.der.m``: ``s.der.m[k] = expr`` sets the derivative of ``s.m[k]``."""

    def __init__(self, family: Family, set_derivative: Callable[[str, ca.SX, Any], None]) -> None:
        self._family, self._set = family, set_derivative

    def __setitem__(self, k: int, expr: Any) -> None:
        self._set(self._family._decl.column(k), self._family[k], expr)


class _Derivatives:
    """``s.der``: ``s.der.x = expr`` for a state, ``s.der.m[k] = expr`` for an indexed one."""

    def __init__(self, owner: Equations) -> None:
        object.__setattr__(self, "_owner", owner)

    def __getattr__(self, name: str) -> _DerivativeFamily:
        family = self._owner._symbols.get(name)
        if not isinstance(family, Family) or not isinstance(family._decl, State):
            raise AttributeError(f"{self._owner._component.name} has no indexed state '{name}'")
        return _DerivativeFamily(family, self._owner._set_derivative)

    def __setattr__(self, name: str, expr: Any) -> None:
        decl = self._owner._declared.get(name)
        if not isinstance(decl, State) or decl.indices is not None:
            raise AttributeError(f"{self._owner._component.type_name} has no state '{name}'"
                                 + (" (indexed: s.der.<name>[k] = ...)" if decl else ""))
        self._owner._set_derivative(name, self._owner._symbols[name], expr)


class Equations:
    """The namespace ``s`` handed to ``Component.equations`` (see the module docstring)."""

    def __init__(self, component: Component, *, parameters: dict[str, Any],
                 ports: dict[str, PortView], symbols: dict[str, ca.SX | Family], time: ca.SX,
                 fluid: Fluid, sink: Sink) -> None:
        fields = {"_component": component, "_parameters": parameters, "_ports": ports,
                  "_symbols": symbols, "time": time, "fluid": fluid, "_sink": sink,
                  # what exists: an option not taken declares nothing (``when``)
                  "_declared": {k: d for k, d in {**component.states, **component.variables,
                                                  **component.unknowns}.items() if k in symbols},
                  "_defined": set(), "_derived": set()}
        for key, value in fields.items():
            object.__setattr__(self, key, value)
        object.__setattr__(self, "der", _Derivatives(self))
        for family in symbols.values():
            if isinstance(family, Family):
                family._assign = self._assign

    def __getattr__(self, name: str) -> Any:
        for table in (self._parameters, self._ports, self._symbols):
            if name in table:
                return table[name]
        raise AttributeError(f"{self._component.type_name} has no parameter, port, state or "
                             f"variable '{name}'")

    def __setattr__(self, name: str, expr: Any) -> None:
        decl = self._declared.get(name)
        if not isinstance(decl, (Variable, Unknown)) or decl.indices is not None:
            raise AttributeError(f"{self._component.type_name}: '{name}' is not a declared scalar "
                                 "variable (states take s.der.<name> = ...; indexed ones s.x[k] = ...)")
        self._assign(name, self._symbols[name], expr)

    def _assign(self, column: str, symbol: ca.SX, expr: Any) -> None:
        self._defined.add(column)
        self._sink.define(symbol, as_sx(expr), f"{self._component.name}.{column}")

    def _set_derivative(self, column: str, symbol: ca.SX, expr: Any) -> None:
        self._derived.add(column)
        self._sink.derivative(symbol, as_sx(expr), f"{self._component.name}.der.{column}")

    def residual(self, expr: Any) -> None:
        """Add the implicit equation 0 = expr."""
        self._sink.residual(as_sx(expr), self._component.name)

    def breakpoint(self, instant: Any) -> None:
        """Declare a corner of an input at ``instant`` (an expression of parameters): the
        integration restarts there instead of stepping across the kink."""
        self._sink.breakpoint(as_sx(instant))

    def after(self, instant: Any) -> ca.SX:
        """1 after ``instant``, 0 before it: a switch that holds over each integration segment
        (the integration restarts at ``instant``)."""
        self.breakpoint(instant)
        return ca.if_else(self._sink.segment_time > instant, 1, 0)

    def at_segment(self, expr: Any) -> ca.SX:
        """``expr`` (of time and parameters) at the middle of the integration segment:
        constant over each segment, it chooses the piece of an input whose corners are
        declared breakpoints (as ``piecewise_linear``'s ``select``)."""
        return ca.substitute(as_sx(expr), self.time, self._sink.segment_time)

    def initial(self, state: ca.SX, expr: Any) -> None:
        """The initial value of a state as an expression of parameters, where its declared
        ``start`` is not enough (a pipe cell holds the mass of its volume at p0)."""
        self._sink.initial(state, as_sx(expr))

    def at_start(self, expr: Any) -> ca.SX:
        """The value ``expr`` (of positions, states, parameters) takes at t = 0: a constant of
        the run, for parameters given as a condition at the start (a spring's force, a
        stack's charge). Everything ``expr`` holds must be known at t = 0 without solving
        (states, sources, fixed points)."""
        return self._sink.at_start(as_sx(expr), self._component.name)

    def mark(self, role: str, *states: ca.SX) -> None:
        """Tag states of this component for the solver: "electric" for electric and magnetic
        storage (a capacitor's voltage, a coil's flux), which a static start brings to rest."""
        self._sink.mark(role, *states)

    def store(self, port: PortView, **amounts: Any) -> None:
        """Put storage on the node of ``port``; what ``amounts`` it takes is the domain's."""
        if not port.connected:
            raise CircuitError(f"{self._component.name}: storage on an unconnected port")
        port._port.domain.check_storage(self._component.name, amounts)
        self._sink.store(self._component.name, port._port, amounts)

    def check_complete(self) -> None:
        """Every declared variable assigned, every state given its derivative."""
        missing_var, missing_der = [], []
        for name, decl in self._declared.items():
            columns = [decl.column(k) for k in self._symbols[name].indices] \
                if decl.indices is not None else [name]
            if isinstance(decl, Variable):
                missing_var += [c for c in columns if c not in self._defined]
            elif isinstance(decl, State):
                missing_der += [c for c in columns if c not in self._derived]
        where = f"component '{self._component.name}' ({self._component.type_name})"
        if missing_var:
            raise CircuitError(f"never defines its variable{'s' if len(missing_var) > 1 else ''} "
                               f"{', '.join(missing_var[:5])} (assign s.<name> = ..., or declare "
                               "it an Unknown fixed by residuals)", where)
        if missing_der:
            raise CircuitError(f"never sets the derivative of its state "
                               f"{', '.join(missing_der[:5])} (s.der.<name> = ...)", where)
