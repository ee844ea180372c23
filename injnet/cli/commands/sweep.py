"""``injnet sweep FILE --param ...``: a grid of runs in parallel, one table row each."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

import numpy as np

from ...analysis.cycles import cycle_time
from ...analysis.metrics import FUNCTIONS, parse_metric
from ...api import split_overrides
from ...core.errors import InjnetError, suggest
from ...io.shipped import circuit_file
from ..options import (
    FILE_HELP,
    add_run_options,
    check_figure,
    check_workers,
    failures,
    fixed_overrides,
    option_time,
    positive_int,
    study_file,
    warn_repeated,
)


def add_parser(commands: argparse._SubParsersAction) -> None:
    swp = commands.add_parser("sweep", help="run a grid of parameter values in parallel",
                              description="Run a circuit over a grid of parameter values; one "
                                          "CSV row per run (injection figures for injectors).")
    swp.add_argument("file", help=FILE_HELP)
    swp.add_argument("--param", action="append", metavar="COMP.PARAM=VALUES",
                     help="values: 80,100,140MPa or start:stop:step with a unit, e.g. "
                          "driver.ET=200:1500:100us, or scale factors of the file's value "
                          "(a time table too): pull.F=x0.8,x1,x1.2 (repeatable; the grid is "
                          "their product)")
    swp.add_argument("--metric", action="append", metavar="NAME=FUNCTION(COLUMN)",
                     help="a number per run, e.g. p_max=max(line.p[50]), "
                          "t_open=first_above(needle.x, 10 um) in us (repeatable); functions: "
                          + ", ".join(FUNCTIONS) + ". Injectors get the injection figures too")
    swp.add_argument("--plot-metric", action="append", metavar="NAME",
                     help="what --plot draws against the swept parameters, a panel each: a "
                          "metric's NAME or an injection figure such as main_mm3 (default: "
                          "injected_mm3, or the first metric)")
    swp.add_argument("--cycles", type=positive_int, metavar="N",
                     help="run N engine cycles at each point (with simulation: engine_speed); "
                          "its row has the last cycle's figures: rail_mean [MPa], "
                          "q_<injector> [mm^3], pump and spill [mm^3], the change [%%]")
    swp.add_argument("--resume", action="store_true",
                     help="keep the rows --out already has and run only the missing points")
    add_run_options(swp, "sweep", "the map", "driver.ET_pilot=0.3ms")
    swp.set_defaults(run=run)


def _metrics(circuit, texts: Sequence[str] | None, fixed: dict[str, str]):
    """The --metric list checked against the circuit's result columns (a compile, before any
    run starts)."""
    metrics = [parse_metric(t) for t in texts or []]
    names = [m.name for m in metrics]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        raise InjnetError(f"--metric {twice[0]} is given twice")
    if not metrics:
        return []
    from ...compiler.dae import compile_circuit  # the symbolic model alone, not its library

    model = compile_circuit(circuit.with_overrides(split_overrides(circuit, fixed)))
    units = dict(zip(model.y_names, model.y_units))
    return [m.bind(units) for m in metrics]


def _plot_columns(args, circuit, metrics, header: list[str]) -> list[str]:
    """The table columns drawn by sweep --plot: --plot-metric NAMEs (a metric by its name or
    an injection figure), by default the injected volume or the first metric."""
    if args.cycles:
        default = [f"q_{next(iter(circuit.injectors()))} [mm^3]"] if circuit.injectors() \
            else ["rail_mean [MPa]"]
    else:
        default = (["injected_mm3"] if len(circuit.injectors()) == 1
                   else [metrics[0].metric.name])
    names = args.plot_metric or default
    by_name = {m.metric.name: m.column for m in metrics}
    out = []
    for name in names:
        column = by_name.get(name, name)
        if column not in header or column == "error":
            raise InjnetError(f"--plot-metric {name}: not a column of this sweep"
                              f"{suggest(name, [*by_name, *header])}")
        out.append(column)
    return out


def run(args: argparse.Namespace) -> int:
    from ...analysis.study import Study, parse_axis, plot_map, run_points, study_circuit

    path = circuit_file(args.file)
    circuit = study_circuit(path)
    axes = []
    for item in args.param or []:
        key, sep, text = item.partition("=")
        if not sep or not text:
            raise InjnetError(f"--param '{item}': write component.parameter=VALUES, e.g. "
                              "rail.p=80,100,140MPa or driver.ET=200:1500:100us")
        axes.append(parse_axis(circuit, key.strip(), text))
        args.readings.note(f"{key.strip()}={text}", text, axes[-1].unit)
    if not axes:
        raise InjnetError("give at least one --param")
    fixed = fixed_overrides(args, circuit, args.set)
    metrics = _metrics(circuit, args.metric, fixed)
    if args.cycles and args.t_end:
        raise InjnetError("--t-end and --cycles: a point that runs engine cycles ends with its "
                          "last cycle; leave --t-end out")
    if args.cycles:
        cycle_time(circuit)  # an engine speed, or the clear error, before any run
    if not metrics and len(circuit.injectors()) != 1 and not args.cycles:
        example = (circuit.report.get("plot", {}).get("columns") or ["COLUMN"])[0]
        raise InjnetError(f"{path}: nothing to measure: give --metric NAME=FUNCTION(COLUMN), e.g. "
                          f"--metric 'peak=max({example})' (the injection figures need a "
                          "'report: injector' section)")
    study = Study(circuit, fixed, tuple(metrics), t_end=option_time(args, "--t-end", args.t_end),
                  config=args.config, cycles=args.cycles)
    header = [a.column for a in axes] + study.columns()
    plotted = _plot_columns(args, circuit, metrics, header) if args.plot else []
    out = study_file(args.out, circuit.name, "_sweep.csv")
    check_figure(args.plot)
    check_workers(args, int(np.prod([len(a.values) for a in axes], dtype=float)))
    warn_repeated(circuit)
    rows = run_points(study, axes, progress=not args.quiet, jobs=args.jobs,
                      scheduler=args.scheduler, out=out, resume=args.resume)
    failed = [r for r in rows if r.get("error")]
    print(f"{len(rows)} runs, {len(failed)} failed; wrote {out}")
    for row in failed[:3]:
        print(f"  failed: {', '.join(f'{a.key}={row[a.key]:g}' for a in axes)}: {row['error']}")
    if args.plot:
        plot_map(rows, axes, args.plot, plotted, circuit=circuit)
        print(f"wrote {args.plot}")
    return failures(rows, out)
