"""Layered (Sugiyama) layout of a component network, with orthogonal wires.

The network is a graph of component boxes and nets (a net of three or more ports is a node of
its own; a net of two ports is an edge). The steps are the classic ones:

1. layers: hydraulic flow runs left to right, supply to return (a longest path over the
   directed flow graph, a -> b, with two-port parts turned round where that is how fluid
   reaches them); mechanical, electrical and magnetic parts join the layer next to what
   they hang on (breadth first), so a needle sits beside its seat;
2. edges spanning several layers get dummy points, so no wire crosses a box;
3. order within each layer: barycentre sweeps, keeping the order with the fewest crossings;
4. ports on the side of their neighbour, in the neighbour's order;
5. heights: each node is pulled to the median of its neighbours' ports, then the layer is
   packed without overlap (a weighted isotonic regression with gaps);
6. wires: between two layers each net gets a vertical track (``routing``).

A pin ``(column, row)`` fixes a node's layer and its height (row * ROW_PITCH below row 0;
unpinned nodes may sit above row 0).
Lengths in millimetres, y pointing down.
"""

from __future__ import annotations

import itertools
from collections import Counter, defaultdict, deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from ..core.errors import CircuitError
from .routing import TRACK_PITCH, assign_tracks, channel_width, junctions

Point = tuple[float, float]
Key = tuple[str, object]  # ("c", component), ("n", net index), ("d", dummy index)

PORT_PITCH = 3.5  # vertical distance of two ports on one side of a body
GAP = 5.0  # between two boxes of one column
POINT_GAP = 2.5  # next to a wire point
ROW_PITCH = 20.0
MARGIN = 6.0
POINT_WEIGHT = 0.3  # a wire point yields to a symbol when both want one height
INLINE_PENALTY = 2.0  # layers of extra wire worth a spring drawn between its two nodes
SNAP = 10.0  # the longest move that straightens a wire


@dataclass(frozen=True)
class NodeSpec:
    """A box to place: body size, the label below it, its ports (declared order) and, for
    hydraulic ports, the flow sense: +1 flow leaves here (an outlet, a supply), -1 enters."""

    width: float
    height: float
    label: tuple[float, float]
    ports: tuple[str, ...]
    flow: Mapping[str, int] = field(default_factory=dict)
    supply: bool = False  # a pressure or flow source: where the flow starts
    drain: bool = False  # a tank: where it ends
    inline: float = 0.0  # a two-terminal part: half its length when drawn upright
    group: str = ""  # the subcircuit instance it belongs to: kept together in its column


@dataclass(frozen=True)
class NetSpec:
    domain: str
    members: tuple[tuple[str, str], ...]


@dataclass
class Placed:
    center: Point  # of the body
    body: tuple[float, float]
    box: tuple[float, float, float, float]  # x0, y0, x1, y1 with the label
    ports: dict[str, Point]
    column: int


@dataclass
class Route:
    net: int
    segments: list[tuple[Point, Point]]
    junctions: list[Point]


@dataclass
class Layout:
    nodes: dict[str, Placed]
    routes: list[Route]
    size: tuple[float, float]


@dataclass(frozen=True)
class _Link:
    """One wire piece between adjacent layers: left end u, right end v."""

    u: Key
    v: Key
    net: int
    port_u: str | None
    port_v: str | None


def layout(nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec],
           pins: Mapping[str, tuple[float, float]] | None = None) -> Layout:
    pins = dict(pins or {})
    graph = _graph(nodes, nets)
    layer = _layers(graph, nodes, nets, pins)
    links, levels = _split(graph, layer)
    order = _order(levels, links, pins, _groups(nodes, nets))
    port_y, sides = _ports(nodes, links, order)
    heights = {("c", n): max(spec.height, 2 * max((abs(y) for y in port_y[n].values()), default=0)
                             + 4.0) for n, spec in nodes.items()}
    y = _vertical(order, links, nodes, heights, port_y, pins)
    return _place(order, links, nodes, heights, port_y, sides, y)


