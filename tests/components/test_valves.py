"""Poppet valves: flow-area geometry, seated pressure force, jet force, all by hand."""

import math

import numpy as np
import pytest

from tests.conftest import CONSTANT_FLUID, E0, PREF, RHO0, run


def rho(p: float) -> float:
    return RHO0 * math.exp((p - PREF) / E0)


def lifted(valve: str, x_from: float, x_to: float, p_a: str = "5 MPa", p_b: str = "1 bar"):
    return run(f"""
    {CONSTANT_FLUID}
    components:
      up:    {{type: pressure_source, p: {p_a}}}
      valve: {valve}
      down:  {{type: pressure_source, p: {p_b}}}
      lift:  {{type: position_source, x: [[0 s, {x_from}], [1 ms, {x_to}]]}}
    connections:
      - [up.port, valve.a]
      - [valve.b, down.port]
      - [valve.flange, lift.flange]
    """, t_end=1e-3, dt=2e-6)


BALL = "{type: ball_poppet, D_b: 3 mm, theta: 45 deg, D_S: 1.5 mm, cd: 0.7}"


def test_ball_poppet_area_grows_from_zero_and_is_capped_by_the_throat():
    res = lifted(BALL, -0.05e-3, 0.45e-3)
    x = -0.05e-3 + 0.5e-3 * res.time / 1e-3
    s = c = math.sqrt(0.5)
    # the gap between ball and cone, by geometry: width x sin(theta) normal to the cone, on a
    # frustum from the contact circle (radius R cos(theta)) outwards by x sin(theta) cos(theta)
    r_contact = 1.5e-3 * c
    curtain = 2 * np.pi * (r_contact + np.maximum(x, 0) * s * c / 2) * np.maximum(x, 0) * s
    throat = math.pi / 4 * 1.5e-3**2
    assert np.allclose(res["valve.A"], np.minimum(curtain, throat), rtol=1e-9, atol=1e-18)
    assert np.all(res["valve.A"][x <= 0] == 0)
    assert np.all(res["valve.mdot"][x <= 0] == 0)
    x_crit = res["valve.x_crit"][0]
    assert 2 * np.pi * (r_contact + x_crit * s * c / 2) * x_crit * s == pytest.approx(throat)
    near = np.abs(x - x_crit) < 2e-6
    assert np.allclose(res["valve.A"][near], throat, rtol=1e-2)  # continuous at x_crit
    assert np.max(res["valve.A"]) == pytest.approx(throat, rel=1e-12)


def test_closed_ball_poppet_force_is_pressure_times_seated_area():
    res = lifted(BALL, -1e-6, -1e-6, p_a="20 MPa", p_b="2 MPa")
    seated = math.pi / 4 * (3e-3 * math.cos(math.pi / 4)) ** 2
    assert res["valve.F"][-1] == pytest.approx(18e6 * seated, rel=1e-9)
    assert res["valve.F_jet"][-1] == 0.0


def test_ball_poppet_jet_force_closes_with_mdot_times_jet_velocity():
    res = lifted(BALL, 0.02e-3, 0.02e-3, p_a="10 MPa", p_b="1 bar")
    dp = 10e6 - 1e5
    s = c = math.sqrt(0.5)
    area = 2 * np.pi * (1.5e-3 * c + 0.02e-3 * s * c / 2) * 0.02e-3 * s
    mdot = 0.7 * area * math.sqrt(2 * rho(10e6) * dp)
    jet_velocity = math.sqrt(2 * dp / rho(10e6))  # Bernoulli at the vena contracta
    expected = -mdot * jet_velocity * math.cos(math.pi / 4)
    assert res["valve.mdot"][-1] == pytest.approx(mdot, rel=1e-6)
    assert res["valve.F_jet"][-1] == pytest.approx(expected, rel=1e-6)
    assert res["valve.F_jet"][-1] < 0


def test_ball_poppet_pushes_its_flange_in_the_opening_direction():
    res = lifted(BALL.replace("}", ", orientation: -1}"), 1e-6, 1e-6, p_a="20 MPa")
    # orientation -1: opening is -x, so the pressure force on the flange points to -x
    assert res["valve.lift"][-1] == pytest.approx(-1e-6)
    assert res["valve.F"][-1] > 0


CONE = "{type: cone_poppet, D_seat: 2 mm, alpha: 30 deg, A_throat: 0.4 mm^2, cd: 0.75}"


def test_cone_poppet_curtain_is_the_gap_frustum_and_is_capped():
    res = lifted(CONE, 0.0, 0.3e-3)
    x = 0.3e-3 * res.time / 1e-3
    s, c = 0.5, math.sqrt(3) / 2
    # width x sin(alpha), frustum from the seat line (radius D/2) inwards by x sin cos
    curtain = 2 * np.pi * (1e-3 - x * s * c / 2) * x * s
    assert np.allclose(res["valve.A"], np.minimum(curtain, 0.4e-6), rtol=1e-9, atol=1e-18)
    assert res["valve.A"][0] == 0
    assert res["valve.F"][0] == pytest.approx((5e6 - 1e5) * math.pi / 4 * 2e-3**2, rel=1e-9)


def test_orientation_is_plus_or_minus_one_even_as_a_late_override():
    from injnet.core.errors import CircuitError
    from tests.conftest import circuit

    text = f"""
    {CONSTANT_FLUID}
    components:
      up:    {{type: pressure_source, p: 5 MPa}}
      valve: {BALL}
      down:  {{type: tank}}
      lift:  {{type: position_source, x: 0.01 mm}}
    connections:
      - [up.port, valve.a]
      - [valve.b, down.port]
      - [valve.flange, lift.flange]
    """
    import injnet

    with pytest.raises(CircuitError, match="not one of -1, \\+1"):
        injnet.simulate(circuit(text), t_end=1e-5, overrides={"valve.orientation": 0.5})
