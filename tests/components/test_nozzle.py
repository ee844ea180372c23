"""Nozzle holes: the discharge coefficient follows the lift history of D10–D13."""

import math

import numpy as np
import pytest

from tests.conftest import CONSTANT_FLUID, run

XI0, XIM, MU_D0, MU_DM, TAU = 60e-6, 250e-6, 0.5, 0.7, 0.1e-3
MU_S = [[0.0, 0.6], [300e-6, 0.9]]  # steady curve (upper bound)


def mu_d(xi):
    """D10 by hand."""
    xi = np.asarray(xi)
    return np.where(xi < XI0, MU_D0 * np.sin(np.pi * np.maximum(xi, 0) / (2 * XI0)),
                    MU_D0 + (MU_DM - MU_D0) * (xi - XI0) / (XIM - XI0))


def mu_s(xi):
    return np.interp(xi, [MU_S[0][0], MU_S[1][0]], [MU_S[0][1], MU_S[1][1]])


@pytest.fixture(scope="module")
def cycle():
    # open to xi_M over 0.2 ms, dwell 0.5 ms, close to 0.1 xi_M over 0.2 ms
    return run(f"""
    {CONSTANT_FLUID}
    components:
      sac:    {{type: pressure_source, p: 80 MPa}}
      holes:  {{type: nozzle_holes, n: 7, d: 0.14 mm, xi0: {XI0}, mu_d0: {MU_D0}, xi_M: {XIM},
               mu_dM: {MU_DM}, mu_s: {MU_S}, tau: {TAU}}}
      cyl:    {{type: pressure_source, p: 5 MPa}}
      needle: {{type: position_source,
               x: [[0, 0], [0.2 ms, {XIM}], [0.7 ms, {XIM}], [0.9 ms, {0.1 * XIM}]]}}
    connections:
      - [sac.port, holes.a]
      - [holes.b, cyl.port]
      - [holes.flange, needle.flange]
    """, t_end=1.2e-3, dt=1e-6, rtol=1e-8)


def test_opening_follows_the_transient_curve(cycle):
    t, xi, mu = cycle.time, cycle["holes.xi"], cycle["holes.mu_h"]
    opening = (t > 0.01e-3) & (t < 0.195e-3)
    assert np.allclose(mu[opening], mu_d(xi[opening]), atol=2e-3)


def test_dwell_approaches_the_steady_curve_with_tau(cycle):
    t, mu = cycle.time, cycle["holes.mu_h"]
    start, target = MU_DM, mu_s(XIM)
    for after in (TAU, 2 * TAU, 4 * TAU):
        k = np.searchsorted(t, 0.2e-3 + after)
        expected = start + (target - start) * (1 - math.exp(-after / TAU))
        assert mu[k] == pytest.approx(expected, abs=0.01 * (target - start))


def test_closing_keeps_the_value_reached(cycle):
    t, mu = cycle.time, cycle["holes.mu_h"]
    reached = mu[np.searchsorted(t, 0.7e-3)]
    closing = (t > 0.705e-3) & (t < 0.895e-3)
    assert np.max(np.abs(mu[closing] - reached)) < 1e-4
    assert cycle["holes.xi"][-1] == pytest.approx(0.1 * XIM)


def test_flow_uses_the_coefficient_in_use(cycle):
    area = 7 * math.pi / 4 * 0.14e-3**2
    rho = 830 * math.exp((80e6 - 1e5) / 1.5e9)
    k = np.searchsorted(cycle.time, 0.5e-3)
    expected = cycle["holes.mu_h"][k] * area * math.sqrt(2 * rho * 75e6)
    assert cycle["holes.mdot"][k] == pytest.approx(expected, rel=1e-9)


