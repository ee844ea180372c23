"""Regenerate the schematics in docs/figures/: one SVG and one PNG per shipped model, its
subcircuits drawn as blocks; for a model made of subcircuits, also the expanded drawing
(``schematic_<model>_expanded``: every component of every instance; as SVG only when it has
more than ``PNG_LIMIT`` symbols, whose PNG would weigh megabytes).

Run from the repository root: python docs/make_schematics.py   (a few seconds; prints the time
each drawing takes)
"""

from __future__ import annotations

import time
from pathlib import Path

from injnet.io.yaml_loader import load_circuit
from injnet.schematic import draw

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
PNG_LIMIT = 100


def main() -> None:
    for path in sorted((ROOT / "models").glob("*.yaml")):
        circuit = load_circuit(path)
        for expand in (False, True) if circuit.subcircuits else (False,):
            stem = f"schematic_{path.stem}" + ("_expanded" if expand else "")
            large = expand and len(circuit.components) > PNG_LIMIT
            for suffix in ("svg",) if large else ("svg", "png"):
                start = time.perf_counter()
                scene = draw(circuit, FIGURES / f"{stem}.{suffix}", expand=expand)
                print(f"{stem:40s} {suffix}: {len(scene.symbols):3d} symbols, "
                      f"{time.perf_counter() - start:.2f} s")


if __name__ == "__main__":
    main()
