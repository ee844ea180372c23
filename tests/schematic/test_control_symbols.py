"""Control diagrams: every signal block has its control-block symbol, signal lines are drawn
as dashed control lines, and a closed loop (rail pressure -> PID -> pump) lays out without
overlaps."""

import itertools

from injnet.core.component import component_types
from injnet.schematic import build_scene, draw
from injnet.schematic.render import WIRE_STYLE
from injnet.schematic.symbols import KINDS
from tests.conftest import circuit

LOOP = """
circuit: rail_pressure_loop
components:
  rail:     {type: chamber, volume: 20 cm^3, p0: 100 MPa}
  spill:    {type: orifice, d: 0.3 mm, cd: 0.7}
  tank:     {type: tank}
  gauge:    {type: pressure_sensor}
  speed:    {type: constant, value: 2000 rpm}
  load:     {type: ramp, y0: 0.2, y1: 0.8, duration: 10 ms}
  setpoint: {type: map_2d, x1: [1000 rpm, 3000 rpm], x2: [0, 1],
             z: [[60 MPa, 100 MPa], [100 MPa, 160 MPa]]}
  pid:      {type: pid, Kp: 0.5 g/s/MPa, Ti: 5 ms, y_min: 0, y_max: 30 g/s}
  pump:     {type: controlled_flow_source}
connections:
  - [rail.port, gauge.port, pump.port, spill.a]
  - [spill.b, tank.port]
  - [speed.y, setpoint.u1]
  - [load.y, setpoint.u2]
  - [setpoint.y, pid.setpoint]
  - [gauge.p, pid.measurement]
  - [pid.y, pump.mdot]
"""


def test_every_signal_block_has_its_own_symbol():
    modules = {f"injnet.components.{m}" for m in ("signals", "control", "sensors",
                                                  "controlled_sources")}
    ours = [name for name, cls in component_types().items() if cls.__module__ in modules]
    assert len(ours) == 28
    for name in ours:
        symbol = component_types()[name].symbol
        assert symbol is not None and symbol.kind in KINDS, name
        assert symbol.kind not in ("box", "block"), name


def test_a_pressure_loop_is_drawn_with_control_blocks_and_dashed_signal_lines(tmp_path):
    c = circuit(LOOP)
    scene = build_scene(c)
    kinds = {name: sym.kind for name, sym in scene.symbols.items()}
    assert kinds["pid"] == "pid" and kinds["setpoint"] == "signal_family"
    assert kinds["gauge"] == "gauge" and kinds["pump"] == "flow_source"
    assert sorted(w.domain for w in scene.wires).count("signal") == 5
    assert WIRE_STYLE["signal"][2] is not None  # dashed, unlike the solid hydraulic lines
    for a, b in itertools.combinations(scene.symbols.values(), 2):
        (ax0, ay0, ax1, ay1), (bx0, by0, bx1, by1) = a.box, b.box
        assert not (ax0 < bx1 and bx0 < ax1 and ay0 < by1 and by0 < ay1), (a.name, b.name)
    assert "Kp 5e-10 kg/s/Pa" in scene.symbols["pid"].label  # a gain in SI, not "500 pm·s"
    assert "value 2000 rpm" in scene.symbols["speed"].label
    draw(c, tmp_path / "loop.png")
    assert (tmp_path / "loop.png").stat().st_size > 10_000
