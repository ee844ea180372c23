"""The scene: what a schematic shows, placed, before any drawing library sees it.

One ``Symbol`` per component (or per collapsed subcircuit instance), with its label, body,
reserved box and port positions; one ``Wire`` per connection, as orthogonal segments with
junction dots. Tests read the scene to check the drawing (one symbol per component, every
connection drawn, nothing overlapping); the renderer only strokes it.

Subcircuits: a component of instance ``noz`` is named ``noz.sac`` in the flat circuit.
Unless ``expand`` is set, the components of each top-level instance are drawn as one labelled
block whose ports are those of its components that connect outside it ("sac.port").
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from ..core.circuit import Circuit
from ..core.report import ROLES
from .layout import NetSpec, NodeSpec, layout
from .symbols import INLINE_HALF, KINDS, key_parameters, symbol_kind

Point = tuple[float, float]
NAME_SIZE = 7.0  # pt, the component's name
TEXT_SIZE = 6.0  # pt, its parameters
LINE = 1.25  # line height / font size
_MM_PER_PT = 25.4 / 72


@dataclass
class Symbol:
    name: str
    type_name: str
    kind: str
    label: list[str]  # the name, then parameter lines
    center: Point  # of the body, mm, y down
    body: tuple[float, float]
    box: tuple[float, float, float, float]  # x0, y0, x1, y1: body and label
    ports: dict[str, Point]
    domains: dict[str, str]  # port -> domain
    members: tuple[str, ...]  # the components it stands for


@dataclass
class Wire:
    domain: str
    ports: tuple[str, ...]  # the joined ports, "component.port" as in the circuit
    ends: tuple[Point, ...]  # where they are drawn, in the same order
    segments: list[tuple[Point, Point]]
    junctions: list[Point]


@dataclass
class Scene:
    name: str
    symbols: dict[str, Symbol]
    wires: list[Wire]
    size: tuple[float, float]  # mm


@lru_cache(maxsize=4096)
def text_width(text: str, size: float, bold: bool = False) -> float:
    """Width [mm] of ``text`` set in the default sans font at ``size`` pt."""
    width, _, _ = _measure().get_text_width_height_descent(text, _font(size, bold), ismath=False)
    return width * _MM_PER_PT


@lru_cache(maxsize=1)
def _measure():
    from matplotlib.textpath import TextToPath

    return TextToPath()


@lru_cache(maxsize=8)
def _font(size: float, bold: bool):
    from matplotlib.font_manager import FontProperties

    return FontProperties(size=size, weight="bold" if bold else "normal")


def groups(circuit: Circuit, expand: bool) -> dict[str, str]:
    """component -> the block it is drawn in (itself unless it is part of a collapsed
    subcircuit instance: the first part of a dotted name)."""
    return {name: name if expand or "." not in name else name.split(".", 1)[0]
            for name in circuit.components}


def build_scene(circuit: Circuit, expand: bool = False) -> Scene:
    """Lay out ``circuit`` as a schematic (components of subcircuits collapsed into one block
    per instance unless ``expand``)."""
    owner = groups(circuit, expand)
    gauges = {name for role, quantity in ROLES.items() if quantity == "p"
              for names in [circuit.report.get("injector", {}).get(role, [])]
              for name in (names if isinstance(names, list) else [names])}

    # the nets, with the ports of collapsed parts renamed to the block's ("sac.port")
    nets: list[NetSpec] = []
    joined: list[tuple[tuple[str, ...], tuple[tuple[str, str], ...]]] = []
    domains: dict[str, dict[str, str]] = {}
    for connection in circuit.connections:
        members = []
        for text in connection:
            comp, _, port = text.rpartition(".")
            block = owner[comp]
            block_port = port if block == comp else f"{comp[len(block) + 1:]}.{port}"
            members.append((block, block_port))
            domain = type(circuit.components[comp]).ports[port].domain.name
            domains.setdefault(block, {})[block_port] = domain
        if len({b for b, _ in members}) == 1 and members[0][0] not in circuit.components:
            continue  # a net inside one collapsed block
        nets.append(NetSpec(domains[members[0][0]][members[0][1]], tuple(members)))
        joined.append((tuple(connection), tuple(members)))

    specs: dict[str, NodeSpec] = {}
    labels: dict[str, list[str]] = {}
    kinds: dict[str, str] = {}
    types: dict[str, str] = {}
    for block in dict.fromkeys(owner.values()):
        if block in circuit.components:
            comp = circuit.components[block]
            kind = symbol_kind(comp)
            if kind == "chamber" and block in gauges:
                kind = "chamber_gauge"
            lines = [block, *key_parameters(comp)]
            ports = tuple(p for p in type(comp).ports if p in domains.get(block, {}))
            flow = {p: _flow_sense(comp.type_name, p) for p in ports
                    if domains[block][p] == "hydraulic"}
            supply, type_name = comp.type_name in ("pressure_source", "flow_source"), comp.type_name
        else:
            parts = [n for n, b in owner.items() if b == block]
            kind, type_name = "block", "subcircuit"
            lines = [block, f"subcircuit, {len(parts)} parts"]
            ports = tuple(domains.get(block, {}))
            flow = {p: _flow_sense(circuit.components[f"{block}.{p.rpartition('.')[0]}"].type_name,
                                   p.rpartition(".")[2])
                    for p in ports if domains[block][p] == "hydraulic"}
            supply = False
        base = KINDS[kind]
        width = base.width
        if kind == "block":  # room for its port names on both sides
            width = max(width, 2 * max((text_width(p, TEXT_SIZE) for p in ports), default=0) + 5)
        label_w = max([text_width(lines[0], NAME_SIZE, bold=True),
                       *(text_width(t, TEXT_SIZE) for t in lines[1:])])
        label_h = (NAME_SIZE + TEXT_SIZE * (len(lines) - 1)) * LINE * _MM_PER_PT + 1.0
        specs[block] = NodeSpec(width, base.height, (label_w, label_h), ports, flow, supply,
                                type_name == "tank", INLINE_HALF if base.inline else 0.0)
        labels[block], kinds[block], types[block] = lines, kind, type_name

    pins = {name: xy for name, xy in circuit.layout.items() if name in specs}
    placed = layout(specs, nets, pins)
    symbols = {}
    for block in specs:
        p = placed.nodes[block]
        symbols[block] = Symbol(block, types[block], kinds[block], labels[block], p.center, p.body,
                                p.box, p.ports, domains.get(block, {}),
                                tuple(n for n, b in owner.items() if b == block))
    wires = []
    for route in placed.routes:
        connection, members = joined[route.net]
        ends = tuple(placed.nodes[b].ports[p] for b, p in members)
        wires.append(Wire(nets[route.net].domain, connection, ends, route.segments, route.junctions))
    return Scene(circuit.name, symbols, wires, placed.size)


def _flow_sense(type_name: str, port: str) -> int:
    """+1 where flow leaves a part (its outlet b, a supply), -1 where it enters."""
    if type_name in ("pressure_source", "flow_source"):
        return 1
    return 1 if port == "b" else -1
