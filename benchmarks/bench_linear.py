"""Linear analysis times for the shipped injectors: compile, then the modes at the static start.

Prints, per model, the compile time and the median over 3 runs of ``injnet.linearize`` on the
compiled circuit (the static start from the solver, the Jacobians built and evaluated, the
algebraic variables eliminated, the eigenproblem), the first call separately (it builds the
CasADi functions and the integrators of the short start run). Target: the injector's modes in
<= 1 s after compile.

Run: python benchmarks/bench_linear.py
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import injnet

MODELS = Path(__file__).resolve().parents[1] / "models"


def main() -> None:
    print(f"{'model':20s} {'states':>6s} {'modes':>5s} {'compile':>8s} {'first':>7s} "
          f"{'again':>7s}  [s]")
    for name in ("solenoid_injector", "piezo_injector"):
        circuit = injnet.load_circuit(MODELS / f"{name}.yaml")
        start = time.perf_counter()
        compiled = injnet.compile(circuit)
        t_compile = time.perf_counter() - start
        start = time.perf_counter()
        model = injnet.linearize(compiled)
        t_first = time.perf_counter() - start
        again = []
        for _ in range(3):
            start = time.perf_counter()
            injnet.linearize(compiled)
            again.append(time.perf_counter() - start)
        print(f"{name:20s} {len(model.states):6d} {len(model.modes):5d} {t_compile:8.3f} "
              f"{t_first:7.3f} {statistics.median(again):7.3f}")


if __name__ == "__main__":
    main()
