"""``injnet report RESULTS... -o report.html``: one self-contained page to explore a run or a sweep.

The page is one HTML file that opens with no network: the plotting library (plotly.js, from
the ``plotly`` package: ``pip install 'injnet[report]'``) and the schematic (SVG) are written
into it. For results files (.csv, .parquet) it shows the circuit's schematic, the summary
and the chosen columns (default: the default plot's rule) in panels of one unit each on one
time axis, zoomed together; several files are overlaid, a curve per run. For a study's table
(``sweep``, ``nozzle-study``) it shows each measured column against the last swept
parameter, a curve per combination of the others.

Why plotly: a well-kept library whose offline bundle is one script with zoom, pan, hover and
linked axes, where a hand-made viewer would be all of that to write; it stays an optional
extra, as the rest of injnet draws with matplotlib.
"""

from __future__ import annotations

import argparse
import csv
import html
import itertools
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..._version import __version__
from ...analysis.injection import InjectionSummary
from ...core.errors import InjnetError
from ...core.results import Results
from ...io.destination import atomic, check_destination
from ...io.plotting import check_columns, default_columns, panel_unit
from ...io.results_file import FORMATS, circuit_of, load_results, split_header

#: a study's figures a sweep page draws by default (with every --metric column)
_STUDY_DEFAULT = ("injected_mm3", "soi_us", "needle_lift_um")
#: what the page's own script records: errors (window.onerror, console.error) and the plots
#: drawn, in the page's DOM, where a headless browser reads them
_WATCH = """<script>
window.injnetErrors = [];
window.addEventListener("error", e => window.injnetErrors.push(String(e.message)));
const _error = console.error;
console.error = (...a) => { window.injnetErrors.push(a.join(" ")); _error(...a); };
window.addEventListener("load", () => {
  document.body.dataset.errors = window.injnetErrors.length;
  document.body.dataset.plots = document.querySelectorAll(".js-plotly-plot").length;
});
</script>"""
_COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
            "#7f7f7f", "#bcbd22", "#17becf")  # matplotlib's, as the other figures
_DASHES = ("solid", "dash", "dot", "dashdot")
_STYLE = """<style>
body { font-family: system-ui, sans-serif; margin: 1.5em auto; max-width: 1100px; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin-top: 1.5em; }
table { border-collapse: collapse; font-size: 0.9em; margin: 0.5em 0; }
td, th { padding: 2px 10px; border-bottom: 1px solid #ddd; }
.schematic svg { max-width: 100%; height: auto; } .note { color: #666; font-size: 0.85em; }
</style>"""


def add_parser(commands: argparse._SubParsersAction) -> None:
    rep = commands.add_parser("report", help="one self-contained HTML page of a run or a sweep",
                              description="Write one HTML file (no network needed to open it) "
                                          "with the schematic, the summary and zoomable plots "
                                          "of results files (several: overlaid) or of a study's "
                                          "table.")
    rep.add_argument("results", nargs="+", help="results files (.csv, .parquet) of runs, or "
                                                "the CSV table of a sweep")
    rep.add_argument("-o", "--out", required=True, help="the page to write (.html)")
    rep.add_argument("--columns", nargs="+", metavar="COLUMN",
                     help="what to draw: result columns of a run (default: the default plot's), "
                          "or a study table's columns (default: injected_mm3 and the metrics)")
    rep.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_destination(args.out, (".html",), "report")
    write_report(args.results, args.out, args.columns)
    print(f"wrote {args.out}")
    return 0


