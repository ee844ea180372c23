"""Regenerate docs/validation.md and its figures: every comparison with a published number.

Run from the repository root: python docs/make_validation.py   (about a minute on 2 cores)
Physics checks against analytic results live in tests/ (each with its tolerance); this
record gathers the comparisons with the reference papers and the figures an engineer reads.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import injnet
from injnet.analysis.injection import injector_sheet, summarize
from injnet.analysis.sweep import nozzle_study, plot_map, plot_traces, sweep
from injnet.io.yaml_loader import parse_circuit

ROOT = Path(__file__).resolve().parents[1]
MODELS, DOCS = ROOT / "models", ROOT / "docs"
FIGURES = DOCS / "figures"
SOLENOID, PIEZO = MODELS / "solenoid_injector.yaml", MODELS / "piezo_injector.yaml"


# the injector body and the valve-stop holder made rigid (k_B, k_Bc: 1e11 N/m)
STIFF_BODY = {"inj.piston.k_body": 1e11, "inj.valve.body_c.k": 1e11}

def row(check: str, reference: str, ours: float, published: float | None, unit: str,
        note: str = "") -> str:
    diff = "" if published in (None, 0) else f"{100 * (ours / published - 1):+.1f} %"
    pub = "" if published is None else f"{published:.4g}"
    return f"| {check} | {reference} | {ours:.4g} | {pub} | {unit} | {diff} | {note} |"


def table1_holes() -> list[str]:
    """Steady flows of Z and A at 10 MPa drop and 4 MPa back pressure (Table 1)."""
    lines = []
    for name, d, cd, measured in (("Z", 249e-6, 0.69, 5.3e-6), ("A", 280e-6, 0.67, 6.5e-6)):
        c = parse_circuit(f"""
fluid: {{model: iso4113, temperature: 40 degC}}
components:
  up: {{type: pressure_source, p: 14 MPa}}
  hole: {{type: orifice, d: {d}, cd: {cd}}}
  down: {{type: pressure_source, p: 4 MPa}}
