"""Simulation results: named trajectories in SI units, CSV export, and plots."""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# Display scaling for plots only; data stay SI.
_DISPLAY = {"Pa": ("MPa", 1e-6), "m": ("mm", 1e3), "kg/s": ("g/s", 1e3), "m/s": ("m/s", 1.0),
            "N": ("N", 1.0), "kg": ("mg", 1e6), "m^3/s": ("mm³/ms", 1e6), "A": ("A", 1.0),
            "V": ("V", 1.0)}
_DEFAULT_PLOTTED = ("p", "x", "mdot", "F", "i")


@dataclass
class Results:
    """Trajectories on the output grid: ``results["cv.p"]`` is a numpy array in SI units."""

    time: np.ndarray
    columns: dict[str, np.ndarray]
    units: dict[str, str]
    stats: dict[str, float] = field(default_factory=dict)
    #: every state and algebraic unknown at the end time, by name (to continue or inspect)
    final: dict[str, float] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        if name not in self.columns:
            from ..core.errors import InjnetError, suggest

            raise InjnetError(f"no result column '{name}'{suggest(name, self.columns)}")
        return self.columns[name]

    def __contains__(self, name: str) -> bool:
        return name == "time" or name in self.columns

    @property
    def names(self) -> list[str]:
        return ["time", *self.columns]

    def to_csv(self, path: str | Path) -> None:
        """Write ``time`` and every column, SI units, unit row as a comment-free second header."""
        names = list(self.columns)
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["time", *names])
            data = np.column_stack([self.time, *(self.columns[n] for n in names)])
            writer.writerows([[f"{v:.10g}" for v in row] for row in data])

    def plot(self, path: str | Path | None = None, columns: list[str] | None = None):
        """Plot columns (default: pressures, positions, mass flows, forces, currents) on a shared time
        axis, one panel per unit; save to ``path`` if given. Returns the matplotlib figure."""
        import matplotlib

        if path is not None:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        if columns is None:
            columns = [n for n in self.columns if n.rsplit(".", 1)[-1] in _DEFAULT_PLOTTED]
        columns = [n for n in columns if n in self.columns]
        groups: dict[str, list[str]] = {}
        for name in columns:
            groups.setdefault(self.units.get(name, ""), []).append(name)
        fig, axes = plt.subplots(max(len(groups), 1), 1, sharex=True,
                                 figsize=(8, 2.2 * max(len(groups), 1) + 0.6), squeeze=False)
        for ax, (unit, names) in zip(axes[:, 0], groups.items()):
            label, scale = _DISPLAY.get(unit, (unit, 1.0))
            for name in names:
                ax.plot(self.time * 1e3, self.columns[name] * scale, label=name)
            ax.set_ylabel(f"[{label}]")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", fontsize=8)
        axes[-1, 0].set_xlabel("time [ms]")
        fig.tight_layout()
        if path is not None:
            fig.savefig(path, dpi=110)
            plt.close(fig)
        return fig