def write_report(paths: Sequence[str | Path], out: str | Path,
                 columns: Sequence[str] | None = None) -> None:
    """The page of results files (a run, or runs overlaid) or of one study table."""
    go = _plotly()
    studies = [p for p in paths if Path(p).suffix.lower() == ".csv" and not _is_results(p)]
    if studies and len(paths) > 1:
        raise InjnetError(f"{studies[0]}: a study's table makes a page of its own; give it alone")
    if studies:
        title, body = _study_page(go, Path(studies[0]), columns)
    else:
        title, body = _runs_page(go, [Path(p) for p in paths], columns)
    from plotly.offline import get_plotlyjs

    page = (f"<!DOCTYPE html>\n<html lang='en'><head><meta charset='utf-8'>"
            f"<title>{html.escape(title)}</title>{_STYLE}{_WATCH}"
            f"<script>{get_plotlyjs()}</script></head><body><h1>{html.escape(title)}</h1>"
            f"{body}<p class='note'>made by injnet {__version__}</p></body></html>\n")
    with atomic(out) as temporary:
        temporary.write_text(page, encoding="utf-8")


def _plotly():
    try:
        import plotly.graph_objects as go
    except ImportError:
        raise InjnetError("injnet report needs plotly: pip install 'injnet[report]'") from None
    return go


def _is_results(path: str | Path) -> bool:
    """A results file (its first column is time), not a study's table."""
    if not Path(path).is_file():
        raise InjnetError(f"'{path}' does not exist")
    with open(path, newline="") as handle:
        first = next(csv.reader(handle), [""])
    return split_header(first[0])[0] == "time"


def _runs_page(go, paths: list[Path], columns: Sequence[str] | None) -> tuple[str, str]:
    for path in paths:
        if path.suffix.lower() not in FORMATS:
            raise InjnetError(f"'{path}': give results files ({', '.join(FORMATS)}) or a study's "
                              "CSV table")
    runs = [(path.stem, load_results(path)) for path in paths]
    first = runs[0][1]
    names = check_columns(first, columns or default_columns(
        first, first.metadata.get("plot_columns")))  # type: ignore[arg-type]
    for _, results in runs[1:]:
        check_columns(results, names)
    name = str(first.metadata.get("circuit") or runs[0][0])
    parts = [f"<p>{html.escape(first.headline())}"
             + (f"; {len(runs)} runs overlaid: {html.escape(', '.join(r for r, _ in runs))}"
                if len(runs) > 1 else "") + "</p>"]
    try:
        circuit = circuit_of(first)
    except InjnetError as err:
        circuit = None
        parts.append(f"<p class='note'>no schematic or summary: {html.escape(err.message)}</p>")
    if circuit is not None:
        from ...schematic import svg  # matplotlib: loaded only for a page that draws

        parts.append(f"<h2>Circuit</h2><div class='schematic'>{svg(circuit)}</div>")
        summaries = [(label, _summary(results)) for label, results in runs]
        if any(s is not None for _, s in summaries):
            parts.append("<h2>Summary</h2>" + "".join(
                (f"<h3>{html.escape(label)}</h3>" if len(runs) > 1 else "") + s.html()
                for label, s in summaries if s is not None))
    parts.append("<h2>Results</h2>" + _time_plot(go, runs, names))
    return name, "".join(parts)


def _summary(results: Results):
    try:
        return results.summary()
    except InjnetError:  # a circuit that reports no injector or system: no summary
        return None


def _time_plot(go, runs: list[tuple[str, Results]], names: list[str]) -> str:
    """One panel per unit on one time axis [ms]; zooming one zooms all."""
    from plotly.subplots import make_subplots

    first = runs[0][1]
    panels: dict[str, list[str]] = {}
    for name in names:
        panels.setdefault(first.units.get(name, ""), []).append(name)
    fig = make_subplots(rows=len(panels), cols=1, shared_xaxes=True, vertical_spacing=0.04)
    for row, (unit, members) in enumerate(panels.items(), start=1):
        display = panel_unit(unit, max(float(np.max(np.abs(r[n]))) for _, r in runs for n in members))
        for k, (label, results) in enumerate(runs):
            for name in members:  # a colour per column, a dash per run
                line = {"color": _COLOURS[names.index(name) % len(_COLOURS)],
                        "dash": _DASHES[k % len(_DASHES)]}
                fig.add_trace(go.Scatter(
                    x=results.time * 1e3, y=results[name] * display.factor, mode="lines",
                    name=f"{name} ({label})" if len(runs) > 1 else name, line=line,
                    legendgroup=name), row=row, col=1)
        fig.update_yaxes(title_text=display.label(), row=row, col=1)
    fig.update_xaxes(title_text="time [ms]", row=len(panels), col=1)
    fig.update_layout(height=260 * len(panels) + 80, margin={"t": 30, "r": 20},
                      hovermode="x unified", template="plotly_white")
    return _div(fig, "results")


