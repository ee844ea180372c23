"""Connection sets: the graph of ports joined by connections, one node per connected set."""

from __future__ import annotations

import networkx as nx

from ..core.circuit import Circuit
from ..core.errors import CircuitError, suggest
from ..core.ports import INPUT, OUTPUT, SIGNAL, Port
from ..core.units import same_dimension
from .model import Node, PortRef


def _resolve(circuit: Circuit, text: str, where: str | None) -> tuple[PortRef, Port]:
    comp_name, _, port_name = text.rpartition(".")  # component names may be dotted paths
    if comp_name not in circuit.components:
        raise CircuitError(f"connection names unknown component '{comp_name}' in '{text}'"
                           f"{suggest(comp_name, circuit.components)}", where)
    comp = circuit.components[comp_name]
    if port_name not in comp.ports:
        raise CircuitError(
            f"component '{comp_name}' ({comp.type_name}) has no port '{port_name}'"
            f"{suggest(port_name, comp.ports)}; ports: {', '.join(comp.ports)}", where)
    return (comp_name, port_name), comp.ports[port_name]


def port_sets(circuit: Circuit) -> tuple[list[list[PortRef]], dict[PortRef, Port]]:
    """Every port of the circuit in its connection set (connection lists that share a port are
    one set; a port left unconnected is a set of its own), sets and ports in declared order;
    and the declared ports. Raises CircuitError for unknown ports and mixed domains."""
    graph = nx.Graph()
    declared: dict[PortRef, Port] = {}
    for comp_name, comp in circuit.components.items():
        for port_name, port in comp.ports.items():
            graph.add_node((comp_name, port_name))
            declared[(comp_name, port_name)] = port
    for k, connection in enumerate(circuit.connections):
        where = circuit.where.get(f"connections.{k}")
        refs = [_resolve(circuit, text, where)[0] for text in connection]
        domains = {declared[r].domain.name for r in refs}
        if len(domains) > 1:
            kinds = ", ".join(f"{'.'.join(r)} ({declared[r].domain.name})" for r in refs)
            raise CircuitError(f"connection joins ports of different domains: {kinds}", where)
        graph.add_edges_from(zip(refs, refs[1:]))
    order = {ref: i for i, ref in enumerate(declared)}
    sets = [sorted(members, key=order.__getitem__) for members in nx.connected_components(graph)]
    return sorted(sets, key=lambda ports: order[ports[0]]), declared


def connection_sets(circuit: Circuit) -> tuple[list[Node], list[tuple[PortRef, Port]]]:
    """The nodes of the circuit, and the optional ports left unconnected.

    Raises CircuitError for unknown ports, mixed domains on a node and unconnected ports.
    """
    sets, declared = port_sets(circuit)
    nodes: list[Node] = []
    unconnected: list[PortRef] = []
    optional_free: list[tuple[PortRef, Port]] = []
    for ports in sets:
        if len(ports) == 1:
            ref = ports[0]
            if declared[ref].optional:
                optional_free.append((ref, declared[ref]))
            else:
                unconnected.append(ref)
            continue
        nodes.append(Node(len(nodes), declared[ports[0]].domain, ports))
        if nodes[-1].domain is SIGNAL:
            _check_signal(circuit, nodes[-1], declared)
    if unconnected:
        listed = ", ".join(".".join(r) for r in unconnected)
        first = circuit.where.get(f"components.{unconnected[0][0]}")
        raise CircuitError(f"unconnected port{'s' if len(unconnected) > 1 else ''}: {listed} "
                           "(connect each port, or remove the component)", first)
    return nodes, optional_free


def _check_signal(circuit: Circuit, node: Node, declared: dict[PortRef, Port]) -> None:
    """A signal node joins one output to inputs of one dimension (``injnet.core.ports``)."""
    members = set(node.ports)
    where = next((circuit.where.get(f"connections.{k}") for k, connection in
                  enumerate(circuit.connections)
                  if members & {tuple(text.rsplit(".", 1)) for text in connection}), None)
    outputs = [r for r in node.ports if declared[r].direction == OUTPUT]
    inputs = [".".join(r) for r in node.ports if declared[r].direction == INPUT]
    if not outputs:
        raise CircuitError(f"signal input{'s' if len(inputs) > 1 else ''} {', '.join(inputs)} "
                           "joined to no output: a signal node takes its value from one output "
                           "(a sensor, a source block, a controller)", where)
    if len(outputs) > 1:
        raise CircuitError("a signal node joins the outputs "
                           f"{', '.join('.'.join(r) for r in outputs)}: one output defines a "
                           "signal (join each to inputs of its own)", where)
    typed = [(r, declared[r].unit) for r in [*outputs, *(r for r in node.ports if r not in outputs)]
             if declared[r].unit is not None]
    for ref, unit in typed[1:]:
        first, first_unit = typed[0]
        if not same_dimension(first_unit, unit):  # type: ignore[arg-type]
            raise CircuitError(f"a signal node joins {'.'.join(first)} (in {first_unit}) and "
                               f"{'.'.join(ref)} (in {unit}): join signals of one quantity (a "
                               "gain or a map converts between them)", where)


def signal_units(circuit: Circuit, nodes: list[Node],
                 free: list[tuple[PortRef, Port]]) -> dict[PortRef, str]:
    """The SI unit each signal port carries, where one is known: declared by a port on its
    node (a sensor's output in Pa), or implied through the blocks (``Component.signal_units``:
    a lag passes its input's unit, a constant of "140 MPa" gives Pa). Found by passes over
    the blocks until nothing changes; a block that implies a second dimension for a node is
    refused, naming both. An output left unconnected (in ``free``) is a signal of its own."""
    signal_nodes = [n for n in nodes if n.domain is SIGNAL]
    signal_nodes += [Node(len(nodes) + k, SIGNAL, [ref]) for k, (ref, port) in enumerate(
        (r, p) for r, p in free if p.direction == OUTPUT)]
    node_of = {ref: node for node in signal_nodes for ref in node.ports}
    unit: dict[int, tuple[str, str]] = {}  # node index -> (unit, the port it came from)
    for ref, node in node_of.items():
        declared = circuit.components[ref[0]].ports[ref[1]].unit
        if declared is not None and node.index not in unit:
            unit[node.index] = (declared, ".".join(ref))
    blocks = [(name, comp) for name, comp in circuit.components.items()
              if any(p.domain is SIGNAL for p in comp.ports.values())]
    for _ in range(len(blocks) + 1):
        changed = False
        for name, comp in blocks:
            known = {port: unit[node_of[(name, port)].index][0] for port in comp.ports
                     if (name, port) in node_of and node_of[(name, port)].index in unit}
            try:
                implied = comp.signal_units(known)
            except CircuitError as err:
                raise CircuitError(err.message, circuit.where.get(f"components.{name}")) from None
            for port, found in implied.items():
                node = node_of.get((name, port))
                if node is None:
                    continue
                if node.index not in unit:
                    unit[node.index] = (found, f"{name}.{port}")
                    changed = True
                elif not same_dimension(unit[node.index][0], found):
                    first, origin = unit[node.index]
                    raise CircuitError(
                        f"{name}.{port} carries {found} ({comp.type_name} {name}) but its signal "
                        f"is in {first} (from {origin}): join signals of one quantity (a gain "
                        "or a map converts between them)", circuit.where.get(f"components.{name}"))
        if not changed:
            break
    return {ref: unit[node.index][0] for ref, node in node_of.items() if node.index in unit}