def test_hole_friction_follows_d5_d6_and_penalises_small_holes():
    """Equal total area, 4 holes against 16: the smaller holes have the larger l/d and the
    lower Reynolds number, so their friction 1/mu^2 = 1/mu_h^2 + f l/d takes more."""
    def run_holes(n: int):
        d = math.sqrt(4 * 0.1e-6 / (math.pi * n))
        res = run(f"""
        {CONSTANT_FLUID}
        components:
          sac:    {{type: pressure_source, p: 80 MPa}}
          holes:  {{type: nozzle_holes, n: {n}, d: {d}, l: 1 mm, xi0: {XI0}, mu_d0: {MU_D0},
                   xi_M: {XIM}, mu_dM: {MU_DM}, mu_s: {MU_S}, tau: {TAU}}}
          cyl:    {{type: pressure_source, p: 5 MPa}}
          needle: {{type: position_source, x: [[0, 0], [0.2 ms, {XIM}]]}}
        connections:
          - [sac.port, holes.a]
          - [holes.b, cyl.port]
          - [holes.flange, needle.flange]
        """, t_end=0.2e-3, dt=1e-5, rtol=1e-8)
        return res, d

    res, d = run_holes(4)
    mu_h, mu = res["holes.mu_h"][-1], res["holes.mu"][-1]
    rho = 830 * math.exp((80e6 - 1e5) / 1.5e9)
    reynolds = mu_h * math.sqrt(2 * 75e6 / rho) * d / 2.5e-6
    f = max(64 / reynolds, 0.316 * reynolds**-0.25)
    assert mu == pytest.approx(1 / math.sqrt(1 / mu_h**2 + f * 1e-3 / d), rel=1e-6)
    small, _ = run_holes(16)
    assert small["holes.mdot"][-1] < res["holes.mdot"][-1]


def _holes_at_full_lift(p_out: float, r: str) -> dict:
    """The needle held at xi_M long enough for mu_h to settle on the steady curve (0.9)."""
    return run(f"""
    {CONSTANT_FLUID}
    components:
      sac:    {{type: pressure_source, p: 80 MPa}}
      holes:  {{type: nozzle_holes, n: 7, d: 0.14 mm, xi0: {XI0}, mu_d0: {MU_D0}, xi_M: {XIM},
               mu_dM: {MU_DM}, mu_s: [[0, 0.9], [1 mm, 0.9]], tau: 20 us {r}}}
      cyl:    {{type: pressure_source, p: {p_out}}}
      needle: {{type: position_source, x: [[0, 0], [0.05 ms, {XIM}]]}}
    connections:
      - [sac.port, holes.a]
      - [holes.b, cyl.port]
      - [holes.flange, needle.flange]
    """, t_end=0.4e-3, dt=1e-5, rtol=1e-8)


def test_sharp_holes_choke_and_their_flow_no_longer_follows_the_back_pressure():
    """With a sharp inlet (r/d = 0.05) the vena contracta of a 75 MPa jet falls below the vapour
    pressure: the flow is set by p_u - p_v alone (the same for 5 and 1 MPa downstream), and
    is the contracted jet's, mu_vc A sqrt(2 rho (p_u - p_v)) with mu_vc = 0.687 (D7)."""
    sharp = [_holes_at_full_lift(p, ", r: 7 um")["holes.mdot"][-1] for p in (5e6, 1e6)]
    assert sharp[0] == pytest.approx(sharp[1], rel=1e-6)
    rho = 830 * math.exp((80e6 - 1e5) / 1.5e9)
    area = 7 * math.pi / 4 * 0.14e-3**2
    mu_vc = 1 / math.sqrt(1 / 0.61**2 - 11.4 * 0.05)
    assert sharp[0] == pytest.approx(mu_vc * area * math.sqrt(2 * rho * (80e6 - 2e3)), rel=1e-4)
    # a well rounded inlet (r/d = 0.2: no contraction) leaves the coefficient of D13 alone,
    # and then the flow does follow the back pressure
    rounded = _holes_at_full_lift(5e6, ", r: 28 um")
    plain = _holes_at_full_lift(5e6, "")
    assert rounded["holes.mdot"][-1] == pytest.approx(plain["holes.mdot"][-1], rel=1e-9)
    assert rounded["holes.mdot"][-1] == pytest.approx(
        0.9 * area * math.sqrt(2 * rho * 75e6), rel=1e-3)
