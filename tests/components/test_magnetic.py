"""Solenoid and flux tubes: inductance from D24–D26 by hand, L/R time constant, the energy
balance of a full drive cycle, the direction of the force, and saturation."""

import math

import numpy as np
import pytest

from tests.conftest import run

MU0 = 4e-7 * math.pi
GEOMETRY = dict(N=32, R=0.3, A1=30e-6, A2=40e-6, g10=220e-6, g20=220e-6,
                d3_e=5.1e-3, d3_i=5.0e-3, t3=0.65e-3, d4_e=8.1e-3, d4_i=8.0e-3, t4=1.5e-3,
                d5_e=12.05e-3, d5_i=12.0e-3, t5=0.05e-3)
SOLENOID = "{type: solenoid, " + ", ".join(f"{k}: {v}" for k, v in GEOMETRY.items())


def reluctance(gap: float) -> float:
    """D24–D26 by hand, both axial gaps equal to ``gap``."""
    g = GEOMETRY
    r1, r2 = gap / (MU0 * g["A1"]), gap / (MU0 * g["A2"])
    r3, r4, r5 = (math.log(g[f"d{j}_e"] / g[f"d{j}_i"]) / (2 * math.pi * MU0 * g[f"t{j}"])
                  for j in (3, 4, 5))
    r34 = 1 / (1 / r3 + 1 / r4)
    return r1 + 1 / (1 / r2 + 1 / (r5 + r34))


def held(extra: str = "", volts: float = 12.0, t_end: float = 3e-3, gap: float = 220e-6,
         dt: float = 1e-6):
    """The solenoid with its armature held at ``gap``, a voltage step applied."""
    geometry = ", ".join(f"{k}: {v}" for k, v in {**GEOMETRY, "g10": gap, "g20": gap}.items())
    return run(f"""
    components:
      supply: {{type: voltage_source, V: [[0, 0], [1 us, {volts}]]}}
      coil:   {{type: solenoid, {geometry}{extra}}}
      gnd:    {{type: ground}}
      arm:    {{type: fixed}}
      stator: {{type: fixed}}
    connections:
      - [supply.p, coil.p]
      - [coil.n, supply.n, gnd.pin]
      - [coil.flange_a, arm.flange]
      - [coil.flange_b, stator.flange]
    """, t_end=t_end, dt=dt, rtol=1e-8)


def test_held_armature_has_the_hand_computed_inductance_and_time_constant():
    res = held()
    inductance = 32**2 / reluctance(220e-6)
    assert res["coil.L"][-1] == pytest.approx(inductance, rel=1e-9)
    assert 100e-6 < inductance < 200e-6  # the order of the paper's 134 uH
    tau = inductance / 0.3
    t, i = res.time, res["coil.i"]
    i_final = 12.0 / 0.3
    # i = i_final (1 - exp(-(t - t0)/tau)): fit tau on the log of the remaining current
    mask = (t > 0.2 * tau) & (t < 3 * tau)
    slope = np.polyfit(t[mask], np.log(i_final - i[mask]), 1)[0]
    assert -1 / slope == pytest.approx(tau, rel=0.01)
    assert res["coil.F"][-1] < 0  # the held faces attract


def test_drive_cycle_closes_the_gap_and_balances_energy():
    res = run(f"""
    components:
      driver: {{type: peak_and_hold, i_peak: 18 A, t_peak: 0.25 ms, i_hold: 10 A, ET: 0.6 ms,
                t_start: 0.1 ms, V_supply: 48 V, V_min: -48 V, K: 20}}
      coil:   {SOLENOID}}}
      gnd:    {{type: ground}}
      arm:    {{type: mass, m: 3 g}}
      seat:   {{type: contact, k: 5e7, c: 100, delta_t: 10 nm}}
      base:   {{type: fixed}}
      spring: {{type: spring, k: 30 kN/m, preload: 30 N}}
      stop:   {{type: contact, gap: 40 um, k: 5e7, c: 100, delta_t: 10 nm}}
      stator: {{type: fixed}}
    connections:
      - [driver.p, coil.p]
      - [coil.n, driver.n, gnd.pin]
      - [base.flange, seat.flange_a]
      - [coil.flange_a, arm.flange, spring.flange_a, stop.flange_a, seat.flange_b]
      - [coil.flange_b, spring.flange_b, stop.flange_b, stator.flange]
    """, t_end=1.5e-3, dt=0.1e-6, rtol=1e-9)  # fine grid: u jumps at the driver corners
    t = res.time

    def integral(y):
        return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))

    x = res["arm.x"]
    assert x.max() > 35e-6  # pulled across the 40 um stroke to the stop ...
    assert x[-1] < 5e-6     # ... and back by the spring after the current is gone
    supplied = integral(res["coil.u"] * res["coil.i"])
    lost = integral(0.3 * res["coil.i"] ** 2)
    work = integral(-res["coil.F"] * res["arm.v"])   # F pushes apart; the armature closes
    stored = res["coil.W_m"][-1] - res["coil.W_m"][0]
    assert abs(supplied - lost - work - stored) < 5e-3 * supplied
    assert work > 0


