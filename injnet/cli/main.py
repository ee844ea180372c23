"""The command line: ``injnet simulate | check | draw | linearize | list-components | describe``.

Every failure prints one line, ``error: <cause>``, and exits with code 1 (2 for usage errors);
never a traceback.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

import numpy as np

from ..core.errors import InjnetError


def _parse_sets(items: Sequence[str]) -> dict[str, str]:
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key or not value:
            raise InjnetError(f"--set '{item}': write component.parameter=VALUE, e.g. rail.p=100MPa")
        out[key.strip()] = value.strip()
    return out


def _fixed_overrides(circuit, items: Sequence[str] | None) -> dict[str, str]:
    """The --set overrides of a command that runs many points, checked (names and units)
    before any run starts."""
    from ..api import split_overrides

    fixed = _parse_sets(items or [])
    split_overrides(circuit, fixed)
    return fixed


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..api import load_circuit, simulate
    from ..core.units import to_si

    circuit = load_circuit(args.file)
    t_end = to_si(args.t_end, "s") if args.t_end else None
    dt = to_si(args.dt, "s") if args.dt else None
    results = simulate(circuit, t_end=t_end, dt=dt, rtol=args.rtol,
                       overrides=_parse_sets(args.set or []))
    stats = results.stats
    print(f"{circuit.name}: simulated {results.time[-1] * 1e3:.4g} ms in "
          f"{stats['wall_time'] * 1e3:.1f} ms ({int(stats['nsteps'])} steps), "
          f"{len(results.columns)} variables")
    injector = len(circuit.injectors()) == 1
    if "system" in circuit.report:
        from ..analysis.system import summarize_system

        print(summarize_system(circuit, results).text())
    elif circuit.injectors():
        from ..analysis.injection import summarize

        for path in circuit.injectors():
            if len(circuit.injectors()) > 1:
                print(f"injector {path}:")
            print(summarize(circuit, results, path).text())
    if args.out:
        results.to_csv(args.out)
        print(f"wrote {args.out}")
    if args.plot:
        if injector:
            from ..analysis.injection import injector_sheet

            injector_sheet(circuit, results, args.plot)
        else:
            results.plot(args.plot)
        print(f"wrote {args.plot}")
    return 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    from ..analysis.sweep import parse_values, plot_map, sweep, write_rows
    from ..api import load_circuit

    circuit = load_circuit(args.file)
    grid = {}
    for item in args.param or []:
        key, sep, text = item.partition("=")
        if not sep or not text:
            raise InjnetError(f"--param '{item}': write component.parameter=VALUES, e.g. "
                              "rail.p=80,100,140MPa or driver.ET=200:1500:100us")
        grid[key.strip()] = parse_values(circuit, key.strip(), text)
    if not grid:
        raise InjnetError("give at least one --param")
    fixed = _fixed_overrides(circuit, args.set)
    rows = sweep(args.file, grid, jobs=args.jobs, progress=not args.quiet, fixed=fixed)
    out = args.out or f"{circuit.name}_sweep.csv"
    write_rows(rows, out)
    failed = [r for r in rows if r.get("error")]
    print(f"{len(rows)} runs, {len(failed)} failed; wrote {out}")
    if args.plot and len(circuit.injectors()) == 1:
        plot_map(rows, grid, args.plot, circuit=circuit)
        print(f"wrote {args.plot}")
    return 0


def _cmd_nozzle(args: argparse.Namespace) -> int:
    from ..analysis.sweep import nozzle_study, plot_traces, write_rows
    from ..api import load_circuit
    from ..core.units import to_si

    circuit = load_circuit(args.file)
    injectors = circuit.injectors()
    nozzle = next(iter(injectors.values())).get("nozzle") if len(injectors) == 1 else None
    if not nozzle:
        raise InjnetError(f"{args.file}: the nozzle study needs a 'report: injector' with a nozzle")
    try:
        counts = [int(c) for c in args.holes.split(",") if c.strip()]
    except ValueError:
        raise InjnetError(f"--holes '{args.holes}': a list of whole numbers, e.g. 5,7,9") from None
    if not counts or min(counts) < 1:
        raise InjnetError(f"--holes '{args.holes}': at least one count >= 1")
    holes = circuit.components[nozzle]
    area = to_si(args.total_area, "m^2") if args.total_area else \
        float(holes.values["n"]) * np.pi / 4 * float(holes.values["d"]) ** 2
    fixed = _fixed_overrides(circuit, args.set)
    rows = nozzle_study(args.file, nozzle, counts, area, jobs=args.jobs, progress=not args.quiet,
                        fixed=fixed)
    out = args.out or f"{circuit.name}_nozzle.csv"
    write_rows(rows, out)
    for row in rows:
        print(f"  {int(row[f'{nozzle}.n']):3d} holes of {row[f'{nozzle}.d'] * 1e6:6.1f} um: "
              + (row["error"] or f"{row['injected_mm3']:.1f} mm^3, peak exit velocity "
                                 f"{row['exit_velocity_m_s']:.0f} m/s, mu {row['mu_at_peak']:.3f}"))
    print(f"wrote {out}")
    if args.plot:
        plot_traces(rows, f"{nozzle}.q", f"{nozzle}.n", args.plot, scale=1e6,
                    ylabel="injection rate [mm^3/ms]")
        print(f"wrote {args.plot}")
    return 0


def _unit_suffix(unit: str) -> str:
    return "" if unit in ("", "1") else f" {unit}"


def _hierarchy(circuit) -> list[str]:
    """The subcircuit instances as an indented tree, with their files and parameters."""
    lines = []
    for path, sub in sorted(circuit.subcircuits.items()):
        depth = path.count(".")
        params = ", ".join(f"{k.rpartition('.')[2]} = {circuit.parameters[k].value:g}"
                           + _unit_suffix(circuit.parameters[k].declaration.unit)
                           for k in sub.parameters)
        members = sum(1 for name in circuit.components if name.startswith(path + "."))
        lines.append(f"  {'  ' * depth}{path.rpartition('.')[2]}: {sub.name} ({sub.file}), "
                     f"{members} components; ports {', '.join(sub.ports) or 'none'}"
                     + (f"; {params}" if params else ""))
    return lines


def _cmd_draw(args: argparse.Namespace) -> int:
    from ..api import load_circuit
    from ..schematic import draw

    circuit = load_circuit(args.file)
    out = args.out or f"{circuit.name}.svg"
    expand = args.expand or []
    scene = draw(circuit, out, expand=True if True in expand else expand)
    print(f"{circuit.name}: {len(scene.symbols)} symbols, {len(scene.wires)} nodes; "
          f"wrote {out}")
    return 0


def _cmd_linearize(args: argparse.Namespace) -> int:
    from ..analysis.linear import Linearizer
    from ..api import compile as compile_circuit
    from ..api import load_circuit
    from ..core.units import to_si

    if (args.plot or args.bode_csv) and not (args.input and args.output):
        raise InjnetError("--plot and --bode-csv draw a frequency response: give --input "
                          "comp.param and --output column")
    circuit = load_circuit(args.file)
    compiled = compile_circuit(circuit)
    linear = Linearizer(compiled, args.input or [], args.output or [])
    model = linear.at(None if args.at is None else to_si(args.at, "s"), _fixed_overrides(
        circuit, args.set))
    print(model.modes_text(args.modes or None))
    if args.csv:
        model.write_modes_csv(args.csv)
        print(f"wrote {args.csv}")
    if not (args.plot or args.bode_csv):
        return 0
    freqs = model.default_frequencies()
    if args.freq:
        low, sep, high = args.freq.partition(":")
        if not sep:
            raise InjnetError(f"--freq '{args.freq}': write FMIN:FMAX, e.g. 10Hz:100kHz")
        low, high = to_si(low, "Hz"), to_si(high, "Hz")
        if not 0 < low < high:
            raise InjnetError(f"--freq '{args.freq}': need 0 < FMIN < FMAX")
        freqs = np.logspace(np.log10(low), np.log10(high), 400)
    if args.plot:
        model.bode(args.plot, freqs)
        print(f"wrote {args.plot}")
    if args.bode_csv:
        model.write_response_csv(args.bode_csv, freqs)
        print(f"wrote {args.bode_csv}")
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    from ..api import load_circuit
    from ..compiler.dae import compile_circuit

    circuit = load_circuit(args.file)
    model = compile_circuit(circuit)
    print(f"{circuit.name}: {len(circuit.components)} components, {len(model.nodes)} nodes")
    if circuit.subcircuits:
        print("  subcircuits:")
        print("\n".join(_hierarchy(circuit)))
    print(f"  differential variables: {len(model.x_names)}  ({', '.join(model.x_names)})")
    print(f"  algebraic variables:    {len(model.z_names)}  ({', '.join(model.z_names)})")
    print(f"  algebraic equations:    {model.alg.shape[0]}")
    print(f"  parameters:             {len(model.p_names)}")
    for note in model.eliminated:
        print(f"  index reduction: {note}")
    print("  problems found: none (index-1 DAE, every port connected)")
    return 0


def _cmd_list(args: argparse.Namespace) -> int:
    from ..core.component import component_types
    from ..core.fluid import fluid_models

    for name, cls in component_types().items():
        doc = (cls.__doc__ or "").strip().splitlines()[0]
        print(f"{name:18s} {doc}")
    print()
    for name, cls in fluid_models().items():
        doc = (cls.__doc__ or "").strip().splitlines()[0]
        print(f"fluid: {name:11s} {doc}")
    return 0


def _cmd_describe(args: argparse.Namespace) -> int:
    from ..core.component import component_type
    from ..core.errors import CircuitError, suggest
    from ..core.fluid import fluid_models

    fluids = fluid_models()
    if args.type in fluids:
        cls = fluids[args.type]
        print(f"fluid {args.type}: {(cls.__doc__ or '').strip()}\n\nparameters:")
        _print_parameters(cls.parameters)
        return 0
    try:
        cls = component_type(args.type)
    except CircuitError as err:
        if _describe_circuit(args.type):
            return 0
        raise CircuitError(err.message.split(";")[0] + suggest(args.type, fluids)
                           + " (or give a circuit file to describe a subcircuit)") from None
    print(f"{args.type}: {(cls.__doc__ or '').strip()}\n\nparameters:")
    _print_parameters(cls.parameters)
    print("ports:")
    for name, port in cls.ports.items():
        across = ", ".join(f"{q.name} [{q.unit}]" for q in port.domain.across)
        through = f"; {port.domain.through.name} [{port.domain.through.unit}]" \
            if port.domain.through else ""
        opt = " (optional)" if port.optional else ""
        print(f"  {name:14s} {port.domain.name}: {across}{through} — {port.description}{opt}")
    print("variables (result columns <name>.<variable>):")
    for name, var in {**cls.states, **cls.variables, **cls.unknowns}.items():
        label = name if var.indices is None else f"{name}[k]"
        span = "" if var.indices is None else f" (k = {var.indices})"
        print(f"  {label:14s} [{var.unit}] {var.description}{span}")
    return 0


def _describe_circuit(name: str) -> bool:
    """Describe a circuit file as a subcircuit: its parameters, exposed ports, parts."""
    from ..io.yaml_loader import find_circuit_file, parse_circuit
    from ..io.yaml_reader import read_text

    path = find_circuit_file(name)
    if not path.is_file():
        return False
    circuit = parse_circuit(read_text(path), str(path), directory=path.parent, file=path)
    text = circuit.text or ""
    print(f"subcircuit {circuit.name} ({path})")
    print("parameters (set them on the instance: name: value):")
    for key, par in circuit.parameters.items():
        if "." not in key:
            print(f"  {key:14s} [{par.declaration.unit}] {par.declaration.description} "
                  f"(default {par.value:g})")
    exposed = _exposed_ports(text, circuit)
    print("ports (connect them as <instance>.<port>):")
    for port, (target, domain) in exposed.items():
        print(f"  {port:14s} {domain}: {target}")
    print(f"components: {len(circuit.components)}" + (
        "; subcircuits:\n" + "\n".join(_hierarchy(circuit)) if circuit.subcircuits else ""))
    return True


def _exposed_ports(text: str, circuit) -> dict[str, tuple[str, str]]:
    """The ports a circuit file exposes: name -> (component.port, domain)."""
    from ..io.yaml_reader import load_yaml

    declared = (load_yaml(text, circuit.source or "") or {}).get("ports") or {}
    out = {}
    for port, target in declared.items():
        comp, _, name = str(target).rpartition(".")
        component = circuit.components.get(comp)
        domain = component.ports[name].domain.name if component and name in component.ports else "?"
        out[port] = (str(target), domain)
    return out


def _print_parameters(parameters: dict) -> None:
    for name, par in parameters.items():
        if par.default is not None:
            default = f"default {par.default:g}"
        else:
            default = "optional" if par.optional else "required"
        extra = [default]
        if par.range_text():
            extra.append(par.range_text())
        if par.table:
            extra.append("or a time table")
        if par.curve:
            extra.append(f"a curve against [{par.curve}]")
        print(f"  {name:14s} [{par.unit}] {par.description} ({'; '.join(extra)})")


def _add_run_options(parser: argparse.ArgumentParser, csv_suffix: str, figure: str,
                     set_example: str) -> None:
    """Options of the commands that run many points in parallel (sweep, nozzle-study)."""
    parser.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE",
                        help=f"a fixed override for every run, e.g. --set {set_example}")
    parser.add_argument("--jobs", type=int, help="worker processes (default: the cores)")
    parser.add_argument("--out", help=f"CSV file (default: <circuit>_{csv_suffix}.csv)")
    parser.add_argument("--plot", help=f"draw {figure} to this image")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="injnet", description="Acausal modelling of fuel-injection systems.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    sim = sub.add_parser("simulate", help="simulate a circuit file",
                         description="Simulate a YAML circuit and write results.")
    sim.add_argument("file", help="circuit YAML file")
    sim.add_argument("--t-end", help="end time, e.g. '5 ms' (default: the file's)")
    sim.add_argument("--dt", help="output interval, e.g. '10 us' (default: the file's)")
    sim.add_argument("--rtol", type=float, help="relative tolerance (default: file or 1e-6)")
    sim.add_argument("--out", help="write the trajectories to this CSV file")
    sim.add_argument("--plot", help="draw the results to this image file (png, pdf, svg)")
    sim.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE",
                     help="override a parameter, e.g. --set rail.p=100MPa (repeatable)")
    sim.set_defaults(run=_cmd_simulate)
    swp = sub.add_parser("sweep", help="run a grid of parameter values in parallel",
                         description="Run a circuit over a grid of parameter values; one CSV "
                                     "row per run (injection figures for injectors).")
    swp.add_argument("file", help="circuit YAML file")
    swp.add_argument("--param", action="append", metavar="COMP.PARAM=VALUES",
                     help="values: 80,100,140MPa or start:stop:step with a unit, e.g. "
                          "driver.ET=200:1500:100us (repeatable; the grid is their product)")
    _add_run_options(swp, "sweep", "the injection map", "driver.ET_pilot=0.3ms")
    swp.set_defaults(run=_cmd_sweep)
    noz = sub.add_parser("nozzle-study", help="hole count against size at equal flow area",
                         description="Run an injector with n holes of d = sqrt(4 A/(pi n)) for "
                                     "each count: injection rate shape and exit velocity.")
    noz.add_argument("file", help="injector YAML file (with a report: injector section)")
    noz.add_argument("--holes", required=True, help="hole counts, e.g. 5,7,9")
    noz.add_argument("--total-area", help="total hole area, e.g. '0.108 mm^2' (default: the "
                                          "file's nozzle)")
    _add_run_options(noz, "nozzle", "the injection-rate traces", "driver.ET=2ms")
    noz.set_defaults(run=_cmd_nozzle)
    drw = sub.add_parser("draw", help="draw a circuit as an ISO 1219 schematic",
                         description="Draw a circuit as an ISO 1219-1 fluid-power diagram.")
    drw.add_argument("file", help="circuit YAML file")
    drw.add_argument("-o", "--out", help="image file: .svg, .png or .pdf (default: "
                                         "<circuit>.svg)")
    drw.add_argument("--expand", action="append", nargs="?", const=True, metavar="INSTANCE",
                     help="draw the parts of every subcircuit instead of one block each; "
                          "--expand inj opens that instance only (repeatable)")
    drw.set_defaults(run=_cmd_draw)
    lin = sub.add_parser("linearize", help="modes and frequency response at an operating point",
                         description="Linearise a circuit at its static start or at the state "
                                     "of a run at time T: natural frequencies, damping ratios "
                                     "and the states taking part; optionally the frequency "
                                     "response from parameters (as inputs) to result columns.")
    lin.add_argument("file", help="circuit YAML file")
    point = lin.add_mutually_exclusive_group()
    point.add_argument("--static", action="store_true",
                       help="at the static start: masses at rest under the loads at t = 0 "
                            "(the default)")
    point.add_argument("--at", metavar="T", help="at the state of a run at time T, e.g. '1.2 ms'")
    lin.add_argument("--input", action="append", metavar="COMP.PARAM",
                     help="a late-bound parameter taken as input, e.g. rail.p (repeatable)")
    lin.add_argument("--output", action="append", metavar="COLUMN",
                     help="a result column taken as output, e.g. cv.p (repeatable)")
    lin.add_argument("--set", action="append", metavar="COMP.PARAM=VALUE",
                     help="override a parameter, e.g. --set rail.p=100MPa (repeatable)")
    lin.add_argument("--modes", type=int, metavar="N", help="print the N lowest modes only")
    lin.add_argument("--csv", help="write the modes to this CSV file")
    lin.add_argument("--plot", help="draw the Bode plot of every input-output pair")
    lin.add_argument("--bode-csv", help="write the frequency response to this CSV file")
    lin.add_argument("--freq", metavar="FMIN:FMAX",
                     help="frequency range of the response, e.g. 10Hz:100kHz (default: from "
                          "the modes)")
    lin.set_defaults(run=_cmd_linearize)
    chk = sub.add_parser("check", help="compile a circuit and report its equations",
                         description="Compile a circuit and report its DAE and any problem.")
    chk.add_argument("file", help="circuit YAML file")
    chk.set_defaults(run=_cmd_check)
    lst = sub.add_parser("list-components", help="list component types and fluids",
                         description="List every component type and fluid model.")
    lst.set_defaults(run=_cmd_list)
    desc = sub.add_parser("describe", help="describe one component type or fluid",
                          description="Print the parameters, ports and variables of a type.")
    desc.add_argument("type", help="component type or fluid model, e.g. orifice")
    desc.set_defaults(run=_cmd_describe)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except InjnetError as err:
        print(f"error: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
