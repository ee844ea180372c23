"""The schematic, checked from the drawing's own data (the scene laid out before rendering):
one symbol per component, every connection drawn as one joined set of lines through the ports
it joins, nothing drawn over a symbol or its label, flow from supply to return."""

from __future__ import annotations

import itertools

import pytest

from injnet.cli.main import main
from injnet.core.circuit import Circuit
from injnet.core.units import engineering
from injnet.io.yaml_loader import load_circuit
from injnet.schematic import build_scene, draw
from injnet.schematic.symbols import CATALOGUE, KINDS, geometry
from tests.conftest import MODELS, ROOT, circuit

SHIPPED = sorted(MODELS.glob("*.yaml"))
# the solenoid injector as one flat file (the shipped one is composed of subcircuits)
FLAT_INJECTOR = ROOT / "tests" / "fixtures" / "solenoid_injector_flat.yaml"
EPS = 1e-6


def _label_box(sym) -> tuple[float, float, float, float]:
    x0, _, x1, y1 = sym.box
    return x0, sym.center[1] + sym.body[1] / 2, x1, y1


def _body_box(sym) -> tuple[float, float, float, float]:
    (cx, cy), (w, h) = sym.center, sym.body
    return cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2


def _overlap(a, b) -> bool:
    return a[0] < b[2] - EPS and b[0] < a[2] - EPS and a[1] < b[3] - EPS and b[1] < a[3] - EPS


def _segment_enters(seg, box) -> bool:
    """Whether an axis-parallel segment passes through the inside of a box."""
    (x1, y1), (x2, y2) = seg
    inside = (min(x1, x2), min(y1, y2), max(x1, x2), max(y1, y2))
    grown = (inside[0] - EPS, inside[1] - EPS, inside[2] + EPS, inside[3] + EPS)
    shrunk = (box[0] + 0.05, box[1] + 0.05, box[2] - 0.05, box[3] - 0.05)
    return _overlap(grown, shrunk)


def _collinear_overlap(a, b) -> bool:
    """Whether two axis-parallel segments lie on one line and share more than a point."""
    for axis in (0, 1):
        other = 1 - axis
        if all(abs(p[other] - a[0][other]) < EPS for p in (*a, *b)):
            lo = max(min(a[0][axis], a[1][axis]), min(b[0][axis], b[1][axis]))
            hi = min(max(a[0][axis], a[1][axis]), max(b[0][axis], b[1][axis]))
            return hi - lo > EPS
    return False


def _touches(p, seg) -> bool:
    (x, y), ((x1, y1), (x2, y2)) = p, seg
    return (min(x1, x2) - EPS <= x <= max(x1, x2) + EPS
            and min(y1, y2) - EPS <= y <= max(y1, y2) + EPS)


def _joined(segments, ends) -> bool:
    """Whether the segments form one connected drawing that reaches every end point."""
    parent = list(range(len(segments)))

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in itertools.combinations(range(len(segments)), 2):
        if any(_touches(p, segments[j]) for p in segments[i]) or \
                any(_touches(p, segments[i]) for p in segments[j]):
            parent[root(i)] = root(j)
    reached = [{root(i) for i, s in enumerate(segments) if _touches(e, s)} for e in ends]
    return all(reached) and len(set.union(*reached)) == 1 and \
        len({root(i) for i in range(len(segments))}) == 1


@pytest.fixture(scope="module", params=SHIPPED, ids=lambda p: p.stem)
def shipped(request):
    c = load_circuit(request.param)
    return c, build_scene(c, expand=bool(c.subcircuits))  # one symbol per component


def test_one_symbol_per_component(shipped):
    c, scene = shipped
    assert sorted(scene.symbols) == sorted(c.components)
    for name, sym in scene.symbols.items():
        assert sym.kind in KINDS and sym.label[0] == name and sym.members == (name,)
        if c.components[name].type_name in CATALOGUE:
            assert sym.kind != "box", f"{name} has an ISO symbol but got a plain box"