def _graph(nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec]) -> nx.MultiGraph:
    graph = nx.MultiGraph()
    graph.add_nodes_from(("c", n) for n in nodes)
    for i, net in enumerate(nets):
        owners = [c for c, _ in net.members]
        if len(net.members) == 2 and owners[0] != owners[1]:
            (c1, p1), (c2, p2) = net.members
            graph.add_edge(("c", c1), ("c", c2), net=i, ports={("c", c1): p1, ("c", c2): p2})
        else:
            graph.add_node(("n", i))
            for c, p in net.members:
                graph.add_edge(("c", c), ("n", i), net=i, ports={("c", c): p})
    return graph


def _flow_edges(graph: nx.MultiGraph, nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec],
                flipped: set[str]) -> nx.DiGraph:
    """The directed hydraulic graph: supply -> ... -> return, a -> b through each part."""

    def sense(key: Key, port: str) -> int:
        s = nodes[key[1]].flow[port]
        return -s if key[1] in flipped else s

    flow = nx.DiGraph()
    for u, v, data in graph.edges(data=True):
        if nets[data["net"]].domain != "hydraulic":
            continue
        if "n" in (u[0], v[0]):
            (c, port), = data["ports"].items()
            net = v if c == u else u
            if not sense(c, port):  # a block's storage face: no flow passes it
                continue
            flow.add_edge(*((c, net) if sense(c, port) > 0 else (net, c)))
            continue
        su, sv = sense(u, data["ports"][u]), sense(v, data["ports"][v])
        if not (su and sv):
            continue
        if su == sv:  # both enter (a chamber on an inlet) or both leave: the one-port first
            su = 1 if len(nodes[u[1]].flow) == 1 else -sv
        flow.add_edge(*((u, v) if su > 0 else (v, u)))
    return flow


def _oriented_flow(graph: nx.MultiGraph, nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec]
                   ) -> tuple[nx.DiGraph, list[Key]]:
    """The flow graph with two-port parts turned round where a -> b cannot be the way fluid
    goes: where the supply would not reach them, and where a node would have no way out but
    into a chamber while the part on its far side is nearer a return (a valve drawn b -> a)."""
    flipped: set[str] = set()
    two_way = {n for n, s in nodes.items() if sorted(filter(None, s.flow.values())) == [-1, 1]}
    while True:
        flow = _flow_edges(graph, nodes, nets, flipped)
        supplies = [("c", n) for n, s in nodes.items() if s.supply and ("c", n) in flow]
        seeds = supplies or [k for k in flow if flow.in_degree(k) == 0]
        reached = set(seeds).union(*(nx.descendants(flow, s) for s in seeds))
        turn = [n for n in sorted(two_way - flipped) if ("c", n) in flow
                and ("c", n) not in reached
                and any(s in reached for s in flow.successors(("c", n)))]
        if not turn:
            break
        flipped.add(turn[0])
    drains = [("c", n) for n, s in nodes.items() if s.drain and ("c", n) in flow]
    if not drains:
        return flow, supplies
    to_drain = nx.multi_source_dijkstra_path_length(flow.to_undirected(), drains)

    def outlet(key: Key) -> bool:
        return key[0] == "n" or key[1] in two_way or nodes[key[1]].drain

    for _ in range(len(two_way)):
        turn = None
        for end in sorted(flow, key=str):
            if (end[0] == "c" and (end[1] not in two_way)) or any(map(outlet, flow.successors(end))):
                continue
            inlets = [end] if end[0] == "c" else [c for c in flow.predecessors(end) if c[1] in two_way]
            far = [(min(to_drain.get(p, np.inf) for p in flow.predecessors(c)), str(c), c)
                   for c in inlets if list(flow.predecessors(c))]
            if far and min(far)[0] < to_drain.get(end, np.inf):
                turn = min(far)[2][1]
                break
        if turn is None:
            break
        flipped ^= {turn}
        flow = _flow_edges(graph, nodes, nets, flipped)
    return flow, supplies


