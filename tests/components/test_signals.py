"""Signal sources, maps and static blocks against values worked out by hand.

Every check compares with numbers computed here from the block's definition (a step's two
levels, a map's bilinear cell by hand, the crank angle at a given speed), never with the
block's own code. Tolerances: 1e-9 relative for algebra that the solver only samples, looser
only where a state integrates.
"""

import math

import numpy as np
import pytest

import injnet
from tests.conftest import circuit, run

RPM = 2 * math.pi / 60  # rad/s per rpm


def at(res, column: str, t: float) -> float:
    """The value at the output instant t (on the dt grid)."""
    k = int(np.argmin(np.abs(res.time - t)))
    assert abs(res.time[k] - t) < 1e-12
    return float(res[column][k])


def test_constant_keeps_the_unit_it_was_given_in():
    res = run("""
    components:
      target: {type: constant, value: 140 MPa}
    connections: []
    """, t_end=1e-3, dt=1e-4)
    assert np.all(res["target.y"] == 140e6)
    assert res.units["target.y"] == "Pa"


def test_step_and_ramp_switch_at_their_instants():
    res = run("""
    components:
      jump:  {type: step, y0: 1 A, y1: 3 A, t_start: 2 ms}
      slope: {type: ramp, y0: 2 MPa, y1: 10 MPa, t_start: 1 ms, duration: 4 ms}
      lag:   {type: lag, T: 1 ms, y0: 1 A}
    connections:
      - [jump.y, lag.u]
    """, t_end=8e-3, dt=2.5e-4, rtol=1e-9)
    assert at(res, "jump.y", 1.75e-3) == 1.0 and at(res, "jump.y", 2.25e-3) == 3.0
    # the ramp: y0 until 1 ms, 2 MPa/ms for 4 ms, then y1
    for t, p in [(0.5e-3, 2e6), (1e-3, 2e6), (2e-3, 4e6), (3.5e-3, 7e6), (5e-3, 10e6), (7e-3, 10e6)]:
        assert at(res, "slope.y", t) == pytest.approx(p, rel=1e-12)
    # a lag driven by the step, at rest at 1 A, starts exactly at the step: 1 -> 3 A, T = 1 ms
    assert np.all(res["lag.y"][res.time <= 2e-3] == 1.0)
    t = res.time[res.time >= 2e-3]
    expected = 3 - 2 * np.exp(-(t - 2e-3) / 1e-3)
    assert np.allclose(res["lag.y"][res.time >= 2e-3], expected, rtol=1e-6)
    assert res.units["lag.x"] == "A"


def test_a_sine_fills_a_chamber_as_its_integral_says():
    """A sine mass flow from t_start into a closed chamber of a constant-modulus fluid: the
    pressure rises by (E / (rho V)) A (1 - cos(omega (t - t_start))) / omega (small amplitude),
    and the flow is zero before the start."""
    amplitude, freq, t0, volume = 1e-4, 2e3, 0.2e-3, 100e-9
    res = run(f"""
    fluid: {{model: constant, density: 830, bulk_modulus: 1.5e9, viscosity: 2.5e-6}}
    components:
      wave:  {{type: sine, amplitude: {amplitude} kg/s, frequency: {freq} Hz, t_start: {t0}}}
      feed:  {{type: controlled_flow_source}}
      vol:   {{type: chamber, volume: {volume}, p0: 10 MPa}}
    connections:
      - [wave.y, feed.mdot]
      - [feed.port, vol.port]
    """, t_end=1.2e-3, dt=1e-6, rtol=1e-9)
    omega, rho = 2 * math.pi * freq, 830 * math.exp((10e6 - 1e5) / 1.5e9)
    assert at(res, "vol.p", 0.1e-3) == pytest.approx(10e6, rel=1e-12)
    swing = 1.5e9 / (rho * volume) * amplitude / omega
    for t in (0.3e-3, 0.55e-3, 0.7e-3, 1.1e-3):
        rise = swing * (1 - math.cos(omega * (t - t0)))
        assert at(res, "vol.p", t) - 10e6 == pytest.approx(rise, rel=2e-3, abs=1e-6 * swing)


