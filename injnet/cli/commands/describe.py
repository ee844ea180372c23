"""``injnet describe TYPE``: the parameters, ports and variables of a component type, a fluid
model, or a circuit file used as a subcircuit."""

from __future__ import annotations

import argparse

from ...core.assembly import Assembly
from ...core.circuit import Circuit
from ...core.component import component_type, component_types
from ...core.display import shown
from ...core.errors import CircuitError, suggest
from ...core.fluid import fluid_models
from ...core.ports import INPUT, SIGNAL
from ...core.units import ANY, engineering
from ...io.yaml_loader import find_circuit_file, parse_circuit
from ...io.yaml_reader import load_yaml, read_text
from ..options import hierarchy


def add_parser(commands: argparse._SubParsersAction) -> None:
    desc = commands.add_parser("describe", help="describe one component type or fluid",
                               description="Print the parameters, ports and variables of a type.")
    desc.add_argument("type", help="component type or fluid model, e.g. orifice")
    desc.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    fluids = fluid_models()
    if args.type in fluids:
        cls = fluids[args.type]
        print(f"fluid {args.type}: {(cls.__doc__ or '').strip()}\n\nparameters:")
        _print_parameters(cls.parameters)
        if args.type not in component_types():
            return 0
        print(f"\nand the component type {args.type}:")  # a constant fluid, a constant signal
    try:
        cls = component_type(args.type)
    except CircuitError as err:
        if _describe_circuit(args.type):
            return 0
        raise CircuitError(err.message.split(";")[0] + suggest(args.type, fluids)
                           + " (or give a circuit file, .yaml, to describe a subcircuit)") from None
    print(f"{args.type}: {(cls.__doc__ or '').strip()}\n\nparameters:")
    _print_parameters(cls.parameters)
    choices = getattr(cls, "choices", {})
    if choices:
        print("choices (write them in the circuit file):")
        for name, choice in choices.items():
            default = f"default {choice.default}" if choice.default else "required"
            print(f"  {name:14s} {' | '.join(choice.options)}: {choice.description} ({default})")
    print("ports:")
    for name, port in cls.ports.items():
        if port.domain is SIGNAL:  # causal: its direction and the unit of its value
            unit = port.unit or "any unit"
            if port.direction == INPUT:
                opt = "" if not port.optional else f" (optional: {dict(port.defaults)['u']:g} " \
                                                   "when unconnected)"
                print(f"  {name:14s} signal in [{unit}] — {port.description}{opt}")
            else:
                print(f"  {name:14s} signal out [{unit}] — {port.description} (result column "
                      f"<name>.{name})")
            continue
        across = ", ".join(f"{q.name} [{q.unit}]" for q in port.domain.across)
        through = f"; {port.domain.through.name} [{port.domain.through.unit}]" \
            if port.domain.through else ""
        opt = " (optional)" if port.optional else ""
        print(f"  {name:14s} {port.domain.name}: {across}{through} — {port.description}{opt}")
    if issubclass(cls, Assembly):
        print("an assembly: its parts' results are columns <name>.<part>.<variable> "
              "(injnet draw --expand shows the parts)")
        return 0
    if not {**cls.states, **cls.variables, **cls.unknowns}:
        return 0  # a block whose only results are its ports' (a signal source, a gain)
    print("variables (result columns <name>.<variable>):")
    for name, var in {**cls.states, **cls.variables, **cls.unknowns}.items():
        label = name if var.indices is None else f"{name}[k]"
        span = "" if var.indices is None else f" (k = {var.indices})"
        span += f" (with {var.when})" if var.when else ""
        unit = f"unit of {var.like}" if var.like else "any unit" if var.unit == ANY else var.unit
        print(f"  {label:14s} [{unit}] {var.description}{span}")
    return 0


def _describe_circuit(name: str) -> bool:
    """Describe a circuit file as a subcircuit: its parameters, exposed ports, parts. Only a
    file named .yaml (or .yml) is read: any other file given by mistake (``describe
    /etc/passwd``) is no circuit, and its lines must not be echoed in an error."""
    path = find_circuit_file(name)
    if not path.is_file() or path.suffix.lower() not in (".yaml", ".yml"):
        return False
    circuit = parse_circuit(read_text(path), str(path), directory=path.parent, file=path)
    text = circuit.text or ""
    print(f"subcircuit {circuit.name} ({path})")
    print("parameters (set them on the instance: name: value):")
    for key, par in circuit.parameters.items():
        if "." not in key:
            unit = par.declaration.unit.replace(" ", "")
            print(f"  {key:14s} [{_shown_unit(unit)}] {par.declaration.description} "
                  f"(default {engineering(par.value, unit)})")
    exposed = _exposed_ports(text, circuit)
    print("ports (connect them as <instance>.<port>):")
    for port, (target, domain) in exposed.items():
        print(f"  {port:14s} {domain}: {target}")
    print(f"components: {len(circuit.components)}" + (
        "; subcircuits:\n" + "\n".join(hierarchy(circuit)) if circuit.subcircuits else ""))
    return True


def _exposed_ports(text: str, circuit: Circuit) -> dict[str, tuple[str, str]]:
    """The ports a circuit file exposes: name -> (component.port, domain)."""
    declared = (load_yaml(text, circuit.source or "") or {}).get("ports") or {}
    out = {}
    for port, target in declared.items():
        comp, _, name = str(target).rpartition(".")
        component = circuit.components.get(comp)
        domain = component.ports[name].domain.name if component and name in component.ports else "?"
        out[port] = (str(target), domain)
    return out


def _shown_unit(unit: str) -> str:
    """The unit users write for values of the SI ``unit``: MPa, mm, deg, rpm."""
    if unit == ANY:
        return "any unit"
    return {"rad": "deg", "rad/s": "rpm"}.get(unit, shown(unit).unit or unit)


def _print_parameters(parameters: dict) -> None:
    """Each parameter in the units users write: [MPa], default 5 bar, > 0 mm."""
    for name, par in parameters.items():
        def text(value: float, par=par) -> str:
            if par.unit == ANY:
                return f"{value:g}"
            if value == 0:
                return "0" if par.unit in ("", "1") else f"0 {_shown_unit(par.unit)}"
            return engineering(value, par.unit)

        if par.default is not None:
            default = f"default {text(par.default)}"
        else:
            default = "optional" if par.optional else "required"
        extra = [default]
        if par.choices is not None:
            extra.append(par.range_text())
        else:
            bounds = [f"{'>' if par.exclusive_min else '>='} {text(par.min)}"
                      if par.min is not None else "",
                      f"<= {text(par.max)}" if par.max is not None else ""]
            if any(bounds):
                extra.append(" and ".join(b for b in bounds if b))
        if par.table:
            extra.append("or a time table")
        if par.curve:
            extra.append(f"a curve against [{_shown_unit(par.curve)}]")
        if par.array:
            extra.append("a list" if par.array == 1 else "a list of rows")
        print(f"  {name:14s} [{_shown_unit(par.unit)}] {par.description} ({'; '.join(extra)})")
