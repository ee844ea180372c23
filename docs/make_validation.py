"""Regenerate docs/validation.md and its figures: every comparison with a published number.

Run from the repository root: python docs/make_validation.py   (a few minutes on 2 cores)

Every row has a kind, derived here from the model files themselves, so that it cannot drift
from what was tuned:
- calibrated: a value in the model was set from this figure. Such a value says so on its own
  line of the model file (or of a part it includes): "calibrated:" followed by the figure IDs
  of ``FIGURES`` in brackets, in a comment or in a parameter's description;
- predicted: nothing was tuned to it (an independent check of the model);
- magnitude: only an order of magnitude is known.
A failing row stays in the table with its difference. Physics checks against analytic results
live in tests/ (each with its tolerance); this record gathers the comparisons with the
reference papers and the figures an engineer reads.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

import injnet
from injnet.analysis.injection import injector_sheet, summarize
from injnet.analysis.sweep import nozzle_study, plot_map, plot_traces, sweep
from injnet.io.yaml_loader import parse_circuit

ROOT = Path(__file__).resolve().parents[1]
MODELS, DOCS = ROOT / "models", ROOT / "docs"
FIGURES_DIR = DOCS / "figures"
SOLENOID, PIEZO = MODELS / "solenoid_injector.yaml", MODELS / "piezo_injector.yaml"
WATER_HAMMER = MODELS / "water_hammer.yaml"

#: the published figures a row can compare with, by ID (the IDs the model files' marks use)
FIGURES = {
    "Table1-Z": "Table 1: steady flow of hole Z", "Table1-A": "Table 1: steady flow of hole A",
    "Table3-L": "Table 3: inductance computed, valve closed",
    "Table3-L-measured": "inductance measured at 5 kHz",
    "Fig12a-140": "Fig. 12a / D11 at 140 MPa", "Fig12a-80": "Fig. 12a / D11 at 80 MPa",
    "D11-K1": "D11: K1", "D11-K2": "D11: K2",
    "Fig12a-body-140": "Fig. 12a: body share, 140 MPa",
    "Fig12a-body-80": "Fig. 12a: body share, 80 MPa",
    "Fig12a-parts": "Fig. 12a: dashed line (parts only), K1 - 0.41",
    "Fig12b-140": "Fig. 12b: -0.06 um/MPa, 140 MPa", "Fig12b-80": "Fig. 12b: -0.06 um/MPa, 80 MPa",
    "Fig12b-160": "Fig. 12b: -0.06 um/MPa, 160 MPa",
    "Fig13-140": "Fig. 13a: 4.3 %", "Fig13-80": "Fig. 13b: 3.6 %",
    "pilot-140": "issue: a pilot of a few mm^3", "main-140": "issue: tens of mm^3",
    "Fig8-points": "Fig. 8 operating points: mains of tens of mm^3, pilots of a few",
    "dwell": "pressure waves (no published number)",
    "Fig4": "Fig. 4 (shape only in the text)", "Fig7": "Fig. 7 (no numbers in the text)",
    "piezo-lift": "piezo paper: lift", "piezo-duration": "piezo paper: ~1 ms",
    "piezo-peak-mass": "piezo paper: peak mass flow",
    "piezo-peak-volume": "piezo paper: peak volume flow",
    "piezo-speed-ratio": "piezo paper: 875 / 400",
    "piezo-speed": "piezo paper: 400 and 875 read as mm/s",
    "conservation": "conservation of mass", "Joukowsky": "Joukowsky rho c v0",
}
_MARK = re.compile(r"calibrated:\s*\[([^\]]*)\]")
_INCLUDE = re.compile(r"\bfile:\s*([\w./-]+\.yaml)")

# the injector body and the valve-stop holder made rigid (k_B, k_Bc: 1e11 N/m)
STIFF_BODY = {"inj.piston.k_body": 1e11, "inj.valve.body_c.k": 1e11}
REST = 2.35e-3  # [s] ET 2.2 ms from 0.2 ms: needle and pin at rest on their stops


def calibration_marks(path: Path) -> dict[str, list[str]]:
    """Figure ID -> the places ("parts/nozzle.yaml:33") of the values set from it, in the model
    file and every part it includes. An unknown ID is an error, so that a typo cannot hide a
    calibration."""
    marks: dict[str, list[str]] = {}
    seen: set[Path] = set()

    def scan(file: Path) -> None:
        if file in seen:
            return
        seen.add(file)
        for number, line in enumerate(file.read_text().splitlines(), 1):
            for group in _MARK.findall(line):
                for figure in (g.strip() for g in group.split(",") if g.strip()):
                    if figure not in FIGURES:
                        raise SystemExit(f"{file}:{number}: unknown figure ID '{figure}' "
                                         f"(known: {', '.join(FIGURES)})")
                    marks.setdefault(figure, []).append(
                        f"{file.relative_to(MODELS).as_posix()}:{number}")
            for include in _INCLUDE.findall(line):
                local = file.parent / include
                scan(local if local.exists() else MODELS / include)

    scan(path)
    return marks


@dataclass
class Row:
    check: str
    figure: str
    value: float
    published: float | None
    unit: str
    note: str = ""
    magnitude: bool = False

    def kind(self, marks: dict[str, list[str]]) -> str:
        if self.figure in marks:
            return "calibrated"
        return "magnitude" if self.magnitude else "predicted"

    def line(self, marks: dict[str, list[str]]) -> str:
        kind = self.kind(marks)
        diff = "" if self.published in (None, 0) or self.magnitude else \
            f"{100 * (self.value / self.published - 1):+.1f} %"
        pub = "" if self.published is None else f"{self.published:.4g}"
        note = self.note
        if kind == "calibrated":
            where = "set from it: " + ", ".join(marks[self.figure])
            note = f"{note}; {where}" if note else where
        return (f"| {self.check} | {kind} | {FIGURES[self.figure]} | {self.value:.4g} | {pub} | "
                f"{self.unit} | {diff} | {note} |")


HEADER = ["| check | kind | reference | injnet | published | unit | difference | note |",
          "|---|---|---|---|---|---|---|---|"]


def table(title: str, rows: list[Row], marks: dict[str, list[str]], text: str = "") -> list[str]:
    return ["", f"## {title}", "", *([text, ""] if text else []), *HEADER,
            *(r.line(marks) for r in rows)]


def steady_hole(d: float, length: float, r_d: float, k_i: float, p_up: float,
                p_down: float) -> float:
    """Steady volume flow [m^3/s] of one hole (D5–D9) between two pressures."""
    c = parse_circuit(f"""
