"""The nozzle: the holes' discharge coefficient follows the lift history of D10–D13 with the
breakpoints of D11–D12, relative to the nozzle; the pressure force between needle and nozzle
(D32, D34)."""

import math

import numpy as np
import pytest

from tests.conftest import CONSTANT_FLUID, E0, PREF, RHO0, run

XI0, XIM, MU_D0, MU_DM, TAU = 60e-6, 250e-6, 0.5, 0.7, 0.1e-3
MU_S = [[0.0, 0.6], [300e-6, 0.9]]  # steady curve (upper bound)


def mu_d(xi):
    """D10 by hand."""
    xi = np.asarray(xi)
    return np.where(xi < XI0, MU_D0 * np.sin(np.pi * np.maximum(xi, 0) / (2 * XI0)),
                    MU_D0 + (MU_DM - MU_D0) * (xi - XI0) / (XIM - XI0))


def mu_s(xi):
    return np.interp(xi, [MU_S[0][0], MU_S[1][0]], [MU_S[0][1], MU_S[1][1]])


def driven(needle: str, nozzle: str | None = None, **kwargs):
    """The holes between an 80 MPa sac and a 5 MPa cylinder, the needle moved along the
    position table ``needle`` (and the nozzle along ``nozzle``)."""
    body = "" if nozzle is None else f"\n      nozzle: {{type: position_source, x: {nozzle}}}"
    link = "" if nozzle is None else "\n      - [holes.body, nozzle.flange]"
    return run(f"""
    {CONSTANT_FLUID}
    components:
      sac:    {{type: pressure_source, p: 80 MPa}}
      holes:  {{type: nozzle_holes, n: 7, d: 0.14 mm, xi0: {XI0}, mu_d0: {MU_D0}, xi_M: {XIM},
               mu_dM: {MU_DM}, mu_s: {MU_S}, tau: {TAU}}}
      cyl:    {{type: pressure_source, p: 5 MPa}}
      needle: {{type: position_source, x: {needle}}}{body}
    connections:
      - [sac.port, holes.a]
      - [holes.b, cyl.port]
      - [holes.flange, needle.flange]{link}
    """, **kwargs)


@pytest.fixture(scope="module")
def cycle():
    # open to xi_M over 0.2 ms, dwell 0.5 ms, close to 0.1 xi_M over 0.2 ms
    return driven(f"[[0, 0], [0.2 ms, {XIM}], [0.7 ms, {XIM}], [0.9 ms, {0.1 * XIM}]]",
                  t_end=1.2e-3, dt=1e-6, rtol=1e-8)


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


def test_a_seated_needle_resets_the_history_however_it_shakes():
    """Seated (xi <= 0) there is no lift history: the coefficient returns to D10's value at zero
    clearance, 0, within a few tau_track (1 us), and stays there while the needle rests in its
    seat (which would count as a dwell, relaxing to the steady curve's 0.6) and while it shakes
    there at 50 mm/s (50 times v_eps: opening and closing phases); the next opening starts again
    on the transient curve."""
    shake = ", ".join(f"[{0.6 + 0.01 * k} ms, {-1e-6 if k % 2 else -0.5e-6}]" for k in range(1, 21))
    res = driven(f"[[0, 0], [0.2 ms, {XIM}], [0.3 ms, {XIM}], [0.45 ms, -1 um], [0.6 ms, -1 um], "
                 f"{shake}, [0.9 ms, {XIM}]]", t_end=0.9e-3, dt=1e-6, rtol=1e-8)
    t, xi, mu = res.time, res["holes.xi"], res["holes.mu_h"]
    assert mu[np.searchsorted(t, 0.3e-3)] > 0.7  # the history of the first lift
    seated = (t > 0.47e-3) & (t < 0.8e-3)
    assert np.all(xi[seated] <= 0)
    assert np.max(np.abs(mu[seated])) < 1e-6
    reopening = (t > 0.81e-3) & (t < 0.9e-3) & (xi < 0.9 * XI0) & (xi > 2e-6)
    assert reopening.sum() > 10
    assert np.allclose(mu[reopening], mu_d(xi[reopening]), atol=2e-3)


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


# --- D11–D12: the breakpoints of the transient curve follow the rail pressure ---------------
K1, K2, K3, K4 = 1.59e-12, 364e-6, 0.25e-12, 25e-6  # [m/Pa], [m], [m/Pa], [m]


