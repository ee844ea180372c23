"""A circuit: named components, the connections between their ports, the fluid, parameters of
its own, run settings; flat, with the hierarchy it was built from kept beside it.

Names are dotted paths: a component ``holes`` inside the subcircuit instance ``noz`` is
``noz.holes``; its parameter ``d`` is ``noz.holes.d`` and its result column ``noz.holes.mdot``.
A (sub)circuit's own parameters (``parameters:`` in its file) are ``noz.d_hole``. Every
parameter of the circuit has one key of that form (``fluid.temperature`` for the fluid's).

A parameter may follow another one ("@rail.p", or "@d_hole" for a parameter of the enclosing
circuit): the reference is resolved when the component is added, so the component's checks see
the number, and the link is kept so that both share one late-bound symbol. It may also follow a
formula over other parameters (``injnet.core.derived``: an assembly's spring preload from its
cracking pressure): its value is the formula's on the numbers, and the compiler evaluates the
formula on their symbols. Links name root keys (keys that follow nothing).

Assemblies (``injnet.core.assembly``) are added like components and flattened into their parts
under their name, as subcircuit instances are; only their exposed ports can be connected.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from .assembly import Assembly, Parts
from .component import Component, component_type
from .declarations import Parameter, Ref, Table
from .derived import Derived, Link, link_text
from .errors import CircuitError, InjnetError, suggest
from .fluid import Fluid, make_fluid
from .ports import Port
from .units import same_dimension

Connection = tuple[str, ...]
#: components in one circuit at the most: compiling takes about 6 ms each on a laptop-class
#: core (a 6,000-component chain: 4 s to load, 40 s to compile), so 20,000 is minutes
MAX_COMPONENTS = 20_000
#: the prefix of the ``where`` entries that note a port named in two connections of a file
REPEATED = "repeated-port "


@dataclass(frozen=True)
class CircuitParameter:
    """A parameter of a (sub)circuit: its declaration, SI value, and the key it follows."""

    declaration: Parameter
    value: float
    link: Link | None = None
    where: str | None = None


@dataclass
class Subcircuit:
    """An instance of a subcircuit file inside a circuit, as the hierarchy shows it."""

    path: str
    file: str
    name: str
    #: exposed port name -> the flattened "component.port" it stands for
    ports: dict[str, str]
    parameters: list[str]
    where: str | None = None
    #: the assembly this instance is (None: a subcircuit file)
    assembly: Assembly | None = None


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
    #: roles of components for summaries by instance path ("" the circuit itself):
    #: {"": {"injector": {"nozzle": "holes", ...}}, "inj2": {"injector": {...}}}
    reports: dict[str, dict[str, dict]] = field(default_factory=dict)
    #: the circuit's own parameters and those of its subcircuit instances, by key
    parameters: dict[str, CircuitParameter] = field(default_factory=dict)
    #: subcircuit instances by path
    subcircuits: dict[str, Subcircuit] = field(default_factory=dict)
    #: the text of the file it was read from (kept with results)
    text: str | None = None
    #: hand hints for the schematic: component -> (column, row) it is pinned to
    layout: dict[str, tuple[float, float]] = field(default_factory=dict)

    @property
    def report(self) -> dict[str, dict]:
        """The roles declared by the circuit itself (not by its subcircuits)."""
        return self.reports.get("", {})

    def engine_speed(self) -> float | None:
        """The engine speed of the runs [rad/s] (``simulation: engine_speed``: a speed, or
        "@key" a parameter of the circuit, which a sweep moves), None where there is none."""
        given = self.settings.get("engine_speed")
        if given is None:
            return None
        if isinstance(given, str):
            return float(self.value(given.strip().lstrip("@")))  # type: ignore[arg-type]
        return float(given)

    def injectors(self) -> dict[str, dict]:
        """Injector roles of the circuit and of every subcircuit instance, by instance path."""
        return {path: kinds["injector"] for path, kinds in self.reports.items()
                if "injector" in kinds}

    # --- building ------------------------------------------------------------------------
    def add(self, name: str, type_name: str, /, **parameters: object) -> Component:
        """Add a component of type ``type_name``; parameters as numbers (SI), unit strings,
        tables, or references "@comp.param" to parameters already in the circuit."""
        if not name.isidentifier():
            raise CircuitError(f"component name '{name}' must be an identifier (letters, digits, _)")
        cls = component_type(type_name)
        values, links = self.resolve_values(cls.parameters, parameters, "",
                                            f"component '{name}' ({type_name})")
        return self.add_component(name, type_name, values, links)

    def add_component(self, name: str, type_name: str, values: Mapping[str, object],
                      links: Mapping[str, Link] | None = None) -> Component:
        """Add a component (or an assembly, flattened into its parts) under its full (dotted)
        ``name`` with resolved values; ``links`` {parameter: key or formula} names the
        parameters that follow others."""
        if not _dotted(name):
            raise CircuitError(f"component name '{name}' must be identifiers joined by '.' "
                               "(letters, digits, _)")
        if name in self.components or name in self.parameters or name in self.subcircuits:
            raise CircuitError(f"'{name}' is defined twice")
        if len(self.components) >= MAX_COMPONENTS:
            raise CircuitError(f"more than {MAX_COMPONENTS:,} components: too large a circuit to "
                               "compile in reasonable time (split the study)")
        component = component_type(type_name)(name, values, links)
        if isinstance(component, Assembly):
            self._expand(component)
        else:
            self.components[name] = component
        return component

    def _expand(self, assembly: Assembly) -> None:
        """The assembly's parameters as parameters of the circuit, its parts built, its ports
        named (``injnet.core.assembly``)."""
        path = assembly.name
        keys = []
        for key, decl in assembly.parameters.items():
            value = assembly.values.get(key)
            if value is None or isinstance(value, Table):
                continue  # left out, or a time table its part takes as it is
            self.add_parameter(f"{path}.{key}", decl, float(value), assembly.links.get(key))
            keys.append(f"{path}.{key}")
        instance = Subcircuit(path, "", assembly.type_name, {}, keys, assembly=assembly)
        self.subcircuits[path] = instance
        parts = Parts(self, assembly)
        assembly.build(parts)
        declared = assembly.ports
        missing = [p for p, decl in declared.items() if not decl.optional and p not in parts.ports]
        extra = [p for p in parts.ports if p not in declared]
        if missing or extra:
            raise CircuitError(f"{assembly.type_name} '{path}' " + (
                f"exposes no part for its port(s) {', '.join(missing)}" if missing else
                f"exposes undeclared port(s) {', '.join(extra)}"))
        instance.ports = {p: self.inner_port(target) for p, target in parts.ports.items()}
        for key, raw in assembly.inner.items():  # values given for the parts by path
            part, _, name = key.rpartition(".")
            comp = self.components.get(f"{path}.{part}")
            mine = [n[len(path) + 1:] for n in self.components if n.startswith(path + ".")]
            if comp is None:
                raise CircuitError(f"{assembly.type_name} '{path}' has no part '{part}'"
                                   f"{suggest(part, mine)}; its parts: {', '.join(mine)}")
            values = {**comp.values, name: raw}
            links = {k: v for k, v in comp.links.items() if k != name}
            self.components[comp.name] = type(comp)(comp.name, values, links, comp.units)

    def assembly_around(self, name: str) -> str | None:
        """The outermost assembly instance whose parts include ``name`` (a component path)."""
        parts = name.split(".")
        for k in range(1, len(parts)):
            path = ".".join(parts[:k])
            sub = self.subcircuits.get(path)
            if sub is not None and sub.assembly is not None:
                return path
        return None

    def inner_port(self, text: str) -> str:
        """The part port an assembly's exposed port "cv.a" stands for ("cv.seat.a"); any
        other port as it is."""
        comp, _, port = text.rpartition(".")
        sub = self.subcircuits.get(comp)
        if sub is None or sub.assembly is None:
            return text
        if port not in sub.ports:
            known = sub.ports or sub.assembly.ports
            raise CircuitError(f"{sub.assembly.type_name} '{comp}' has no port '{port}'"
                               f"{suggest(port, known)}; ports: {', '.join(known)}")
        return sub.ports[port]

    def _outside(self, text: str) -> str:
        """The port a connection from outside an assembly names, through its exposed ports;
        a part's own port inside an assembly is refused."""
        inner = self.inner_port(text)
        if inner == text:
            around = self.assembly_around(text.rpartition(".")[0])
            if around is not None:
                sub = self.subcircuits[around]
                raise CircuitError(f"'{text}' is a port inside the {sub.name} '{around}': connect "
                                   f"its ports ({', '.join(f'{around}.{p}' for p in sub.ports)})")
        return inner

    def join_inside(self, *ports: str) -> None:
        """Join ports of the parts of one assembly (``Parts.connect``)."""
        self.connections.append(tuple(self.inner_port(p) for p in ports))

    def add_parameter(self, key: str, declaration: Parameter, value: float,
                      link: Link | None = None, where: str | None = None) -> None:
        """Declare a parameter of the circuit (or of a subcircuit instance) under ``key``."""
        if key in self.parameters or key in self.components:
            raise CircuitError(f"'{key}' is defined twice")
        declaration.check_range(value)
        self.parameters[key] = CircuitParameter(declaration, value, link, where)

    def resolve_values(self, declared: Mapping[str, Parameter], raw: Mapping[str, object],
                       scope: str, owner: str) -> tuple[dict[str, object], dict[str, Link]]:
        """Raw values with every reference replaced by the value of the parameter it names
        (already in the circuit), and the links {parameter: what it follows}."""
        values: dict[str, object] = {}
        links: dict[str, Link] = {}
        for key, value in raw.items():
            decl = declared.get(key)
            ref = _reference(decl, value) if decl is not None else None
            if ref is None:
                values[key] = value
                continue
            target = self.resolve_reference(ref.target, scope, f"{owner}, parameter '{key}'")
            target_decl = self.declaration(target)
            if not same_dimension(target_decl.unit, decl.unit):  # type: ignore[union-attr]
                raise CircuitError(f"{owner}, parameter '{key}': @{ref.target} is in "
                                   f"{target_decl.unit}, expected {decl.unit}")  # type: ignore[union-attr]
            values[key] = self.value(target)
            links[key] = self.follows(target)
        return values, links

    def resolve_reference(self, target: str, scope: str, owner: str) -> str:
        """The key of the parameter a reference names, looked up in ``scope``: "@d_hole" a
        parameter of the enclosing (sub)circuit, "@rail.p" a component's parameter."""
        key = f"{scope}.{target}" if scope else target
        if key in self.parameters:
            return key
        comp, _, param = key.rpartition(".")
        if comp in self.components and param in self.components[comp].parameters:
            if param not in self.components[comp].values:
                raise CircuitError(f"{owner}: @{target} is an optional parameter left out")
            value = self.components[comp].values[param]
            if not isinstance(value, float):
                raise CircuitError(f"{owner}: @{target} must be a plain number parameter "
                                   "(not a table or curve)")
            return key
        known = [k[len(scope) + 1:] if scope else k for k in self._keys()
                 if not scope or k.startswith(scope + ".")]
        raise CircuitError(f"{owner}: reference @{target} names no parameter defined before it"
                           f"{suggest(target, known)}")

    def connect(self, *ports: str) -> None:
        """Join ports ("comp.port", an assembly's "cv.a") into one node: equal across
        variables, through sum zero."""
        if len(ports) < 2:
            raise CircuitError(f"a connection joins at least two ports, got {list(ports)}")
        self.connections.append(tuple(self._outside(p) for p in ports))

    def repeated_ports(self) -> list[str]:
        """A note for each port that a file names in two of its connections, naming both
        lines (kept in ``where`` under ``REPEATED`` by the loader): the two nodes are one (the
        acausal meaning, as in Modelica), but in a list of nodes that is mostly a slip. A
        subcircuit's exposed port joined outside and inside is not one: that is how it is
        reached."""
        return [note for key, note in self.where.items() if key.startswith(REPEATED)]

    def port(self, text: str) -> Port:
        """The port that "component.port" names (component names may be dotted paths, an
        assembly's port stands for a part's); a clear error naming the nearest components or
        ports when there is none."""
        given, _, given_port = text.rpartition(".")
        if not (_dotted(given) and given_port.isidentifier()):
            raise CircuitError(f"'{text}': a port is written component.port (names of letters, "
                               "digits and _, a subcircuit's components by their path)")
        comp_name, _, port_name = self._outside(text).rpartition(".")
        if comp_name not in self.components:
            known = [*self.components, *(p for p, s in self.subcircuits.items() if s.assembly)]
            raise CircuitError(f"connection names unknown component '{comp_name}' in '{text}'"
                               f"{suggest(comp_name, known)}")
        comp = self.components[comp_name]
        if port_name not in comp.ports:
            raise CircuitError(f"component '{comp_name}' ({comp.type_name}) has no port "
                               f"'{port_name}'{suggest(port_name, comp.ports)}; ports: "
                               f"{', '.join(comp.ports)}")
        return comp.ports[port_name]

    def set_fluid(self, model: str, **parameters: object) -> None:
        self.fluid = make_fluid(model, **parameters)

    def locate(self, error: InjnetError) -> InjnetError:
        """The error with the file and line of the first component its message names (kept
        when it has a place already): structure and solver errors name variables such as
        ``node[inj.z.b].p`` or ``inj.piston.needle.x``."""
        if error.where:
            return error
        names = sorted(self.components, key=len, reverse=True)
        found = [(error.message.find(n), n) for n in names
                 if re.search(rf"(?<![\w.]){re.escape(n)}[.\]]", error.message)]
        if not found:  # an equation named by its component: "the equation of volt1 fixes ..."
            found = [(m.start(), n) for n in names for m in
                     [re.search(rf"\b(?:of|by) {re.escape(n)}(?![\w.])", error.message)] if m]
        if not found:
            return error
        first = min((i, -len(n), n) for i, n in found if i >= 0)[2]
        place = self.where.get(f"components.{first}")
        return error.located(f"{place}: component '{first}'" if place else f"component '{first}'")

    # --- parameters by key -----------------------------------------------------------------
    def _keys(self) -> list[str]:
        keys = list(self.parameters)
        keys += [f"{name}.{p}" for name, comp in self.components.items() for p in comp.parameters]
        keys += [f"fluid.{p}" for p in self.fluid.parameters]
        return keys

    def declaration(self, key: str, flag: str = "parameter") -> Parameter:
        """The declaration of a parameter key; a clear error naming the nearest keys."""
        if key in self.parameters:
            return self.parameters[key].declaration
        owner, _, name = key.rpartition(".")
        if owner == "fluid":
            if name in self.fluid.parameters:
                return self.fluid.parameters[name]
            raise CircuitError(f"{flag} {key}: fluid '{self.fluid.model_name}' has no parameter "
                               f"'{name}'{suggest(name, self.fluid.parameters)}")
        if owner in self.components:
            comp = self.components[owner]
            if name in comp.parameters:
                return comp.parameters[name]
            raise CircuitError(f"{flag} {key}: component '{owner}' ({comp.type_name}) has no "
                               f"parameter '{name}'{suggest(name, comp.parameters)}")
        if owner in self.subcircuits:
            assembly = self.subcircuits[owner].assembly
            if assembly is not None and name in assembly.choices:
                raise CircuitError(f"{flag} {key}: '{name}' chooses the parts of the "
                                   f"{assembly.type_name} '{owner}' ({assembly.chosen[name]}); "
                                   "write it in the circuit file")
            if assembly is not None and isinstance(assembly.values.get(name), Table):
                raise CircuitError(f"{flag} {key}: a time table in the circuit file; change it "
                                   "there")
            # the subcircuit's own parameters and its parts', by their path inside it
            own = [k[len(owner) + 1:] for k in self.parameters if k.startswith(owner + ".")]
            raise CircuitError(f"{flag} {key}: subcircuit '{owner}' has no parameter '{name}'"
                               f"{suggest(name, own)}")
        where = owner or key
        names = [*self.components, *self.subcircuits, *self.parameters, "fluid"]
        raise CircuitError(f"{flag} {key}: no component, subcircuit or parameter '{where}'"
                           f"{suggest(where, names)}")

    def value(self, key: str) -> float | Table:
        """The SI value of a parameter key."""
        self.declaration(key)
        if key in self.parameters:
            return self.parameters[key].value
        owner, _, name = key.rpartition(".")
        if owner == "fluid":
            return self.fluid.values[name]
        value = self.components[owner].values.get(name)
        if value is None:
            raise CircuitError(f"{key} is an optional parameter that was left out")
        return value

    def follows(self, key: str) -> Link:
        """What the value of ``key`` is: the root key it follows by equality (itself when it
        follows nothing), or a formula over root keys."""
        seen = []
        while True:
            seen.append(key)
            if key in self.parameters:
                link = self.parameters[key].link
            else:
                owner, _, name = key.rpartition(".")
                comp = self.components.get(owner)
                link = comp.links.get(name) if comp is not None else None
            if link is None:
                return key
            if isinstance(link, Derived):
                return link
            if link in seen:
                raise CircuitError("parameters follow each other in a cycle: " + " -> ".join(seen))
            key = link

    def root(self, key: str) -> str:
        """The key a parameter finally follows (itself when it follows nothing), or the text
        of the formula it follows."""
        link = self.follows(key)
        return link if isinstance(link, str) else str(link)

    def link_to(self, formula: Derived) -> Link:
        """``formula`` over root keys (each key replaced by what it follows); a formula that
        is one key alone is a link by equality to that key."""
        resolved = formula.substitute(self.follows)
        return resolved.args[0] if resolved.is_key else resolved

    def evaluate(self, link: Link) -> float:
        """The number a link gives with the circuit's values."""
        if isinstance(link, str):
            return float(self.value(link))  # type: ignore[arg-type]
        return float(link.evaluate(lambda key: float(self.value(key))))  # type: ignore[arg-type]

    # --- variants --------------------------------------------------------------------------
    def convert_overrides(self, overrides: Mapping[str, object], flag: str = "override"
                          ) -> dict[str, object]:
        """{"comp.param": value} checked against the declarations, as SI values by key; a
        value, not a reference (what a parameter follows is the file's to say). Errors name
        ``flag`` (the option the values came from)."""
        converted: dict[str, object] = {}
        for key, raw in overrides.items():
            declaration = self.declaration(key, flag)
            try:
                converted[key] = declaration.convert(raw)
            except InjnetError as err:
                raise CircuitError(f"{flag} {key}: {err.message}") from None
            if isinstance(converted[key], Ref):
                raise CircuitError(f"{flag} {key}={raw}: a reference cannot be set by an "
                                   "override; give a value")
            owner = key.rpartition(".")[0]
            if declaration.structural and key in self.parameters and owner in self.subcircuits:
                raise CircuitError(f"{flag} {key}: a structural parameter of the "
                                   f"{self.subcircuits[owner].name} '{owner}' (it shapes its "
                                   "parts); write it in the circuit file")
        return converted

    def with_overrides(self, overrides: Mapping[str, object]) -> Circuit:
        """A copy with parameters changed: {"comp.param": value, "noz.d_hole": "130 um",
        "fluid.temperature": "60 degC"}. Every component is built again, so its checks hold
        for the new values; parameters that follow a changed one follow it; a parameter that
        followed another and is given a value of its own stops following."""
        converted = self.convert_overrides(overrides)
        fluid_values = dict(self.fluid.values)
        fluid_values.update({k.rpartition(".")[2]: v for k, v in converted.items()
                             if k.rpartition(".")[0] == "fluid" and k not in self.parameters})
        copy = Circuit(self.name, make_fluid(self.fluid.model_name, **fluid_values), {},
                       list(self.connections), dict(self.settings), self.source, dict(self.where),
                       {k: dict(v) for k, v in self.reports.items()}, {}, dict(self.subcircuits),
                       self.text, dict(self.layout))

        def value_of(root: str) -> float:
            return converted[root] if root in converted else self.value(root)  # type: ignore[return-value]

        def new_value(key: str, own: object, link: Link | None) -> tuple[object, Link | None]:
            if key in converted:
                return converted[key], None
            if link is None:
                return own, None
            # links name roots, which follow nothing
            return (value_of(link) if isinstance(link, str) else link.evaluate(value_of)), link

        for key, par in self.parameters.items():
            value, link = new_value(key, par.value, par.link)
            par.declaration.check_range(float(value))  # type: ignore[arg-type]
            copy.parameters[key] = replace(par, value=float(value), link=link)  # type: ignore[arg-type]
        for name, comp in self.components.items():
            values: dict[str, object] = {}
            links: dict[str, Link] = {}
            for param, own in comp.values.items():
                values[param], link = new_value(f"{name}.{param}", own, comp.links.get(param))
                if link is not None:
                    links[param] = link
            for key, value in converted.items():
                owner, _, param = key.rpartition(".")
                if owner == name and param not in values:
                    values[param] = value
            try:
                copy.components[name] = type(comp)(name, values, links, comp.units)
            except CircuitError as err:  # the new values break a check of the component
                changed = [k for k in converted if k.rpartition(".")[0] == name]
                place = self.where.get(f"components.{name}")
                raise CircuitError(err.message + (f" (with {', '.join(changed)} overridden)"
                                                  if changed else ""),
                                   f"{place}: {err.where}" if place else err.where) from None
        for path, sub in self.subcircuits.items():  # an assembly's checks, on its new values
            assembly = sub.assembly
            if assembly is None or all(copy.parameters[k].value == self.parameters[k].value
                                       for k in sub.parameters):
                continue
            values = {**assembly.chosen, **{k: v for k, v in assembly.values.items()
                                            if isinstance(v, Table)},
                      **{k.rpartition(".")[2]: copy.parameters[k].value for k in sub.parameters}}
            try:
                rebuilt = type(assembly)(path, values, assembly.links)
            except CircuitError as err:
                place = self.where.get(f"components.{path}")
                raise CircuitError(err.message, f"{place}: {err.where}" if place else err.where
                                   ) from None
            copy.subcircuits[path] = replace(sub, assembly=rebuilt)
        return copy

    # --- in a notebook ---------------------------------------------------------------------
    def __repr__(self) -> str:
        kinds: dict[str, int] = {}
        for component in self.components.values():
            kinds[component.type_name] = kinds.get(component.type_name, 0) + 1
        common = sorted(kinds.items(), key=lambda item: (-item[1], item[0]))
        types = ", ".join(f"{n} {t}" for t, n in common[:8]) + (", ..." if len(common) > 8 else "")
        inside = f", {len(self.subcircuits)} subcircuit instances" if self.subcircuits else ""
        reports = sorted({kind for kinds_ in self.reports.values() for kind in kinds_})
        return (f"<Circuit {self.name}{f' ({self.source})' if self.source else ''}: "
                f"{len(self.components)} components ({types}){inside}; {len(self.connections)} "
                f"connections; fluid {self.fluid.model_name}"
                + (f"; reports {', '.join(reports)}" if reports else "") + ">")

    def _repr_svg_(self) -> str:
        """The schematic (``injnet.schematic``), as a notebook shows the circuit."""
        from .views import provided

        return provided("svg")(self)

    def structure(self) -> tuple:
        """What a compiled DAE depends on beyond the numbers bound late: types, which
        parameters are given, time tables and curves (compiled in as constants), links,
        structural numbers, connections, fluid model."""
        parts = []
        for name, comp in self.components.items():
            given = []
            for key, value in sorted(comp.values.items()):
                if isinstance(value, Table):
                    given.append((key, (tuple(value.times), tuple(value.values))))
                elif isinstance(value, np.ndarray):  # a grid, compiled in
                    given.append((key, value.shape, tuple(value.ravel())))
                elif key in comp.links:
                    given.append((key, link_text(comp.links[key]),
                                  value if comp.parameters[key].structural else None))
                else:
                    given.append((key, value if comp.parameters[key].structural else None))
            parts.append((name, comp.type_name, tuple(given), tuple(sorted(comp.units.items()))))
        params = tuple((k, None if p.link is None else link_text(p.link),
                        p.value if p.declaration.structural else None)
                       for k, p in self.parameters.items())
        return (self.name, self.fluid.model_name, tuple(parts), params, tuple(self.connections))

    def late_bound_values(self) -> dict[str, float]:
        """The SI values of every parameter bound late, by key (what a compiled circuit of
        this structure takes as numbers)."""
        values = {f"fluid.{k}": v for k, v in self.fluid.values.items()}
        values.update({k: p.value for k, p in self.parameters.items()
                       if p.link is None and not p.declaration.structural})
        for name, comp in self.components.items():
            values.update({f"{name}.{k}": float(v) for k, v in comp.values.items()
                           if isinstance(v, float) and k not in comp.links
                           and not comp.parameters[k].structural})
        return values


def _dotted(name: str) -> bool:
    """Whether ``name`` is identifiers joined by dots (a component's path)."""
    return isinstance(name, str) and all(part.isidentifier() for part in name.split("."))


def _reference(decl: Parameter, value: object) -> Ref | None:
    if isinstance(value, Ref):
        return value
    if isinstance(value, str) and value.strip().startswith("@"):
        ref = decl.convert(value)
        return ref if isinstance(ref, Ref) else None
    return None
