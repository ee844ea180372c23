"""Compile a circuit into one flat, semi-explicit, index-1 DAE in CasADi SX.

    dx/dt = f(t, x, z, p),   0 = g(t, x, z, p),   y = h(t, x, z, p)

Steps: connection sets (graph) -> symbols (parameters stay symbols, bound late) -> component
equations (the contract of ``injnet.core.equations``) -> node equations (each domain assembles
its nodes: storage or Kirchhoff sums) -> alias and explicit-definition elimination -> index
reduction -> structural index-1 check. The index reduction takes the fast path of
``index`` (constraints that sources put on states, differentiated one at a time: the DAE the
circuits it applies to have always had); where that does not give an index-1 DAE, the general
one of ``pantelides`` (Pantelides' algorithm with dummy derivatives). A circuit neither makes
solvable is refused with the rule it breaks (``structure.explain``). Only the solver builds
an integrator from this.

Inputs that switch or have corners are written with the segment time ``t_seg``, the middle of
the integration segment being integrated (the solver restarts at every corner), so that each
segment sees one smooth piece of every input.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import networkx as nx
import numpy as np

from ..core.circuit import Circuit
from ..core.declarations import State, Table, index_range
from ..core.domains import MECHANICAL, Stored
from ..core.equations import Equations, Family, PortView, as_sx, piecewise_linear
from ..core.errors import CircuitError, StructureError
from ..core.ports import OUTPUT, SIGNAL, Port
from .graph import connection_sets, signal_units
from .index import reduce_index
from .model import Model, Node
from .ordering import solver_order
from .pantelides import Singular, reduce_generally
from .structure import Circuitry, check_index_one, explain, singular_block

#: the magnitude of a signal by its unit (its absolute tolerance where it is solved for)
_NOMINAL = {"Pa": 1e7, "kg/s": 1e-2, "m^3/s": 1e-5, "m": 1e-4, "m/s": 1.0, "N": 1e2, "V": 10.0,
            "A": 1.0}


def _reordered(column: ca.SX, order: list[int]) -> ca.SX:
    """The entries of ``column`` in ``order`` (an empty column stays as it is)."""
    return column[order] if column.numel() else column


def _vec(items: list[ca.SX]) -> ca.SX:
    """Column vector of scalars; an empty SX (not DM) when there are none."""
    return ca.vertcat(*items) if items else ca.SX(0, 1)


@dataclass
class _Definition:
    symbol: ca.SX
    expr: ca.SX
    origin: str


def _resolve_definitions(definitions: dict[str, _Definition]) -> tuple[dict[str, ca.SX],
                                                                        list[_Definition]]:
    """Substitute definitions into each other in dependency order.

    Returns the resolved expression of every acyclic definition, and the definitions caught in
    a cycle (an algebraic loop), which the caller keeps as residuals.
    """
    deps = nx.DiGraph()
    deps.add_nodes_from(definitions)
    for key, d in definitions.items():
        for s in ca.symvar(d.expr):
            if s.name() in definitions:
                deps.add_edge(s.name(), key)
    looped: list[_Definition] = []
    for scc in nx.strongly_connected_components(deps):
        if len(scc) > 1 or any(deps.has_edge(k, k) for k in scc):
            looped.extend(definitions[k] for k in scc)
    deps.remove_nodes_from(d.symbol.name() for d in looped)
    resolved: dict[str, ca.SX] = {}
    done_syms: list[ca.SX] = []
    done_exprs: list[ca.SX] = []
    for generation in nx.topological_generations(deps):
        exprs = [definitions[k].expr for k in generation]
        if done_syms:
            exprs = ca.substitute(exprs, done_syms, done_exprs)
        for k, e in zip(generation, exprs):
            resolved[k] = e
            done_syms.append(definitions[k].symbol)
            done_exprs.append(e)
    return resolved, looped


_LINEAR_OPS = {ca.OP_ADD, ca.OP_SUB, ca.OP_NEG, ca.OP_TWICE, ca.OP_MUL, ca.OP_DIV}


def _affine(expr: ca.SX, symbol: ca.SX) -> bool:
    """Whether the scalar ``expr`` is affine in ``symbol`` by construction: every path from
    the symbol to the root passes only sums, differences, negations, and products with (or
    quotients by) factors free of it. A constant derivative alone does not say so: CasADi
    gives sign(z), floor(z) and the conditions of if_else a zero derivative."""
    target = symbol.element_hash()
    depends: dict[int, bool] = {}
    stack = [(expr, False)]
    while stack:
        node, expanded = stack.pop()
        key = node.element_hash()
        if key in depends:
            continue
        if node.is_leaf():
            depends[key] = key == target
            continue
        args = [node.dep(k) for k in range(node.n_dep())]
        if not expanded:
            stack.append((node, True))
            stack.extend((a, False) for a in args if a.element_hash() not in depends)
            continue
        inside = [depends[a.element_hash()] for a in args]
        if any(inside):
            op = node.op()
            if op not in _LINEAR_OPS or (op == ca.OP_MUL and all(inside)) or (
                    op == ca.OP_DIV and inside[1]):
                return False
        depends[key] = any(inside)
    return True


def _gives_explicitly(equation: ca.SX, symbol: ca.SX) -> bool:
    """Whether ``equation`` = 0 gives ``symbol`` explicitly: affine in it with a constant,
    nonzero coefficient (``_affine``)."""
    slope = ca.jacobian(equation, symbol)
    if slope.nnz() == 0 or not slope.is_constant():
        return False
    value = float(ca.evalf(slope))
    return math.isfinite(value) and value != 0 and _affine(equation, symbol)


class _Builder:
    """One compile: the sink of every component's equations and the assembly context of every
    node (``injnet.core.equations.Sink``, ``injnet.core.domains.NodeAssembly``)."""

    def __init__(self, circuit: Circuit) -> None:
        self.circuit = circuit
        self.fluid = circuit.fluid
        self.t = ca.SX.sym("time")
        self.segment_time = ca.SX.sym("t_seg")
        self.params: list[ca.SX] = []
        self.p_default: list[float] = []
        self.states: list[ca.SX] = []
        self.state_start: dict[str, ca.SX] = {}
        self.state_nominal: dict[str, float] = {}
        self.nominal: dict[str, float] = {}
        self.hints: dict[str, str] = {}
        self.outputs: list[tuple[str, ca.SX, str]] = []
        self.z_start: dict[str, ca.SX] = {}
        self.definitions: dict[str, _Definition] = {}
        self.residuals: list[tuple[ca.SX, str]] = []
        self.derivatives: dict[str, _Definition] = {}
        self.stored: list[tuple[Port, Stored]] = []
        self.breakpoints: list[ca.SX] = []
        self.conflicts: list[str] = []
        self.rates: list[tuple[ca.SX, ca.SX, str]] = []
        self.marks: dict[str, list[tuple[str, ...]]] = {"body": [], "fluid_mass": [],
                                                        "electric": []}
        self.start_values: list[tuple[ca.SX, ca.SX, str]] = []  # at_start: symbol, expr
        self.declared_unknowns: set[str] = set()  # a component's own Unknowns

    # --- Sink (components) and NodeAssembly (domains) ------------------------------------
    def define(self, symbol: ca.SX, expr: ca.SX, origin: str) -> None:
        key = symbol.name()
        if key in self.definitions:
            first = self.definitions[key].origin
            self.conflicts.append(f"'{key}' is set twice: by {first} and by {origin}")
            return
        self.definitions[key] = _Definition(symbol, as_sx(expr), origin)

    def residual(self, expr: ca.SX, origin: str) -> None:
        self.residuals.append((as_sx(expr), origin))

    def derivative(self, state: ca.SX, expr: ca.SX, origin: str) -> None:
        self.derivatives[state.name()] = _Definition(state, as_sx(expr), origin)

    def store(self, component: str, port: Port, amounts: dict[str, Any]) -> None:
        self.stored.append((port, Stored(component, port.name, amounts)))

    def breakpoint(self, instant: ca.SX) -> None:
        self.breakpoints.append(as_sx(instant))

    def initial(self, state: ca.SX, expr: ca.SX) -> None:
        self.state_start[state.name()] = ca.SX(expr)

    def at_start(self, expr: ca.SX, origin: str) -> ca.SX:
        symbol = ca.SX.sym(f"{origin}.start[{len(self.start_values)}]")
        self.start_values.append((symbol, expr, origin))
        return symbol

    def is_defined(self, symbol: ca.SX) -> bool:
        return symbol.name() in self.definitions

    def new_state(self, name: str, start: ca.SX, nominal: float, unit: str) -> ca.SX:
        sym = ca.SX.sym(name)
        self.adopt_state(sym, start, nominal, unit)
        return sym

    def adopt_state(self, symbol: ca.SX, start: ca.SX, nominal: float, unit: str) -> None:
        self.states.append(symbol)
        self.state_start[symbol.name()] = ca.SX(start)
        self.state_nominal[symbol.name()] = nominal
        self.outputs.append((symbol.name(), symbol, unit))

    def guess(self, symbol: ca.SX, expr: ca.SX) -> None:
        self.z_start[symbol.name()] = ca.SX(expr)

    def rate(self, symbol: ca.SX, of: ca.SX, origin: str) -> None:
        self.rates.append((symbol, of, origin))

    def mark(self, role: str, *states: ca.SX) -> None:
        self.marks[role].append(tuple(s.name() for s in states))

    # --- symbols ---------------------------------------------------------------------------
    def parameter(self, name: str, value: float) -> ca.SX:
        sym = ca.SX.sym(name)
        self.params.append(sym)
        self.p_default.append(value)
        return sym

    def _parameters(self) -> dict[str, dict[str, object]]:
        """Symbols (or tables, curves, structural numbers) of every component's parameters;
        parameters that follow another one share the symbol of the key they follow, those that
        follow a formula get the formula of the symbols of its keys."""
        circuit = self.circuit
        late: dict[str, ca.SX] = {}

        def symbol_of(key: str) -> ca.SX | None:
            """The late-bound symbol of a root key (None for a structural number)."""
            if key not in late:
                if key in circuit.parameters:
                    if circuit.parameters[key].declaration.structural:
                        return None
                    late[key] = self.parameter(key, circuit.parameters[key].value)
                else:
                    owner, _, name = key.rpartition(".")
                    comp = circuit.components[owner]
                    if comp.parameters[name].structural:
                        return None
                    late[key] = self.parameter(key, float(comp.values[name]))  # type: ignore[arg-type]
            return late[key]

        def bound(key: str) -> ca.SX | float:
            symbol = symbol_of(key)
            return float(circuit.value(key)) if symbol is None else symbol  # type: ignore[arg-type]

        for key, par in circuit.parameters.items():
            if par.link is None:
                symbol_of(key)
        out: dict[str, dict[str, object]] = {}
        for comp_name, comp in circuit.components.items():
            parameters: dict[str, object] = {}
            for key, decl in comp.parameters.items():
                value = comp.values.get(key)
                if value is None:
                    parameters[key] = None
                elif decl.curve:
                    parameters[key] = lambda x, table=value: piecewise_linear(x, table)
                elif isinstance(value, np.ndarray):  # a grid: compiled in as numbers
                    parameters[key] = value
                elif isinstance(value, Table):
                    parameters[key] = piecewise_linear(self.t, value, self.segment_time)
                    self.breakpoints.extend(ca.SX(float(v)) for v in value.times)
                elif decl.structural:
                    parameters[key] = float(value)
                elif key in comp.links:  # a key it follows, or a formula of keys
                    link = comp.links[key]
                    parameters[key] = bound(link) if isinstance(link, str) else link.evaluate(bound)
                else:
                    parameters[key] = symbol_of(f"{comp_name}.{key}")
            out[comp_name] = parameters
        return out

    def _own_symbols(self, comp_name: str, comp: Any, parameters: dict[str, object],
                     ) -> dict[str, ca.SX | Family]:
        """Symbols of a component's states, variables and unknowns (families for indexed
        ones), registered as outputs."""
        symbols: dict[str, ca.SX | Family] = {}
        structural = {k: v for k, v in parameters.items() if isinstance(v, float)}
        for key, decl in {**comp.states, **comp.variables, **comp.unknowns}.items():
            if decl.when is not None and not structural.get(decl.when):
                continue  # an option not taken: the declaration does not exist
            start = parameters[decl.start] if isinstance(decl.start, str) else decl.start
            unit = self.signal_unit.get((comp_name, decl.like), "") if decl.like else decl.unit
            indices = [None] if decl.indices is None else list(index_range(decl.indices, structural))
            made: dict[int, ca.SX] = {}
            for k in indices:
                column = decl.column(k)
                sym = ca.SX.sym(f"{comp_name}.{column}")
                if isinstance(decl, State):
                    self.adopt_state(sym, ca.SX(start), decl.nominal, unit)
                else:
                    if key in comp.unknowns:
                        self.declared_unknowns.add(sym.name())
                    self.nominal[sym.name()] = decl.nominal
                    self.z_start[sym.name()] = ca.SX(start)
                    self.outputs.append((sym.name(), sym, unit))
                made[k] = sym  # type: ignore[index]
            symbols[key] = made[None] if decl.indices is None else Family(comp_name, decl, made)  # type: ignore[index]
        return symbols

    def build(self) -> Model:
        circuit = self.circuit
        nodes, free_ports = connection_sets(circuit)
        self.signal_unit = signal_units(circuit, nodes, free_ports)
        self.fluid = self.fluid.laws({k: self.parameter(f"fluid.{k}", v)
                                      for k, v in self.fluid.values.items()})

        node_of: dict[tuple[str, str], Node] = {r: n for n in nodes for r in n.ports}
        across: dict[int, dict[str, ca.SX]] = {}
        for node in nodes:
            across[node.index] = {}
            for q in node.domain.across:
                sym = ca.SX.sym(f"node[{node.name}].{q.name}")
                across[node.index][q.name] = sym
                self.nominal[sym.name()] = q.nominal if node.domain is not SIGNAL else \
                    _NOMINAL.get(self.signal_unit.get(node.ports[0], ""), q.nominal)
                self.hints[sym.name()] = f"{q.description} of node {node.describe()}"
        through: dict[tuple[str, str], ca.SX] = {}
        free = dict(free_ports)

        all_parameters = self._parameters()
        for comp_name, comp in circuit.components.items():
            parameters = all_parameters[comp_name]
            ports: dict[str, PortView] = {}
            for port_name, port in comp.ports.items():
                ref = (comp_name, port_name)
                if ref in free and port.direction == OUTPUT:  # its value still reaches results
                    value = ca.SX.sym(f"{comp_name}.{port_name}.u")
                    self.nominal[value.name()] = _NOMINAL.get(self.signal_unit.get(ref, ""), 1.0)
                    ports[port_name] = PortView(comp_name, port, {"u": value}, self)
                    continue
                if ref in free:
                    fixed = {q.name: 0.0 for q in port.domain.across}
                    fixed.update(dict(port.defaults))
                    ports[port_name] = PortView(comp_name, port, {}, self, fixed)
                    continue
                symbols = dict(across[node_of[ref].index])
                if port.domain.through is not None:
                    q = port.domain.through
                    sym = ca.SX.sym(f"{comp_name}.{port_name}.{q.name}")
                    through[ref] = sym
                    symbols[q.name] = sym
                    self.nominal[sym.name()] = q.nominal
                    self.hints[sym.name()] = f"{q.description} at {comp_name}.{port_name}"
                ports[port_name] = PortView(comp_name, port, symbols, self)
            own = self._own_symbols(comp_name, comp, parameters)
            s = Equations(comp, parameters=parameters, ports=ports, symbols=own, time=self.t,
                          fluid=self.fluid, sink=self)
            try:
                comp.equations(s)
                s.check_complete()
            except CircuitError as err:
                raise err.located(circuit.where.get(f"components.{comp_name}", "")
                                  or f"component '{comp_name}'") from None
            for port_name, port in comp.ports.items():  # a block's value: a result column
                if port.direction == OUTPUT:
                    self.outputs.append((f"{comp_name}.{port_name}", ports[port_name].u,
                                         self.signal_unit.get((comp_name, port_name), "")))
        self._node_equations(nodes, across, through)
        if self.conflicts:
            raise StructureError("the circuit is over-determined: " + "; ".join(self.conflicts))
        return _started_from_guesses(self._assemble(nodes, across))

    def _node_equations(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
                        through: dict[tuple[str, str], ca.SX]) -> None:
        node_of = {r: n for n in nodes for r in n.ports}
        stored: dict[int, list[Stored]] = {}
        for _, st in self.stored:
            stored.setdefault(node_of[(st.component, st.port)].index, []).append(st)
        for node in nodes:
            own = stored.get(node.index, [])
            storing = {(st.component, st.port) for st in own}
            flows = [through[r] for r in node.ports if r in through and r not in storing]
            node.domain.assemble(node, own, across[node.index], flows, self)

    # --- assembly --------------------------------------------------------------------------
    def _assemble(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]]) -> Model:
        self._nodes = nodes
        state_names = {s.name() for s in self.states}
        self._define_start_values()
        # a source that fixes a storage state (an imposed motion on a mass): a constraint
        for key in [k for k in self.definitions if k in state_names]:
            d = self.definitions.pop(key)
            self.residuals.append((d.symbol - d.expr, d.origin))
        missing = [s.name() for s in self.states if s.name() not in self.derivatives]
        if missing:
            raise CircuitError(f"no derivative given for the state{'s' if len(missing) > 1 else ''} "
                               f"{', '.join(missing)}")
        self._solve_linear(state_names)
        resolved, looped = self._resolve_with_rates(state_names)
        residuals = list(self.residuals) + [(d.symbol - d.expr, d.origin) for d in looped]
        defined_syms = [self.definitions[k].symbol for k in resolved]
        defined_vals = [resolved[k] for k in resolved]

        def sub(exprs: list[ca.SX]) -> list[ca.SX]:
            return ca.substitute(exprs, defined_syms, defined_vals) if exprs else []

        ode = sub([self.derivatives[s.name()].expr for s in self.states])
        alg = sub([e for e, _ in residuals])
        y_exprs = sub([e for _, e, _ in self.outputs])
        param_names = {s.name() for s in self.params}
        known = state_names | param_names | {self.t.name(), self.segment_time.name()}
        unknowns: dict[str, ca.SX] = {}
        for expr in [*ode, *alg, *y_exprs]:
            for s in ca.symvar(expr):
                if s.name() not in known:
                    unknowns.setdefault(s.name(), s)

        flat = (ode, alg, [o for _, o in residuals], y_exprs, unknowns, resolved, sub)
        try:
            reduction = reduce_index(self.states, ode, list(zip(alg, [o for _, o in residuals])),
                                     set(unknowns), self.t)
            demoted = {self.states[k].name() for k in reduction.demoted}
            explicit = {s.name() for s, _ in reduction.explicit}
            z_list = list(unknowns.values()) + [self.states[k] for k in reduction.demoted
                                                if self.states[k].name() not in explicit]
            states = [s for s in self.states if s.name() not in demoted]
            ode = [f for s, f in zip(self.states, ode) if s.name() not in demoted]
            alg = [e for e, _ in reduction.residuals]
            origins = [o for _, o in reduction.residuals]
            for _ in range(len(reduction.explicit)):
                for symbol, value in reduction.explicit:  # x = x_s(t): given, not solved for
                    ode, alg, y_exprs = ([*ca.substitute(v, [symbol], [value])] if v else []
                                         for v in (ode, alg, y_exprs))
                # a solution given in terms of one found before it: once more
                if not any(s.name() in explicit for e in [*ode, *alg, *y_exprs]
                           for s in ca.symvar(e)):
                    break
            check_index_one(alg, origins, z_list, self.hints)
        except StructureError:
            return self._reduce_generally(nodes, across, *flat)
        return self._model(nodes, across, states, ode, alg, origins, z_list, y_exprs, sub,
                           resolved, demoted, reduction.notes)

    def _model(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
               states: list[ca.SX], ode: list[ca.SX], alg: list[ca.SX], origins: list[str],
               z_list: list[ca.SX],
               y_exprs: list[ca.SX], sub: Any, resolved: dict[str, ca.SX], demoted: set[str],
               notes: list[str], extra: dict[str, ca.SX] | None = None) -> Model:
        """The Model of a reduced system: start values, guesses, nominal values, marks.
        ``extra`` gives the start values of states that are not states of the flat system
        (an algebraic variable made a state by the general reduction)."""
        starts_all = {s.name(): self.state_start[s.name()] for s in self.states}
        x = _vec(states)
        p = _vec(self.params)
        # initial values of storage may depend on other states (a piston's swept volume)
        all_x = _vec(self.states)
        start_all = ca.substitute(_vec(sub([starts_all[s.name()] for s in self.states])),
                                  ca.vertcat(self.t, self.segment_time), ca.DM.zeros(2))
        x0_all = start_all
        for _ in range(3):
            x0_all = ca.substitute(x0_all, all_x, x0_all)
        keep = [i for i, s in enumerate(self.states) if s.name() not in demoted]
        dropped = [i for i, s in enumerate(self.states) if s.name() in demoted]
        if extra is None:
            x0 = x0_all[keep] if keep else ca.SX(0, 1)
            start_of_x = start_all[keep] if keep else ca.SX(0, 1)
        else:  # the states in their own order, some of them new
            position = {s.name(): i for i, s in enumerate(self.states)}
            x0 = _vec([x0_all[position[s.name()]] if s.name() in position else extra[s.name()]
                       for s in states])
            start_of_x = _vec([start_all[position[s.name()]] if s.name() in position
                               else extra[s.name()] for s in states])
        if dropped:  # starts of dependent states refer to themselves only through x0
            x0 = ca.substitute(x0, _vec([self.states[i] for i in dropped]), x0_all[dropped])
            start_of_x = ca.substitute(start_of_x, _vec([self.states[i] for i in dropped]),
                                       x0_all[dropped])
            for i in dropped:
                self.z_start[self.states[i].name()] = x0_all[i]
        if extra:  # a storage that starts with the start of a new state (a piston's volume)
            x0 = ca.substitute(x0, _vec([s for s in states if s.name() in extra]),
                               _vec([extra[s.name()] for s in states if s.name() in extra]))
        guesses = self._guesses(nodes, across, z_list, x, x0, resolved)
        positions = {across[n.index][q.name].name() for n in nodes if n.domain is MECHANICAL
                     for q in n.domain.across}
        follows = [k for k, z in enumerate(z_list) if z.name() not in positions]
        if follows and ca.depends_on(x0, _vec([z_list[k] for k in follows])):
            # a start that follows an algebraic unknown (a magnet settled on the current a
            # controller gives from the rail's pressure) takes that unknown's guess; one that
            # needs the position of a massless node (a piston's swept volume) stays refused
            x0 = ca.substitute(x0, _vec([z_list[k] for k in follows]),
                               ca.vertcat(*[guesses[k] for k in follows]))
        self._check_closed(states, z_list, ode, alg, y_exprs, start_of_x, [x0, guesses])
        block = singular_block(alg, z_list, _vec(self.params), self.p_default)
        if block is not None:
            raise self._refusal(Singular(([origins[e] for e in block[0]], []),
                                         ([], [z_list[k].name() for k in block[1]])), square=True)
        # the order the integrator's sparse LU factorizes with the least fill
        xs, zs, rows = solver_order(_vec(states), _vec(z_list), _vec(ode), _vec(alg))
        states, ode = [states[i] for i in xs], [ode[i] for i in xs]
        z_list, alg = [z_list[i] for i in zs], [alg[i] for i in rows]
        x, x0, start_of_x = _vec(states), _reordered(x0, xs), _reordered(start_of_x, xs)
        guesses = _reordered(guesses, zs)
        index = {s.name(): i for i, s in enumerate(states)}
        x_nominal = np.array([self.state_nominal[s.name()] for s in states])
        # 0: taken from the magnitude of the start value by the solver (as for states)
        z_nominal = np.array([self.nominal.get(s.name(), self.state_nominal.get(s.name(), 1.0))
                              for s in z_list])
        return Model(
            name=self.circuit.name, t=self.t, t_seg=self.segment_time, x=x, z=_vec(z_list), p=p,
            ode=_vec(ode), alg=_vec(alg), y=_vec(y_exprs),
            x_names=[s.name() for s in states], z_names=[s.name() for s in z_list],
            p_names=[s.name() for s in self.params], y_names=[n for n, _, _ in self.outputs],
            y_units=[u for _, _, u in self.outputs], x0=x0, z_guess=guesses,
            x_nominal=x_nominal, z_nominal=z_nominal, p_default=np.array(self.p_default),
            breakpoints=_vec(self.breakpoints), settings=dict(self.circuit.settings),
            nodes=nodes, start_of_x=start_of_x,
            mechanical=[(index[a], index[b]) for a, b in self.marks["body"]
                        if a in index and b in index],
            storage=[index[a] for (a,) in self.marks["fluid_mass"] if a in index],
            electric=[index[a] for (a,) in self.marks["electric"] if a in index],
            eliminated=notes)

    def _check_closed(self, states: list[ca.SX], z_list: list[ca.SX], ode: list[ca.SX],
                      alg: list[ca.SX], y_exprs: list[ca.SX], start_of_x: ca.SX,
                      starts: list[ca.SX]) -> None:
        """Every symbol of the DAE is a state, an algebraic unknown, a parameter or the time;
        start values and guesses hold parameters only (start_of_x the states too)."""
        fixed = {s.name() for s in [*self.params, self.t, self.segment_time]}
        allowed = fixed | {s.name() for s in [*states, *z_list]}

        def loose(exprs: list[ca.SX], known: set[str]) -> list[str]:
            out: dict[str, None] = {}
            for expr in exprs:
                for s in ca.symvar(expr):
                    if s.name() not in known:
                        out.setdefault(s.name())
            return [n + (f" ({self.hints[n]})" if n in self.hints else "") for n in out]

        free = loose([*ode, *alg, *y_exprs], allowed)
        if free:
            raise StructureError("the circuit is under-determined: nothing determines "
                                 + ", ".join(free[:6]))
        late = loose([*starts], fixed) + loose([start_of_x], allowed)
        if late:
            raise StructureError(
                "a start value needs " + ", ".join(late[:3]) + ", which only the run "
                "determines (the swept volume of a piston on a massless node): give the node "
                "a mass (with x0), a fixed point or a source")

    def _define_start_values(self) -> None:
        """Define every ``at_start`` symbol as its expression at t = 0: definitions resolved,
        states at their start values (which may hold other states), inputs at t = 0."""
        if not self.start_values:
            return
        resolved, _ = _resolve_definitions(self.definitions)
        syms = [self.definitions[k].symbol for k in resolved]
        states = _vec(self.states)
        starts = _vec([self.state_start[s.name()] for s in self.states])
        params = {s.name() for s in self.params}
        for symbol, expr, origin in self.start_values:
            value = ca.substitute([expr], syms, list(resolved.values()))[0] if syms else expr
            for _ in range(4):
                if self.states:
                    value = ca.substitute(value, states, starts)
            value = ca.substitute(value, ca.vertcat(self.t, self.segment_time), ca.DM.zeros(2))
            loose = [s.name() for s in ca.symvar(value) if s.name() not in params]
            if loose:
                place = self.circuit.where.get(f"components.{origin}")
                raise CircuitError(
                    f"a parameter given at the start (a force or charge at t = 0) needs "
                    f"{', '.join(loose[:3])}"
                    f"{' (' + self.hints[loose[0]] + ')' if loose[0] in self.hints else ''}, which "
                    "is not known before the run: give it a mass (with x0), a fixed point or a "
                    "source, or give the parameter that does not refer to the start",
                    f"{place}: component '{origin}'" if place else f"component '{origin}'")
            self.define(symbol, value, f"{origin} (at the start)")

    def _refusal(self, err: Singular, square: bool = False) -> StructureError:
        """The error of equations that cannot be solved, in the words of circuit theory,
        located at the first component it names."""
        circuitry = Circuitry({n: c.type_name for n, c in self.circuit.components.items()},
                              {n.describe(): n.domain.name for n in self._nodes}, self.hints)
        sentences, named = explain(err.over, err.under, circuitry, self._provenance(err.over[0]),
                                   square)
        text = "; ".join(sentences)
        if err.lead and "float" not in text:
            text = f"{err.lead}: {text or 'the circuit is over-determined'}"
        where = None
        if named:
            place = self.circuit.where.get(f"components.{named[0]}")
            where = f"{place}: component '{named[0]}'" if place else f"component '{named[0]}'"
        return StructureError(text, where)

    def _provenance(self, origins: list[str]) -> list[str]:
        """``origins`` and, after each, the origins of the definitions its equations were
        written with (a node potential that a voltage source set): the components an equation
        of parameters only came from."""
        raw = [(e, o) for e, o in self.residuals] + [(d.symbol - d.expr, d.origin)
                                                    for d in self.definitions.values()]
        out: dict[str, None] = {}
        for origin in origins:
            out.setdefault(origin)
            frontier = [e for e, o in raw if o == origin]
            for _ in range(3):
                names = {s.name() for e in frontier for s in ca.symvar(e)}
                found = [self.definitions[n] for n in names if n in self.definitions]
                for d in found:
                    out.setdefault(d.origin)
                frontier = [d.expr for d in found]
        return list(out)

    def _reduce_generally(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
                          ode: list[ca.SX], alg: list[ca.SX], origins: list[str],
                          y_exprs: list[ca.SX], unknowns: dict[str, ca.SX],
                          resolved: dict[str, ca.SX], sub: Any) -> Model:
        """The general index reduction (``pantelides``) of the flat system, where the fast
        one (``index.reduce_index``: constraints on states alone, one at a time) does not
        give an index-1 DAE: constraints through algebraic variables (a current source on a
        coil), dependent choices (capacitor loops that share a capacitor), massless nodes
        whose velocity a damper needs."""
        state_names = {s.name() for s in self.states}
        rates = []
        for v, q, origin in self.rates:
            if v.name() in unknowns and v.name() not in self.definitions \
                    and q.name() not in state_names:
                if q.name() not in resolved and q.name() not in unknowns:
                    unknowns[q.name()] = q  # a position only its velocity's rate holds
                rates.append((v, resolved.get(q.name(), q), origin))
        z = list(unknowns.values())
        brings = [any(s.name() in unknowns for s in ca.symvar(f)) for f in ode]
        try:
            system = reduce_generally(
                self.states, ode, list(zip(alg, origins)), z, rates, self.t,
                self._generic_point(), brings.__getitem__,
                [self.derivatives[s.name()].origin for s in self.states], _gives_explicitly)
        except Singular as err:
            raise self._refusal(err) from None
        for name, (base, order) in system.derivatives.items():
            scale = self.state_nominal.get(base.name()) or self.nominal.get(base.name(), 1.0)
            self.nominal[name] = scale / 1e-3**order  # a rate over a millisecond
            self.hints[name] = f"rate of {self.hints.get(base.name(), base.name())}"
        extra: dict[str, ca.SX] = {}
        for s in system.states:
            if s.name() not in state_names:
                self.state_nominal[s.name()] = self.nominal.get(s.name(), 0.0)
                start = self.z_start.get(s.name(), ca.SX(0))
                extra[s.name()] = ca.substitute(start, ca.vertcat(self.t, self.segment_time),
                                                ca.DM.zeros(2))
        definitions: dict[str, _Definition] = {}
        kept: list[tuple[ca.SX, str]] = []
        for (expr, origin), j in zip(system.equations, system.matching):
            symbol = system.unknowns[j] if j >= 0 else None
            if symbol is not None and _gives_explicitly(expr, symbol):
                rest = ca.substitute(expr, symbol, ca.SX(0))
                slope = float(ca.evalf(ca.jacobian(expr, symbol)))
                definitions[symbol.name()] = _Definition(symbol, -rest / slope, origin)
            else:
                kept.append((expr, origin))
        solved, looped = _resolve_definitions(definitions)
        kept += [(d.symbol - d.expr, d.origin) for d in looped]
        syms = [definitions[k].symbol for k in solved]
        vals = list(solved.values())

        def given(exprs: list[ca.SX]) -> list[ca.SX]:
            return ca.substitute(exprs, syms, vals) if exprs and syms else list(exprs)

        alg = given([e for e, _ in kept])
        z_list = [u for u in system.unknowns if u.name() not in solved]
        check_index_one(alg, [o for _, o in kept], z_list, self.hints)
        demoted = {s.name() for s in system.demoted}
        return self._model(nodes, across, system.states, given(system.rates), alg,
                           [o for _, o in kept], z_list, given(y_exprs), sub, resolved, demoted,
                           system.notes, extra)

    def _generic_point(self) -> Any:
        """Values of symbols at a generic point of the circuit, for the choice of the dummy
        derivatives: parameters at their defaults, states near their start values, other
        variables near their guesses or nominal magnitudes (off by a random few per cent, so
        that no coefficient vanishes by accident), the time in the middle of no segment."""
        rng = np.random.default_rng(20230)
        known = {s.name(): v for s, v in zip(self.params, self.p_default)}
        t_zero = ca.vertcat(self.t, self.segment_time)
        starts = [ca.substitute(self.state_start[s.name()], t_zero, ca.DM.zeros(2))
                  for s in self.states]
        all_x = _vec(self.states)
        x0 = _vec(starts)
        for _ in range(3):
            x0 = ca.substitute(x0, all_x, x0)
        p = _vec(self.params)
        try:
            x0_values = np.array(ca.Function("x0", [p], [x0])(self.p_default)).ravel() \
                if self.states else np.zeros(0)
        except RuntimeError:  # a start that depends on an algebraic variable
            x0_values = np.zeros(len(self.states))
        start = {s.name(): v for s, v in zip(self.states, x0_values)}

        def values(symbols: list[ca.SX]) -> np.ndarray:
            out = []
            for sym in symbols:
                name = sym.name()
                if name in known:
                    out.append(known[name])
                    continue
                if name in (self.t.name(), self.segment_time.name()):
                    out.append(0.7071e-3)
                    continue
                guess = start.get(name)
                if guess is None and name in self.z_start:
                    try:
                        guess = float(ca.evalf(ca.substitute(
                            ca.substitute(self.z_start[name], p, ca.DM(self.p_default)),
                            t_zero, ca.DM.zeros(2))))
                    except RuntimeError:
                        guess = None
                if not guess or not math.isfinite(guess):
                    guess = self.nominal.get(name) or self.state_nominal.get(name) or 1.0
                out.append(guess * rng.uniform(0.9, 1.1))
            return np.array(out)

        return values

    def _solve_linear(self, state_names: set[str]) -> None:
        """Turn every residual that is affine in an unknown with a constant coefficient,
        c z + r = 0 with r free of z (a driver's voltage, a stack's charge balance), into the
        definition z = -r / c, the other definitions substituted first. Such a variable is a
        function of the others: solved for explicitly it is neither a Newton unknown nor under
        the integrator's error control, where its error would be the others' magnified (a
        regulator's voltage is its current's error times its gain). A component's own
        Unknowns stay unknowns: its author chose to solve for them (a cell's pressure, which
        from its mass alone would carry the mass's error times E/p); so do positions and
        velocities that are rates of each other (``rates``: their pairing is resolved later). A
        definition that closes a loop is kept as a residual by ``_resolve_definitions``."""
        known = (state_names | self.declared_unknowns | {s.name() for s in self.params}
                 | {self.t.name(), self.segment_time.name()}
                 | {s.name() for v, x, _ in self.rates for s in (v, x)})
        if not self.residuals:
            return
        resolved, _ = _resolve_definitions(self.definitions)
        exprs = [e for e, _ in self.residuals]
        if resolved:  # one pass: a residual that becomes linear only later stays a residual
            exprs = ca.substitute(exprs, [self.definitions[k].symbol for k in resolved],
                                  list(resolved.values()))
        kept = []
        for full, (expr, origin) in zip(exprs, self.residuals):
            for symbol in ca.symvar(full):
                if symbol.name() in known or symbol.name() in self.definitions:
                    continue
                coefficient = ca.jacobian(full, symbol)
                if (coefficient.is_constant() and math.isfinite(float(coefficient))
                        and float(coefficient) != 0 and _affine(full, symbol)):
                    rest = ca.substitute(full, symbol, ca.SX(0))
                    self.define(symbol, -rest / float(coefficient), origin)
                    break
            else:
                kept.append((expr, origin))
        self.residuals = kept

    def _resolve_with_rates(self, state_names: set[str]) -> tuple[dict[str, ca.SX],
                                                                    list[_Definition]]:
        """Resolve the definitions; then give every velocity that is the rate of a position
        known explicitly (a ground, an imposed motion) its time derivative, and resolve again."""
        resolved, looped = _resolve_definitions(self.definitions)
        added = False
        params = {s.name() for s in self.params} | {self.t.name(), self.segment_time.name()}
        for v, x, origin in self.rates:
            if v.name() in self.definitions or x.name() in state_names or x.name() not in resolved:
                continue
            expr = resolved[x.name()]
            names = {s.name() for s in ca.symvar(expr)}
            if not names <= params:
                continue  # a position the circuit determines: its rate needs a mass
            self.define(v, ca.jacobian(expr, self.t), origin)
            added = True
        if added:
            resolved, looped = _resolve_definitions(self.definitions)
        return resolved, looped

    def _guesses(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
                 z_list: list[ca.SX], x: ca.SX, x0: ca.SX, resolved: dict[str, ca.SX]) -> ca.SX:
        """Starting guesses for the algebraic unknowns, for the consistent-initialisation solve.

        An across variable that its domain spreads (a node pressure) and that has no guess of
        its own takes the mean of its neighbours' (nodes joined to it through one component),
        so a chain of orifices starts in between; other unknowns take their domain's default.
        """
        guess: dict[str, ca.SX] = dict(self.z_start)
        start = ca.vertcat(self.t, self.segment_time)
        defaults: dict[str, float] = {}
        for node in nodes:
            for q in node.domain.across:
                defaults[across[node.index][q.name].name()] = node.domain.guess_default.get(q.name, 0.0)
        for domain in {n.domain.name: n.domain for n in nodes}.values():
            if domain.spread_guess is None:
                continue
            members = [n for n in nodes if n.domain is domain]
            name_of = {n.index: across[n.index][domain.spread_guess].name() for n in members}
            known = [k for k in name_of.values() if k in resolved and k not in guess]
            if known:  # set by sources or storage: their values at t = 0
                at_start = ca.substitute([resolved[k] for k in known], [x, start],
                                         [x0, ca.DM.zeros(2)]) if x.numel() else \
                    ca.substitute([resolved[k] for k in known], [start], [ca.DM.zeros(2)])
                guess.update(zip(known, at_start))
            neighbours: dict[int, set[int]] = {n.index: set() for n in members}
            by_component: dict[str, list[int]] = {}
            for n in members:
                for comp, _ in n.ports:
                    by_component.setdefault(comp, []).append(n.index)
            for group in by_component.values():
                for i in group:
                    neighbours[i].update(j for j in group if j != i)
            for _ in range(len(members)):
                missing = [i for i in neighbours if name_of[i] not in guess]
                if not missing:
                    break
                for i in missing:
                    found = [guess[name_of[j]] for j in neighbours[i] if name_of[j] in guess]
                    if found:
                        guess[name_of[i]] = sum(found, ca.SX(0)) / len(found)
        out = [guess.get(z.name(), ca.SX(defaults.get(z.name(), 0.0))) for z in z_list]
        if not out:
            return ca.SX(0, 1)
        # guesses may refer to other unknowns or states: resolve them to parameters only
        z = ca.vertcat(*z_list)
        vec = ca.vertcat(*out)
        if x.numel():
            vec = ca.substitute(vec, x, x0)
        vec = ca.substitute(vec, start, ca.DM.zeros(2))
        for _ in range(3):
            vec = ca.substitute(vec, z, vec)
        return ca.substitute(vec, z, ca.DM.zeros(z.shape))


def _started_from_guesses(model: Model) -> Model:
    """A start value that depends on an algebraic unknown (a PID's derivative filter starts
    at its measurement, a node pressure solved for) takes that unknown's start guess, which
    is exact where it is set by storage (a chamber's p0) or by sources."""
    if model.z.numel() and ca.depends_on(model.x0, model.z):
        model.x0 = ca.substitute(model.x0, model.z, model.z_guess)
        if model.start_of_x is not None:
            model.start_of_x = ca.substitute(model.start_of_x, model.z, model.z_guess)
    return model


def compile_circuit(circuit: Circuit) -> Model:
    """Compile ``circuit`` into a flat index-1 DAE (raises CircuitError / StructureError, with
    the file and line of the component concerned)."""
    try:
        return _Builder(circuit).build()
    except (CircuitError, StructureError) as err:
        raise circuit.locate(err) from None


@dataclass
class Findings:
    """What the structural analysis of a circuit found: the compiled model, or the refusal
    (every rule the circuit breaks, located at a component); and what the index reduction
    made dependent, one line each."""

    model: Model | None
    refusal: StructureError | CircuitError | None
    reductions: list[str]


def structural_findings(circuit: Circuit) -> Findings:
    """The structural analysis of ``circuit`` without raising: what ``compile_circuit`` would
    refuse (``injnet check`` reports it before a run meets it), or the model and what its
    index reduction made dependent."""
    try:
        model = compile_circuit(circuit)
    except (CircuitError, StructureError) as err:
        return Findings(None, err, [])
    return Findings(model, None, list(model.eliminated))
