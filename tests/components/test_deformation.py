"""Deformation: a needle pushed by pressure against a stop carried by compliant parts reaches
a maximum lift that grows linearly with pressure at the series-spring slope."""

import math

import numpy as np
import pytest

from tests.conftest import CONSTANT_FLUID, run

A_P = math.pi / 4 * 4e-3**2     # piston under the needle
K_N, F0 = 5e4, 40.0             # needle return spring and its preload
K_C = 2e8                       # contact stiffness at the stop
K_B = 5e7                       # body spring carrying the stop
E, A_ROD, L_ROD = 2.1e11, 12e-6, 30e-3
K_ROD = E * A_ROD / L_ROD       # D41 rod stiffness, 8.4e7 N/m
GAP = 0.2e-3


def max_lift(p_mpa: float) -> float:
    res = run(f"""
    {CONSTANT_FLUID}
    components:
      rail:   {{type: pressure_source, p: [[0, 1 bar], [1 ms, {p_mpa} MPa]]}}
      feed:   {{type: orifice, d: 1 mm, cd: 0.7}}
      vol:    {{type: chamber, volume: 100 mm^3, p0: 1 bar}}
      piston: {{type: piston, D_p: 4 mm}}
      needle: {{type: mass, m: 4 g, x0: 0}}
      spring: {{type: spring, k: {K_N}, preload: {F0}}}
      damp:   {{type: damper, c: 50}}
      stop:   {{type: contact, gap: {GAP}, k: {K_C}, c: 200, delta_t: 1 nm}}
      piece:  {{type: mass, m: 1 g}}
      rod:    {{type: rod, l0: {L_ROD}, A: {A_ROD}, E: {E}}}
      holder: {{type: mass, m: 1 g}}
      body:   {{type: spring, k: {K_B}}}
      ground: {{type: fixed}}
    connections:
      - [rail.port, feed.a]
      - [feed.b, vol.port, piston.port]
      - [piston.flange, needle.flange, spring.flange_a, damp.flange_a, stop.flange_a]
      - [spring.flange_b, damp.flange_b, ground.flange, body.flange_b]
      - [stop.flange_b, piece.flange, rod.flange_a]
      - [rod.flange_b, holder.flange, body.flange_a]
    """, t_end=4e-3, dt=1e-5)
    return float(res["needle.x"][-1])


def test_maximum_lift_grows_with_pressure_at_the_series_spring_slope():
    pressures = np.array([60.0, 100.0, 140.0])
    lifts = np.array([max_lift(p) for p in pressures])
    assert np.all(lifts > GAP)
    # the stop chain contact + rod + body spring in series, against the pressure force
    k_stop = 1 / (1 / K_C + 1 / K_ROD + 1 / K_B)
    slope = A_P / (K_N + k_stop) * 1e6          # [m/MPa]
    fitted = np.polyfit(pressures, lifts, 1)
    assert fitted[0] == pytest.approx(slope, rel=0.01)
    # and the absolute lift: p A - F0 - k_n x = k_stop (x - gap)
    expected = (pressures * 1e6 * A_P - F0 + k_stop * GAP) / (K_N + k_stop)
    assert np.allclose(lifts, expected, rtol=1e-3)


def test_a_part_of_several_sections_shortens_by_the_sum_of_d41():
    """A stepped part (three sections) under a known end load, held at its top: each section
    shortens by F l_j / (E A_j) (D41), so the loaded end moves by their sum and the part's
    length is sum l0_j (1 - F / (E A_j)); by hand for a 600 N load."""
    sections = [(10e-3, 7.07e-6), (12e-3, 12.57e-6), (12e-3, 6.16e-6)]
    load = 600.0
    res = run(f"""
    {CONSTANT_FLUID}
    components:
      push:  {{type: force_source, F: [[0, 0], [0.5 ms, {load}]]}}
      tip:   {{type: mass, m: 1 g}}
      part:  {{type: rod, l0: 10 mm, A: 7.07 mm^2, l0_2: 12 mm, A_2: 12.57 mm^2, l0_3: 12 mm,
              A_3: 6.16 mm^2}}
      loss:  {{type: damper, c: 300}}
      top:   {{type: fixed}}
    connections:
      - [push.flange, tip.flange, part.flange_a, loss.flange_a]
      - [part.flange_b, loss.flange_b, top.flange]
    """, t_end=2e-3, dt=1e-5, rtol=1e-9)
    shortening = sum(length * load / (E * area) for length, area in sections)
    assert res["tip.x"][-1] == pytest.approx(shortening, rel=1e-4)
    assert res["part.l"][-1] == pytest.approx(sum(length for length, _ in sections) - shortening,
                                              rel=1e-9)