fluid: {{model: iso4113, temperature: 40 degC}}
components:
  up: {{type: pressure_source, p: {p_up}}}
  hole: {{type: cavitating_orifice, d: {d}, l: {length}, r_d: {r_d}, K_I: {k_i}}}
  down: {{type: pressure_source, p: {p_down}}}
connections: [[up.port, hole.a], [hole.b, down.port]]
""")
    return float(injnet.simulate(c, t_end=1e-5)["hole.q"][-1])


def length_for(flow: float, d: float, r_d: float, k_i: float, p_up: float, p_down: float) -> float:
    """The hole length that passes ``flow`` (bisection on D5–D6: the flow falls with l)."""
    low, high = 1e-6, 50e-3
    for _ in range(40):
        mid = math.sqrt(low * high)
        low, high = (mid, high) if steady_hole(d, mid, r_d, k_i, p_up, p_down) > flow else (low, mid)
    return math.sqrt(low * high)


HOLES = (("Z", "z", 249e-6, 0.22, 0.034, 5.3e-6), ("A", "a", 280e-6, 0.23, 0.033, 6.5e-6))
READINGS = (("10 MPa upstream, 4 MPa back pressure (6 MPa drop)", 10e6, 4e6),
            ("10 MPa drop, 4 MPa back pressure (14 MPa upstream)", 14e6, 4e6))


def table1(circuit) -> tuple[list[Row], list[str]]:
    """Holes Z and A through D5–D9 with Table 1's d, r/d, K_I: the shipped lengths against the
    measured flows (the shipped reading), and both readings of the test condition."""
    rows, lines, lengths = [], [], {}
    for name, key, d, r_d, k_i, measured in HOLES:
        shipped = circuit.components[f"inj.{key}"].values["l"]
        p_up, p_down = READINGS[0][1:]
        q = steady_hole(d, shipped, r_d, k_i, p_up, p_down)
        rows.append(Row(f"steady flow of hole {name} (D5–D9, l = {shipped * 1e3:.2f} mm)",
                        f"Table1-{name}", q * 1e6, measured * 1e6, "cm^3/s",
                        "10 MPa upstream against 4 MPa"))
        for reading, p_up, p_down in READINGS:
            lengths[(name, reading)] = length_for(measured, d, r_d, k_i, p_up, p_down)
    lines += ["", "Table 1 gives d, r/d and K_I of the holes and their flows \"under a pressure "
              "drop of 10 MPa, with a back pressure of 4 MPa\", not their length. The hole "
              "length that gives the measured flow through D5–D9, for both readings of the "
              "test condition:", "",
              "| reading | Z: length [mm] | Z: l/d | A: length [mm] | A: l/d |", "|---|---|---|---|---|"]
    for reading, _, _ in READINGS:
        lz, la = lengths[("Z", reading)], lengths[("A", reading)]
        lines.append(f"| {reading} | {lz * 1e3:.2f} | {lz / 249e-6:.1f} | {la * 1e3:.2f} | "
                     f"{la / 280e-6:.1f} |")
    lines += ["", "The model reads the first: holes 1.7 and 2.7 mm long, as control-valve pieces "
              "have them. The second needs holes of l/d 33 and 38, 8–11 mm long, and for holes of "
              "1–3 mm the paper's diameters would then give 34–39 % more than the measured flows "
              "(`cavitating_orifice`, 1 mm: Z 7.11, A 9.06 cm^3/s). The injector with the second "
              "reading's lengths, ET 1 ms, 140 MPa:", ""]
    first = summarize(circuit, injnet.simulate(circuit, t_end=5e-3))
    second = summarize(circuit, injnet.simulate(circuit, t_end=5e-3, overrides={
        "inj.l_z": lengths[("Z", READINGS[1][0])], "inj.l_a": lengths[("A", READINGS[1][0])]}))
    lines += ["| reading | injected [mm^3] | SOI [us] | EOI [us] | needle lift [um] | "
              "control volume min [MPa] |", "|---|---|---|---|---|---|"]
    for reading, s in ((READINGS[0][0], first), (READINGS[1][0], second)):
        lines.append(f"| {reading} | {s.volume * 1e9:.1f} | {s.start * 1e6:.0f} | "
                     f"{s.end * 1e6:.0f} | {s.needle_lift * 1e6:.0f} | {s.p_cv_min * 1e-6:.1f} |")
    return rows, lines


def at_rest(circuit, p_mpa: float, stiff: bool) -> tuple[float, float]:
    """Needle-seat clearance and pin lift resting on their stops (ET 2.2 ms), at p_mpa."""
    r = injnet.simulate(circuit, t_end=3e-3, overrides={
        "rail.p": f"{p_mpa} MPa", "driver.ET": "2.2 ms", **(STIFF_BODY if stiff else {})})
    k = int(np.searchsorted(r.time, REST))
    return float(r["inj.nozzle.holes.xi"][k]), float(r["inj.valve.pin.x"][k])


def lifts(circuit) -> tuple[list[Row], list[Row]]:
    """Fig. 12: calibrated at 140 MPa only; 80 and 160 MPa, K1 and K2 are predictions."""
    rest = {(p, stiff): at_rest(circuit, p, stiff) for p in (80, 140, 160) for stiff in (False, True)}
    xi = {p: rest[(p, False)][0] * 1e6 for p in (80, 140, 160)}
    k1 = (xi[160] - xi[80]) / 80
    k2 = xi[80] - 80 * k1
    parts = (rest[(160, True)][0] - rest[(80, True)][0]) * 1e6 / 80
    body = {p: (rest[(p, False)][0] - rest[(p, True)][0]) * 1e6 / p for p in (80, 140)}
    valve = {p: (rest[(p, False)][1] - rest[(p, True)][1]) * 1e6 / p for p in (80, 140, 160)}
    rest_note = "needle at rest on its stop, ET 2.2 ms"
    needle = [
        Row("maximum needle-seat clearance xi_M, 140 MPa", "Fig12a-140", xi[140], 364 + 1.59 * 140,
            "um", rest_note),
        Row("body share of xi_M, 140 MPa (with k_B against a rigid body) / p", "Fig12a-body-140",
            body[140], 0.41, "um/MPa"),
        Row("maximum needle-seat clearance xi_M, 80 MPa", "Fig12a-80", xi[80], 364 + 1.59 * 80,
            "um", rest_note),
        Row("slope of xi_M over 80–160 MPa", "D11-K1", k1, 1.59, "um/MPa"),
        Row("xi_M extrapolated to 0 MPa", "D11-K2", k2, 364, "um"),
        Row("body share of xi_M, 80 MPa / p", "Fig12a-body-80", body[80], 0.41, "um/MPa"),
        Row("slope of xi_M with a rigid body (piston, needle, nozzle, D41)", "Fig12a-parts", parts,
            1.59 - 0.41, "um/MPa", "steel parts of plausible size (chosen, not tuned)"),
    ]
    valve_rows = [Row(f"valve stroke, body against rigid, {p} MPa / p", f"Fig12b-{p}", valve[p],
                      -0.06, "um/MPa", "pin at rest on its stop") for p in (140, 80, 160)]
    return needle, valve_rows


def body_loss(circuit) -> list[Row]:
    rows = []
    for p, paper in ((140, 4.3), (80, 3.6)):
        on = summarize(circuit, injnet.simulate(circuit, t_end=5e-3, overrides={
            "rail.p": f"{p} MPa", "driver.ET": "1.23 ms"}))
        off = summarize(circuit, injnet.simulate(circuit, t_end=5e-3, overrides={
            "rail.p": f"{p} MPa", "driver.ET": "1.23 ms", **STIFF_BODY}))
        rows.append(Row(f"volume lost without body compliance, {p} MPa, ET 1230 us",
                        f"Fig13-{p}", 100 * (1 - off.volume / on.volume), paper, "%",
                        f"k_B, k_Bc 1e11 N/m; needle lift {on.needle_lift * 1e6:.0f} -> "
                        f"{off.needle_lift * 1e6:.0f} um"))
    return rows


def event(circuit) -> tuple[list[Row], list[Row]]:
    base = injnet.simulate(circuit)
    injector_sheet(circuit, base, FIGURES_DIR / "solenoid_injector.png")
    s = summarize(circuit, base)
    coil = base["inj.valve.coil.L"]
    checks = [Row("mass balance, one event (ET 1 ms, 140 MPa)", "conservation",
                  abs(s.balance_error) * 100, None, "% of injected", "must be < 0.1 %")]
    magnet = [Row("solenoid inductance, control valve closed (at rest)", "Table3-L",
                  coil[0] * 1e6, 134.0, "uH",
                  f"{coil.max() * 1e6:.0f} uH with the armature attracted"),
              Row("solenoid inductance, control valve closed (at rest)", "Table3-L-measured",
                  coil[0] * 1e6, 137.0, "uH", "small-signal: 5 kHz leaves the armature at rest")]
    return checks, magnet


def operating_points(circuit) -> tuple[list[Row], list[str]]:
    """Fig. 8's operating points: mains at ET 780, 700, 670 us and pilots at 300 us (its
    pressures are in its legend only; 140 and 80 MPa here), mu_h against xi as in Fig. 8."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = []
    fig, ax = plt.subplots(figsize=(7, 4))
    for p, style in ((140, "-"), (80, "--")):
        for et in (780, 700, 670, 300):
            r = injnet.simulate(circuit, t_end=5e-3, overrides={"rail.p": f"{p} MPa",
                                                               "driver.ET": f"{et} us"})
            s = summarize(circuit, r)
            xi, mu = r["inj.nozzle.holes.xi"], r["inj.nozzle.holes.mu_h"]
            lifted = xi > 1e-6
            ax.plot(xi[lifted] * 1e6, mu[lifted], style, label=f"{p} MPa, ET {et} us")
            pilot = et == 300
            rows.append(Row(f"{'pilot' if pilot else 'main'}, ET {et} us, {p} MPa: injected",
                            "pilot-140" if pilot and p == 140 else "Fig8-points",
                            s.volume * 1e9, None, "mm^3",
                            f"max clearance {xi.max() * 1e6:.0f} um, mu_h {mu[np.argmax(xi)]:.3f} "
                            "there", magnitude=True))
    ax.set_xlabel("needle-seat clearance xi [um]")
    ax.set_ylabel("nozzle-hole discharge coefficient mu_h")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(FIGURES_DIR / "fig8_mu_h.png", dpi=110)
    plt.close(fig)
    return rows, ["", "![mu_h against the clearance at Fig. 8's operating points](figures/fig8_mu_h.png)"]