def _layers(graph: nx.MultiGraph, nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec],
            pins: Mapping[str, tuple[float, float]]) -> dict[Key, int]:
    flow, supplies = _oriented_flow(graph, nodes, nets)
    while not nx.is_directed_acyclic_graph(flow):  # a loop in the flow: cut it where it closes
        flow.remove_edge(*nx.find_cycle(flow)[-1][:2])
    layer: dict[Key, int] = {}
    for key in nx.topological_sort(flow):
        layer[key] = max((layer[p] + 1 for p in flow.predecessors(key)), default=0)
    for key in flow:  # a start that is not a supply sits just before what it feeds
        if flow.in_degree(key) == 0 and key not in supplies and flow.out_degree(key):
            layer[key] = min(layer[s] for s in flow.successors(key)) - 1

    # the rest, breadth first from what is placed (or from a source of each separate part)
    for part in nx.connected_components(graph):
        if not any(k in layer for k in part):
            start = min(part, key=lambda k: (k[0] != "c" or not nodes[k[1]].supply, str(k)))
            layer[start] = 0
    queue = deque(sorted((k for k in layer), key=lambda k: layer[k]))
    while queue:
        key = queue.popleft()
        for other in graph.neighbors(key):
            if other in layer:
                continue
            taken = {layer[n] for n in graph.neighbors(other) if n in layer}
            steps = itertools.chain.from_iterable((d, -d) for d in itertools.count(1))
            layer[other] = next(layer[key] + d for d in steps if layer[key] + d not in taken)
            queue.append(other)
    _pull_together(graph, layer, free=set(graph) - set(flow) - {("c", n) for n in pins})
    low = min(layer.values())
    layer = {k: v - low for k, v in layer.items()}
    for name, (column, _row) in pins.items():
        layer[("c", name)] = int(round(column))
    _separate(graph, layer, {("c", n) for n in pins})
    return layer


def _pull_together(graph: nx.MultiGraph, layer: dict[Key, int], free: set[Key]) -> None:
    """Move each free node to the layer nearest its neighbours (least total edge span, never
    sharing a neighbour's layer): a mass beside what it moves, its springs beside it. A part
    between two nodes (a spring, a stop) is kept between them rather than with both on one
    side, where its symbol could not run from one to the other."""
    inline = {k for k in free if k[0] == "c" and len(set(graph.neighbors(k))) == 2}

    def one_sided(key: Key) -> bool:
        sides = {layer[n] > layer[key] for n in graph.neighbors(key)}
        return key in inline and len(sides) == 1

    def cost(key: Key, c: int) -> float:
        here, layer[key] = layer[key], c
        span = sum(abs(c - layer[n]) for n in graph.neighbors(key))
        penalty = sum(one_sided(m) for m in (key, *graph.neighbors(key)))
        layer[key] = here
        return span + INLINE_PENALTY * penalty

    # between equal spans, a part hanging on one node (a ground, a mass) takes the layer with
    # fewer parts: beside a crowded column of drivers a ground finds no room by its wires
    crowd = Counter(v for k, v in layer.items() if k[0] == "c")
    for _ in range(12):
        moved = False
        for key in sorted(free, key=str):
            near = [layer[n] for n in graph.neighbors(key)]
            if not near:
                continue
            options = [c for c in range(min(near) - 2, max(near) + 3) if c not in near]
            leaf = key[0] == "c" and len(near) == 1

            def rank(c: int, key: Key = key, leaf: bool = leaf) -> tuple:
                room = crowd[c] - (c == layer[key]) if leaf else 0
                return cost(key, c), room, abs(c - layer[key])

            best = min(options, key=rank)
            if best != layer[key]:
                if key[0] == "c":
                    crowd[layer[key]] -= 1
                    crowd[best] += 1
                layer[key], moved = best, True
        if not moved:
            break


def _separate(graph: nx.MultiGraph, layer: dict[Key, int], pinned: set[Key]) -> None:
    """Neighbours never share a layer (a wire between them would have no channel)."""
    for _ in range(4 * len(layer) + 4):
        clash = next(((u, v) for u, v in graph.edges() if layer[u] == layer[v]), None)
        if clash is None:
            break
        u, v = clash
        if u in pinned and v in pinned:
            raise CircuitError(f"layout: '{u[1]}' and '{v[1]}' are connected and pinned to "
                               "the same column; give them different columns")
        layer[v if v not in pinned else u] += 1
    low = min(layer.values())
    if low < 0:
        for k in layer:
            layer[k] -= low