connections: [[up.port, hole.a], [hole.b, down.port]]
""")
        q = injnet.simulate(c, t_end=1e-5)["hole.q"][-1]
        lines.append(row(f"steady flow of hole {name}", "Table 1", q * 1e6, measured * 1e6,
                         "cm^3/s", "cd set from this measurement (calibration, not a check)"))
    return lines


def events() -> tuple[list[str], dict]:
    c = injnet.load_circuit(SOLENOID)
    lines, figures = [], {}
    base = injnet.simulate(c)
    injector_sheet(c, base, FIGURES / "solenoid_injector.png")
    s = summarize(c, base)
    figures["solenoid"] = s
    lines.append(row("mass balance, one event (ET 1 ms, 140 MPa)", "conservation",
                     abs(s.balance_error) * 100, None, "% of injected", "must be < 0.1 %"))
    coil = base["inj.valve.coil.L"]
    lines.append(row("solenoid inductance, control valve closed (at rest)",
                     "Table 3 (model; 137 uH measured at 5 kHz)", coil[0] * 1e6, 134.0, "uH",
                     f"air gaps chosen for it; {coil.max() * 1e6:.0f} uH with the armature attracted"))
    lifts = {}
    for p in (80, 160):
        r = injnet.simulate(c, t_end=5e-3, overrides={"rail.p": f"{p} MPa", "driver.ET": "2.2 ms"})
        lifts[p] = summarize(c, r).needle_lift
        stiff = injnet.simulate(c, t_end=5e-3, overrides={
            "rail.p": f"{p} MPa", "driver.ET": "2.2 ms", **STIFF_BODY})
        lifts[(p, "stiff")] = summarize(c, stiff).needle_lift
    slope = (lifts[160] - lifts[80]) / 80 * 1e6
    body = ((lifts[160] - lifts[(160, "stiff")]) - (lifts[80] - lifts[(80, "stiff")])) / 80 * 1e6
    lines.append(row("max needle lift vs rail pressure, slope", "D11: K1", slope, 1.59, "um/MPa"))
    lines.append(row("max needle lift at 80 MPa", "D11: K1 p + K2", lifts[80] * 1e6,
                     364 + 1.59 * 80, "um"))
    lines.append(row("body share of the lift slope", "paper: 0.41 um/MPa", body, 0.41, "um/MPa"))
    for p, paper in ((140, 4.3), (80, 3.6)):
        on = summarize(c, injnet.simulate(c, t_end=5e-3, overrides={
            "rail.p": f"{p} MPa", "driver.ET": "1.23 ms"}))
        off = summarize(c, injnet.simulate(c, t_end=5e-3, overrides={
            "rail.p": f"{p} MPa", "driver.ET": "1.23 ms", **STIFF_BODY}))
        lines.append(row(f"volume lost without body compliance, {p} MPa, ET 1230 us",
                         "paper Fig. 13", 100 * (1 - off.volume / on.volume), paper, "%",
                         f"k_B, k_Bc set to 1e11 N/m; max needle lift {on.needle_lift * 1e6:.0f} um "
                         f"-> {off.needle_lift * 1e6:.0f} um"))
    p = injnet.load_circuit(PIEZO)
    pr = injnet.simulate(p)
    injector_sheet(p, pr, FIGURES / "piezo_injector.png")
    ps = summarize(p, pr)
    rho = ps.mass / ps.volume
    lines.append(row("piezo injector: needle (poppet) lift", "piezo paper", ps.needle_lift * 1e3,
                     0.22, "mm"))
    lines.append(row("piezo injector: event duration", "piezo paper (~1 ms)",
                     (ps.end - ps.start) * 1e3, 1.0, "ms"))
    lines.append(row("piezo injector: peak mass flow", "piezo paper", ps.peak_rate, 0.055, "kg/s"))
    lines.append(row("piezo injector: peak volume flow", "piezo paper",
                     ps.peak_rate / rho * 1e3, 0.0625, "L/s"))
    return lines, figures


def maps() -> list[str]:
    grid = {"rail.p": [80e6, 100e6, 120e6, 140e6], "driver.ET": [300e-6, 500e-6, 800e-6, 1000e-6,
                                                                1300e-6]}
    circuit = injnet.load_circuit(SOLENOID)
    rows = sweep(SOLENOID, grid, progress=False)
    plot_map(rows, grid, FIGURES / "injection_map.png", circuit=circuit)
    volume = {(r["rail.p"], r["driver.ET"]): r["injected_mm3"] for r in rows}
    lines = [row("pilot volume, ET 300 us, 140 MPa", "issue: a few mm^3", volume[(140e6, 300e-6)],
                 None, "mm^3"),
             row("main volume, ET 1000 us, 140 MPa", "issue: tens of mm^3",
                 volume[(140e6, 1000e-6)], None, "mm^3")]
    # every event to its end: the sweep runs a point longer while its main is still injecting
    dwell = {"driver.dwell": [round(0.2e-3 + 0.1e-3 * k, 6) for k in range(11)]}
    fixed = {"driver.ET_pilot": "0.3 ms", "driver.ET": "0.8 ms"}
    rows = sweep(SOLENOID, dwell, progress=False, fixed=fixed)
    assert not any(r["error"] for r in rows), [r["error"] for r in rows if r["error"]]
    plot_map(rows, dwell, FIGURES / "dwell.png", quantity="main_mm3", circuit=circuit)
    mains = [r["main_mm3"] for r in rows]
    extended = sum(r["t_end_ms"] > 3.5 for r in rows)
    lines.append(row("main volume, spread over dwell 0.2–1.2 ms", "pressure waves",
                     max(mains) - min(mains), None, "mm^3",
                     f"pilot 0.3 ms + main 0.8 ms; {extended} of {len(rows)} runs extended "
                     "past 3.5 ms until the main had ended"))
    return lines


def nozzle() -> list[str]:
    """Hole count at equal total area (7 x 0.14 mm), rounded and sharp inlets."""
    area = 7 * math.pi / 4 * 0.14e-3**2
    lines = ["", "Nozzle study, equal total hole area 0.108 mm^2, ET 1 ms, 140 MPa "
             "(`injnet nozzle-study`):", "",
             "| inlet radius | holes | diameter [um] | injected [mm^3] | peak exit velocity [m/s] "
             "| mu at peak rate |", "|---|---|---|---|---|---|"]
    for inlet in ("20 um", "5 um"):
        rows = nozzle_study(SOLENOID, "holes", [3, 5, 7, 10], area, progress=False,
                            fixed={"inj.nozzle.r_inlet": inlet})
        if inlet == "20 um":
            plot_traces(rows, "inj.nozzle.holes.q", "inj.nozzle.holes.n",
                        FIGURES / "nozzle_study.png", scale=1e6, ylabel="injection rate [mm^3/ms]")
        lines += [f"| {inlet} | {r['inj.nozzle.holes.n']:.0f} | {r['inj.nozzle.holes.d'] * 1e6:.1f} | "
                  f"{r['injected_mm3']:.2f} | {r['exit_velocity_m_s']:.0f} | {r['mu_at_peak']:.3f} |"
                  for r in rows]
    lines += ["", "Rounded inlets: wall friction (D5–D6, larger l/d) makes many small holes pass "
              "less. Sharp inlets: the large holes, at the smaller r/d, cavitate (D7–D9) and the "
              "order turns."]
    return lines


def water_hammer() -> list[str]:
    res = injnet.simulate(MODELS / "water_hammer.yaml")
    rho = 830 * math.exp((10e6 - 1e5) / 1.5e9)
    c = math.sqrt(1.5e9 / rho) / math.sqrt(1 + 0.91 * 1.5e9 / 2.1e11 * 0.01 / 2e-3)
    t, p = res.time, res["line.p[50]"]
    before = np.searchsorted(t, 1.9e-3)
    v0 = res["line.mdot[49]"][before] / (rho * math.pi / 4 * 0.01**2)
    window = (t > 2.1e-3 + 0.6 * 3 / c) & (t < 2.1e-3 + 1.8 * 3 / c)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.5))
    ax.plot(t * 1e3, p * 1e-6)
    ax.set_xlabel("time [ms]")
    ax.set_ylabel("pressure at the valve [MPa]")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(FIGURES / "water_hammer.png", dpi=110)
    plt.close(fig)
    return [row("water hammer: first rise", "Joukowsky rho c v0", np.mean(p[window]) - 10e6,
                rho * c * v0, "Pa", "N = 50, c from D15")]


def main() -> None:
    FIGURES.mkdir(exist_ok=True)
    header = ["| check | reference | injnet | published | unit | difference | note |",
              "|---|---|---|---|---|---|---|"]
    lines_events, _ = events()
    body = table1_holes() + lines_events + maps() + water_hammer()
    text = ["# Validation record", "",
            "Generated by `python docs/make_validation.py`; do not edit by hand. Physics checks",
            "against analytic solutions and conservation laws are the tests (`tests/`), each with",
            "its tolerance; this page compares the shipped models with the reference papers",
            "(EQUATIONS.md numbering) and shows the figures.", "", *header, *body, "",
            "No published injection map with numbers was available among the stored sources; the",
            "map is compared with the magnitudes the project asked for (a pilot of a few mm^3 at",
            "ET 300 us, tens of mm^3 at ET 1000 us and 140 MPa) and should be checked against a",
            "measured UNIJET/CRI map when one is at hand.", *nozzle(), "",
            "![nozzle study: injection rate per hole count](figures/nozzle_study.png)", "",
            "![solenoid injector](figures/solenoid_injector.png)", "",
            "![injection map](figures/injection_map.png)", "",
            "![main injection against the dwell after a 0.3 ms pilot](figures/dwell.png)", "",
            "![piezo injector](figures/piezo_injector.png)", "",
            "![water hammer](figures/water_hammer.png)", ""]
    (DOCS / "validation.md").write_text("\n".join(text))
    print("\n".join(body))


if __name__ == "__main__":
    main()
