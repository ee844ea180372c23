"""The 1-D pipe against water-hammer theory and steady pipe friction."""

import math

import numpy as np
import pytest

import injnet
from tests.conftest import circuit, run

RHO0, E_L, NU = 830.0, 1.5e9, 2.5e-6
FLUID = f"fluid: {{model: constant, density: {RHO0}, bulk_modulus: {E_L}, viscosity: {NU}}}"


def rho(p: float) -> float:
    return RHO0 * math.exp((p - 1e5) / E_L)


def wave_speed(d: float, t: float | None, e_wall: float = 2.1e11, poisson: float = 0.3) -> float:
    """D15–D16, by hand: c = c_l / sqrt(1 + K_p (E_l / E_p)(d / t)), K_p = 1 - nu_p^2."""
    c_l = math.sqrt(E_L / rho(10e6))
    return c_l if t is None else c_l / math.sqrt(1 + (1 - poisson**2) * E_L / e_wall * d / t)


def hammer(n: int, wall: str = "wall_thickness: 2 mm", length: float = 3.0):
    hole = math.pi / 4 * 1e-3**2
    mdot0 = 0.7 * hole * math.sqrt(2 * rho(10e6) * (10e6 - 1e5))
    res = run(f"""
    {FLUID}
    components:
      reservoir: {{type: chamber, volume: 1 m^3, p0: 10 MPa}}
      line: {{type: pipe, L: {length} m, d: 10 mm, N: {n}, {wall}, p0: 10 MPa, mdot0: {mdot0}}}
      valve: {{type: orifice, cd: 0.7, area: [[0, {hole}], [2 ms, {hole}], [2.05 ms, 0]]}}
      tank: {{type: tank}}
    connections:
      - [reservoir.port, line.a]
      - [line.b, valve.a]
      - [valve.b, tank.port]
    """, t_end=0.03, dt=5e-6)
    v0 = mdot0 / (rho(10e6) * math.pi / 4 * 0.01**2)
    return res, v0, f"line.p[{n}]"


def plateau_rise(res, column: str, c: float, length: float) -> float:
    """Mean pressure rise at the valve between the closure and the return of the wave."""
    t = res.time
    window = (t > 2.05e-3 + 0.3 * 2 * length / c) & (t < 2.05e-3 + 0.9 * 2 * length / c)
    return float(np.mean(res[column][window]) - 10e6)


def period(res, column: str, amplitude: float = 5e5) -> float:
    """Mean period of the pressure at the valve, from upward mean crossings, each counted only
    after the signal has been below -amplitude/2 (so the ripple of a front is not a crossing)."""
    t, p = res.time, res[column] - 10e6
    crossings, armed = [], False
    for k in range(int(np.searchsorted(t, 2.1e-3)), len(t)):
        armed = armed or p[k] < -0.5 * amplitude
        if armed and p[k - 1] < 0 <= p[k]:
            crossings.append(t[k - 1] - p[k - 1] * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))
            armed = False
    assert len(crossings) >= 2
    return float(np.mean(np.diff(crossings)))


@pytest.mark.parametrize("n", [50, 100])
def test_water_hammer_rise_is_joukowsky_and_period_is_4L_over_c(n):
    res, v0, column = hammer(n)
    c = wave_speed(0.01, 2e-3)
    assert plateau_rise(res, column, c, 3.0) == pytest.approx(rho(10e6) * c * v0, rel=0.02)
    assert period(res, column) == pytest.approx(4 * 3.0 / c, rel=0.01)


def test_rigid_wall_rings_at_the_liquid_sound_speed():
    res, v0, column = hammer(50, wall="E_wall: 210 GPa")
    c = wave_speed(0.01, None)
    assert period(res, column) == pytest.approx(4 * 3.0 / c, rel=0.01)
    # the elastic wall is 1.6 % slower: the two differ by more than the 1 % tolerance
    assert c / wave_speed(0.01, 2e-3) > 1.015