def _opening_at(p_rail: float):
    """The needle opened along a slow ramp; mu_h follows the transient curve (D10)."""
    return run(f"""
    {CONSTANT_FLUID}
    components:
      sac:    {{type: pressure_source, p: 80 MPa}}
      holes:  {{type: nozzle_holes, n: 7, d: 0.14 mm, p_r0: {p_rail}, K1: {K1}, K2: {K2},
               K3: {K3}, K4: {K4}, mu_d0: {MU_D0}, mu_dM: {MU_DM}, mu_s: {MU_S}, tau: {TAU}}}
      cyl:    {{type: pressure_source, p: 5 MPa}}
      needle: {{type: position_source, x: [[0, 0], [0.5 ms, 0.3 mm]]}}
    connections:
      - [sac.port, holes.a]
      - [holes.b, cyl.port]
      - [holes.flange, needle.flange]
    """, t_end=0.5e-3, dt=0.5e-6, rtol=1e-8)


@pytest.mark.parametrize("p_rail", [80e6, 140e6])
def test_the_sine_of_d10_peaks_at_the_xi0_of_d12(p_rail):
    """While the needle opens mu_h is mu_d(xi): its sine part rises with a slope that vanishes
    at xi0 = K3 p_r0 + K4 (D12), where the linear part takes over; the linear part would reach
    mu_dM at xi_M = K1 p_r0 + K2 (D11). Read off the trajectory, not the component's outputs."""
    res = _opening_at(p_rail)
    xi, mu = res["holes.xi"], res["holes.mu_h"]
    slope = np.gradient(mu, xi)
    rising = (xi > 2e-6) & (xi < 0.3e-3)
    # the slope of the sine falls to its minimum (the kink) at xi0
    kink = xi[rising][np.argmin(slope[rising][: np.searchsorted(xi[rising], 0.2e-3)])]
    assert kink == pytest.approx(K3 * p_rail + K4, abs=2e-6)
    # the linear part: its slope gives xi_M where it would reach mu_dM
    lin = (xi > K3 * p_rail + K4 + 10e-6) & (xi < 0.3e-3)
    fit = np.polyfit(xi[lin], mu[lin], 1)
    assert (MU_DM - fit[1]) / fit[0] == pytest.approx(K1 * p_rail + K2, rel=2e-3)


def test_holes_clearance_is_relative_to_the_nozzle():
    """Needle and nozzle moved together: the clearance, and so the coefficient, stays put."""
    res = driven("[[0, 100 um], [0.2 ms, 60 um]]", nozzle="[[0, 0], [0.2 ms, -40 um]]",
                 t_end=0.2e-3, dt=1e-5, rtol=1e-8)
    assert np.allclose(res["holes.xi"], 100e-6, atol=1e-12)


# --- D32, D34: the pressure force between needle and nozzle --------------------------------
D_GUIDE, D_BAND, D_SEAT = 4.0e-3, 2.6e-3, 2.4e-3
S_N, S_S = math.pi / 4 * D_GUIDE**2, math.pi / 4 * D_SEAT**2
NEEDLE = f"{{type: needle_pressure, d_guide: {D_GUIDE}, d_band: {D_BAND}, d_seat: {D_SEAT}}}"


def test_a_seated_needle_opens_at_the_pressure_its_spring_balances():
    """Textbook opening pressure of a spring-loaded needle valve: seated, the delivery pressure
    acts on the guide section outside the sealing line and the sac pressure inside it, so the
    needle lifts at p_D = (F0 - p_S S_S) / (S_n - S_S). The delivery pressure rises slowly."""
    f0, p_sac = 900.0, 5e6
    res = run(f"""
    {CONSTANT_FLUID}
    components:
      feed:   {{type: pressure_source, p: [[0, 100 MPa], [2 ms, 120 MPa]]}}
      deliv:  {{type: chamber, volume: 100 mm^3, p0: 100 MPa}}
      sac_s:  {{type: pressure_source, p: {p_sac}}}
      sac:    {{type: chamber, volume: 1 mm^3, p0: {p_sac}}}
      force:  {NEEDLE}
      needle: {{type: mass, m: 3 g}}
      seat:   {{type: contact, k: 2e8, c: 1500, delta_t: 0.1 um}}
      spring: {{type: spring, k: 1 kN/m, preload: {f0}}}
      damp:   {{type: damper, c: 200}}
      ground: {{type: fixed}}
    connections:
      - [feed.port, deliv.port, force.delivery]
      - [sac_s.port, sac.port, force.sac]
      - [force.needle, needle.flange, seat.flange_b, spring.flange_a, damp.flange_a]
      - [seat.flange_a, spring.flange_b, damp.flange_b, ground.flange]
    simulation: {{initialize: static}}
    """, t_end=2e-3, dt=1e-6, rtol=1e-8)
    p_open = (f0 - p_sac * S_S) / (S_N - S_S)
    k = np.argmax(res["force.xi"] > 0.0)
    assert res["deliv.p"][k] == pytest.approx(p_open, rel=2e-3)
    assert res["force.gamma"][0] == 0


