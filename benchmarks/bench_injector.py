"""The solenoid injector: compile, one event compiled and in CasADi's VM, cold and warm cache,
memory, and the 4 x 14 injection map.

Prints, for models/solenoid_injector.yaml (its own event: t_end, grid, tolerance, static start):
- size: states, algebraic unknowns, residual and Jacobian instructions;
- compile: file -> flat DAE; the C compile of the residual, Jacobian and outputs into a cold
  cache (once per model), and loading the library from a warm cache;
- one event, the median of interleaved runs (compiled, VM, compiled, VM, ...) after a first
  run of each (integrators built), with IDAS's counters (the same for both: same bits);
  targets: warm <= 0.3 s;
- whole processes (``python -c "import injnet; injnet.simulate(...)"``, medians of 3): first
  run with a cold cache (compile included, target <= 8 s), with a warm cache, and with
  INJNET_COMPILE=0, each with its peak resident memory (target <= 150 MB);
- the 4 x 14 injection map (rail pressure x ET) on all cores: compiled (warm cache) and with
  INJNET_COMPILE=0 (target <= 20 s wall on two cores).

Run: python benchmarks/bench_injector.py [--no-map]
"""

from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import injnet
from injnet.analysis.sweep import sweep

MODEL = Path(__file__).resolve().parents[1] / "models" / "solenoid_injector.yaml"
ONE_EVENT = ("import resource, time; t = time.perf_counter(); import injnet; "
             f"r = injnet.simulate({str(MODEL)!r}); "
             "print(time.perf_counter() - t, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")


def process(env: dict[str, str], repeat: int = 3) -> tuple[float, float]:
    """Median wall seconds and peak resident MB of a fresh process running one event."""
    walls, peaks = [], []
    for _ in range(repeat):
        out = subprocess.run([sys.executable, "-c", ONE_EVENT], env={**os.environ, **env},
                             capture_output=True, text=True, check=True).stdout.split()
        walls.append(float(out[0]))
        peaks.append(float(out[1]) / 1024)
    return statistics.median(walls), max(peaks)


def main() -> None:
    cold = tempfile.mkdtemp(prefix="injnet-bench-")
    os.environ["INJNET_CACHE"] = cold
    print(f"solenoid injector; load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    start = time.perf_counter()
    circuit = injnet.load_circuit(MODEL)
    model = injnet.compile_circuit(circuit)
    t_dae = time.perf_counter() - start
    start = time.perf_counter()
    compiled = injnet.Simulator(model, compiled=True)
    t_cold = time.perf_counter() - start
    start = time.perf_counter()
    warm = injnet.Simulator(injnet.compile_circuit(circuit), compiled=True)
    t_warm = time.perf_counter() - start
    vm = injnet.Simulator(model, compiled=False)
    assert compiled.compiled and warm.compiled and not vm.compiled
    dae = compiled.dae
    print(f"  {len(model.x_names)} states, {len(model.z_names)} algebraic; residual "
          f"{dae.residual_code.n_instructions()} instructions, Jacobian {dae.jacobian.n_instructions()}")
    print(f"  compile file -> DAE                     {t_dae:7.3f} s")
    print(f"  C compile into a cold cache (once)      {t_cold:7.3f} s   (scaled DAE, C, gcc, load)")
    print(f"  load from the warm cache                {t_warm:7.3f} s   (scaled DAE, key, load)")
    settings = circuit.settings

    def event(simulator):
        return simulator.run(settings["t_end"], dt=settings["dt"], rtol=settings["rtol"],
                             initialize="static")

    first = {"compiled": event(compiled), "VM": event(vm)}
    samples: dict[str, list[float]] = {"compiled": [], "VM": []}
    for _ in range(5):
        for label, simulator in (("compiled", compiled), ("VM", vm)):
            t0 = time.perf_counter()
            res = event(simulator)
            samples[label].append(time.perf_counter() - t0)
            assert res["inj.nozzle.holes.m"][-1] == first[label]["inj.nozzle.holes.m"][-1]
    runs = {label: statistics.median(v) for label, v in samples.items()}
    print(f"  one event, compiled (median of 5)       {runs['compiled']:7.3f} s   (target <= 0.3 s)")
    print(f"  one event, VM (median of 5)             {runs['VM']:7.3f} s   "
          f"compiled is {runs['VM'] / runs['compiled']:.2f}x faster")
    st = first["compiled"].stats
    same = all((first["compiled"][n] == first["VM"][n]).all() for n in first["VM"].columns)
    print(f"  IDAS: {int(st['nsteps'])} steps, {int(st['nfevals'])} residuals, "
          f"{int(st['njevals'])} Jacobians, {int(st['netfails'])} error-test and "
          f"{int(st['nncfails'])} convergence failures; compiled = VM bit for bit: {same}")
    fresh = tempfile.mkdtemp(prefix="injnet-bench-")
    walls = []
    for _ in range(3):  # each in a cold cache of its own
        walls.append(process({"INJNET_CACHE": tempfile.mkdtemp(prefix="injnet-bench-")}, 1))
    cold_wall = statistics.median(w for w, _ in walls), max(m for _, m in walls)
    process({"INJNET_CACHE": fresh}, 1)  # fills it
    warm_wall = process({"INJNET_CACHE": fresh})
    vm_wall = process({"INJNET_CACHE": fresh, "INJNET_COMPILE": "0"})
    print("  whole process: import, load, compile, one event (median of 3; peak memory):")
    print(f"    cold cache (C compile included)       {cold_wall[0]:7.2f} s  {cold_wall[1]:5.0f} MB"
          "   (target <= 8 s)")
    print(f"    warm cache                            {warm_wall[0]:7.2f} s  {warm_wall[1]:5.0f} MB"
          "   (target <= 150 MB)")
    print(f"    INJNET_COMPILE=0                      {vm_wall[0]:7.2f} s  {vm_wall[1]:5.0f} MB")
    if "--no-map" in sys.argv:
        return
    grid = {"rail.p": [80e6, 100e6, 120e6, 140e6],
            "driver.ET": [round(200e-6 + 100e-6 * k, 6) for k in range(14)]}
    for label, env in (("compiled (warm cache)", {"INJNET_CACHE": fresh}),
                       ("INJNET_COMPILE=0", {"INJNET_COMPILE": "0"})):
        saved = {k: os.environ.get(k) for k in env}
        os.environ.update(env)
        t0 = time.perf_counter()
        rows = sweep(MODEL, grid, progress=False)
        took = time.perf_counter() - t0
        for key, value in saved.items():
            if value is None:
                del os.environ[key]
            else:
                os.environ[key] = value
        failed = sum(1 for r in rows if r["error"])
        print(f"  4 x 14 injection map, {label:22s} {took:6.1f} s wall on {os.cpu_count()} "
              f"cores (target <= 20 s), {failed} failed runs")


if __name__ == "__main__":
    main()