def tubes(volts: float, extra: str = "", gap: str = "220 um", t_end: float = 12e-3):
    """The D26 circuit assembled from separate flux tubes (each its own saturation, the same
    convention as the solenoid), the armature held at ``gap``."""
    g = GEOMETRY
    return run(f"""
    components:
      supply: {{type: voltage_source, V: [[0, 0], [1 us, {volts}]]}}
      wind:   {{type: coil, N: 32, R: 0.3}}
      gap1:   {{type: axial_gap, A: {g['A1']}, g0: {gap}{extra}}}
      gap2:   {{type: axial_gap, A: {g['A2']}, g0: {gap}{extra}}}
      r3:     {{type: radial_gap, d_e: {g['d3_e']}, d_i: {g['d3_i']}, t: {g['t3']}{extra}}}
      r4:     {{type: radial_gap, d_e: {g['d4_e']}, d_i: {g['d4_i']}, t: {g['t4']}{extra}}}
      r5:     {{type: radial_gap, d_e: {g['d5_e']}, d_i: {g['d5_i']}, t: {g['t5']}{extra}}}
      gnd:    {{type: ground}}
      mgnd:   {{type: magnetic_ground}}
      arm:    {{type: fixed}}
      stator: {{type: fixed}}
    connections:
      - [supply.p, wind.p]
      - [wind.n, supply.n, gnd.pin]
      - [wind.m_p, gap1.m_p]
      - [gap1.m_n, gap2.m_p, r5.m_p]
      - [r5.m_n, r3.m_p, r4.m_p]
      - [gap2.m_n, r3.m_n, r4.m_n, wind.m_n, mgnd.m]
      - [gap1.flange_a, gap2.flange_a, arm.flange]
      - [gap1.flange_b, gap2.flange_b, stator.flange]
    """, t_end=t_end, dt=1e-5, rtol=1e-8)


def test_flux_tubes_assembled_by_hand_give_the_same_inductance():
    g = GEOMETRY
    res = tubes(12.0)
    phi = res["wind.Phi"][-1]
    assert phi == pytest.approx(32 * 40.0 / reluctance(220e-6), rel=1e-6)  # N i / R
    # the gap force is the energy-method value Phi^2 / (2 mu0 A)
    assert res["gap1.F"][-1] == pytest.approx(-phi**2 / (2 * MU0 * g["A1"]), rel=1e-9)


def test_saturation_holds_the_flux_near_b_star_times_the_limiting_area():
    b_star, area = 2.5, GEOMETRY["A1"]  # branch 1 carries the whole flux: it limits
    linear = held(volts=30.0, t_end=6e-3)
    saturated = held(extra=", B_sat: 2.5, l_sat: 20 mm", volts=30.0, t_end=6e-3)
    assert linear["coil.Phi"][-1] > 1.3 * b_star * area        # unsaturated: far above
    assert saturated["coil.Phi"][-1] == pytest.approx(b_star * area, rel=0.1)
    assert saturated["coil.i"][-1] == pytest.approx(100.0, rel=1e-3)  # same current, u / R


def attracted(extra: str = "") -> dict:
    """The armature held near the stator (100 um gaps) at 17 A, an injector's peak current."""
    return held(extra, volts=5.1, t_end=6e-3, gap=100e-6, dt=1e-5)


def test_every_branch_saturates_on_its_own_flux_tube():
    """D28–D29 per branch: at 17 A with the armature attracted no branch carries more than
    about B* times its own area, the thin radial bridge t5 first of all (linear, it would carry
    10 T, and the pull would be 2.6 times larger); the solenoid's Kirchhoff solution is that of
    the same circuit built from separate flux tubes; and the pull of the saturated poles stays
    below Maxwell's B*^2 A / (2 mu0) for the two gaps."""
    g, b_star = GEOMETRY, 2.5
    areas = {"1": g["A1"], "2": g["A2"], **{j: math.pi * (g[f"d{j}_e"] + g[f"d{j}_i"]) / 2 * g[f"t{j}"]
                                            for j in ("3", "4", "5")}}
    saturated = attracted(", B_sat: 2.5, l_sat: 20 mm")
    linear = attracted()
    phi, phi2, phi3 = (saturated[f"coil.{n}"][-1] for n in ("Phi", "Phi2", "Phi3"))
    branch = {"1": phi, "2": phi2, "3": phi3, "4": phi - phi2 - phi3, "5": phi - phi2}
    for j, flux in branch.items():
        assert abs(flux) / areas[j] < 1.01 * b_star, j
    assert (linear["coil.Phi"][-1] - linear["coil.Phi2"][-1]) / areas["5"] > 3 * b_star
    assert linear["coil.F"][-1] < 2 * saturated["coil.F"][-1]  # both negative: attraction
    tubes_ = tubes(5.1, ", B_sat: 2.5, l_sat: 20 mm", "100 um", t_end=6e-3)
    assert tubes_["wind.Phi"][-1] == pytest.approx(phi, rel=1e-6)
    assert tubes_["gap2.Phi"][-1] == pytest.approx(phi2, rel=1e-6)
    force = -saturated["coil.F"][-1]
    assert force == pytest.approx(-(tubes_["gap1.F"][-1] + tubes_["gap2.F"][-1]), rel=1e-6)
    assert force < b_star**2 * (g["A1"] + g["A2"]) / (2 * MU0)


def test_the_iron_length_in_saturation_barely_matters_at_an_injectors_current():
    """The paper leaves D28's iron length undefined ("mu0 negligible"): at 17 A the limit of
    D29 is nearly hard for any length of centimetres, so the pull moves by under 3 % between
    10 and 40 mm. (Driven far harder, 100 A, it would not: 162 against 133 N.)"""
    pulls = [-attracted(f", B_sat: 2.5, l_sat: {length}")["coil.F"][-1] for length in ("10 mm", "40 mm")]
    assert pulls[0] == pytest.approx(pulls[1], rel=0.03)
