"""The component base class and the catalogue of component types.

A component class declares ``Parameter``, ``Port``, ``State`` and ``Variable`` attributes and
writes its physics in ``equations(s)``, where ``s`` gives CasADi symbols by name:

- ``s.<param>`` a parameter (a symbol bound late; ``None`` if an optional one was left out),
- ``s.<port>.<var>`` a port variable (``s.a.p``, ``s.flange.F``),
- ``s.<state>`` / ``s.<variable>`` its own states and variables, ``s.time`` the time,
- ``s.fluid`` the circuit's fluid (``rho(p)``, ``bulk_modulus(p)``, ``nu(p)``, ...).

Assigning defines: ``s.mdot = ...`` (a variable), ``s.a.mdot = ...`` (a port variable),
``s.der.x = ...`` (a state derivative). ``s.residual(expr)`` adds an implicit equation
``0 = expr``. Storage that belongs to a node rather than to one component (a fluid volume, a
mass) is declared with ``s.store(...)``, so that two chambers or two masses on one node merge
into one storage and the DAE stays index 1.
"""

from __future__ import annotations

from typing import Any, ClassVar

from .declarations import Parameter, Ref, State, Table, Variable
from .errors import CircuitError, suggest
from .ports import Port

_REGISTRY: dict[str, type[Component]] = {}


class Component:
    """Base class of all components. Subclasses set ``type_name`` and declare their parts."""

    type_name: ClassVar[str] = ""
    parameters: ClassVar[dict[str, Parameter]] = {}
    ports: ClassVar[dict[str, Port]] = {}
    states: ClassVar[dict[str, State]] = {}
    variables: ClassVar[dict[str, Variable]] = {}

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        found: dict[str, dict[str, Any]] = {"parameters": {}, "ports": {}, "states": {},
                                            "variables": {}}
        kinds = {Parameter: "parameters", Port: "ports", State: "states", Variable: "variables"}
        for klass in reversed(cls.__mro__):
            for name, value in vars(klass).items():
                kind = kinds.get(type(value))
                if kind:
                    for other in found.values():
                        other.pop(name, None)
                    found[kind][name] = value
        for kind, table in found.items():
            setattr(cls, kind, table)
        if cls.type_name:
            _REGISTRY[cls.type_name] = cls

    def __init__(self, name: str, **values: object) -> None:
        self.name = name
        self.values: dict[str, float | Table] = {}
        for key, raw in values.items():
            if key not in self.parameters:
                raise CircuitError(
                    f"{self.type_name} has no parameter '{key}'{suggest(key, self.parameters)}; "
                    f"parameters: {', '.join(self.parameters)}", where=f"component '{name}'")
            try:
                self.values[key] = self.parameters[key].convert(raw)
            except CircuitError as err:
                raise CircuitError(f"parameter '{key}': {err.message}",
                                   where=f"component '{name}'") from None
        for key, par in self.parameters.items():
            if key not in self.values and par.default is not None:
                self.values[key] = float(par.default)
        missing = [k for k, p in self.parameters.items() if p.required and k not in self.values]
        if missing:
            raise CircuitError(
                f"missing parameter {', '.join(repr(m) for m in missing)} "
                f"({'; '.join(self.parameters[m].description for m in missing)})",
                where=f"component '{name}' ({self.type_name})")
        try:
            self.check()
        except TypeError:
            # a check comparing a "@comp.param" reference: its value is known only at compile
            if not any(isinstance(v, Ref) for v in self.values.values()):
                raise
        except CircuitError as err:
            raise CircuitError(err.message, where=f"component '{name}' ({self.type_name})") from None

    def check(self) -> None:
        """Cross-parameter checks (e.g. exactly one of two alternatives); raise CircuitError."""

    def given(self, *names: str) -> list[str]:
        return [n for n in names if n in self.values]

    def exactly_one_of(self, *groups: tuple[str, ...]) -> tuple[str, ...]:
        """The one parameter group that is fully given; a clear error otherwise."""
        full = [g for g in groups if all(n in self.values for n in g)]
        touched = [g for g in groups if any(n in self.values for n in g)]
        if len(full) == 1 and len(touched) == 1:
            return full[0]
        options = " or ".join("(" + ", ".join(g) + ")" for g in groups)
        raise CircuitError(f"give exactly one of {options}")

    def equations(self, s: Any) -> None:
        raise NotImplementedError(f"{type(self).__name__} does not define equations")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"


def component_types() -> dict[str, type[Component]]:
    """All registered component types by type name (the library registers on import)."""
    return dict(sorted(_REGISTRY.items()))


def component_type(type_name: str) -> type[Component]:
    types = component_types()
    if type_name not in types:
        raise CircuitError(f"unknown component type '{type_name}'{suggest(type_name, types)}; "
                           "run 'injnet list-components' for the catalogue")
    return types[type_name]
