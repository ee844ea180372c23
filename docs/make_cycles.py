"""Regenerate docs/cycles.md: the four-cylinder system (models/common_rail_4cyl.yaml) run cycle
by cycle to its periodic state, and a step of its rail-pressure setpoint, per crank angle
(docs/figures/cycles_setpoint_step.png), and the per-cycle map over rail pressure and engine
speed (``injnet sweep common_rail_4cyl --param p_set=... --param engine_speed=... --cycles N``).

Run from the repository root: python docs/make_cycles.py [--save STATE.pkl | --resume
STATE.pkl] [--no-map | --only-map]   (about 40 s per engine cycle on a quiet core, 45 cycles in
all: half an hour on two cores; --save keeps the settled run, --resume takes it instead of
settling again, --no-map leaves the map's section as it was, --only-map makes the map's section
alone and leaves the rest of the page as it was)

What it checks, and prints as PASS or FAIL in the page: the run settles (every state at the
cycle boundary within 0.1 % of its scale of where it was a cycle before, as
``injnet simulate common_rail_4cyl --until-periodic 0.1%`` runs it); in its last three cycles
the rail's mean is within 0.5 MPa of the setpoint and each cylinder's quantity changes by less
than 0.5 % from one cycle to the next; after the step the rail's mean reaches the new setpoint
within 0.5 MPa.
"""

from __future__ import annotations

import csv
import pickle
import sys
import tempfile
from pathlib import Path

import numpy as np
import yaml

import injnet
from injnet.analysis.cycles import CycleRun, run_cycles
from injnet.core.units import to_si
from injnet.io.yaml_loader import parse_circuit
from injnet.solver.simulate import Resume

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / "docs" / "figures"
MODEL = ROOT / "models" / "common_rail_4cyl.yaml"
TOLERANCE, MAX_CYCLES = 1e-3, 16
STEP_TO, STEP_CYCLES = 160e6, 6
MEAN_WITHIN, QUANTITY_WITHIN = 0.5e6, 5e-3
#: the map: setpoints x engine speeds, each point this many cycles from its own static start
#: (up to 160 MPa: the injectors' control valves, 70 N of spring on the ball's seat, lift off on
#: their own at about 178 MPa, where the standalone injector no longer starts closed)
MAP_PRESSURES, MAP_SPEEDS, MAP_CYCLES = "100,130,160MPa", "1500,2500rpm", 5
MAP_START = "## Map over rail pressure and engine speed"


def _loop_decay(spill: float) -> tuple[float, float, float]:
    """The loop's expected settling: the PCV alone, fed the system's mean spill ``spill``
    [m^3 per s at 1 bar] at two currents about the operating one, gives the valve's pressure
    gain P = dp/di at that flow (its static characteristic, the model file's values). The valve
    is much faster than the loop's integrator, so the rail follows dp = P di, and the PI's
    di = -Kp (dp + I/Ti), dI/dt = dp, leave one slow mode: dI/dt = -(g/(1+g)) I/Ti with
    g = Kp P. Returns P [Pa/A], g and the decay of that mode over one cycle."""
    model = yaml.safe_load(MODEL.read_text())
    parts = model["components"]
    pcv = {k: v for k, v in parts["pcv"].items() if k != "type"}
    kp = to_si(parts["pid"]["Kp"], "A/Pa")
    ti = to_si(parts["pid"]["Ti"], "s")
    setpoint = to_si(model["parameters"]["p_set"]["default"], "Pa")
    rho = 830.0  # [kg/m^3] the reference density of the volumes at 1 bar, as the tables'
    held = []
    for current in (1.40, 1.50):
        text = yaml.safe_dump({
            "fluid": model["fluid"],
            "components": {"feed": {"type": "flow_source", "mdot": float(spill * rho)},
                           "rail": {"type": "chamber", "volume": "20 cm^3", "p0": setpoint},
                           "pcv": {"type": "pressure_control_valve", **pcv,
                                   "current": current},
                           "tank": {"type": "tank", "p": "1 bar"}},
            "connections": [["feed.port", "rail.port", "pcv.a"], ["pcv.b", "tank.port"]]})
        circuit = parse_circuit(text, "<the PCV alone>")
        held.append(injnet.simulate(circuit, t_end=0.02, initialize="steady")["rail.p"][-1])
    gain = (held[1] - held[0]) / 0.10
    g = kp * gain
    return gain, g, float(np.exp(-60e-3 / ti * g / (1 + g)))