def _split(graph: nx.MultiGraph, layer: dict[Key, int]) -> tuple[list[_Link], list[list[Key]]]:
    """Long edges as chains of dummy points; the branches of one net share theirs, so a net
    runs as one bus line that its members leave where they sit."""
    links: dict[_Link, None] = {}
    extra: dict[Key, int] = {}
    for index, (a, b, data) in enumerate(graph.edges(data=True)):
        u, v = (a, b) if layer[a] < layer[b] else (b, a)
        pu, pv = data["ports"].get(u), data["ports"].get(v)
        owner = ("net", data["net"]) if "n" in (u[0], v[0]) else ("edge", index)
        chain = [u]
        for step in range(layer[u] + 1, layer[v]):
            dummy = ("d", (owner, step))
            extra[dummy] = step
            chain.append(dummy)
        chain.append(v)
        for k, (left, right) in enumerate(itertools.pairwise(chain)):
            links[_Link(left, right, data["net"], pu if k == 0 else None,
                        pv if k == len(chain) - 2 else None)] = None
    layer.update(extra)
    levels: list[list[Key]] = [[] for _ in range(max(layer.values()) + 1)]
    # initial order: depth first from the left, so what hangs together starts together
    dfs_rank = {k: i for i, k in enumerate(nx.dfs_preorder_nodes(graph))}
    for key, lev in sorted(layer.items(), key=lambda kv: dfs_rank.get(kv[0], len(dfs_rank))):
        levels[lev].append(key)
    return list(links), levels


def _crossings(order: list[list[Key]], by_left: dict[int, list[_Link]]) -> int:
    pos = {k: i for lev in order for i, k in enumerate(lev)}
    total = 0
    for links in by_left.values():
        ends = sorted((pos[ln.u], pos[ln.v]) for ln in links)
        right = [v for _, v in ends]
        total += sum(1 for i, j in itertools.combinations(range(len(right)), 2)
                     if right[i] > right[j] and ends[i][0] != ends[j][0])
    return total


def _groups(nodes: Mapping[str, NodeSpec], nets: Sequence[NetSpec]) -> dict[Key, str]:
    """The instance of each part, and of each junction whose members are all in one; none
    unless there are two instances to keep apart."""
    out: dict[Key, str] = {("c", n): s.group for n, s in nodes.items() if s.group}
    if len(set(out.values())) < 2:
        return {}
    for i, net in enumerate(nets):
        found = {nodes[c].group for c, _ in net.members}
        if len(found) == 1 and "" not in found:
            out[("n", i)] = found.pop()
    return out


def _together(lev: list[Key], groups: Mapping[Key, str]) -> list[Key]:
    """The layer with the members of each instance next to each other, where their mean
    place is, in their order (what belongs to no instance stays where it is)."""
    if not groups:
        return lev
    places: dict[object, list[int]] = defaultdict(list)
    for j, key in enumerate(lev):
        places[groups.get(key, key)].append(j)
    rank = {g: sum(js) / len(js) for g, js in places.items()}
    return sorted(lev, key=lambda k: (rank[groups.get(k, k)], lev.index(k)))