def maps(circuit) -> list[Row]:
    grid = {"rail.p": [80e6, 100e6, 120e6, 140e6], "driver.ET": [300e-6, 500e-6, 800e-6, 1000e-6,
                                                                1300e-6]}
    rows = sweep(SOLENOID, grid, progress=False)
    plot_map(rows, grid, FIGURES_DIR / "injection_map.png", circuit=circuit)
    volume = {(r["rail.p"], r["driver.ET"]): r["injected_mm3"] for r in rows}
    out = [Row("main volume, ET 1000 us, 140 MPa", "main-140", volume[(140e6, 1000e-6)], None,
               "mm^3", magnitude=True)]
    # every event to its end: the sweep runs a point longer while its main is still injecting
    dwell = {"driver.dwell": [round(0.2e-3 + 0.1e-3 * k, 6) for k in range(11)]}
    fixed = {"driver.ET_pilot": "0.3 ms", "driver.ET": "0.8 ms"}
    rows = sweep(SOLENOID, dwell, progress=False, fixed=fixed)
    assert not any(r["error"] for r in rows), [r["error"] for r in rows if r["error"]]
    plot_map(rows, dwell, FIGURES_DIR / "dwell.png", quantity="main_mm3", circuit=circuit)
    mains = [r["main_mm3"] for r in rows]
    extended = sum(r["t_end_ms"] > 3.5 for r in rows)
    out.append(Row("main volume, spread over dwell 0.2–1.2 ms", "dwell", max(mains) - min(mains),
                   None, "mm^3", f"pilot 0.3 ms + main 0.8 ms; {extended} of {len(rows)} runs "
                   "extended past 3.5 ms until the main had ended", magnitude=True))
    return out


