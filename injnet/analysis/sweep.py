"""Parameter studies: a grid of runs of one circuit, in parallel, one row per run.

The circuit is compiled once per worker process; every run passes its parameter values as
numbers to that compiled model (late binding). A run that fails is reported in its row with
the cause and does not stop the others.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from ..api import load_circuit, parameter_declaration, simulate, split_overrides
from ..core.circuit import Circuit
from ..core.errors import CircuitError, InjnetError
from ..core.units import to_si
from .injection import summarize

_RANGE = re.compile(r"^\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*:\s*([-+0-9.eE]+)\s*(.*?)\s*$")


def parse_values(circuit: Circuit, key: str, text: str) -> list[float]:
    """Values of ``--param key=text``: "80,100,140MPa" (the unit applies to bare numbers) or
    "200:1500:100us" (start:stop:step, stop included when on the grid). SI floats."""
    match = _RANGE.match(text)
    if match:
        start, stop, step, suffix = match.groups()
        start_v, stop_v = (float(split_overrides(circuit, {key: f"{v} {suffix}".strip()},
                                                 "--param")[key])  # type: ignore[arg-type]
                           for v in (start, stop))
        try:
            step_v = to_si(f"{step} {suffix}".strip(), parameter_declaration(circuit, key).unit)
        except InjnetError as err:
            raise CircuitError(f"--param {key}: {err.message}") from None
        if step_v <= 0 or stop_v < start_v:
            raise CircuitError(f"--param {key}={text}: empty range (start <= stop, step > 0)")
        count = int(np.floor((stop_v - start_v) / step_v + 1e-9)) + 1
        return [float(f"{start_v + k * step_v:.12g}") for k in range(count)]
    items = [t.strip() for t in text.split(",") if t.strip()]
    if not items:
        raise CircuitError(f"--param {key}: no values")
    suffix = re.sub(r"^[-+0-9.eE]+\s*", "", items[-1])
    values = []
    for item in items:
        has_unit = re.sub(r"^[-+0-9.eE]+\s*", "", item) != ""
        raw = item if has_unit or not suffix else f"{item} {suffix}"
        values.append(float(split_overrides(circuit, {key: raw}, "--param")[key]))  # type: ignore[arg-type]
    return values


_WORKER: dict[str, object] = {}


def _start_worker(path: str, fixed: dict[str, object], traces: tuple[str, ...]) -> None:
    _WORKER["circuit"] = load_circuit(path)
    _WORKER["fixed"] = fixed
    _WORKER["traces"] = traces


def _one_run(point: dict[str, float]) -> dict[str, object]:
    circuit: Circuit = _WORKER["circuit"]  # type: ignore[assignment]
    row: dict[str, object] = dict(point)
    try:
        results = simulate(circuit, overrides={**_WORKER["fixed"], **point})  # type: ignore[dict-item]
        if len(circuit.injectors()) == 1:
            row.update(summarize(circuit, results).as_row())
        if _WORKER["traces"]:
            row["_time"] = results.time
            for name in _WORKER["traces"]:  # type: ignore[union-attr]
                row[f"_{name}"] = results[name]
        row["error"] = ""
    except InjnetError as err:
        row["error"] = str(err)
    except Exception as err:  # noqa: BLE001  (one bad run must not stop the map)
        row["error"] = f"{type(err).__name__}: {err}"
    return row


def run_points(path: str | Path, points: list[dict[str, float]],
               fixed: dict[str, object] | None = None, jobs: int | None = None,
               progress: bool = True, traces: Sequence[str] = ()) -> list[dict[str, object]]:
    """Run each point {"comp.param": SI value} (with ``fixed`` overrides on every run) in
    parallel; rows in the order of the points. ``traces`` keeps those result columns."""
    if not points:
        raise CircuitError("the study has no runs")
    from tqdm import tqdm

    with ProcessPoolExecutor(max_workers=jobs, initializer=_start_worker,
                             initargs=(str(path), dict(fixed or {}), tuple(traces))) as pool:
        return list(tqdm(pool.map(_one_run, points), total=len(points), disable=not progress,
                         desc="runs", unit="run"))


def sweep(path: str | Path, grid: dict[str, Sequence[float]], jobs: int | None = None,
          progress: bool = True, fixed: dict[str, object] | None = None
          ) -> list[dict[str, object]]:
    """Run every combination of ``grid`` {"comp.param": [SI values]}; rows in grid order."""
    points = [dict(zip(grid, combo)) for combo in itertools.product(*grid.values())]
    return run_points(path, points, fixed, jobs, progress)


def nozzle_study(path: str | Path, nozzle: str, counts: Sequence[int], total_area: float,
                 jobs: int | None = None, progress: bool = True,
                 fixed: Mapping[str, object] | None = None) -> list[dict[str, object]]:
    """Hole count against hole size at equal total flow area: for each count n the holes get
    d = sqrt(4 A / (pi n)). Rows carry the injection figures, the peak mean exit velocity in
    the holes (volume flow over n pi d^2/4), the holes' discharge coefficient at that instant
    and the injection-rate trace. ``fixed`` overrides hold for every run."""
    points = [{f"{nozzle}.n": float(n), f"{nozzle}.d": float(np.sqrt(4 * total_area / (np.pi * n)))}
              for n in counts]
    rows = run_points(path, points, fixed, jobs, progress,
                      traces=(f"{nozzle}.mdot", f"{nozzle}.q", f"{nozzle}.mu"))
    for row in rows:
        if not row.get("error"):
            peak = int(np.argmax(row[f"_{nozzle}.q"]))
            row["exit_velocity_m_s"] = float(row[f"_{nozzle}.q"][peak]) / total_area
            row["mu_at_peak"] = float(row[f"_{nozzle}.mu"][peak])
    return rows


def write_rows(rows: list[dict[str, object]], path: str | Path) -> None:
    """A tidy CSV: one row per run, the parameters first."""
    import csv

    columns: list[str] = []
    for row in rows:
        columns += [k for k in row if k not in columns and not k.startswith("_")]
    with open(path, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: ("" if row.get(k) is None else row.get(k)) for k in columns})


def plot_traces(rows: list[dict[str, object]], trace: str, label_key: str, path: str | Path,
                scale: float = 1.0, ylabel: str = "") -> None:
    """Overlay a kept trace of every run (e.g. the injection rate per hole count)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for row in rows:
        if not row.get("error"):
            ax.plot(np.asarray(row["_time"]) * 1e3, np.asarray(row[f"_{trace}"]) * scale,
                    label=f"{label_key} = {row[label_key]:g}")
    ax.set_xlabel("time [ms]")
    ax.set_ylabel(ylabel or trace)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# SI unit of a swept parameter -> (factor, unit) an injection engineer reads on a map