def test_one_pressure_all_round_pushes_the_guide_section_and_does_the_work_p_dv():
    """With the sac and the delivery chamber at one pressure the needle feels p S_n whatever
    the band does (hydrostatics); and over a sweep through the band, with the two chambers at
    different pressures, the force does exactly the work the pressures do on the swept
    volumes: int F_S dxi = sum int p dV, and the nozzle takes the reaction."""
    def sweep(p_sac):
        return run(f"""
        {CONSTANT_FLUID}
        components:
          feed:   {{type: pressure_source, p: 100 MPa}}
          deliv:  {{type: chamber, volume: 100 mm^3, p0: 100 MPa}}
          sac_s:  {{type: pressure_source, p: {p_sac}}}
          sac:    {{type: chamber, volume: 1 mm^3, p0: {p_sac}}}
          force:  {NEEDLE}
          needle: {{type: position_source, x: [[0, -20 um], [1 ms, 20 um]]}}
          nozzle: {{type: mass, m: 10 g}}
          holder: {{type: spring, k: 1e8}}
          loss:   {{type: damper, c: 1400}}
          ground: {{type: fixed}}
        connections:
          - [feed.port, deliv.port, force.delivery]
          - [sac_s.port, sac.port, force.sac]
          - [force.needle, needle.flange]
          - [force.nozzle, nozzle.flange, holder.flange_b, loss.flange_b]
          - [holder.flange_a, loss.flange_a, ground.flange]
        simulation: {{initialize: static}}
        """, t_end=1e-3, dt=2e-6, rtol=1e-9)

    same = sweep(100e6)
    assert np.allclose(same["force.F_S"], 100e6 * S_N, rtol=1e-9)
    res = sweep(10e6)
    xi, force = res["force.xi"], res["force.F_S"]
    work = np.sum(0.5 * (force[1:] + force[:-1]) * np.diff(xi))
    # the chambers' fluid volumes change by the needle's swept volumes only
    swept = {"sac": res["node[sac_s.port].m"], "delivery": res["node[feed.port].m"]}
    p_of = {"sac": 10e6, "delivery": 100e6}
    rho = {port: RHO0 * math.exp((p_of[port] - PREF) / E0) for port in p_of}
    volume_work = sum(p_of[port] * (swept[port][-1] - swept[port][0]) / rho[port] for port in p_of)
    assert work == pytest.approx(volume_work, rel=1e-5)  # (trapezoid over 500 steps)
    assert work > 0
    # and the band moved from p_D to p_S: the force fell by (p_D - p_S) S_band as it opened
    s_band = math.pi / 4 * (D_BAND**2 - D_SEAT**2)
    assert force[0] - force[-1] == pytest.approx(90e6 * s_band, rel=1e-9)
    # Newton's third law: the nozzle, held by its spring, is pushed down by F_S
    assert res["nozzle.x"][-1] == pytest.approx(-force[-1] / 1e8, rel=1e-4)


def seated_sac(mu_seated: str):
    """A sac of 0.4 mm^3 left at 30 MPa behind a seated needle that rises inside its seat's
    compliance (from 5 to 1 um pressed in, as a seat unloads before lift-off), its holes open
    to a 4 MPa cylinder."""
    return run(f"""
    {CONSTANT_FLUID}
    components:
      sac:    {{type: chamber, volume: 0.4 mm^3, p0: 30 MPa}}
      holes:  {{type: nozzle_holes, n: 7, d: 0.14 mm, xi0: {XI0}, mu_d0: {MU_D0}, xi_M: {XIM},
               mu_dM: {MU_DM}, mu_s: {MU_S}, tau: {TAU}{mu_seated}}}
      cyl:    {{type: pressure_source, p: 4 MPa}}
      needle: {{type: position_source, x: [[0, -5 um], [0.1 ms, -1 um]]}}
    connections:
      - [sac.port, holes.a]
      - [holes.b, cyl.port]
      - [holes.flange, needle.flange]
    """, t_end=0.1e-3, dt=1e-7, rtol=1e-8)


def test_seated_holes_let_the_sac_settle_to_the_cylinder_with_their_own_coefficient():
    res = seated_sac(", mu_seated: 0.7")
    p, q = res["sac.p"], res["holes.q"]
    # the orifice law with mu 0.7 over the seven holes, by hand, at the first instants
    k = 5
    dp = p[k] - 4e6
    rho = RHO0 * math.exp((p[k] - PREF) / E0)
    assert q[k] == pytest.approx(0.7 * 7 * math.pi / 4 * 0.14e-3**2 * math.sqrt(2 * dp / rho), rel=2e-3)
    assert p[-1] == pytest.approx(4e6, rel=1e-3)  # the sac has emptied into the cylinder


def test_without_a_seated_coefficient_d10_cuts_the_sac_off_while_the_needle_rises():
    # rising, mu_h is locked on D10's mu_d, which is zero at zero clearance and below it
    res = seated_sac("")
    assert res["holes.mu_h"][-1] < 1e-3
    assert res["sac.p"][-1] > 25e6