def nozzle() -> list[str]:
    """Hole count at equal total area (7 x 0.14 mm), rounded and sharp inlets."""
    area = 7 * math.pi / 4 * 0.14e-3**2
    lines = ["", "## Nozzle study", "", "Equal total hole area 0.108 mm^2, ET 1 ms, 140 MPa "
             "(`injnet nozzle-study`):", "",
             "| inlet radius | holes | diameter [um] | injected [mm^3] | peak exit velocity [m/s] "
             "| mu at peak rate |", "|---|---|---|---|---|---|"]
    for inlet in ("20 um", "5 um"):
        rows = nozzle_study(SOLENOID, "inj.nozzle.holes", [3, 5, 7, 10], area, progress=False,
                            fixed={"inj.nozzle.r_inlet": inlet})
        if inlet == "20 um":
            plot_traces(rows, "inj.nozzle.holes.q", "inj.nozzle.holes.n",
                        FIGURES_DIR / "nozzle_study.png", scale=1e6,
                        ylabel="injection rate [mm^3/ms]")
        lines += [f"| {inlet} | {r['inj.nozzle.holes.n']:.0f} | {r['inj.nozzle.holes.d'] * 1e6:.1f} | "
                  f"{r['injected_mm3']:.2f} | {r['exit_velocity_m_s']:.0f} | {r['mu_at_peak']:.3f} |"
                  for r in rows]
    lines += ["", "Rounded inlets: wall friction (D5–D6, larger l/d) makes many small holes pass "
              "less. Sharp inlets: the large holes, at the smaller r/d, cavitate (D7–D9) and the "
              "order turns.", "",
              "![nozzle study: injection rate per hole count](figures/nozzle_study.png)"]
    return lines