def test_pipe_conserves_mass():
    """Sealed at b after closure: the line's mass (inner cells plus the half cell at b) changes
    only by what its first segment draws from the reservoir, minus what left through the
    valve before it shut."""
    res, _, _ = hammer(20)
    t = res.time
    inner = sum(res[f"line.m[{k}]"] for k in range(1, 20))
    p_b = res["line.p[20]"]
    half_b = np.array([rho(p) for p in p_b]) * math.pi / 4 * 0.01**2 * 3.0 / 40 \
        * (1 + 0.91 * 0.01 / (2.1e11 * 2e-3) * (p_b - 10e6))
    first = res["line.mdot[0]"]
    entered = np.concatenate([[0], np.cumsum(0.5 * (first[1:] + first[:-1]) * np.diff(t))])
    balance = (inner + half_b) - (inner[0] + half_b[0]) - (entered - res["valve.m"])
    # trapezoidal integration of the sampled inflow is the only approximation here
    assert np.max(np.abs(balance)) < 1e-4 * np.max(np.abs(entered))
def steady_flow(d: float, length: float, dp: float, mdot_guess: float) -> float:
    res = run(f"""
    {FLUID}
    components:
      up:   {{type: chamber, volume: 1e4 m^3, p0: {1e6 + dp} Pa}}
      line: {{type: pipe, L: {length} m, d: {d} m, N: 10, p0: {1e6 + dp / 2} Pa,
              mdot0: {mdot_guess}}}
      down: {{type: chamber, volume: 1e4 m^3, p0: 1 MPa}}
    connections:
      - [up.port, line.a]
      - [line.b, down.port]
    """, t_end=0.2, dt=1e-3)
    return float(res["line.mdot[5]"][-1])


def test_laminar_pipe_flow_is_hagen_poiseuille():
    d, length, dp = 1e-3, 1.0, 1e4
    mu = rho(1e6 + dp / 2) * NU
    q = math.pi * d**4 * dp / (128 * mu * length)
    mdot = q * rho(1e6 + dp / 2)
    assert q / (math.pi / 4 * d**2) * d / NU < 2000  # laminar
    assert steady_flow(d, length, dp, mdot) == pytest.approx(mdot, rel=0.01)


def test_turbulent_pipe_flow_follows_blasius():
    d, length, dp = 0.01, 3.0, 1e5
    density = rho(1e6 + dp / 2)
    v = 1.0
    for _ in range(50):  # dp = 0.316 Re^-0.25 (L/d) rho v^2 / 2, solved for v
        v = math.sqrt(2 * dp / (0.316 * (v * d / NU) ** -0.25 * length / d * density))
    mdot = density * v * math.pi / 4 * d**2
    assert v * d / NU > 4000
    assert steady_flow(d, length, dp, mdot) == pytest.approx(mdot, rel=0.01)


# --- unsteady friction: oscillatory laminar flow (Womersley), Zielke's friction -----------
def _womersley_impedance(alpha: float, nu: float, radius: float) -> complex:
    """The impedance A G / mdot [1/s] of fully developed laminar flow under an oscillating
    pressure gradient G (Womersley's exact solution: mean velocity (G / (i omega rho))
    (1 - 2 J1(b) / (b J0(b))), b = i^(3/2) alpha, alpha = R sqrt(omega / nu)): its real part
    the resistance, its imaginary part omega times the inertia of the profile (4/3 of the
    plug's at low alpha, tending to 1)."""
    from scipy.special import jv

    omega = alpha**2 * nu / radius**2
    b = 1j**1.5 * alpha
    return complex(1j * omega / (1 - 2 * jv(1, b) / (b * jv(0, b))))


