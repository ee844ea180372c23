"""Piezo stack: free stroke, blocked force and drawn charge against P1–P3 by hand."""

import numpy as np
import pytest

from tests.conftest import run

N, T, AREA, D33, E, C = 300, 80e-6, 49e-6, 600e-12, 50e9, 5e-6
PHI = D33 * E * AREA / T          # force factor [N/V]
K = E * AREA / (N * T)            # stack stiffness [N/m]
STACK = (f"{{type: piezo_stack, N: {N}, t: {T}, A: {AREA}, d33: {D33}, E: {E}, C: {C}, "
         f"c: 2000}}")


def driven(top: str, volts: float = 150.0):
    return run(f"""
    components:
      drive:  {{type: voltage_source, V: {volts}}}
      wire:   {{type: resistor, R: 1 ohm}}
      stack:  {STACK}
      gnd:    {{type: ground}}
      base:   {{type: fixed}}
      {top}
    connections:
      - [drive.p, wire.p]
      - [wire.n, stack.p]
      - [stack.n, drive.n, gnd.pin]
      - [base.flange, stack.flange_a]
      - [stack.flange_b, top.flange]
    """, t_end=2e-3, dt=1e-6, rtol=1e-8)


def test_free_stroke_is_phi_u_over_k():
    res = driven("top: {type: mass, m: 10 g}")
    assert res["stack.x"][-1] == pytest.approx(PHI * 150 / K, rel=5e-3)
    assert PHI * 150 / K == pytest.approx(N * D33 * 150, rel=1e-12)  # = N d33 u
    assert res["stack.F"][-1] == pytest.approx(0, abs=1e-3 * PHI * 150)


def test_blocked_force_is_phi_u():
    res = driven("top: {type: fixed}")
    assert res["stack.F"][-1] == pytest.approx(PHI * 150, rel=5e-3)
    assert res["stack.x"][-1] == 0


def test_charge_drawn_is_c_u_plus_phi_x():
    res = driven("top: {type: mass, m: 10 g}")
    i = res["wire.i"]
    drawn = np.sum(0.5 * (i[1:] + i[:-1]) * np.diff(res.time))  # what the wire delivered
    expected = C * 150 + PHI * (PHI * 150 / K)
    assert drawn == pytest.approx(expected, rel=5e-3)
    assert res["stack.q"][-1] == pytest.approx(expected, rel=5e-3)
    # the mechanical share is visible: without phi x the charge would be 5 % lower
    assert PHI * PHI * 150 / K / (C * 150) > 0.01


def test_voltage_pulse_is_a_trapezoid():
    res = run("""
    components:
      drive: {type: voltage_pulse, V_max: 150 V, t_start: 0.1 ms, t_rise: 0.1 ms,
              t_hold: 0.3 ms, t_fall: 0.2 ms}
      load:  {type: resistor, R: 100 ohm}
      gnd:   {type: ground}
    connections:
      - [drive.p, load.p]
      - [load.n, drive.n, gnd.pin]
    """, t_end=1e-3, dt=1e-5)
    t = res.time
    expected = 150 * (np.clip((t - 1e-4) / 1e-4, 0, 1) - np.clip((t - 5e-4) / 2e-4, 0, 1))
    assert np.allclose(res["load.u"], expected, rtol=1e-9, atol=1e-9)