def test_every_connection_is_drawn_joined_through_its_ports(shipped):
    c, scene = shipped
    assert sorted(w.ports for w in scene.wires) == sorted(tuple(x) for x in c.connections)
    for wire in scene.wires:
        for port, end in zip(wire.ports, wire.ends):
            comp, _, name = port.rpartition(".")
            assert scene.symbols[comp].ports[name] == pytest.approx(end)
        for (x1, y1), (x2, y2) in wire.segments:
            assert abs(x1 - x2) < EPS or abs(y1 - y2) < EPS, "wires are horizontal or vertical"
        assert _joined(wire.segments, wire.ends), f"{wire.ports} is not one joined line"
        domains = {scene.symbols[p.rpartition('.')[0]].domains[p.rpartition('.')[2]]
                   for p in wire.ports}
        assert domains == {wire.domain}


def test_nothing_overlaps(shipped):
    _, scene = shipped
    for a, b in itertools.combinations(scene.symbols.values(), 2):
        assert not _overlap(a.box, b.box), f"{a.name} overlaps {b.name}"
    for wire in scene.wires:
        for seg in wire.segments:
            for sym in scene.symbols.values():
                assert not _segment_enters(seg, _label_box(sym)), \
                    f"a wire of {wire.ports[0]} runs over the label of {sym.name}"
                assert not _segment_enters(seg, _body_box(sym)) or \
                    any(p.rpartition(".")[0] == sym.name for p in wire.ports), \
                    f"a wire of {wire.ports[0]} runs through {sym.name}"
    pieces = [(k, seg) for k, w in enumerate(scene.wires) for seg in w.segments]
    for (i, a), (j, b) in itertools.combinations(pieces, 2):
        if i != j:
            assert not _collinear_overlap(a, b), \
                f"{scene.wires[i].ports} runs along {scene.wires[j].ports}"
    width, height = scene.size
    for sym in scene.symbols.values():
        assert 0 <= sym.box[0] and sym.box[2] <= width and 0 <= sym.box[1] and sym.box[3] <= height


def test_junction_dots_only_where_three_lines_meet(shipped):
    _, scene = shipped
    for wire in scene.wires:
        for dot in wire.junctions:
            meeting = sum(2 if _touches(dot, s) and dot not in s else 1
                          for s in wire.segments if _touches(dot, s))
            assert meeting >= 3
        if len(wire.ports) >= 3:
            assert wire.junctions, f"{wire.ports} joins {len(wire.ports)} ports without a dot"
    for wire, other in itertools.permutations(scene.wires, 2):  # a dot joins only its own net
        for dot in wire.junctions:
            assert not any(_touches(dot, s) for s in other.segments), \
                f"a junction of {wire.ports} sits on {other.ports}"


def test_flow_runs_from_supply_to_return():
    scene = build_scene(load_circuit(FLAT_INJECTOR))
    x = {name: sym.center[0] for name, sym in scene.symbols.items()}
    # the control path of the file: rail, throttle, line, Z, R_AZ, A, control valve, return
    path = ["rail", "rail_throttle", "line", "z", "r_az", "a", "valve", "r_t", "tank"]
    assert [x[a] < x[b] for a, b in itertools.pairwise(path)] == [True] * (len(path) - 1)
    # chambers hang on their node, after what fills them and before what drains them
    assert x["z"] < x["cv_z"] < x["a"] < x["vch"] < x["c_t"] < x["tank"]
    assert x["seat"] < x["sac"] and x["seat"] < x["holes"] < x["cyl"]


def test_a_valve_written_b_to_a_is_drawn_the_way_the_fluid_goes():
    # the piezo injector's control valve has b on the control side and a on the return side
    scene = build_scene(load_circuit(MODELS / "piezo_injector.yaml"))
    x = {name: sym.center[0] for name, sym in scene.symbols.items()}
    assert x["z"] < x["a"] < x["valve"] < x["r_t"] < x["tank"]
    valve = scene.symbols["valve"]
    assert valve.ports["b"][0] < valve.center[0] < valve.ports["a"][0]


def test_labels_carry_key_parameters_in_engineering_units():
    scene = build_scene(load_circuit(FLAT_INJECTOR))
    assert scene.symbols["z"].label == ["z", "⌀249 µm"]
    assert "p 140 MPa" in scene.symbols["rail"].label
    assert "volume 40 mm³" in scene.symbols["cv_z"].label
    assert scene.symbols["cv_z"].kind == "chamber_gauge"  # the reported control-volume pressure
    assert "k 30 kN/m" in scene.symbols["needle_spring"].label
    assert "m 1.5 g" in scene.symbols["needle"].label  # the needle's tip half (D41)