def _measured_decay(run: CycleRun) -> float:
    """The median ratio of one cycle's change to the one before, once the loop's slow mode is
    all that is left (from the third cycle)."""
    changes = [c.change for c in run.cycles[2:] if c.change]
    return float(np.median([b / a for a, b in zip(changes, changes[1:])]))


def _table(run: CycleRun) -> list[str]:
    rows = run.table()
    keys = [k for k in rows[0] if k not in ("wall [s]",)]
    lines = ["| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    for row in rows:
        cells = []
        for k in keys:
            v = row[k]
            cells.append("-" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    return lines


def _checks(run: CycleRun, setpoint: float) -> list[tuple[str, bool, str]]:
    last = run.cycles[-3:]
    means = [c.rail_mean for c in last]
    worst_mean = max(abs(m - setpoint) for m in means)  # type: ignore[operator]
    changes = [abs(b.injected[k] / a.injected[k] - 1) for a, b in zip(last, last[1:])
               for k in a.injected]
    return [("rail mean of the last three cycles within 0.5 MPa of the setpoint",
             worst_mean < MEAN_WITHIN, f"largest deviation {worst_mean * 1e-6:.3f} MPa"),
            ("each cylinder's quantity changes < 0.5 % cycle to cycle (last three)",
             max(changes) < QUANTITY_WITHIN, f"largest change {max(changes) * 100:.3f} %")]


def _progress(cycle) -> None:
    row = cycle.row()
    print("  ".join(f"{k}={v:.5g}" if isinstance(v, float) else f"{k}={v}"
                    for k, v in row.items()), flush=True)


def main() -> None:
    if "--only-map" in sys.argv:
        page = (ROOT / "docs" / "cycles.md").read_text()
        head = page[:page.index(MAP_START)] if MAP_START in page else page + "\n"
        (ROOT / "docs" / "cycles.md").write_text(head + "\n".join(_map()))
        return
    compiled = injnet.compile(MODEL)
    circuit = compiled.bind()
    setpoint = float(circuit.value("p_set"))  # type: ignore[arg-type]
    if "--resume" in sys.argv:
        with open(sys.argv[sys.argv.index("--resume") + 1], "rb") as handle:
            settle = pickle.load(handle)
    else:
        print("to the periodic state:")
        settle = run_cycles(compiled, circuit, until_periodic=TOLERANCE,
                            max_cycles=MAX_CYCLES, keep="last", progress=_progress)
    if "--save" in sys.argv:
        with open(sys.argv[sys.argv.index("--save") + 1], "wb") as handle:
            pickle.dump(settle, handle)
    print(settle.verdict())
    before = settle.results
    print(f"setpoint step to {STEP_TO * 1e-6:g} MPa:")
    stepped = compiled.bind({"p_set": STEP_TO})
    step = run_cycles(compiled, stepped, cycles=STEP_CYCLES, keep="all",
                      overrides={"p_set": STEP_TO},
                      start=Resume(before.time[-1], before.final), progress=_progress)
    checks = _checks(settle, setpoint)
    reached = abs(step.cycles[-1].rail_mean - STEP_TO)  # type: ignore[operator]
    checks.append((f"rail mean of the last step cycle within 0.5 MPa of {STEP_TO * 1e-6:g} MPa",
                   reached < MEAN_WITHIN, f"deviation {reached * 1e-6:.3f} MPa"))
    _figure(before, step.results, setpoint)
    previous = (ROOT / "docs" / "cycles.md").read_text() if (ROOT / "docs" / "cycles.md").exists() \
        else ""
    kept = previous[previous.index(MAP_START):] if MAP_START in previous else ""
    spill = settle.cycles[-1].spill / 60e-3  # type: ignore[operator]
    decay = (*_loop_decay(spill), _measured_decay(settle))
    checks.append(("the loop settles as the valve's static characteristic predicts (decay a "
                   "cycle within 15 %)", abs(decay[3] / decay[2] - 1) < 0.15,
                   f"{decay[3]:.3f} measured, {decay[2]:.3f} predicted"))
    _page(settle, step, checks, compiled.model.x.numel(), decay,
          kept if "--no-map" in sys.argv else "\n".join(_map()))
    if not all(ok for _, ok, _ in checks):
        sys.exit(1)


def _figure(before, after, setpoint: float) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    start = before["crank_angle"][0]
    angle = np.concatenate([before["crank_angle"], after["crank_angle"][1:]]) - start

    def joined(name):
        return np.concatenate([before[name], after[name][1:]])

    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(10, 7.5))
    boundary = 720.0
    axes[0].plot(angle, joined("sensor.p") * 1e-6, lw=0.8, label="rail (sensor)")
    axes[0].plot(angle, joined("setpoint.y") * 1e-6, "k--", lw=1, label="setpoint")
    axes[0].set_ylabel("rail pressure [MPa]")
    axes[1].plot(angle, joined("limit.y"), lw=0.8, label="PCV current")
    axes[1].plot(angle, joined("ff.y"), "k--", lw=1, label="feed-forward")
    axes[1].set_ylabel("current [A]")
    rho = 830.0
    axes[2].plot(angle, joined("pcv.seat.mdot") / rho * 1e6, lw=0.8, label="PCV spill")
    for k in range(1, 5):
        axes[2].plot(angle, joined(f"inj{k}.nozzle.holes.mdot") / rho * 1e6, lw=0.8,
                     label=f"inj{k}")
    axes[2].set_ylabel("flow [mm^3/ms]")
    axes[2].set_xlabel("crank angle from the last settled cycle's start [deg]")
    for ax in axes:
        ax.axvline(boundary, color="r", lw=0.8)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title(f"common_rail_4cyl: setpoint {setpoint * 1e-6:g} -> "
                      f"{STEP_TO * 1e-6:g} MPa at the cycle boundary (red), 2000 rpm")
    fig.tight_layout()
    fig.savefig(FIGURES / "cycles_setpoint_step.png", dpi=110)
    plt.close(fig)


def _map() -> list[str]:
    """The map's section: ``injnet sweep ... --cycles`` run as a user runs it, its rows as a
    table (the last cycle of each point)."""
    from injnet.cli.main import main as cli

    with tempfile.TemporaryDirectory() as folder:
        out = Path(folder) / "map.csv"
        print("the map:", flush=True)
        if cli(["sweep", str(MODEL), "--param", f"p_set={MAP_PRESSURES}", "--param",
                f"engine_speed={MAP_SPEEDS}", "--cycles", str(MAP_CYCLES), "--jobs", "2",
                "--out", str(out)]):
            raise SystemExit("the map's sweep failed")
        with out.open(newline="") as handle:
            rows = [row for row in csv.DictReader(handle) if not row.get("error")]
    keys = ["p_set [MPa]", "engine_speed [rpm]", "rail_mean [MPa]", "rail_ripple [MPa]",
            *(k for k in rows[0] if k.startswith("q_")), "pump [mm^3]", "spill [mm^3]",
            "change [%]"]
    names = {k: next((c for c in rows[0] if c.split(" [")[0] == k.split(" [")[0]), k)
             for k in keys}
    lines = [MAP_START, "",
             f"`injnet sweep common_rail_4cyl --param p_set={MAP_PRESSURES} --param "
             f"engine_speed={MAP_SPEEDS} --cycles {MAP_CYCLES}`: each point starts as the file "
             "says (static start, the rail at its setpoint) and runs "
             f"{MAP_CYCLES} engine cycles; the row is the last cycle's (volumes at 1 bar per "
             "stroke; `change`: the cycle-to-cycle change at its end, as above, mostly the "
             "loop's integrator still settling). The injectors' commands are the same times "
             "at every speed (pilot and main). Up to 160 MPa: the injectors' control valves "
             "(70 N of spring on the ball's seat) lift off on their own at about 178 MPa.", "",
             "| " + " | ".join(keys) + " |", "|" + "---|" * len(keys)]
    short = []
    for row in rows:
        lines.append("| " + " | ".join(_shown(row.get(names[k], "")) for k in keys) + " |")
        setpoint, mean = float(row[names["p_set [MPa]"]]), float(row[names["rail_mean [MPa]"]])
        if float(row[names["spill [mm^3]"]]) == 0 and abs(mean - setpoint) > MEAN_WITHIN * 1e-6:
            short.append(f"{setpoint:g} MPa at {float(row[names['engine_speed [rpm]']]):g} rpm "
                         f"(rail {mean:.4g} MPa)")
    if short:
        lines += ["", "Where the PCV spills nothing, all the pump delivers leaves through the "
                  "injectors and the plunger's gap and the rail stays below its setpoint: "
                  f"{'; '.join(short)}."]
    return [*lines, ""]


def _shown(text: str) -> str:
    try:
        return f"{float(text):.4g}"
    except ValueError:
        return text or "-"


def _page(settle: CycleRun, step: CycleRun, checks, states: int,
          decay: tuple[float, float, float, float], map_section: str) -> None:
    gain, g, expected, measured = decay
    settle_steps = [c.steps for c in settle.cycles]
    lines = [
        "# The four-cylinder system cycle by cycle",
        "",
        "Generated by `python docs/make_cycles.py`; edit the generator, not this page.",
        "",
        "`models/common_rail_4cyl.yaml` at 2000 rpm (one engine cycle: 720 degCA = 60 ms), its "
        "rail pressure held by the PCV on a PI loop with the valve's static characteristic as "
        "feed-forward (the model file says where every value comes from). The first cycle "
        "starts as the file says (static start: every mass at rest, the rail at the "
        "setpoint); each next one continues from where the one before ended. A cycle's "
        "`change` is the largest over the "
        f"{states} states of the change at the cycle boundary from the cycle before, relative "
        "to the state's swing over the cycle (at least 1 % of its magnitude); `slowest` names "
        "that state. Quantities are volumes at 1 bar.",
        "",
        f"## To the periodic state (tolerance {TOLERANCE * 100:g} %)",
        "",
        *_table(settle),
        "",
        str(settle.verdict()),
        "",
        f"Integrator steps per cycle: {min(settle_steps)} to {max(settle_steps)}.",
        "",
        f"## Setpoint step to {STEP_TO * 1e-6:g} MPa",
        "",
        "At the end of the last periodic cycle the setpoint steps; the feed-forward moves the "
        "PCV's current at once and the valve shuts until the pump's surplus has raised the "
        "rail. Expected from the flows alone: the spill the valve no longer passes "
        f"({settle.cycles[-1].spill * 1e9 / 60:.1f} mm^3/ms over the cycle) raises the rail "
        "and its lines (about 26 cm^3, bulk modulus about 1.9 GPa) by 20 MPa in about "
        f"{26e-6 * 20e6 / 1.9e9 / (settle.cycles[-1].spill / 60e-3) * 1e3:.0f} ms.",
        "",
        *_table(step),
        "",
        "![setpoint step](figures/cycles_setpoint_step.png)",
        "",
        "The loop's expected settling: the PCV alone, fed the same mean spill, holds "
        f"{gain * 1e-6:.1f} MPa more per ampere: the static characteristic of the valve model "
        "at that flow, with the ball lifted (the pressure and jet forces on it), not the "
        "magnet's force over the seat bore of a closed seat, k_F/A_s. The valve follows the "
        "current far faster than the PI's "
        f"integrator moves, so one slow mode is left, decaying at (g/(1+g))/Ti with g = Kp "
        f"dp/di = {g:.3f}: by {expected:.2f} over a 60 ms cycle. Measured, the cycle-to-cycle "
        f"change falls by {measured:.2f} a cycle (median from the third cycle of the run to "
        "the periodic state; a prediction, nothing tuned to it).",
        "",
        "## Checks",
        "",
        *[f"- {'PASS' if ok else 'FAIL'}: {what} ({figure})" for what, ok, figure in checks],
        "",
        map_section,
    ]
    (ROOT / "docs" / "cycles.md").write_text("\n".join(lines))
    print("\n".join(lines[-len(checks) - 2:-1]))


if __name__ == "__main__":
    main()
