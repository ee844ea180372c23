"""Where an idle injector's steps go: one branch of models/common_rail_4cyl.yaml (its rail
throttle, line and injector, driven as cylinder 1) fed from a constant rail at the file's
setpoint, one engine cycle (60 ms at 2000 rpm: a pilot and a main 2 ms in, then nothing), as
the file has it (its pipes' cell damping) and without the cell damping.

Prints per variant: the steps of the event (to 5 ms) and of the idle rest of the cycle (a
deterministic run to 5 ms and one to 60 ms: the difference is exact), the idle steps per
millisecond, the wall time of the cycle and the mass injected; then, at 20 ms (long after the
needle closed), the three least damped modes above 2 kHz of the linearised branch with the
states that take part (what the integrator still follows there: the cause of the idle steps).

Run: python benchmarks/bench_idle.py
"""

from __future__ import annotations

import copy
import os
import time
from pathlib import Path

import yaml

import injnet
from injnet.io.yaml_loader import parse_circuit

MODELS = Path(__file__).resolve().parents[1] / "models"
SYSTEM = MODELS / "common_rail_4cyl.yaml"
EVENT, CYCLE = 5e-3, 60e-3  # [s]


def branch(damped: bool) -> injnet.Circuit:
    """Cylinder 1's throttle, line, injector, driver and cylinder on a constant rail."""
    data = yaml.safe_load(SYSTEM.read_text())
    parts = {k: copy.deepcopy(v) for k, v in data["components"].items()
             if k in ("thr1", "line1", "inj1", "drv1", "gnd1", "cyl1")}
    parts["inj1"]["file"] = str(MODELS / parts["inj1"]["file"])
    if not damped:
        parts["line1"]["cell_damping"] = 0
        parts["inj1"]["duct_damping"] = 0
    parts["rail"] = {"type": "pressure_source", "p": "@p_set"}
    parts["tank"] = {"type": "tank", "p": "1 bar"}
    connections = [["rail.port", "thr1.a"], ["thr1.b", "line1.a"], ["line1.b", "inj1.inlet"],
                   ["inj1.cylinder", "cyl1.port"], ["drv1.p", "inj1.p"],
                   ["inj1.n", "drv1.n", "gnd1.pin"], ["inj1.return", "tank.port"]]
    text = yaml.safe_dump({"circuit": "branch", "fluid": data["fluid"],
                           "parameters": data["parameters"], "components": parts,
                           "connections": connections, "simulation": data["simulation"]},
                          sort_keys=False)
    return parse_circuit(text, "branch", MODELS)


def main() -> None:
    print(f"an idle injector's steps; load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    for damped in (True, False):
        circuit = branch(damped)
        compiled = injnet.compile(circuit)
        compiled.simulator  # noqa: B018  (the library compiled or loaded: not timed)
        event = compiled.simulate(t_end=EVENT)
        began = time.perf_counter()
        cycle = compiled.simulate(t_end=CYCLE)
        wall = time.perf_counter() - began
        steps_event = int(event.stats["nsteps"])
        idle = int(cycle.stats["nsteps"]) - steps_event
        injected = cycle["inj1.nozzle.holes.m"][-1] * 1e6
        label = "as the file has it (cell damping)" if damped else "without cell damping"
        print(f"  {label}: event {steps_event} steps, idle {idle} steps "
              f"({idle / ((CYCLE - EVENT) * 1e3):.0f} a ms), cycle {wall:.2f} s, "
              f"injected {injected:.4f} mg")
        modes = injnet.linearize(compiled, at=20e-3).modes
        ringing = sorted((m for m in modes if m.oscillatory and m.frequency > 2e3),
                         key=lambda m: -m.eigenvalue.real)[:3]
        for mode in ringing:
            states = ", ".join(f"{name} {share:.2f}" for name, share in mode.participation[:2])
            print(f"    at 20 ms: {mode.frequency / 1e3:5.1f} kHz decays at "
                  f"{-mode.eigenvalue.real:7.1f} 1/s (damping ratio {mode.damping:.1e}): {states}")


if __name__ == "__main__":
    main()
