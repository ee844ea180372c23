"""Load and compile time of large circuits written as YAML files (issue 10: 6,000 components).

Each circuit is a line from a rail to a tank: (n - 2) / 2 cells of an orifice and a chamber,
so n components, n / 2 fluid volumes. Prints per size the file's size, the YAML parse, the
whole load (parse, flatten, unit conversion, components built), the compile to the flat DAE
(``injnet check`` does both) and, with ``--profile``, where the compile of the largest size
spends its time (cumulative, the ten largest entries of injnet's own functions).

Run: python benchmarks/bench_large_circuits.py [--sizes 1000 3000 6000 20000] [--profile]
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import tempfile
import time
from pathlib import Path

from injnet.compiler.dae import compile_circuit
from injnet.io.yaml_loader import load_circuit
from injnet.io.yaml_reader import load_yaml


def line_file(n: int, folder: Path) -> Path:
    """A YAML file of a rail, (n - 2) / 2 orifice-chamber cells and a tank."""
    cells = (n - 2) // 2
    rows = ["circuit: line", "fluid: {model: iso4113, temperature: 40 degC}", "components:",
            "  rail: {type: pressure_source, p: 100 MPa}", "  tank: {type: tank, p: 1 bar}"]
    rows += [f"  o{k}: {{type: orifice, d: 0.5 mm, cd: 0.7}}\n"
             f"  v{k}: {{type: chamber, volume: 10 mm^3, p0: 1 bar}}" for k in range(cells)]
    rows.append("connections:")
    previous = "rail.port"
    for k in range(cells):
        rows += [f"  - [{previous}, o{k}.a]", f"  - [o{k}.b, v{k}.port]"]
        previous = f"v{k}.port"
    rows += [f"  - [{previous}, tank.port]", "simulation: {t_end: 1 ms}"]
    path = folder / f"line_{n}.yaml"
    path.write_text("\n".join(rows) + "\n")
    return path


def _timed(run, *args):
    start = time.perf_counter()
    result = run(*args)
    return result, time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 3000, 6000, 20000])
    parser.add_argument("--profile", action="store_true")
    args = parser.parse_args()
    print(f"{'components':>10} {'file [MB]':>9} {'parse [s]':>9} {'load [s]':>8} "
          f"{'compile [s]':>11} {'states':>7} {'algebraic':>9}")
    with tempfile.TemporaryDirectory() as folder:
        for n in args.sizes:
            path = line_file(n, Path(folder))
            _, parsed = _timed(load_yaml, path.read_text(), str(path))
            circuit, loaded = _timed(load_circuit, path)
            profile = cProfile.Profile() if args.profile and n == max(args.sizes) else None
            if profile:
                profile.enable()
            model, compiled = _timed(compile_circuit, circuit)
            if profile:
                profile.disable()
            print(f"{len(circuit.components):10d} {path.stat().st_size / 1e6:9.2f} {parsed:9.2f} "
                  f"{loaded:8.2f} {compiled:11.2f} {len(model.x_names):7d} {len(model.z_names):9d}",
                  flush=True)
            if profile:
                stats = pstats.Stats(profile)
                stats.sort_stats("cumulative").print_stats(r"injnet.*\.py", 12)


if __name__ == "__main__":
    main()