FIG7_LIFTS = (5, 10, 20, 30, 40, 60, 80, 100, 150, 200, 300, 400, 500)  # [um]


def steady_nozzle(p_rail: float, p_back: float) -> tuple[np.ndarray, ...]:
    """Fig. 7 as a steady test: the nozzle fed at p_rail, the needle held at each lift for
    1 ms (mu_h settles on its steady curve, tau 0.15 ms), flow into p_back."""
    table, t = [[0.0, 0.0]], 0.0
    for lift in FIG7_LIFTS:
        table += [[t + 0.05e-3, lift * 1e-6], [t + 1e-3, lift * 1e-6]]
        t += 1e-3
    c = parse_circuit(f"""
fluid: {{model: iso4113, temperature: 40 degC}}
components:
  rail:   {{type: pressure_source, p: {p_rail}}}
  gallery: {{type: chamber, volume: 120 mm^3, p0: {p_rail}}}
  nozzle: {{type: subcircuit, file: parts/nozzle.yaml, p_start: {p_back}, p_rail: {p_rail}}}
  back:   {{type: pressure_source, p: {p_back}}}
  needle: {{type: position_source, x: {table}}}
connections:
  - [rail.port, gallery.port, nozzle.gallery]
  - [nozzle.cylinder, back.port]
  - [needle.flange, nozzle.needle]
""", source="fig7", directory=MODELS)
    r = injnet.simulate(c, t_end=t, dt=2e-5, rtol=1e-7)
    ends = np.searchsorted(r.time, [(k + 1) * 1e-3 - 1e-5 for k in range(len(FIG7_LIFTS))])
    q = r["nozzle.holes.q"][ends]
    rho = r["nozzle.holes.mdot"][ends] / q
    area = 7 * math.pi / 4 * 0.14e-3**2
    mu = q / (area * np.sqrt(2 * (p_rail - p_back) / rho))
    return r["nozzle.holes.xi"][ends], q, mu, r["nozzle.holes.mu_h"][ends]