@pytest.mark.parametrize("alpha", [3.0, 10.0, 30.0, 60.0])
def test_unsteady_friction_damps_oscillating_laminar_flow_as_the_exact_solution(alpha):
    """One pipe segment between a pressure that oscillates and one that does not: the flow's
    in-phase resistance r (the damping of a wave at that frequency) is Womersley's within 5 %
    (Zielke's weighting is exact for laminar flow; its five-exponential fit is within 2.5 %).
    Steady friction alone gives 32 nu/d^2 at every frequency: at alpha = 10 that is half the
    exact value, at alpha = 60 an eighth. Without forcing the flow decays to steady friction's
    Hagen-Poiseuille (the history terms vanish in steady flow)."""
    nu, radius, length, dp = 1e-5, 0.5e-3, 0.1, 2e3
    omega = alpha**2 * nu / radius**2
    period = 2 * math.pi / omega
    settle = 12 * radius**2 / (8 * nu)  # the slowest transient fades in ~1.5 R^2/nu
    t_end = settle + 4 * period
    fluid = (f"fluid: {{model: constant, density: {RHO0}, bulk_modulus: {E_L}, "
             f"viscosity: {nu}}}")
    res = run(f"""
    {fluid}
    components:
      wave: {{type: sine, amplitude: {dp} Pa, offset: 10 MPa, frequency: {omega / 2 / math.pi}}}
      up:   {{type: controlled_pressure_source}}
      line: {{type: pipe, L: {length}, d: {2 * radius}, N: 1, p0: 10 MPa, unsteady_friction: 1}}
      down: {{type: pressure_source, p: 10 MPa}}
    connections:
      - [wave.y, up.p]
      - [up.port, line.a]
      - [line.b, down.port]
    """, t_end=t_end, dt=period / 200, rtol=1e-8)
    t, mdot = res.time, res["line.mdot[0]"]
    last = t > t_end - 4 * period
    basis = np.column_stack([np.sin(omega * t[last]), np.cos(omega * t[last]),
                             np.ones(last.sum())])
    (a, b, _), *_ = np.linalg.lstsq(basis, mdot[last], rcond=None)
    area = math.pi * radius**2
    impedance = area * (dp / length) / complex(a, b)
    exact = _womersley_impedance(alpha, nu, radius)
    assert impedance.real == pytest.approx(exact.real, rel=0.05)
    assert impedance.imag == pytest.approx(exact.imag, rel=0.02)  # the profile's inertia
    steady = 32 * nu / (2 * radius) ** 2
    assert alpha < 5 or abs(steady / exact.real - 1) > 0.4  # what steady friction would miss


def steady_laminar(option: str):
    """A 1 m x 1 mm line of 4 cells with ``option`` between two pressures 0.1 bar apart,
    started steady, and its Hagen-Poiseuille mass flow pi d^4 dp / (128 mu L) rho."""
    d, length, dp = 1e-3, 1.0, 1e4
    mu = rho(1e6 + dp / 2) * NU
    mdot = math.pi * d**4 * dp / (128 * mu * length) * rho(1e6 + dp / 2)
    res = run(f"""
    {FLUID}
    components:
      up:   {{type: pressure_source, p: {1e6 + dp} Pa}}
      line: {{type: pipe, L: {length} m, d: {d} m, N: 4, p0: {1e6 + dp / 2} Pa, {option}}}
      down: {{type: pressure_source, p: 1 MPa}}
    connections:
      - [up.port, line.a]
      - [line.b, down.port]
    simulation: {{initialize: steady}}
    """, t_end=0.05, dt=1e-3)
    return res, mdot


def test_unsteady_friction_leaves_steady_flow_to_hagen_poiseuille():
    res, mdot = steady_laminar("unsteady_friction: 1")
    assert res["line.mdot[2]"][-1] == pytest.approx(mdot, rel=0.01)
    assert np.ptp(res["line.mdot[2]"]) < 1e-9 * mdot  # the steady start is steady
    assert max(abs(res[f"line.w{i}[2]"][-1]) for i in range(1, 6)) < 1e-9 * mdot