def _study_page(go, path: Path, columns: Sequence[str] | None) -> tuple[str, str]:
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    if not rows:
        raise InjnetError(f"{path}: the table has no rows")
    header = list(rows[0])
    inputs = list(itertools.takewhile(lambda h: "." in split_header(h)[0], header)) or header[:1]
    if columns:
        missing = [c for c in columns if c not in header]
        if missing:
            raise InjnetError(f"{path}: no column '{missing[0]}' (the table has "
                              f"{', '.join(header)})")
        measured = list(columns)
    else:
        figures = set(InjectionSummary.columns())
        measured = [h for h in header[len(inputs):] if h in _STUDY_DEFAULT or
                    (h not in figures and h not in ("error", "t_end_ms", "exit_velocity_m_s",
                                                     "mu_at_peak"))]
    if not measured:
        raise InjnetError(f"{path}: no measured column to draw; give --columns")
    failed = sum(1 for r in rows if r.get("error"))
    parts = [f"<p>{len(rows)} runs over {html.escape(', '.join(inputs))}"
             + (f"; {failed} failed (their rows say why)" if failed else "") + "</p>",
             "<h2>Measured against the last parameter</h2>", _study_plot(go, rows, inputs, measured),
             "<h2>Table</h2>", _table(rows, [*inputs, *measured])]
    return f"{path.stem}: {len(rows)} runs", "".join(parts)


def _number(text: object) -> float | None:
    try:
        return float(text)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None


def _study_plot(go, rows: list[dict], inputs: list[str], measured: list[str]) -> str:
    """Each measured column (a panel) against the last input, a curve per value of the others."""
    from plotly.subplots import make_subplots

    x_name, others = inputs[-1], inputs[:-1]
    groups: dict[tuple[str, ...], list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[o] for o in others), []).append(row)
    fig = make_subplots(rows=len(measured), cols=1, shared_xaxes=True, vertical_spacing=0.05)
    for k, name in enumerate(measured, start=1):
        for g, (group, members) in enumerate(groups.items()):
            points = sorted((_number(r[x_name]), _number(r[name])) for r in members
                            if not r.get("error") and _number(r.get(name)) is not None)
            label = ", ".join(f"{o} = {v}" for o, v in zip(others, group)) or name
            fig.add_trace(go.Scatter(x=[p[0] for p in points], y=[p[1] for p in points],
                                     mode="lines+markers", name=label, legendgroup=label,
                                     line={"color": _COLOURS[g % len(_COLOURS)]},
                                     showlegend=k == 1), row=k, col=1)
        fig.update_yaxes(title_text=name, row=k, col=1)
    fig.update_xaxes(title_text=x_name, row=len(measured), col=1)
    fig.update_layout(height=280 * len(measured) + 80, margin={"t": 30, "r": 20},
                      template="plotly_white")
    return _div(fig, "study")


def _table(rows: list[dict], columns: list[str]) -> str:
    from ...core.views import html_table

    return html_table(([r.get(c, "") for c in columns] for r in rows), columns)


def _div(fig, name: str) -> str:
    import plotly.io as pio

    return pio.to_html(fig, include_plotlyjs=False, full_html=False, div_id=f"plot-{name}",
                       config={"responsive": True, "displaylogo": False})