def fig7() -> tuple[list[Row], list[str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    rows = []
    for p_rail, p_back, label in ((10e6, 1e5, "10 MPa, ambient"), (20e6, 1e5, "20 MPa, ambient"),
                                  (10e6, 4e6, "10 MPa, 4 MPa"), (20e6, 4e6, "20 MPa, 4 MPa")):
        xi, q, mu, mu_h = steady_nozzle(p_rail, p_back)
        left.plot(xi * 1e6, q * 1e6, "o-", ms=3, label=label)
        right.plot(xi * 1e6, mu, "o-", ms=3, label=label)
        rows.append(Row(f"steady flow at 500 um lift, {label}", "Fig7", q[-1] * 1e6, None,
                        "cm^3/s", f"mu {mu[-1]:.3f} overall, holes' mu_h {mu_h[-1]:.3f}; "
                        f"mu at 20 um {mu[2]:.3f}"))
    right.plot(xi * 1e6, mu_h, "k:", label="holes' steady curve mu_s (chosen)")
    left.set_ylabel("steady flow [cm^3/s]")
    right.set_ylabel("stationary discharge coefficient")
    for ax in (left, right):
        ax.set_xlabel("needle-seat clearance [um]")
        ax.grid(True, alpha=0.3)
    right.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(FIGURES_DIR / "fig7_steady_nozzle.png", dpi=110)
    plt.close(fig)
    text = ["", "The needle held at fixed lifts by a position source on the nozzle part "
            "(`parts/nozzle.yaml`), fed at 10 or 20 MPa, into ambient or 4 MPa; mu is the flow "
            "over 7 A_hole sqrt(2 dp / rho), dp rail to back pressure (seat included). The "
            "paper's Fig. 7 numbers are not in the text, so nothing is compared; the holes' "
            "steady curve mu_s is chosen.", "",
            "![Fig. 7 as a steady test of the nozzle](figures/fig7_steady_nozzle.png)"]
    return rows, text


def fig4() -> tuple[list[Row], list[str]]:
    """Fig. 4: one hole, same d and l, r/d 0.2 and 0.02, p_u held, p_d lowered."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 3.6))
    rows = []
    for r_d in (0.2, 0.02):
        c = parse_circuit(f"""
fluid: {{model: iso4113, temperature: 40 degC}}
components:
  up:   {{type: pressure_source, p: 30 MPa}}
  hole: {{type: cavitating_orifice, d: 0.25 mm, l: 1 mm, r_d: {r_d}}}
  down: {{type: pressure_source, p: [[0, 29.9 MPa], [1 ms, 0.1 MPa]]}}
connections: [[up.port, hole.a], [hole.b, down.port]]
""")
        r = injnet.simulate(c, t_end=1e-3, dt=5e-6)
        dp, q, mu = r["hole.dp"], r["hole.q"], r["hole.mu"]
        left.plot(dp * 1e-6, q * 1e6, label=f"r/d = {r_d}")
        right.plot(dp * 1e-6, mu, label=f"r/d = {r_d}")
        choked = np.asarray(r["hole.cavitating"]) > 0.5
        onset = float(dp[np.argmax(choked)] * 1e-6) if choked.any() else float("nan")
        rows.append(Row(f"r/d = {r_d}: Q/Q0 at the largest drop over its maximum", "Fig4",
                        float(mu[-1] / mu.max()), None, "1",
                        (f"chokes from dp = {onset:.1f} MPa on (30 MPa upstream); the flow then "
                         f"stays at {q[-1] * 1e6:.2f} cm^3/s; paper: falls") if choked.any()
                        else "no cavitation: rises monotonically; paper: monotonic"))
    left.set_ylabel("flow Q [cm^3/s]")
    right.set_ylabel("Q / Q0 = mu (Q0 = A sqrt(2 dp / rho))")
    for ax in (left, right):
        ax.set_xlabel("pressure drop p_u - p_d [MPa]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(FIGURES_DIR / "fig4_orifice.png", dpi=110)
    plt.close(fig)
    text = ["", "One hole of 0.25 mm x 1 mm at 30 MPa upstream, the downstream pressure lowered "
            "(`cavitating_orifice`, D5–D9). D9 fixes the choked flow by p_u - p_v, so the flow "
            "stops growing and Q/Q0 falls; the paper's text says the flow itself decreases, "
            "which D9 as written cannot give: its Q/Q0 is read as the discharge coefficient.",
            "", "![Fig. 4: flow through an orifice with and without cavitation]"
            "(figures/fig4_orifice.png)"]
    return rows, text


def piezo() -> list[Row]:
    circuit = injnet.load_circuit(PIEZO)
    r = injnet.simulate(circuit)
    injector_sheet(circuit, r, FIGURES_DIR / "piezo_injector.png")
    s = summarize(circuit, r)
    paper_density = 0.055 / 0.0625  # [kg/L] the paper's own ratio of its peak flows
    v = r["needle.v"]
    return [
        Row("needle (poppet) lift", "piezo-lift", s.needle_lift * 1e3, 0.22, "mm"),
        Row("event duration", "piezo-duration", (s.end - s.start) * 1e3, 1.0, "ms"),
        Row("peak mass flow", "piezo-peak-mass", s.peak_rate, 0.055, "kg/s"),
        Row("peak volume flow", "piezo-peak-volume", s.peak_rate / paper_density, 0.0625, "L/s",
            f"at the paper's density {paper_density:.2f} kg/L (0.055 kg/s over 0.0625 L/s; "
            "GT-SUITE's default is the density at 1 bar, 0.81 kg/L for ISO 4113 at 40 degC)"),
        Row("peak closing speed over peak opening speed", "piezo-speed-ratio",
            float(-v.min() / v.max()), 875 / 400, "1", "a ratio: free of the paper's unit slip"),
        Row("peak opening speed", "piezo-speed", float(v.max()), 0.4, "m/s",
            "paper: 400 'm/s', read as mm/s", magnitude=True),
        Row("peak closing speed", "piezo-speed", float(-v.min()), 0.875, "m/s",
            "paper: 875 'm/s', read as mm/s", magnitude=True),
    ]


def water_hammer() -> list[Row]:
    res = injnet.simulate(WATER_HAMMER)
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
    fig.savefig(FIGURES_DIR / "water_hammer.png", dpi=110)
    plt.close(fig)
    return [Row("water hammer: first rise", "Joukowsky", np.mean(p[window]) - 10e6, rho * c * v0,
                "Pa", "N = 50, c from D15")]


def main() -> None:
    FIGURES_DIR.mkdir(exist_ok=True)
    solenoid_marks = calibration_marks(SOLENOID)
    circuit = injnet.load_circuit(SOLENOID)
    checks, magnet = event(circuit)
    holes, holes_text = table1(circuit)
    needle, valve = lifts(circuit)
    points, points_text = operating_points(circuit)
    fig7_rows, fig7_text = fig7()
    fig4_rows, fig4_text = fig4()
    sections = [
        *table("Holes A and Z (Table 1, D5–D9)", holes, solenoid_marks), *holes_text,
        *table("Solenoid (Table 3, D21–D30)", magnet, solenoid_marks),
        *table("Lift against rail pressure (Fig. 12, D11, D41): calibrated at 140 MPa only",
               needle + valve, solenoid_marks,
               "The stroke and k_B were set at 140 MPa from the lift and the body's share, k_Bc "
               "from the valve's figure at 140 MPa; nothing at 80 or 160 MPa was used."),
        *table("Body deformation and injected volume (Fig. 13)", body_loss(circuit),
               solenoid_marks),
        *table("Operating points (Fig. 8) and magnitudes", points + maps(circuit), solenoid_marks,
               "No published injection map with numbers was among the stored sources; the map "
               "is compared with the magnitudes the project asked for and should be checked "
               "against a measured UNIJET/CRI map when one is at hand."), *points_text,
        "", "![injection map](figures/injection_map.png)", "",
        "![main injection against the dwell after a 0.3 ms pilot](figures/dwell.png)",
        *table("Steady flow through the nozzle against lift (Fig. 7)", fig7_rows, solenoid_marks),
        *fig7_text,
        *table("Flow through an orifice with and without cavitation (Fig. 4)", fig4_rows, {}),
        *fig4_text,
        *table("Piezo injector (piezo paper)", piezo(), calibration_marks(PIEZO)),
        "", "![piezo injector](figures/piezo_injector.png)",
        *table("Conservation and analytic checks", checks + water_hammer(),
               calibration_marks(WATER_HAMMER)),
        *nozzle(), "", "![solenoid injector](figures/solenoid_injector.png)", "",
        "![water hammer](figures/water_hammer.png)", ""]
    text = ["# Validation record", "",
            "Generated by `python docs/make_validation.py`; do not edit by hand. Every row has a "
            "kind: *calibrated* (a value of the model was set from this figure: the model file "
            "says so on that value's line, and the note names the place), *predicted* (nothing "
            "was tuned to it) or *magnitude* (only an order of magnitude is known). The kinds "
            "are derived from the model files, not written here. Physics checks against "
            "analytic solutions and conservation laws are the tests (`tests/`); equation by "
            "equation, how the model follows the papers is in `docs/equations.md`.", "",
            "Modes of the shipped injectors at rest (`injnet linearize`): [modes.md](modes.md), "
            "generated by `python docs/make_modes.py`.", *sections]
    (DOCS / "validation.md").write_text("\n".join(text))
    print("\n".join(text))


if __name__ == "__main__":
    main()