def _order(levels: list[list[Key]], links: list[_Link],
           pins: Mapping[str, tuple[float, float]], groups: Mapping[Key, str]) -> list[list[Key]]:
    left_of: dict[Key, list[Key]] = defaultdict(list)
    right_of: dict[Key, list[Key]] = defaultdict(list)
    by_left: dict[int, list[_Link]] = defaultdict(list)
    layer = {k: i for i, lev in enumerate(levels) for k in lev}
    for ln in links:
        left_of[ln.v].append(ln.u)
        right_of[ln.u].append(ln.v)
        by_left[layer[ln.u]].append(ln)
    order = [list(lev) for lev in levels]
    best, best_cost = [list(lev) for lev in order], _crossings(order, by_left)
    for sweep in range(16):
        down = sweep % 2 == 0
        indices = range(1, len(order)) if down else range(len(order) - 2, -1, -1)
        for i in indices:
            ref = {k: j for j, k in enumerate(order[i - 1 if down else i + 1])}
            lev = order[i]
            neighbours = left_of if down else right_of

            def barycentre(key: Key, place: int, ref=ref, neighbours=neighbours) -> float:
                if key[0] == "c" and key[1] in pins:
                    return pins[key[1]][1] - 0.5  # a pinned row ranks as that index, first
                near = [ref[n] for n in neighbours[key] if n in ref]
                return sum(near) / len(near) if near else place

            order[i] = _together([k for _, _, k in sorted((barycentre(k, j), j, k)
                                                          for j, k in enumerate(lev))], groups)
        _transpose(order, left_of, right_of, pins, groups)
        cost = _crossings(order, by_left)
        if cost < best_cost:
            best, best_cost = [list(lev) for lev in order], cost
    for lev in best:  # a pinned node goes to its row's place in its column
        for key in sorted((k for k in lev if k[0] == "c" and k[1] in pins),
                          key=lambda k: pins[k[1]][1]):
            lev.remove(key)
            lev.insert(min(int(pins[key[1]][1]), len(lev)), key)
    return best


def _transpose(order: list[list[Key]], left_of: dict[Key, list[Key]],
               right_of: dict[Key, list[Key]], pins: Mapping, groups: Mapping[Key, str]) -> None:
    """Swap neighbours in a layer while that removes crossings (the "transpose" step)."""
    pos = {k: j for lev in order for j, k in enumerate(lev)}

    def crossing(a: Key, b: Key) -> int:  # with a above b
        return sum(1 for near in (left_of, right_of) for na in near[a] for nb in near[b]
                   if pos[na] > pos[nb])

    for _ in range(4):
        improved = False
        for lev in order:
            for j in range(len(lev) - 1):
                a, b = lev[j], lev[j + 1]
                if (a[0] == "c" and a[1] in pins) or (b[0] == "c" and b[1] in pins):
                    continue
                if groups.get(a) != groups.get(b) and a in groups and b in groups:
                    continue  # two instances: they stay apart
                if crossing(b, a) < crossing(a, b):
                    lev[j], lev[j + 1] = b, a
                    pos[a], pos[b] = j + 1, j
                    improved = True
        if not improved:
            break


def _ports(nodes: Mapping[str, NodeSpec], links: list[_Link], order: list[list[Key]]
           ) -> tuple[dict[str, dict[str, float]], dict[str, dict[str, str]]]:
    """Each connected port's side ("left", "right": where its wire goes) and its vertical
    offset from the body centre, in the order of what it leads to."""
    pos = {k: i for lev in order for i, k in enumerate(lev)}
    entries: dict[str, dict[str, list[tuple[int, int, str]]]] = {
        n: {"left": [], "right": []} for n in nodes}
    for ln in links:
        for key, port, side, other in ((ln.u, ln.port_u, "right", ln.v),
                                       (ln.v, ln.port_v, "left", ln.u)):
            if port is not None:
                entries[key[1]][side].append((pos[other], nodes[key[1]].ports.index(port), port))
    offsets: dict[str, dict[str, float]] = {n: {} for n in nodes}
    sides: dict[str, dict[str, str]] = {n: {} for n in nodes}
    for name, both in entries.items():
        for side, found in both.items():
            found.sort()
            # a hydraulic port runs through the middle of its symbol; the others stack by it
            middle = next((k for k, (_, _, port) in enumerate(found) if port in nodes[name].flow),
                          (len(found) - 1) / 2)
            upright = nodes[name].inline and len(found) == 2 and len(nodes[name].ports) == 2
            for k, (_, _, port) in enumerate(found):
                offsets[name][port] = (2 * k - 1) * nodes[name].inline if upright \
                    else (k - middle) * PORT_PITCH
                sides[name][port] = side
    return offsets, sides