@pytest.mark.parametrize("value, unit, text", [
    (249e-6, "m", "249 µm"), (140e6, "Pa", "140 MPa"), (4e5, "Pa", "4 bar"),
    (4e-8, "m^3", "40 mm³"), (1.45e-6, "m^2", "1.45 mm²"), (3e4, "N/m", "30 kN/m"),
    (2.5e-3, "kg", "2.5 g"), (0.3, "ohm", "300 mΩ"), (1.0471975512, "rad", "60°"),
    (1e-3, "s", "1 ms"), (7, "1", "7")])
def test_engineering_units(value, unit, text):
    assert engineering(value, unit) == text


PINNED = """\
circuit: pinned
components:
  rail: {type: pressure_source, p: 140 MPa}
  z:    {type: orifice, d: 249 um, cd: 0.8}
  cv:   {type: chamber, volume: 50 mm^3, p0: 1 bar}
  a:    {type: orifice, d: 280 um, cd: 0.8}
  tank: {type: tank, p: 1 bar}
connections:
  - [rail.port, z.a]
  - [z.b, cv.port, a.a]
  - [a.b, tank.port]
layout: {tank: [0, 0]}
"""


def test_a_layout_hint_pins_a_component():
    free = build_scene(circuit(PINNED.replace("layout: {tank: [0, 0]}\n", "")))
    pinned = build_scene(circuit(PINNED))
    assert free.symbols["tank"].center[0] > free.symbols["a"].center[0]
    tank = pinned.symbols["tank"]
    assert tank.center[0] <= min(s.center[0] for s in pinned.symbols.values()) + EPS
    column = [s for s in pinned.symbols.values() if abs(s.center[0] - tank.center[0]) < EPS]
    assert tank.box[1] <= min(s.box[1] for s in column) + EPS


def test_pins_in_a_large_circuit_keep_the_drawing_sound():
    c = load_circuit(FLAT_INJECTOR)
    c.layout = {"tank": (0, 0), "coil": (3, 0), "needle": (20, 5)}
    scene = build_scene(c)
    columns = sorted({round(s.center[0], 6) for s in scene.symbols.values()})
    assert round(scene.symbols["tank"].center[0], 6) == columns[0]
    for a, b in itertools.combinations(scene.symbols.values(), 2):
        assert not _overlap(a.box, b.box), f"{a.name} overlaps {b.name}"
    pieces = [(k, seg) for k, w in enumerate(scene.wires) for seg in w.segments]
    for (i, a), (j, b) in itertools.combinations(pieces, 2):
        assert i == j or not _collinear_overlap(a, b)
    for wire in scene.wires:
        assert _joined(wire.segments, wire.ends)


