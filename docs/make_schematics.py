"""Regenerate the schematics in docs/figures/: one SVG and one PNG per shipped model.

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


def main() -> None:
    for path in sorted((ROOT / "models").glob("*.yaml")):
        circuit = load_circuit(path)
        for suffix in ("svg", "png"):
            start = time.perf_counter()
            scene = draw(circuit, FIGURES / f"schematic_{path.stem}.{suffix}")
            print(f"{path.stem:20s} {suffix}: {len(scene.symbols):3d} symbols, "
                  f"{time.perf_counter() - start:.2f} s")


if __name__ == "__main__":
    main()