def test_time_table_interpolates_linearly_and_holds_outside():
    res = run("""
    components:
      command: {type: time_table, table: [[1 ms, 0 A], [2 ms, 4 A], [4 ms, 1 A]]}
    connections: []
    """, t_end=5e-3, dt=2.5e-4)
    for t, i in [(0.5e-3, 0), (1.5e-3, 2), (2e-3, 4), (3e-3, 2.5), (3.5e-3, 1.75), (4.5e-3, 1)]:
        assert at(res, "command.y", t) == pytest.approx(i, abs=1e-12)
    assert res.units["command.y"] == "A"


CRANK = """
components:
  pcv: {{type: crank_table, engine_speed: 2000 rpm, table: [[0 degCA, 0], [30 degCA, 1 A],
        [60 degCA, 1 A], [90 degCA, 0]], {extra}}}
connections: []
"""


def _hand_crank(angle_deg: np.ndarray) -> np.ndarray:
    """The table by hand: up over 0-30 degCA, held to 60, down to 0 at 90, 0 after."""
    return np.interp(angle_deg, [0, 30, 60, 90], [0, 1, 1, 0])


def test_crank_table_at_2000_rpm():
    # 2000 rpm = 12 000 degCA/s: 30 degCA take 2.5 ms
    res = run(CRANK.format(extra="angle0: 15 degCA"), t_end=10e-3, dt=1.25e-4)
    angle = 15 + 12000 * res.time
    assert np.allclose(res["pcv.angle"], np.radians(angle), rtol=1e-12)
    assert np.allclose(res["pcv.y"], _hand_crank(angle), atol=1e-9)
    assert at(res, "pcv.y", 1.25e-3) == pytest.approx(1.0)  # 30 degCA reached at 1.25 ms


@pytest.mark.parametrize("cycles", [100, 1])
def test_crank_table_repeats_every_period(cycles):
    # a period of 120 degCA = 10 ms at 2000 rpm; with cycles: 1 only the first period's
    # corners are breakpoints, and the later ones must still be right
    res = run(CRANK.format(extra=f"period: 120 degCA, cycles: {cycles}"), t_end=35e-3,
              dt=1.25e-4)
    angle = 12000 * res.time
    assert np.allclose(res["pcv.y"], _hand_crank(np.mod(angle, 120)), atol=1e-7)
    assert at(res, "pcv.y", 21.25e-3) == pytest.approx(0.5, abs=1e-7)  # 255 = 2 x 120 + 15 degCA


def test_crank_table_outside_its_period_is_refused():
    with pytest.raises(injnet.CircuitError, match="within one period"):
        circuit(CRANK.format(extra="period: 60 degCA"))


def test_crank_angles_without_a_unit_are_refused():
    # 30 would be 30 rad, almost five turns: the engineer meant degrees
    with pytest.raises(injnet.CircuitError, match=r"with their unit.*read in rad"):
        circuit("""
        components:
          pcv: {type: crank_table, engine_speed: 2000 rpm, table: [[0, 0], [30, 1 A]]}
        connections: []
        """)


def test_map_1d_is_linear_between_rows_and_clamped():
    res = run("""
    components:
      sweep: {type: ramp, y0: -50 MPa, y1: 250 MPa, duration: 3 ms}
      curve: {type: map_1d, table: [[0 MPa, 0.2 A], [100 MPa, 1.2 A], [200 MPa, 1.7 A]]}
    connections:
      - [sweep.y, curve.u]
    """, t_end=3e-3, dt=2.5e-4)
    p = res["sweep.y"] / 1e6
    expected = np.interp(p, [0, 100, 200], [0.2, 1.2, 1.7])  # np.interp also holds the ends
    assert np.allclose(res["curve.y"], expected, rtol=1e-12, atol=1e-12)
    assert res.units["curve.y"] == "A" and res.units["sweep.y"] == "Pa"