# --- cell damping: a scale-selective numerical viscosity of the finite volumes ------------
def closed_pipe_modes(n: int, beta: float, length: float = 1.0, d: float = 0.01):
    """The modes of a pipe closed at both ends (constant fluid, rigid wall) at rest: each end
    capped by a chamber of no volume to speak of (it merges with the end's half cell)."""
    circuit_text = f"""
    {FLUID}
    components:
      cap_a: {{type: chamber, volume: 1e-12 m^3, p0: 10 MPa}}
      line: {{type: pipe, L: {length} m, d: {d} m, N: {n}, p0: 10 MPa, cell_damping: {beta}}}
      cap_b: {{type: chamber, volume: 1e-12 m^3, p0: 10 MPa}}
    connections: [[cap_a.port, line.a], [line.b, cap_b.port]]
    """
    return injnet.linearize(circuit(circuit_text)).modes


def _decay(modes, frequency: float) -> float:
    """The decay rate -Re(lambda) [1/s] of the oscillating mode nearest ``frequency``."""
    mode = min((m for m in modes if m.oscillatory), key=lambda m: abs(m.frequency - frequency))
    return -mode.eigenvalue.real


@pytest.mark.parametrize("n", [20, 40])
def test_cell_damping_damps_each_mode_as_its_energy_balance_says(n):
    """The closed pipe's mode m (flows mdot_j ~ sin(theta (j + 1/2)), theta = m pi / N, at
    (2 c / dx) sin(theta / 2)) loses, per the energy balance, sum_k q_k d_k over the inner
    points against the energy sum_j mdot_j^2 = N / 2 it holds. Its flow differences d_k go as
    cos(k theta), their differences d_k+1 - d_k as sin((k + 1/2) theta), and the viscous
    pressure's quadratic form is beta c0 / (4 A) sum_(k=1..N-2) (d_k+1 - d_k)^2 (held flat at
    the ends: no term beyond them), where sin^2 sums to N/2 - 2 sin^2(theta/2): the decay added
    is (2 beta c / dx) sin^4(theta / 2) (1 - 4 sin^2(theta / 2) / N). For the fundamental that is
    beta c dx^3 k^4 / 8 to leading order: it falls as dx^3 as the cells shrink. The laminar
    friction's own damping is the same with and without (subtracted)."""
    beta, length = 0.1, 1.0
    c, dx = math.sqrt(E_L / rho(10e6)), length / n
    damped, bare = closed_pipe_modes(n, beta), closed_pipe_modes(n, 0.0)
    for m in (1, n // 2):
        theta = m * math.pi / n
        f_m = 2 * c / dx * math.sin(theta / 2) / (2 * math.pi)
        expected = 2 * beta * c / dx * math.sin(theta / 2) ** 4 * (1 - 4 * math.sin(theta / 2) ** 2 / n)
        assert _decay(damped, f_m) - _decay(bare, f_m) == pytest.approx(expected, rel=0.005), m
    k = math.pi / length
    assert 2 * beta * c / dx * math.sin(k * dx / 2) ** 4 == pytest.approx(beta * c * dx**3 * k**4 / 8,
                                                                          rel=0.01)


def test_cell_damping_damps_the_cell_mode_within_a_few_periods_and_leaves_steady_flow():
    """The highest mode of a 10-cell line (alternate flows, about c / (pi dx)) decays at the
    order of 2 beta c / dx, against the laminar friction's few per second without it; a steady
    flow (no flow difference between cells) is untouched: Hagen-Poiseuille as before."""
    n, beta, length = 10, 0.1, 1.0
    c, dx = math.sqrt(E_L / rho(10e6)), length / n
    damped, bare = closed_pipe_modes(n, beta), closed_pipe_modes(n, 0.0)
    top = max((m for m in bare if m.oscillatory), key=lambda m: m.frequency).frequency
    assert top == pytest.approx(2 * c / dx / (2 * math.pi), rel=0.05)  # the grid's cut-off
    assert _decay(bare, top) < 10
    assert 0.5 * 2 * beta * c / dx < _decay(damped, top) < 1.5 * 2 * beta * c / dx
    res, mdot = steady_laminar(f"cell_damping: {beta}")
    assert res["line.mdot[2]"][-1] == pytest.approx(mdot, rel=0.01)
