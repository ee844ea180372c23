"""What a run costs beside its integration, on models/solenoid_injector.yaml.

Prints:
- the warm whole process ``injnet simulate solenoid_injector`` (its library and built model in
  the cache: one run first to fill it), wall time against the solve's own wall time (the
  summary's "simulated ... in"), medians of 3; target <= 2.5x;
- the imports of such a process (``python -X importtime``): the CLI, pint, and dask, which
  pint imports whenever it is installed (the ``cluster`` extra);
- a sweep of ``driver.ET`` in one process (5 points after a first run): seconds a point against
  its integration (the static start is solved once: the drive begins after t = 0), and then of
  ``rail.p`` (a new start every point);
- the output map: one of ``simulate.OUTPUT_CHUNK`` instants, built once per simulator, against
  one map of all 1751 instants of the run (what every new number of instants built before).

Run: python benchmarks/bench_overheads.py
"""

from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import time

import injnet
from injnet.solver import simulate


def _imports(statement: str) -> dict[str, float]:
    """Cumulative import seconds by module of a fresh process that runs ``statement``."""
    err = subprocess.run([sys.executable, "-X", "importtime", "-c", statement],
                         capture_output=True, text=True, check=True).stderr
    out = {}
    for line in err.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit():
            out.setdefault(parts[2].strip(), int(parts[1]) / 1e6)
    return out


def _process() -> tuple[float, float]:
    """Wall seconds of a whole ``injnet simulate solenoid_injector`` and of its solve."""
    start = time.perf_counter()
    out = subprocess.run([sys.executable, "-m", "injnet.cli.main", "simulate",
                          "solenoid_injector"], capture_output=True, text=True, check=True).stdout
    wall = time.perf_counter() - start
    return wall, float(re.search(r"simulated .* in ([0-9.]+) ms", out).group(1)) / 1e3


def _sweep(compiled: injnet.CompiledCircuit, name: str, values: list[float]
           ) -> tuple[float, float]:
    """Seconds a point and integration seconds a point of a sweep of ``name``."""
    start, integration = time.perf_counter(), 0.0
    for value in values:
        integration += compiled.simulate(overrides={name: value}).stats["wall_time"]
    return (time.perf_counter() - start) / len(values), integration / len(values)


def main() -> None:
    print(f"solenoid injector overheads; load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    _process()  # fills the cache
    runs = [_process() for _ in range(3)]
    wall, solve = statistics.median(w for w, _ in runs), statistics.median(s for _, s in runs)
    print(f"  warm process `injnet simulate` (median of 3) {wall:6.2f} s wall, solve {solve:6.3f} s:"
          f" {wall / solve:4.1f}x (target <= 2.5x)")
    imports = _imports("import injnet.cli.main")
    print("  imports: " + ", ".join(f"{m} {imports.get(m, 0.0):.2f} s" for m in
                                    ("injnet.cli.main", "pint", "dask", "matplotlib", "casadi")))
    compiled = injnet.compile("solenoid_injector")
    compiled.simulate()
    for name, values in (("driver.ET", [0.5e-3, 0.6e-3, 0.7e-3, 0.8e-3, 0.9e-3]),
                         ("rail.p", [100e6, 110e6, 120e6, 130e6, 150e6])):
        point, integration = _sweep(compiled, name, values)
        print(f"  sweep of {name:9s} in one process   {point:6.3f} s a point, integration "
              f"{integration:6.3f} s")
    outputs = compiled.simulator._outputs
    for label, size in (("one of the chunk's size", simulate.OUTPUT_CHUNK),
                        ("one of the run's 1751 instants", 1751)):
        start = time.perf_counter()
        outputs.map("y_map", "serial", size, [3], [])
        print(f"  output map build, {label:31s} {time.perf_counter() - start:6.3f} s")


if __name__ == "__main__":
    main()
