"""The solenoid injector: compile time, one event, solver counters, memory, an injection map.

Prints, for models/solenoid_injector.yaml:
- compile: file -> flat DAE -> first integrator (targets: <= 2 s),
- one injection event on the compiled model (target <= 1 s), with IDAS's step, residual and
  Jacobian counts,
- the peak resident memory of this process (target <= 1 GB),
- a 4 x 14 injection map (rail pressure x ET) on all cores, compiled once per worker process
  (target <= 60 s).

Run: python benchmarks/bench_injector.py [--no-map]
"""

from __future__ import annotations

import resource
import sys
import time
from pathlib import Path

import injnet
from injnet.analysis.sweep import sweep

MODEL = Path(__file__).resolve().parents[1] / "models" / "solenoid_injector.yaml"


def main() -> None:
    start = time.perf_counter()
    circuit = injnet.load_circuit(MODEL)
    model = injnet.compile_circuit(circuit)
    compiled = time.perf_counter() - start
    simulator = injnet.Simulator(model)
    settings = circuit.settings  # the model's own event: t_end, grid, tolerance

    def event():
        return simulator.run(settings["t_end"], dt=settings["dt"], rtol=settings["rtol"],
                             initialize="static")

    first = event()  # builds the integrators
    build_and_run = time.perf_counter() - start - compiled
    runs = []
    for _ in range(3):
        t0 = time.perf_counter()
        res = event()
        runs.append(time.perf_counter() - t0)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"solenoid injector: {len(model.x_names)} states, {len(model.z_names)} algebraic")
    print(f"  compile (file -> DAE)                  {compiled:7.3f} s   (target <= 2 s)")
    print(f"  first run incl. integrator build       {build_and_run:7.3f} s")
    print(f"  one event, compiled (median of 3)      {sorted(runs)[1]:7.3f} s   (target <= 1 s)")
    st = res.stats
    print(f"  IDAS: {int(st['nsteps'])} steps, {int(st['nfevals'])} residual evaluations, "
          f"{int(st['njevals'])} Jacobian evaluations, {int(st['netfails'])} error-test and "
          f"{int(st['nncfails'])} convergence failures")
    print(f"  peak resident memory                   {peak_mb:7.0f} MB  (target <= 1000 MB)")
    assert abs(first["inj.nozzle.holes.m"][-1] - res["inj.nozzle.holes.m"][-1]) == 0  # deterministic
    if "--no-map" in sys.argv:
        return
    grid = {"rail.p": [80e6, 100e6, 120e6, 140e6],
            "driver.ET": [round(200e-6 + 100e-6 * k, 6) for k in range(14)]}
    t0 = time.perf_counter()
    rows = sweep(MODEL, grid, progress=False)
    took = time.perf_counter() - t0
    failed = sum(1 for r in rows if r["error"])
    print(f"  4 x 14 injection map                   {took:7.1f} s   (target <= 60 s), "
          f"{failed} failed runs")


if __name__ == "__main__":
    main()