def test_map_2d_against_hand_interpolation():
    # rail pressure setpoint [MPa] over engine speed (rows) and load (columns)
    #            load 0   0.5   1
    #  1000 rpm:    40    60    80
    #  2000 rpm:    60   100   140
    #  4000 rpm:    80   140   200
    # the inputs pass a point every millisecond; by hand, bilinear in the cell:
    points = [  # (speed rpm, load, setpoint MPa)
        (1500, 0.25, 0.25 * (40 + 60 + 60 + 100)),  # the middle of the first cell: 65
        (3000, 0.75, 0.25 * (100 + 140 + 140 + 200)),  # the middle of the last: 145
        (2000, 0.5, 100),  # a grid point
        (2500, 0.1, 0.75 * 0.8 * 60 + 0.75 * 0.2 * 100 + 0.25 * 0.8 * 80 + 0.25 * 0.2 * 140),
        (500, 0.25, 50),  # below the speed grid: the 1000 rpm row, halfway 40 -> 60
        (5000, 1.2, 200),  # beyond both: the corner
    ]
    rows = lambda k: ", ".join(f"[{j} ms, {p[k]}]" for j, p in enumerate(points))  # noqa: E731
    res = run(f"""
    components:
      speed:    {{type: time_table, table: [{", ".join(f"[{j} ms, {p[0]} rpm]"
                                                    for j, p in enumerate(points))}]}}
      load:     {{type: time_table, table: [{rows(1)}]}}
      setpoint: {{type: map_2d, x1: [1000 rpm, 2000 rpm, 4000 rpm], x2: [0, 0.5, 1],
                 z: [[40 MPa, 60 MPa, 80 MPa], [60 MPa, 100 MPa, 140 MPa],
                     [80 MPa, 140 MPa, 200 MPa]]}}
    connections:
      - [speed.y, setpoint.u1]
      - [load.y, setpoint.u2]
    """, t_end=5e-3, dt=1e-3)
    for j, (_, _, expected) in enumerate(points):
        assert at(res, "setpoint.y", j * 1e-3) == pytest.approx(expected * 1e6, rel=1e-12)
    assert res.units["setpoint.y"] == "Pa" and res.units["speed.y"] == "rad/s"


def test_map_2d_grid_mismatch_is_refused():
    with pytest.raises(injnet.CircuitError, match=r"z has 2 rows of 3; the grid needs 3 rows"):
        circuit("""
        components:
          m: {type: map_2d, x1: [0, 1, 2], x2: [0, 1, 2], z: [[0, 1, 2], [1, 2, 3]]}
        connections: []
        """)


def test_static_blocks_on_a_ramp():
    res = run("""
    components:
      u:     {type: ramp, y1: 10, duration: 10 ms}
      four:  {type: constant, value: 4}
      gain:  {type: gain, K: 3}
      diff:  {type: sum, k2: -1}
      total: {type: sum, k1: 2, k3: 0.5}
      sq:    {type: product}
      low:   {type: min}
      high:  {type: max}
      clip:  {type: saturation, y_min: 2, y_max: 6}
    connections:
      - [u.y, gain.u, diff.u1, total.u1, total.u2, sq.u1, sq.u2, low.u1, high.u1, clip.u]
      - [four.y, diff.u2, low.u2, high.u2, total.u3]
    """, t_end=10e-3, dt=5e-4)
    u = 1000 * res.time  # 0 -> 10 over 10 ms
    checks = {"gain.y": 3 * u, "diff.y": u - 4, "total.y": 3 * u + 2, "sq.y": u**2,
              "low.y": np.minimum(u, 4), "high.y": np.maximum(u, 4), "clip.y": np.clip(u, 2, 6)}
    for column, expected in checks.items():
        assert np.allclose(res[column], expected, rtol=1e-12, atol=1e-12), column


def test_units_follow_through_gains_and_products():
    res = run("""
    components:
      p:     {type: constant, value: 20 MPa}
      area:  {type: constant, value: 3 mm^2}
      force: {type: product}
      drive: {type: gain, K: 0.05 A/MPa}
    connections:
      - [p.y, force.u1, drive.u]
      - [area.y, force.u2]
    """, t_end=1e-4, dt=1e-4)
    assert res["force.y"][-1] == pytest.approx(60.0) and res.units["force.y"] == "N"
    assert res["drive.y"][-1] == pytest.approx(1.0) and res.units["drive.y"] == "A"


def test_signals_of_two_quantities_in_one_sum_are_refused():
    with pytest.raises(injnet.CircuitError, match=r"error.*in Pa.*in A|in A.*in Pa"):
        injnet.compile(circuit("""
        components:
          p:     {type: constant, value: 20 MPa}
          i:     {type: constant, value: 2 A}
          error: {type: sum}
        connections:
          - [p.y, error.u1]
          - [i.y, error.u2]
        """))


def test_a_table_mixing_quantities_is_refused():
    with pytest.raises(injnet.CircuitError, match="mix dimensions: '1 A' and '2 MPa'"):
        circuit("""
        components:
          c: {type: map_1d, table: [[0, 1 A], [1, 2 MPa]]}
        connections: []
        """)