_DISPLAY = {"s": (1e6, "us"), "Pa": (1e-6, "MPa"), "m": (1e6, "um"), "m^2": (1e6, "mm^2"),
            "m^3": (1e9, "mm^3"), "K": (1.0, "K")}
_QUANTITY_LABELS = {"injected_mm3": "injected volume [mm^3]", "injected_mg": "injected mass [mg]"}


def plot_map(rows: list[dict[str, object]], grid: dict[str, Sequence[float]], path: str | Path,
             quantity: str = "injected_mm3", circuit: Circuit | None = None) -> None:
    """The injection map: ``quantity`` against the last parameter, a curve per value of the
    first one (e.g. injected volume against ET, one curve per rail pressure). With the
    ``circuit``, parameters are shown in engineering units (us, MPa, um, ...)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    def display(key: str) -> tuple[float, str]:
        unit = parameter_declaration(circuit, key).unit if circuit is not None else "SI"
        return _DISPLAY.get(unit, (1.0, unit))

    keys = list(grid)
    x_key, curve_key = keys[-1], keys[0]
    (x_scale, x_unit), (c_scale, c_unit) = display(x_key), display(curve_key)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for value in grid[curve_key] if len(keys) > 1 else [None]:
        chosen = [r for r in rows if (value is None or r[curve_key] == value)
                  and not r.get("error") and r.get(quantity) is not None]
        xs = [float(r[x_key]) for r in chosen]
        ys = [float(r[quantity]) for r in chosen]
        label = None if value is None else f"{curve_key} = {value * c_scale:g} {c_unit}"
        ax.plot(np.array(xs) * x_scale, ys, "o-", label=label)
    ax.set_xlabel(f"{x_key} [{x_unit}]")
    ax.set_ylabel(_QUANTITY_LABELS.get(quantity, quantity))
    ax.grid(True, alpha=0.3)
    if len(keys) > 1:
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
