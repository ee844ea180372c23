"""The injection summary: what an injector engineer reads off one event.

A circuit names the parts that play each role (YAML ``report: injector: {...}``):

- ``nozzle``: the flow path to the cylinder (its ``m`` is the injected mass);
- ``needle``: the needle mass (lift); ``control_valve``: the pilot-valve mass (lift), or the
  piezo injector's poppet;
- ``control_volume``: the chamber whose pressure drives the needle;
- ``driver``: the drive source (its ``t_start`` is the electrical command);
- ``supply``, ``return``: flow paths into the injector and back to the tank;
- ``control_flow``: the control valve's flow (dynamic leakage), ``leaks``: guide leakages
  (static leakage).

Volumes are at the density of the fluid at 1 bar (the way injected quantities are quoted).
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..core.circuit import Circuit
from ..core.errors import CircuitError
from ..solver.results import Results

SOI_THRESHOLD = 0.01  # start/end of injection: the rate crosses 1 % of its peak

@dataclass
class InjectionSummary:
    """Figures of one injection event, SI units (the printout converts)."""

    mass: float
    volume: float
    start: float | None
    end: float | None
    delay: float | None
    needle_lift: float
    valve_lift: float | None
    dynamic_leak: float | None
    static_leak: float | None
    p_cv_min: float | None
    p_cv_max: float | None
    peak_rate: float
    balance_error: float | None

    def as_row(self) -> dict[str, float]:
        """Engineering units for tables: mg, mm^3, us, um, MPa, kg/s."""
        def scaled(value, factor):
            return None if value is None else value * factor

        return {
            "injected_mg": self.mass * 1e6, "injected_mm3": self.volume * 1e9,
            "soi_us": scaled(self.start, 1e6), "eoi_us": scaled(self.end, 1e6),
            "hydraulic_delay_us": scaled(self.delay, 1e6),
            "needle_lift_um": self.needle_lift * 1e6,
            "valve_lift_um": scaled(self.valve_lift, 1e6),
            "dynamic_leak_mm3": scaled(self.dynamic_leak, 1e9),
            "static_leak_mm3": scaled(self.static_leak, 1e9),
            "p_cv_min_MPa": scaled(self.p_cv_min, 1e-6), "p_cv_max_MPa": scaled(self.p_cv_max, 1e-6),
            "peak_rate_kg_s": self.peak_rate,
            "mass_balance_error_pct": scaled(self.balance_error, 100),
        }

    def text(self) -> str:
        row = self.as_row()

        def fmt(key, label, unit, digits=3):
            value = row[key]
            return f"  {label:34s} {'-' if value is None else f'{value:.{digits}g}'} {unit}"

        lines = [fmt("injected_mg", "injected mass per stroke", "mg"),
                 fmt("injected_mm3", "injected volume per stroke", "mm^3 (at 1 bar)"),
                 fmt("soi_us", "start of injection", "us"),
                 fmt("eoi_us", "end of injection", "us"),
                 fmt("hydraulic_delay_us", "hydraulic delay after the command", "us"),
                 fmt("needle_lift_um", "maximum needle lift", "um"),
                 fmt("valve_lift_um", "maximum control-valve lift", "um"),
                 fmt("dynamic_leak_mm3", "dynamic leakage per stroke", "mm^3"),
                 fmt("static_leak_mm3", "static leakage per stroke", "mm^3"),
                 fmt("p_cv_min_MPa", "control-volume pressure, min", "MPa"),
                 fmt("p_cv_max_MPa", "control-volume pressure, max", "MPa"),
                 fmt("peak_rate_kg_s", "peak injection rate", "kg/s"),
                 fmt("mass_balance_error_pct", "mass balance error (of injected)", "%", 2)]
        return "\n".join(lines)


def command_start(values: dict) -> float:
    """When a driver's (first) command starts: t_start, plus crank_angle / engine_speed for a
    command timed in crank angle."""
    start = float(values["t_start"])
    if "crank_angle" in values and "engine_speed" in values:
        start += float(values["crank_angle"]) / float(values["engine_speed"])
    return start


def reference_density(circuit: Circuit) -> float:
    fluid = circuit.fluid
    fluid.bind({k: ca.SX(v) for k, v in fluid.values.items()})
    return float(ca.evalf(fluid.rho(ca.SX(1e5))))


def _passed(results: Results, name: str) -> float:
    series = results[f"{name}.m"]
    return float(series[-1] - series[0])


def injector_roles(circuit: Circuit, path: str | None = None) -> dict:
    """The roles of the injector at instance ``path`` ("" the circuit itself; by default the
    circuit's only injector)."""
    injectors = circuit.injectors()
    if path is None:
        if len(injectors) != 1:
            raise CircuitError("this circuit has no 'report: injector' roles to summarise" if
                               not injectors else "this circuit has several injectors "
                               f"({', '.join(injectors)}): say which")
        return next(iter(injectors.values()))
    if path not in injectors:
        raise CircuitError(f"no injector report at '{path}'; injectors: "
                           f"{', '.join(injectors) or 'none'}")
    return injectors[path]


def stored_mass(results: Results) -> np.ndarray:
    """The fluid mass the circuit holds, against time: every node volume and pipe cell."""
    return sum((results[n] for n in results.columns
                if (n.startswith("node[") and n.endswith("].m")) or ".m[" in n),
               np.zeros_like(results.time))


def summarize(circuit: Circuit, results: Results, path: str | None = None) -> InjectionSummary:
    """The injection figures of a run of ``circuit`` for its injector at ``path`` (default:
    its only injector)."""
    roles = injector_roles(circuit, path)
    t = results.time
    nozzle = roles["nozzle"]
    rate = results[f"{nozzle}.mdot"]
    mass = _passed(results, nozzle)
    rho = reference_density(circuit)
    peak = float(np.max(rate))
    start = end = delay = None
    if mass / rho > 0.05e-9:  # below 0.05 mm^3 there is no injection to time
        above = np.where(rate > SOI_THRESHOLD * peak)[0]
        start, end = float(t[above[0]]), float(t[above[-1]])
        driver = roles.get("driver")
        if driver and "t_start" in circuit.components[driver].values:
            delay = start - command_start(circuit.components[driver].values)

    def lift(role: str) -> float | None:
        name = roles.get(role)
        if not name:
            return None
        x = results[f"{name}.x"]
        return float(np.max(x) - x[0])

    def passed(role: str) -> float | None:
        """Volume that went through the role's flow paths, whichever way each is drawn."""
        names = roles.get(role)
        if not names:
            return None
        names = names if isinstance(names, list) else [names]
        return sum(abs(_passed(results, n)) for n in names) / rho

    cv = roles.get("control_volume")
    p_cv = results[f"{cv}.p"] if cv else None
    balance = None
    if roles.get("supply") and roles.get("return") and mass > 0:
        stored = stored_mass(results)
        supplied = _passed(results, roles["supply"])
        returned = _passed(results, roles["return"])
        balance = (supplied - mass - returned - float(stored[-1] - stored[0])) / mass
    return InjectionSummary(
        mass=mass, volume=mass / rho, start=start, end=end, delay=delay,
        needle_lift=lift("needle") or 0.0, valve_lift=lift("control_valve"),
        dynamic_leak=passed("control_flow"), static_leak=passed("leaks"),
        p_cv_min=None if p_cv is None else float(np.min(p_cv)),
        p_cv_max=None if p_cv is None else float(np.max(p_cv)),
        peak_rate=peak, balance_error=balance)


def injector_sheet(circuit: Circuit, results: Results, path: str) -> None:
    """The standard injector sheet: drive, control-valve lift, control-volume pressure,
    needle lift and injection rate on one time axis."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    roles = injector_roles(circuit)
    rho = reference_density(circuit)
    panels = []
    driver = roles.get("driver")
    if driver:  # a current-regulated driver shows its current, a voltage command its voltage
        if circuit.components[driver].type_name == "peak_and_hold":
            panels.append(("drive current [A]", -results[f"{driver}.i"]))
        else:
            panels.append(("drive voltage [V]", results[f"{driver}.u"]))
    if roles.get("control_valve"):
        x = results[f"{roles['control_valve']}.x"]
        panels.append(("control-valve lift [um]", (x - x[0]) * 1e6))
    if roles.get("control_volume"):
        panels.append(("control-volume pressure [MPa]", results[f"{roles['control_volume']}.p"] * 1e-6))
    x = results[f"{roles['needle']}.x"]
    panels.append(("needle lift [um]", (x - x[0]) * 1e6))
    panels.append(("injection rate [mm^3/ms]", results[f"{roles['nozzle']}.mdot"] / rho * 1e6))
    fig, axes = plt.subplots(len(panels), 1, sharex=True, figsize=(8, 1.9 * len(panels) + 0.8))
    for ax, (label, values) in zip(np.atleast_1d(axes), panels):
        ax.plot(results.time * 1e3, values)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("time [ms]")
    fig.suptitle(circuit.name)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