@pytest.mark.parametrize("hint, line, fragment", [
    ("layout: {tnak: [0, 0]}", 12, "no component 'tnak' (did you mean: tank?)"),
    ("layout: {tank: [0]}", 12, "expected [column, row]"),
    ("layout: {tank: [-1, 0]}", 12, "both >= 0"),
    ("layout: {tank: [0.5, 0]}", 12, "a whole column"),
    ("layout: [tank]", 12, "'layout' maps components"),
    ("layout: {a: [2, 0], tank: [2, 1]}", 12, "'a' and 'tank' are joined and pinned to one column"),
])
def test_bad_layout_hints_are_located(hint, line, fragment, tmp_path, capsys):
    path = tmp_path / "c.yaml"
    path.write_text(PINNED.replace("layout: {tank: [0, 0]}", hint))
    assert main(["draw", str(path), "-o", str(tmp_path / "c.svg")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"error: {path}:{line}:") and fragment in err and err.count("\n") == 1


def test_draw_writes_svg_with_text_png_and_pdf(tmp_path, capsys):
    c = load_circuit(MODELS / "check_valve.yaml")
    svg = tmp_path / "cv.svg"
    assert main(["draw", str(MODELS / "check_valve.yaml"), "-o", str(svg)]) == 0
    assert "wrote" in capsys.readouterr().out
    text = svg.read_text()
    assert text.count("<text") >= len(c.components)  # text stays text
    for name in c.components:
        assert f">{name}<" in text
    draw(c, tmp_path / "cv.png")
    draw(c, tmp_path / "cv.pdf")
    assert (tmp_path / "cv.png").read_bytes()[:4] == b"\x89PNG"
    assert (tmp_path / "cv.pdf").read_bytes()[:5] == b"%PDF-"
    assert main(["draw", str(MODELS / "check_valve.yaml"), "-o", str(tmp_path / "cv.jpg")]) == 1
    assert "use .svg, .png or .pdf" in capsys.readouterr().err


def _with_subcircuit() -> Circuit:
    """An injector whose nozzle is an instance 'noz' (dotted names, as the flat circuit of a
    subcircuit will have them), built bypassing Circuit.add's identifier check."""
    c = Circuit("grouped")
    c.add("rail", "pressure_source", p="140 MPa")
    c.add("feed", "orifice", d="0.3 mm", cd=0.7)
    c.add("needle", "mass", m="3 g")
    c.add("cyl", "tank", p="4 MPa")
    parts = Circuit("parts")
    parts.add("sac", "chamber", volume="0.4 mm^3", p0="4 MPa")
    parts.add("seat", "cone_poppet", D_seat="2.5 mm", alpha="30 deg", cd=0.8)
    parts.add("holes", "nozzle_holes", n=7, d="0.14 mm", xi0="60 um", mu_d0=0.55, xi_M="500 um",
              mu_dM=0.75, mu_s=[["0 mm", 0.7], ["0.6 mm", 0.86]], tau="0.1 ms")
    for name, comp in parts.components.items():
        comp.name = f"noz.{name}"
        c.components[comp.name] = comp
    for ports in (["rail.port", "feed.a"], ["feed.b", "noz.seat.a"],
                  ["noz.seat.b", "noz.sac.port", "noz.holes.a"], ["noz.holes.b", "cyl.port"],
                  ["needle.flange", "noz.seat.flange", "noz.holes.flange"]):
        c.connect(*ports)
    return c


def test_a_subcircuit_instance_collapses_into_one_block():
    c = _with_subcircuit()
    block = build_scene(c).symbols
    assert sorted(block) == ["cyl", "feed", "needle", "noz", "rail"]
    noz = block["noz"]
    assert noz.kind == "block" and sorted(noz.members) == ["noz.holes", "noz.sac", "noz.seat"]
    # its ports are those that connect outside; the inner node (seat.b, sac, holes.a) is gone
    assert sorted(noz.ports) == ["holes.b", "holes.flange", "seat.a", "seat.flange"]
    wires = {w.ports for w in build_scene(c).wires}
    assert ("noz.seat.b", "noz.sac.port", "noz.holes.a") not in wires and len(wires) == 4

    expanded = build_scene(c, expand=True)
    assert sorted(expanded.symbols) == sorted(c.components)
    assert len(expanded.wires) == len(c.connections)
    for a, b in itertools.combinations(expanded.symbols.values(), 2):
        assert not _overlap(a.box, b.box)


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_every_symbol_stays_inside_its_body(kind):
    spec = KINDS[kind]
    w, h = spec.width, max(spec.height, 12.0)
    layouts = [{"a": (-w / 2, 0.0), "b": (w / 2, 0.0)},
               {"a": (-w / 2, 0.0), "b": (w / 2, 0.0), "flange": (w / 2, 3.5)},
               {"a": (w / 2, -4.0), "b": (w / 2, 4.0)},
               {"p": (-w / 2, 0.0), "n": (w / 2, 0.0), "m_p": (-w / 2, 3.5), "m_n": (w / 2, 3.5)},
               {"port": (w / 2, 0.0), "flange": (-w / 2, 0.0)}]
    for ports in layouts:
        for prim in geometry(kind, w, h, ports):
            points = getattr(prim, "points", None) or [getattr(prim, "center", None) or prim.at]
            pad = getattr(prim, "radius", 0.0)
            for x, y in points:
                assert abs(x) + pad <= w / 2 + 1e-9 and abs(y) + pad <= h / 2 + 1e-9, (kind, ports)
