"""The cost of a system against its number of injectors: models/common_rail_4cyl.yaml with 0, 1,
2, 4 and 8 injectors on the same pump, rail and PCV loop, one engine cycle each (60 ms at 2000
rpm, static start), against one warm injector event (models/solenoid_injector.yaml) run in the
same process.

Prints per variant: unknowns, integrator steps, wall time of the cycle, wall time per step, and
the cycle's time over the event's (the target of the speed work: the four-injector cycle within
10 event times); then the growth per injector (a straight line through the 1-8 points). The
variants' libraries compile once (gcc, not timed; eight injectors take a minute or two).
Injectors beyond the file's four repeat its line and injector, their commands at the crank
angles between the others' (an eight-cylinder firing every 90 degCA).

Run: python benchmarks/bench_injectors.py [COUNTS...]   (default 0 1 2 4 8)
"""

from __future__ import annotations

import copy
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

import injnet

MODELS = Path(__file__).resolve().parents[1] / "models"
SYSTEM, INJECTOR = MODELS / "common_rail_4cyl.yaml", MODELS / "solenoid_injector.yaml"
PARTS = ("thr", "line", "inj", "drv", "gnd", "cyl")


def variant(count: int, folder: Path) -> Path:
    """The system file with ``count`` injectors (copies of the first one's line, injector,
    drive and cylinder beyond four), written to ``folder``."""
    data = yaml.safe_load(SYSTEM.read_text())
    components, connections = data["components"], data["connections"]
    for part in components.values():
        if isinstance(part, dict) and part.get("type") == "subcircuit":
            part["file"] = str(MODELS / part["file"])
    rail = next(line for line in connections if "thr1.a" in line)
    tank = next(line for line in connections if "inj1.return" in line)
    for k in range(5, count + 1):  # the extra cylinders fire between the file's four
        for kind in PARTS:
            components[f"{kind}{k}"] = copy.deepcopy(components[f"{kind}1"])
        components[f"inj{k}"]["p_back"] = f"@cyl{k}.p"
        components[f"inj{k}"]["report"] = {"driver": f"drv{k}"}
        components[f"drv{k}"]["crank_angle"] = f"{90 + 180 * (k - 5)} deg"
        rail.append(f"thr{k}.a")
        tank.append(f"inj{k}.return")
        connections += [[f"thr{k}.b", f"line{k}.a"], [f"line{k}.b", f"inj{k}.inlet"],
                        [f"inj{k}.cylinder", f"cyl{k}.port"], [f"drv{k}.p", f"inj{k}.p"],
                        [f"inj{k}.n", f"drv{k}.n", f"gnd{k}.pin"]]
    dropped = {f"{kind}{k}" for k in range(count + 1, 5) for kind in PARTS}
    data["components"] = {k: v for k, v in components.items() if k not in dropped}
    kept = [[end for end in line if end.split(".")[0] not in dropped] for line in connections]
    data["connections"] = [line for line in kept if len(line) >= 2]
    path = folder / f"common_rail_{count}inj.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def main() -> None:
    counts = [int(a) for a in sys.argv[1:]] or [0, 1, 2, 4, 8]
    print(f"system cost against injectors; load {os.getloadavg()[0]:.1f} on {os.cpu_count()} "
          "cores (one run each)")
    event = injnet.compile(INJECTOR)
    event.run(event.bind())  # warm: the library loaded, the start made
    began = time.perf_counter()
    one = event.run(event.bind())
    t_event = time.perf_counter() - began
    print(f"  injector event: {t_event:.3f} s, {int(one.stats['nsteps'])} steps")
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for count in counts:
            compiled = injnet.compile(variant(count, Path(folder)))
            circuit = compiled.bind()
            compiled.simulator  # noqa: B018  (the library compiled or loaded: not timed)
            began = time.perf_counter()
            res = compiled.run(circuit, 60e-3)
            wall = time.perf_counter() - began
            steps = int(res.stats["nsteps"])
            unknowns = len(compiled.model.x_names) + len(compiled.model.z_names)
            rows.append((count, wall, steps))
            print(f"  {count} injectors: {unknowns:4d} unknowns, {steps:7d} steps, {wall:6.1f} s "
                  f"a cycle, {wall / steps * 1e6:5.0f} us a step, {wall / t_event:6.1f} event "
                  "times", flush=True)
    some = [(c, w, s) for c, w, s in rows if c >= 1]
    if len(some) >= 2:
        n = np.array([c for c, _, _ in some], dtype=float)
        slope, base = np.polyfit(n, [w for _, w, _ in some], 1)
        step_slope, step_base = np.polyfit(n, [s for _, _, s in some], 1)
        print(f"  growth: {slope:.1f} s and {step_slope:.0f} steps per injector on "
              f"{base:.1f} s and {step_base:.0f} steps")


if __name__ == "__main__":
    main()
