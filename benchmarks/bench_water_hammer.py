"""Water hammer: error of the pipe model against theory as the number of segments grows.

For N = 10, 25, 50, 100 prints the first pressure rise against Joukowsky's rho c v0, the
oscillation period against 4L/c (c from D15–D16), and compile and run times.

Run: python benchmarks/bench_water_hammer.py
"""

from __future__ import annotations

import math
import time

import numpy as np

import injnet
from injnet.io.yaml_loader import parse_circuit

RHO0, E_L = 830.0, 1.5e9
P_RES, LENGTH, D, WALL = 10e6, 3.0, 0.01, 2e-3


def rho(p: float) -> float:
    return RHO0 * math.exp((p - 1e5) / E_L)


def circuit(n: int) -> injnet.Circuit:
    hole = math.pi / 4 * 1e-3**2
    mdot0 = 0.7 * hole * math.sqrt(2 * rho(P_RES) * (P_RES - 1e5))
    text = f"""
fluid: {{model: constant, density: {RHO0}, bulk_modulus: {E_L}, viscosity: 2.5e-6}}
components:
  reservoir: {{type: chamber, volume: 1 m^3, p0: {P_RES}}}
  line: {{type: pipe, L: {LENGTH}, d: {D}, N: {n}, wall_thickness: {WALL}, p0: {P_RES},
          mdot0: {mdot0}}}
  valve: {{type: orifice, cd: 0.7, area: [[0, {hole}], [2 ms, {hole}], [2.05 ms, 0]]}}
  tank: {{type: tank}}
connections:
  - [reservoir.port, line.a]
  - [line.b, valve.a]
  - [valve.b, tank.port]
"""
    return parse_circuit(text, "water_hammer")


def period_of(t: np.ndarray, p: np.ndarray, amplitude: float) -> float:
    """Mean period from upward zero crossings, each counted only after the signal has been
    below -amplitude/2 (the ripple of the fronts does not count as a crossing)."""
    crossings, armed = [], False
    for k in range(1, len(t)):
        armed = armed or p[k] < -0.5 * amplitude
        if armed and p[k - 1] < 0 <= p[k]:
            crossings.append(t[k - 1] - p[k - 1] * (t[k] - t[k - 1]) / (p[k] - p[k - 1]))
            armed = False
    return float(np.mean(np.diff(crossings)))


def main() -> None:
    c = math.sqrt(E_L / rho(P_RES)) / math.sqrt(1 + (1 - 0.3**2) * E_L / 2.1e11 * D / WALL)
    t_close = 2.025e-3  # middle of the 50 us closure
    print(f"theory: c = {c:.1f} m/s (D15), 4L/c = {4 * LENGTH / c * 1e3:.3f} ms")
    print("errors: first rise against rho c v0; period against 4L/c; trace = mean |p - p_ideal|")
    print("over two periods against the frictionless square wave, in units of rho c v0")
    print(f"{'N':>5} {'rise %':>8} {'period %':>9} {'trace %':>8} {'compile s':>10} {'run s':>7}")
    for n in (10, 25, 50, 100):
        start = time.perf_counter()
        model = injnet.compile_circuit(circuit(n))
        compiled = time.perf_counter() - start
        start = time.perf_counter()
        res = injnet.simulate(model, t_end=0.03, dt=5e-6)
        ran = time.perf_counter() - start
        t, p = res.time, res[f"line.p[{n}]"] - P_RES
        before = np.searchsorted(t, 2e-3) - 1
        v0 = res["line.mdot[0]"][before] / (rho(P_RES) * math.pi / 4 * D**2)
        surge = rho(P_RES) * c * v0
        window = (t > t_close + 0.6 * LENGTH / c) & (t < t_close + 1.8 * LENGTH / c)
        rise = np.mean(p[window]) / surge - 1
        after = t > 2.1e-3
        period = period_of(t[after], p[after], surge) / (4 * LENGTH / c) - 1
        span = (t > t_close) & (t < t_close + 8 * LENGTH / c)
        phase = ((t[span] - t_close) / (2 * LENGTH / c)).astype(int)
        ideal = surge * np.where(phase % 2 == 0, 1.0, -1.0)
        trace = np.mean(np.abs(p[span] - ideal)) / surge
        print(f"{n:5d} {100 * rise:8.3f} {100 * period:9.3f} {100 * trace:8.2f} "
              f"{compiled:10.3f} {ran:7.3f}")


if __name__ == "__main__":
    main()