def _extent(key: Key, nodes: Mapping[str, NodeSpec], heights: dict[Key, float]) -> tuple[float, float]:
    """(above, below) the reference line of a node: its body centre, or its wire."""
    if key[0] != "c":
        return 0.0, 0.0
    h = heights[key]
    return h / 2, h / 2 + nodes[key[1]].label[1]


def _isotonic(desired: np.ndarray, weights: np.ndarray, gaps: np.ndarray) -> np.ndarray:
    """Positions closest to ``desired`` (weighted least squares) with y[k+1] - y[k] >= gaps[k]:
    pool adjacent violators on the gap-free coordinates."""
    offset = np.concatenate(([0.0], np.cumsum(gaps)))
    target = desired - offset
    blocks: list[list[float]] = []  # [value, weight, count]
    for t, w in zip(target, weights):
        blocks.append([t, w, 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            v2, w2, n2 = blocks.pop()
            v1, w1, n1 = blocks.pop()
            blocks.append([(v1 * w1 + v2 * w2) / (w1 + w2), w1 + w2, n1 + n2])
    z = np.concatenate([np.full(int(n), v) for v, _, n in blocks])
    return z + offset


def _vertical(order: list[list[Key]], links: list[_Link], nodes: Mapping[str, NodeSpec],
              heights: dict[Key, float], port_y: dict[str, dict], pins: Mapping) -> dict[Key, float]:
    def offset(key: Key, port: str | None) -> float:
        return port_y[key[1]][port] if port is not None else 0.0

    ends: dict[Key, list[tuple[Key, float, float, bool]]] = defaultdict(list)
    for ln in links:  # (other node, own port offset, other port offset, other is on the left)
        ends[ln.u].append((ln.v, offset(ln.u, ln.port_u), offset(ln.v, ln.port_v), False))
        ends[ln.v].append((ln.u, offset(ln.v, ln.port_v), offset(ln.u, ln.port_u), True))
    gaps = []
    for lev in order:
        g = []
        for a, b in itertools.pairwise(lev):
            space = GAP if a[0] == "c" and b[0] == "c" else POINT_GAP
            g.append(_extent(a, nodes, heights)[1] + _extent(b, nodes, heights)[0] + space)
        gaps.append(np.array(g))
    y: dict[Key, float] = {}
    for lev, g in zip(order, gaps):
        for key, pos in zip(lev, np.concatenate(([0.0], np.cumsum(g)))):
            y[key] = float(pos)
    pinned = {("c", n): r * ROW_PITCH for n, (_, r) in pins.items()}
    passes = ["left", "right"] * 5 + ["both", "both"]
    for sweep in passes:
        indices = range(len(order)) if sweep != "right" else range(len(order) - 1, -1, -1)
        for i in indices:
            lev = order[i]
            desired, weights = [], []
            for key in lev:
                near = [y[o] + oo - own for o, own, oo, on_left in ends[key]
                        if sweep == "both" or on_left == (sweep == "left")]
                if key in pinned:
                    desired.append(pinned[key])
                    weights.append(1e6)
                else:
                    desired.append(float(np.median(near)) if near else y[key])
                    weights.append((1.0 if key[0] == "c" else POINT_WEIGHT) if near else 0.1)
            new = _isotonic(np.array(desired), np.array(weights), gaps[i])
            for key, value in zip(lev, new):
                y[key] = float(value)
    _straighten(order, links, gaps, y, offset)
    _snap(order, ends, gaps, y)
    _shift_runs(order, ends, gaps, y)
    return y


def _shift_runs(order: list[list[Key]], ends: dict, gaps: list[np.ndarray],
                y: dict[Key, float]) -> None:
    """Shift a straight run (nodes joined by level wires) as one piece where that straightens
    one more wire at its ends and its columns leave room."""
    where = {k: (i, j) for i, lev in enumerate(order) for j, k in enumerate(lev)}

    def level(key: Key, o: Key, own: float, oo: float, at: dict[Key, float]) -> bool:
        return abs(at[key] + own - at[o] - oo) < 1e-6

    for _ in range(2):
        for start in where:
            run, todo = {start}, [start]
            while todo and len(run) <= 16:
                key = todo.pop()
                for o, own, oo, _ in ends[key]:
                    if o not in run and level(key, o, own, oo, y):
                        run.add(o)
                        todo.append(o)
            border = [(k, o, own, oo) for k in run for o, own, oo, _ in ends[k] if o not in run]
            before = sum(level(k, o, own, oo, y) for k, o, own, oo in border)
            for k, o, own, oo in border:
                delta = y[o] + oo - own - y[k]
                if delta == 0 or abs(delta) > SNAP:
                    continue
                moved = {m: y[m] + delta for m in run}
                trial = {**y, **moved}
                if sum(level(a, b, p, q, trial) for a, b, p, q in border) <= before:
                    continue
                if all(_room(order, gaps, trial, where[m], moved[m]) for m in run):
                    y.update(moved)
                    break


def _snap(order: list[list[Key]], ends: dict, gaps: list[np.ndarray], y: dict[Key, float]) -> None:
    """Move a node by a few millimetres where that puts one more of its wires in line (no
    small jogs), pushing its column neighbours along if none of them loses a straight wire."""
    where = {k: (i, j) for i, lev in enumerate(order) for j, k in enumerate(lev)}

    def aligned(key: Key, at: float) -> int:
        return sum(1 for o, own, oo, _ in ends[key] if abs(at + own - y[o] - oo) < 1e-6)

    def pushed(key: Key, target: float) -> dict[Key, float] | None:
        """The new heights of ``key`` and the neighbours it pushes, or None if that costs."""
        i, j = where[key]
        lev, moves = order[i], {key: target}
        step = 1 if target > y[key] else -1
        k, last = j, target
        while 0 <= k + step < len(lev):
            other = lev[k + step]
            gap = gaps[i][k] if step > 0 else gaps[i][k - 1]
            wanted = last + gap if step > 0 else last - gap
            if (step > 0 and y[other] >= wanted - 1e-9) or (step < 0 and y[other] <= wanted + 1e-9):
                break
            moves[other], last, k = wanted, wanted, k + step
        before = {m: y[m] for m in moves}
        losses = 0
        for m, v in moves.items():
            if m != key:
                losses += aligned(m, before[m])
                y[m] = v
                losses -= aligned(m, v)
        for m in moves:
            y[m] = before[m]
        return moves if losses <= 0 else None

    for _ in range(3):
        for key in where:
            here = aligned(key, y[key])
            targets = sorted({y[o] + oo - own for o, own, oo, _ in ends[key]},
                             key=lambda t: abs(t - y[key]))
            for target in targets:
                if abs(target - y[key]) > SNAP:
                    break
                if aligned(key, target) <= here:
                    continue
                moves = pushed(key, target)
                if moves is not None:
                    y.update(moves)
                    break


def _straighten(order: list[list[Key]], links: list[_Link], gaps: list[np.ndarray],
                y: dict[Key, float], offset) -> None:
    """Put the dummy points of each long wire on one height where the columns leave room:
    in line with one of its ends, else with the median of its points."""
    where = {k: (i, j) for i, lev in enumerate(order) for j, k in enumerate(lev)}
    after: dict[Key, _Link] = {}
    for ln in links:  # along a shared bus, follow the next point rather than a branch
        if ln.u[0] == "d" and (ln.u not in after or ln.v[0] == "d"):
            after[ln.u] = ln
    for first in (ln for ln in links if ln.u[0] != "d" and ln.v[0] == "d"):
        chain, ln = [], first
        while ln.v[0] == "d":
            chain.append(ln.v)
            ln = after[ln.v]
        candidates = [y[first.u] + offset(first.u, first.port_u), y[ln.v] + offset(ln.v, ln.port_v),
                      float(np.median([y[d] for d in chain]))]
        for target in candidates:
            if all(_room(order, gaps, y, where[d], target) for d in chain):
                for d in chain:
                    y[d] = target
                break


def _room(order: list[list[Key]], gaps: list[np.ndarray], y: dict[Key, float],
          at: tuple[int, int], target: float) -> bool:
    i, j = at
    lev = order[i]
    above = j == 0 or target - y[lev[j - 1]] >= gaps[i][j - 1] - 1e-9
    below = j == len(lev) - 1 or y[lev[j + 1]] - target >= gaps[i][j] - 1e-9
    return above and below


def _place(order: list[list[Key]], links: list[_Link], nodes: Mapping[str, NodeSpec],
           heights: dict[Key, float], port_y: dict[str, dict[str, float]],
           sides: dict[str, dict[str, str]], y: dict[Key, float]) -> Layout:
    layer = {k: i for i, lev in enumerate(order) for k in lev}
    top = min(y[k] - _extent(k, nodes, heights)[0] for k in y) - MARGIN
    y = {k: v - top for k, v in y.items()}

    def attach_y(key: Key, port: str | None) -> float:
        return y[key] + (port_y[key[1]][port] if port is not None else 0.0)

    def box_width(key: Key) -> float:
        return max(nodes[key[1]].width, nodes[key[1]].label[0]) if key[0] == "c" else 0.0

    # nets in each channel, with their left and right stub heights
    one_sided = {k for k in layer if k[0] == "n"
                 and len({ln.u == k for ln in links if k in (ln.u, ln.v)}) == 1}
    channels: list[dict[int, list[list[tuple[Key, str | None, float]]]]] = [
        defaultdict(lambda: [[], []]) for _ in order]
    for ln in links:
        group = channels[layer[ln.u]][ln.net]
        group[0].append((ln.u, ln.port_u, attach_y(ln.u, ln.port_u)))
        group[1].append((ln.v, ln.port_v, attach_y(ln.v, ln.port_v)))
    tracks: list[dict[int, int]] = []
    for channel in channels:
        for group in channel.values():  # one stub per end point; a one-sided net has none
            for s in (0, 1):
                group[s] = [e for e in dict.fromkeys(group[s]) if e[0] not in one_sided]
        tracks.append(assign_tracks(channel))
    widths = [max((box_width(k) for k in lev), default=0.0) for lev in order]
    centers, x = [], MARGIN
    for i, w in enumerate(widths):
        centers.append(x + w / 2)
        x += w + channel_width(tracks[i])
    total_width = x - channel_width(tracks[-1]) + MARGIN

    placed: dict[str, Placed] = {}
    for key in layer:
        if key[0] != "c":
            continue
        spec, cx, cy, h = nodes[key[1]], centers[layer[key]], y[key], heights[key]
        w = box_width(key)
        half = {"left": -spec.width / 2, "right": spec.width / 2}
        ports = {p: (cx + half[sides[key[1]][p]], cy + dy) for p, dy in port_y[key[1]].items()}
        placed[key[1]] = Placed((cx, cy), (spec.width, h),
                                (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2 + spec.label[1]),
                                ports, layer[key])

    def attach_x(key: Key, port: str | None) -> float:
        return placed[key[1]].ports[port][0] if port is not None else centers[layer[key]]

    segments: dict[int, list[tuple[Point, Point]]] = defaultdict(list)
    for i, channel in enumerate(channels):
        edge = centers[i] + widths[i] / 2
        for net, (lefts, rights) in channel.items():
            if net not in tracks[i]:
                (u, pu, yu), (v, pv, yv) = lefts[0], rights[0]
                segments[net].append(((attach_x(u, pu), yu), (attach_x(v, pv), yv)))
                continue
            xt = edge + (tracks[i][net] + 1) * TRACK_PITCH
            ys = [e[2] for e in lefts + rights]
            segments[net].append(((xt, min(ys)), (xt, max(ys))))
            for key, port, ye in lefts:
                segments[net].append(((attach_x(key, port), ye), (xt, ye)))
            for key, port, ye in rights:
                segments[net].append(((xt, ye), (attach_x(key, port), ye)))
    routes = [Route(net, segs, junctions(segs)) for net, segs in sorted(segments.items())]
    height = float(max(b.box[3] for b in placed.values())) + MARGIN
    return Layout(placed, routes, (total_width, height))
