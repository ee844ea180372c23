"""Electrical components: an RC circuit against its exponential, Kirchhoff's laws."""

import math

import numpy as np

from tests.conftest import run

RC = """
components:
  supply: {type: voltage_source, V: 12 V}
  r:      {type: resistor, R: 100 ohm}
  c:      {type: capacitor, C: 10 uF}
  gnd:    {type: ground}
connections:
  - [supply.p, r.p]
  - [r.n, c.p]
  - [c.n, supply.n, gnd.pin]
"""


def test_rc_charging_follows_the_exponential():
    res = run(RC, t_end=5e-3, dt=1e-5, rtol=1e-8)
    tau = 100 * 10e-6
    # the capacitor's voltage is the only quantity under IDAS's error control (rtol 1e-8 on
    # its 10 V nominal: 1e-7 V a step); the global error stays within ten of that
    assert np.allclose(res["c.u"], 12 * (1 - np.exp(-res.time / tau)), rtol=1e-6, atol=1e-6)
    # series loop: one current, delivered by the source (negative into it)
    assert np.allclose(res["r.i"], res["c.i"], rtol=1e-9, atol=1e-12)
    assert np.allclose(res["supply.i"], -res["r.i"], rtol=1e-9, atol=1e-12)
    assert math.isclose(res["r.i"][0], 12 / 100, rel_tol=1e-6)


def test_current_source_into_resistor_obeys_ohm():
    res = run("""
    components:
      src: {type: current_source, I: 0.5 A}
      r:   {type: resistor, R: 8 ohm}
      gnd: {type: ground}
    connections:
      - [src.n, r.p]
      - [r.n, src.p, gnd.pin]
    """, t_end=1e-3)
    assert math.isclose(res["r.u"][-1], 4.0, rel_tol=1e-9)
    assert math.isclose(res["src.u"][-1], -4.0, rel_tol=1e-9)
