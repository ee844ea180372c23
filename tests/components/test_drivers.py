"""Drive sources: the peak-and-hold regulator on an R-L load."""

import numpy as np
import pytest

from tests.conftest import run

N, R_M, R_COIL = 32, 8e6, 0.3
L = N**2 / R_M  # 128 uH


def drive(v_supply: float, k: float):
    return run(f"""
    components:
      driver: {{type: peak_and_hold, i_peak: 15 A, t_peak: 0.3 ms, i_hold: 8 A, ET: 0.7 ms,
                t_start: 0.1 ms, V_supply: {v_supply}, V_min: -{v_supply}, K: {k}}}
      wind:   {{type: coil, N: {N}, R: {R_COIL}}}
      path:   {{type: reluctance, R: {R_M}}}
      gnd:    {{type: ground}}
      mgnd:   {{type: magnetic_ground}}
    connections:
      - [driver.p, wind.p]
      - [wind.n, driver.n, gnd.pin]
      - [wind.m_p, path.m_p]
      - [path.m_n, wind.m_n, mgnd.m]
    """, t_end=1.2e-3, dt=1e-6, rtol=1e-8)


def test_current_follows_the_peak_and_hold_reference():
    res = drive(48.0, 1000.0)
    t, i = res.time, res["wind.i"]
    # a proportional regulator holds i_ref - i = R i / K
    assert i[np.searchsorted(t, 0.35e-3)] == pytest.approx(15 / (1 + R_COIL / 1000), rel=1e-3)
    assert i[np.searchsorted(t, 0.75e-3)] == pytest.approx(8 / (1 + R_COIL / 1000), rel=1e-3)
    assert abs(i[-1]) < 1e-3  # quenched after the energising time
    assert np.all(np.abs(i[t < 0.1e-3]) < 1e-9)


def test_supply_voltage_limits_the_current_rise():
    res = drive(24.0, 1000.0)
    t, i = res.time, res["wind.i"]
    rising = (t > 0.1e-3) & (t < 0.15e-3)  # below i_peak: the driver gives its full 24 V
    assert np.all(i[rising] < 15 * 0.95)
    expected = 24.0 / R_COIL * (1 - np.exp(-(t[rising] - 0.1e-3) * R_COIL / L))
    assert np.allclose(i[rising], expected, rtol=5e-3, atol=1e-3)
