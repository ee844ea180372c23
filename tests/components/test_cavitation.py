"""Cavitating orifice (D5–D9) at a hand-computed point and over a sweep of back pressure."""

import math

import numpy as np
import pytest

from tests.conftest import CONSTANT_FLUID, E0, NU0, PREF, RHO0, run

P_V = 2e3  # the constant fluid's default vapour pressure


def rho(p: float) -> float:
    return RHO0 * math.exp((p - PREF) / E0)


def hole(r_d: float, k_i: str = "", p_down: str = "1 MPa"):
    return run(f"""
    {CONSTANT_FLUID}
    components:
      up:   {{type: pressure_source, p: 30 MPa}}
      hole: {{type: cavitating_orifice, d: 0.25 mm, l: 1 mm, r_d: {r_d}{k_i}}}
      down: {{type: pressure_source, p: {p_down}}}
    connections:
      - [up.port, hole.a]
      - [hole.b, down.port]
    """, t_end=1e-3, dt=2e-6)


def d5(dp: float, k_i: float, d: float = 0.25e-3, length: float = 1e-3) -> float:
    """1/mu^2 = K_I + f l/d + 1 with f = max(64/Re, 0.316 Re^-0.25), solved by iteration."""
    density = rho(30e6)
    mu = 0.7
    for _ in range(200):
        re = mu * math.sqrt(2 * dp / density) * d / NU0
        f = max(64 / re, 0.316 * re**-0.25)
        mu = 1 / math.sqrt(k_i + f * length / d + 1)
    return mu


def test_choked_hole_matches_d9_at_a_hand_computed_point():
    res = hole(0.02, ", K_I: 0.28")
    dp = 30e6 - 1e6
    mu = d5(dp, 0.28)
    mu_vc = 1 / math.sqrt(1 / 0.61**2 - 11.4 * 0.02)
    p_vc = 30e6 - (mu / mu_vc) ** 2 * dp
    assert p_vc < P_V  # so D9 applies
    mu9 = mu_vc * math.sqrt((30e6 - P_V) / dp)
    area = math.pi / 4 * 0.25e-3**2
    # D6's corner is rounded (components.hydraulic.friction_over_laminar): at this Re (~2e4)
    # the friction is 0.03 % above D6's max, which moves mu by 1e-5
    assert res["hole.mu_d5"][-1] == pytest.approx(mu, rel=3e-5)
    assert res["hole.mu"][-1] == pytest.approx(mu9, rel=1e-6)
    assert res["hole.mdot"][-1] == pytest.approx(mu9 * area * math.sqrt(2 * rho(30e6) * dp),
                                                 rel=1e-6)
    assert res["hole.cavitating"][-1] == 1


def test_inlet_loss_defaults_to_munsons_value():
    with_default = hole(0.02)
    given = hole(0.02, ", K_I: 0.28")
    assert with_default["hole.mu_d5"][-1] == pytest.approx(given["hole.mu_d5"][-1], rel=1e-9)


SWEEP = "[[0 ms, 29.9 MPa], [1 ms, 0.1 MPa]]"


def test_sharp_inlet_chokes_and_its_discharge_coefficient_falls():
    res = hole(0.02, p_down=SWEEP)
    dp, mu, mdot = res["hole.dp"], res["hole.mu"], res["hole.mdot"]
    choked = res["hole.cavitating"] == 1
    assert choked.any() and not choked[0]
    onset = np.argmax(choked)
    # past choking, Q/Q0 (= mu) keeps falling as the pressure drop grows ...
    assert np.all(np.diff(mu[onset + 1:]) < 0)
    assert mu[-1] < 0.9 * mu[onset]
    # ... because the flow itself no longer grows: it is fixed by p_u - p_v (D9)
    assert np.ptp(mdot[onset + 1:]) < 1e-6 * mdot[-1]
    assert np.all(np.diff(dp) > 0)


def test_rounded_inlet_does_not_cavitate_and_flow_rises_monotonically():
    res = hole(0.2, p_down=SWEEP)
    assert not np.any(res["hole.cavitating"] == 1)
    assert np.all(np.diff(res["hole.mdot"]) > 0)
    assert np.all(np.diff(res["hole.mu"]) > 0)  # Re grows, friction falls


def test_a_creeping_flow_is_hagen_poiseuille():
    """At a pressure drop of a few pascal D5–D6 reduce to laminar pipe friction: the hole passes
    Q = pi d^4 dp / (128 mu l), and the law stays regular through zero flow."""
    res = run(f"""
    {CONSTANT_FLUID}
    components:
      up:   {{type: pressure_source, p: [[0, 1 bar], [1 ms, 1.00005 bar]]}}
      hole: {{type: cavitating_orifice, d: 0.25 mm, l: 5 mm, r_d: 0.2}}
      down: {{type: pressure_source, p: 1 bar}}
    connections:
      - [up.port, hole.a]
      - [hole.b, down.port]
    """, t_end=1e-3, dt=1e-4)
    mu = RHO0 * NU0  # the constant fluid at 1 bar
    poiseuille = math.pi * (0.25e-3) ** 4 * 5.0 / (128 * mu * 5e-3)
    assert res["hole.q"][0] == 0
    assert res["hole.q"][-1] == pytest.approx(poiseuille, rel=1e-3)
