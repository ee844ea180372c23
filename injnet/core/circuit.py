"""A circuit: named components, the connections between their ports, the fluid, run settings."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from .component import Component, component_type
from .errors import CircuitError, suggest
from .fluid import Fluid, make_fluid

Connection = tuple[str, ...]


@dataclass
class Circuit:
    """A component network, built in Python or loaded from YAML.

    >>> c = Circuit("orifice_test")
    >>> c.add("rail", "pressure_source", p="140 MPa")
    >>> c.add("z", "orifice", d="249 um", cd=0.8)
    >>> c.add("tank", "tank")
    >>> c.connect("rail.port", "z.a"); c.connect("z.b", "tank.port")
    """

    name: str = "circuit"
    fluid: Fluid = field(default_factory=lambda: make_fluid("iso4113"))
    components: dict[str, Component] = field(default_factory=dict)
    connections: list[Connection] = field(default_factory=list)
    settings: dict[str, float | str] = field(default_factory=dict)
    source: str | None = None
    #: where each component / connection was written, for error messages ("file:line")
    where: dict[str, str] = field(default_factory=dict)
    #: roles of components for summaries, e.g. {"injector": {"nozzle": "holes", ...}}
    report: dict[str, dict] = field(default_factory=dict)
    #: hand hints for the schematic: component -> (column, row) it is pinned to
    layout: dict[str, tuple[float, float]] = field(default_factory=dict)

    def add(self, name: str, type_name: str, **parameters: object) -> Component:
        """Add a component of type ``type_name``; parameters as numbers (SI) or unit strings."""
        if not name.isidentifier():
            raise CircuitError(f"component name '{name}' must be an identifier (letters, digits, _)")
        if name in self.components:
            raise CircuitError(f"component '{name}' is defined twice")
        component = component_type(type_name)(name, **parameters)
        self.components[name] = component
        return component

    def connect(self, *ports: str) -> None:
        """Join ports ("comp.port") into one node: equal across variables, through sum zero."""
        if len(ports) < 2:
            raise CircuitError(f"a connection joins at least two ports, got {list(ports)}")
        self.connections.append(tuple(ports))

    def set_fluid(self, model: str, **parameters: object) -> None:
        self.fluid = make_fluid(model, **parameters)

    def with_overrides(self, overrides: Mapping[str, object]) -> Circuit:
        """A copy with parameters changed: {"comp.param": value, "fluid.temperature": "60 degC"}."""
        fluid_values: dict[str, object] = dict(self.fluid.values)
        per_component: dict[str, dict[str, object]] = {}
        for key, value in overrides.items():
            comp, _, param = key.partition(".")
            if not param:
                raise CircuitError(f"override '{key}' must be written component.parameter")
            if comp == "fluid":
                fluid_values[param] = value
            elif comp in self.components:
                per_component.setdefault(comp, {})[param] = value
            else:
                raise CircuitError(f"override '{key}': no component '{comp}'"
                                   f"{suggest(comp, [*self.components, 'fluid'])}")
        copy = Circuit(self.name, make_fluid(self.fluid.model_name, **fluid_values),
                       {}, list(self.connections), dict(self.settings), self.source,
                       dict(self.where), dict(self.report), dict(self.layout))
        for name, comp in self.components.items():
            values: dict[str, object] = dict(comp.values)
            values.update(per_component.get(name, {}))
            copy.components[name] = type(comp)(name, **values)
        return copy
