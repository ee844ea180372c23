"""Schematic drawing times for every shipped model: layout (scene) and each output format.

Prints, per model (and per model made of subcircuits, also expanded: "+x"), the median over 3
runs of building the scene (layout and wires) and of rendering it to SVG, PNG and PDF, and
their sum for SVG (target: the solenoid injector, 54 components expanded, in <= 2 s). The
whole command, ``injnet draw``, adds the interpreter and the import of injnet (about 0.7 s
here): time it with farm-bench.

Run: python benchmarks/bench_schematic.py
"""

from __future__ import annotations

import tempfile
from pathlib import Path

from timing import median_time

from injnet.io.yaml_loader import load_circuit
from injnet.schematic import build_scene
from injnet.schematic.render import render

MODELS = Path(__file__).resolve().parents[1] / "models"


def main() -> None:
    out = Path(tempfile.mkdtemp())
    print(f"{'model':20s} {'syms':>5s} {'scene':>7s} {'svg':>7s} {'png':>7s} {'pdf':>7s} "
          f"{'scene+svg':>9s}  [s]")
    for path in sorted(MODELS.glob("*.yaml")):
        circuit = load_circuit(path)
        for expand in (False, True) if circuit.subcircuits else (False,):
            scene = build_scene(circuit, expand=expand)  # warm: fonts, caches
            render(scene, out / "warm.svg")
            t_scene = median_time(lambda: build_scene(circuit, expand=expand))  # noqa: B023
            t = {fmt: median_time(lambda: render(scene, out / f"{path.stem}.{fmt}"))  # noqa: B023
                 for fmt in ("svg", "png", "pdf")}
            name = path.stem + ("+x" if expand else "")
            print(f"{name:20s} {len(scene.symbols):5d} {t_scene:7.3f} {t['svg']:7.3f} "
                  f"{t['png']:7.3f} {t['pdf']:7.3f} {t_scene + t['svg']:9.3f}")

if __name__ == "__main__":
    main()
