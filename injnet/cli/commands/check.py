"""``injnet check FILE``: compile a circuit and report its equations and any problem."""

from __future__ import annotations

import argparse

from ..options import FILE_HELP, hierarchy, load


def add_parser(commands: argparse._SubParsersAction) -> None:
    chk = commands.add_parser("check", help="compile a circuit and report its equations",
                              description="Compile a circuit and report its DAE and any problem.")
    chk.add_argument("file", help=FILE_HELP)
    chk.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ...compiler.dae import structural_findings  # the compiler itself, only for this command

    circuit = load(args.file)
    found = structural_findings(circuit)
    if found.refusal is not None:
        raise found.refusal
    model = found.model
    print(f"{circuit.name}: {len(circuit.components)} components, {len(model.nodes)} nodes")
    if circuit.subcircuits:
        print("  subcircuits:")
        print("\n".join(hierarchy(circuit)))
    print(f"  differential variables: {len(model.x_names)}  ({', '.join(model.x_names)})")
    print(f"  algebraic variables:    {len(model.z_names)}  ({', '.join(model.z_names)})")
    print(f"  algebraic equations:    {model.alg.shape[0]}")
    print(f"  parameters:             {len(model.p_names)}")
    for note in found.reductions:
        print(f"  index reduction: {note}")
    for note in circuit.repeated_ports():
        print(f"  note: {note}")
    print("  problems found: none (index-1 DAE, every port connected)")
    margins = [f"  {circuit.where.get('components.' + name, name)}: {name} "
               f"({component.type_name}): {line}"
               for name, component in circuit.components.items() for line in component.warnings()]
    if margins:
        print(f"  margins to look at ({len(margins)}: possible, but check them):")
        print("\n".join(margins))
    return 0
