"""Compile a circuit into one flat, semi-explicit, index-1 DAE in CasADi SX.

    dx/dt = f(t, x, z, p),   0 = g(t, x, z, p),   y = h(t, x, z, p)

Steps: connection sets (graph) -> symbols (parameters stay symbols, bound late) -> component
equations -> node equations (storage, or Kirchhoff sums) -> alias and explicit-definition
elimination -> structural index-1 check. Only the solver builds an integrator from this.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import networkx as nx
import numpy as np

from ..core.circuit import Circuit
from ..core.declarations import Ref, Table
from ..core.errors import CircuitError, StructureError
from ..core.ports import HYDRAULIC, MECHANICAL
from .graph import Node, connection_sets
from .namespace import ComponentSymbols, Definition, PortSymbols, Records, Storage
from .structure import check_index_one


@dataclass
class Model:
    """The compiled DAE. Symbols are CasADi SX column vectors; names follow their order."""

    name: str
    t: ca.SX
    x: ca.SX
    z: ca.SX
    p: ca.SX
    ode: ca.SX
    alg: ca.SX
    y: ca.SX
    x_names: list[str]
    z_names: list[str]
    p_names: list[str]
    y_names: list[str]
    y_units: list[str]
    x0: ca.SX  # initial states as expressions of p
    z_guess: ca.SX  # guesses for the algebraic unknowns, expressions of p
    x_nominal: np.ndarray
    z_nominal: np.ndarray
    p_default: np.ndarray
    breakpoints: ca.SX  # instants of input corners, expressions of p
    settings: dict[str, float] = field(default_factory=dict)
    nodes: list[Node] = field(default_factory=list)
    #: start values as expressions of the states and p (storage follows positions)
    start_of_x: ca.SX | None = None
    #: (position, velocity) state indices of every mass-carrying node
    mechanical: list[tuple[int, int]] = field(default_factory=list)
    #: state indices of the fluid mass of every node with a volume
    storage: list[int] = field(default_factory=list)
    _breakpoint_function: ca.Function | None = field(default=None, repr=False)

    def breakpoint_times(self, p: np.ndarray) -> list[float]:
        """The sorted instants of input corners for parameter values ``p``."""
        if not self.breakpoints.numel():
            return []
        if self._breakpoint_function is None:
            self._breakpoint_function = ca.Function("bp", [self.p], [self.breakpoints])
        values = np.array(self._breakpoint_function(p)).ravel()
        return sorted(set(float(v) for v in values))

    def parameter_values(self, overrides: dict[str, float] | None = None) -> np.ndarray:
        """Defaults with ``overrides`` {"comp.param": SI value}; unknown names raise."""
        values = self.p_default.copy()
        for key, value in (overrides or {}).items():
            if key not in self.p_names:
                raise CircuitError(f"'{key}' is not a parameter of this compiled circuit")
            values[self.p_names.index(key)] = value
        return values


def _vec(items: list[ca.SX]) -> ca.SX:
    """Column vector of scalars; an empty SX (not DM) when there are none."""
    return ca.vertcat(*items) if items else ca.SX(0, 1)


def _table_expr(t: ca.SX, table: Table) -> ca.SX:
    """Piecewise linear in t (or a curve's abscissa) through the rows, constant outside."""
    slopes = np.diff(table.values) / np.diff(table.times)
    changes = np.diff(np.concatenate(([0.0], slopes, [0.0])))
    expr = ca.SX(float(table.values[0]))
    for t_k, dslope in zip(table.times, changes):
        if dslope != 0.0:
            expr = expr + dslope * ca.fmax(t - float(t_k), 0.0)
    return expr


def _resolve_definitions(definitions: dict[str, Definition]) -> tuple[dict[str, ca.SX],
                                                                       list[Definition]]:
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
    looped: list[Definition] = []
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


class _Builder:
    """One compile: holds the symbols and records while the DAE is assembled."""

    def __init__(self, circuit: Circuit) -> None:
        self.circuit = circuit
        self.records = Records()
        self.t = ca.SX.sym("time")
        self.params: list[ca.SX] = []
        self.p_default: list[float] = []
        self.states: list[ca.SX] = []
        self.state_start: dict[str, ca.SX] = {}
        self.state_nominal: dict[str, float] = {}
        self.nominal: dict[str, float] = {}
        self.hints: dict[str, str] = {}
        self.outputs: list[tuple[str, ca.SX, str]] = []
        self.z_start: dict[str, ca.SX] = {}
        self.mechanical: list[tuple[int, int]] = []
        self.storage: list[int] = []

    def parameter(self, name: str, value: float) -> ca.SX:
        sym = ca.SX.sym(name)
        self.params.append(sym)
        self.p_default.append(value)
        return sym

    def state(self, name: str, start: ca.SX, nominal: float) -> ca.SX:
        sym = ca.SX.sym(name)
        self._adopt_state(sym, start, nominal)
        return sym

    def _adopt_state(self, sym: ca.SX, start: ca.SX, nominal: float) -> None:
        name = sym.name()
        self.states.append(sym)
        self.state_start[name] = ca.SX(start)
        self.state_nominal[name] = nominal

    def _parameters(self) -> dict[str, dict[str, object]]:
        """Symbols (or tables, curves, structural numbers) of every component's parameters;
        references "@comp.param" share the symbol of their target."""
        out: dict[str, dict[str, object]] = {}
        refs: list[tuple[str, str, Ref]] = []
        for comp_name, comp in self.circuit.components.items():
            parameters: dict[str, object] = {}
            for key, decl in comp.parameters.items():
                value = comp.values.get(key)
                if value is None:
                    parameters[key] = None
                elif isinstance(value, Ref):
                    refs.append((comp_name, key, value))
                elif decl.curve:
                    parameters[key] = lambda x, table=value: _table_expr(x, table)
                elif isinstance(value, Table):
                    parameters[key] = _table_expr(self.t, value)
                    self.records.breakpoints.extend(ca.SX(float(v)) for v in value.times)
                elif decl.structural:
                    parameters[key] = float(value)
                else:
                    parameters[key] = self.parameter(f"{comp_name}.{key}", float(value))
            out[comp_name] = parameters
        for comp_name, key, ref in refs:
            place = self.circuit.where.get(f"components.{comp_name}")
            where = f"{place + ': ' if place else ''}component '{comp_name}', parameter '{key}'"
            target_comp, _, target_key = ref.target.partition(".")
            target = self.circuit.components.get(target_comp)
            if target is None or target_key not in target.parameters:
                raise CircuitError(f"{where}: reference @{ref.target} names no parameter")
            value = out[target_comp][target_key]
            if not isinstance(value, ca.SX) or isinstance(target.values.get(target_key), Ref):
                raise CircuitError(f"{where}: @{ref.target} must be a plain number parameter")
            unit, expected = target.parameters[target_key].unit, \
                self.circuit.components[comp_name].parameters[key].unit
            if unit != expected:
                raise CircuitError(f"{where}: @{ref.target} is in {unit}, expected {expected}")
            out[comp_name][key] = value
        return out

    def build(self) -> Model:
        circuit = self.circuit
        nodes, free_ports = connection_sets(circuit)
        fluid = circuit.fluid
        fluid.bind({k: self.parameter(f"fluid.{k}", v) for k, v in fluid.values.items()})

        node_of: dict[tuple[str, str], Node] = {r: n for n in nodes for r in n.ports}
        across: dict[int, dict[str, ca.SX]] = {}
        for node in nodes:
            across[node.index] = {}
            for q in node.domain.across:
                sym = ca.SX.sym(f"node[{node.name}].{q.name}")
                across[node.index][q.name] = sym
                self.nominal[sym.name()] = q.nominal
                self.hints[sym.name()] = f"{q.description} of node {node.describe()}"
        through: dict[tuple[str, str], ca.SX] = {}
        free = {ref: port for ref, port in free_ports}

        all_parameters = self._parameters()
        for comp_name, comp in circuit.components.items():
            parameters = all_parameters[comp_name]
            ports: dict[str, PortSymbols] = {}
            for port_name, port in comp.ports.items():
                ref = (comp_name, port_name)
                if ref in free:
                    fixed = {q.name: 0.0 for q in port.domain.across}
                    fixed.update(dict(port.defaults))
                    ports[port_name] = PortSymbols(comp_name, port_name, {}, self.records, fixed)
                    continue
                symbols = dict(across[node_of[ref].index])
                if port.domain.through is not None:
                    q = port.domain.through
                    sym = ca.SX.sym(f"{comp_name}.{port_name}.{q.name}")
                    through[ref] = sym
                    symbols[q.name] = sym
                    self.nominal[sym.name()] = q.nominal
                    self.hints[sym.name()] = f"{q.description} at {comp_name}.{port_name}"
                ports[port_name] = PortSymbols(comp_name, port_name, symbols, self.records)
            states = {}
            for key, decl in comp.states.items():
                start = decl.start if not isinstance(decl.start, str) else parameters[decl.start]
                states[key] = self.state(f"{comp_name}.{key}", ca.SX(start), decl.nominal)
            variables = {}
            for key, decl in comp.variables.items():
                sym = ca.SX.sym(f"{comp_name}.{key}")
                variables[key] = sym
                self.nominal[sym.name()] = decl.nominal
                self.z_start[sym.name()] = ca.SX(decl.start)
                self.outputs.append((sym.name(), sym, decl.unit))
            s = ComponentSymbols(comp, parameters=parameters, ports=ports, states=states,
                                 variables=variables, time=self.t, fluid=fluid,
                                 records=self.records)
            comp.equations(s)
            for sym, start, nominal, unit in self.records.new_states:
                self._adopt_state(sym, start, nominal)
                self.outputs.append((sym.name(), sym, unit))
            for sym, nominal, unit, start in self.records.new_variables:
                self.nominal[sym.name()] = nominal
                self.z_start[sym.name()] = start
                self.outputs.append((sym.name(), sym, unit))
            self.records.new_states.clear()
            self.records.new_variables.clear()
            for key in states:
                if f"{comp_name}.{key}" not in self.records.derivatives:
                    raise CircuitError(f"component '{comp_name}' never sets the derivative of "
                                       f"its state '{key}'")
            for key, sym in states.items():
                decl = comp.states[key]
                self.outputs.append((sym.name(), sym, decl.unit))

        self._node_equations(nodes, across, through)
        if self.records.conflicts:
            raise StructureError("the circuit is over-determined: "
                                 + "; ".join(self.records.conflicts))
        return self._assemble(nodes, across)

    def _node_equations(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
                        through: dict[tuple[str, str], ca.SX]) -> None:
        storages: dict[int, list[Storage]] = {}
        node_of = {r: n for n in nodes for r in n.ports}
        for st in self.records.storages:
            storages.setdefault(node_of[(st.component, st.port)].index, []).append(st)
        for node in nodes:
            own = storages.get(node.index, [])
            stored = {(st.component, st.port) for st in own}
            flows = [through[r] for r in node.ports if r in through and r not in stored]
            sym = across[node.index]
            if own and node.domain is HYDRAULIC:
                self._fluid_volume(node, own, sym["p"], flows)
            elif own and node.domain is MECHANICAL:
                self._inertia(node, own, sym, flows)
            elif own:
                raise CircuitError(f"storage on a {node.domain.name} node is not supported")
            elif node.domain.through is not None:
                self._balance(node, flows)

    def _set_across(self, node: Node, sym: ca.SX, what: str) -> None:
        key = sym.name()
        if key in self.records.definitions:
            setter = self.records.definitions[key].origin.rsplit(".", 2)[0]
            raise StructureError(
                f"node {node.describe()} holds {what} and its {key.rsplit('.', 1)[1]} is also set "
                f"by {setter}: the state would be fixed twice (higher index); put a restriction "
                f"(orifice, leak, spring) between them")

    def _fluid_volume(self, node: Node, own: list[Storage], p: ca.SX, flows: list[ca.SX]) -> None:
        """Mass storage of the node: dM/dt = sum of inflows, M = rho(p) * (sum of volumes)."""
        names = ", ".join(st.component for st in own)
        self._set_across(node, p, f"fluid volume ({names})")
        fluid = self.circuit.fluid
        p0s = [st.amounts["p0"] for st in own if st.amounts.get("p0") is not None]
        if not p0s:
            raise CircuitError(f"node {node.describe()}: the fluid volume of {names} needs a "
                               "chamber that sets the initial pressure p0")
        volume = sum((st.amounts["volume"] for st in own), ca.SX(0))
        m0 = sum((fluid.rho_storage(st.amounts.get("p0") if st.amounts.get("p0") is not None else p0s[0])
                  * st.amounts["volume"] for st in own), ca.SX(0))
        m0 = ca.substitute(m0, p, p0s[0])  # volumes that breathe with pressure start at p0
        self.storage.append(len(self.states))
        mass = self.state(f"node[{node.name}].m", m0, 0.0)
        drawn = sum((st.amounts.get("mdot", 0) for st in own), ca.SX(0))
        self.records.derivatives[mass.name()] = Definition(
            mass, -sum(flows, ca.SX(0)) - drawn, f"mass balance of node {node.describe()}")
        self.outputs.append((mass.name(), mass, "kg"))  # the node's fluid mass, for balances
        p_explicit = fluid.p_from_rho(mass / volume)
        if p_explicit is not None:
            self.records.define(p, p_explicit, f"fluid volume ({names})")
        else:
            # written as a pressure, E ln(rho_M / rho(p)) ~ p(M) - p, so dg/dp ~ -1
            residual = fluid.storage_residual(mass, volume, p)
            self.records.residuals.append((residual, f"fluid volume of node {node.describe()}"))
            self.z_start[p.name()] = ca.SX(p0s[0])

    def _inertia(self, node: Node, own: list[Storage], sym: dict[str, ca.SX],
                 flows: list[ca.SX]) -> None:
        """Newton's law of the node: dx/dt = v, (sum of masses) dv/dt = sum of forces."""
        names = ", ".join(st.component for st in own)
        self._set_across(node, sym["x"], f"mass ({names})")
        self._set_across(node, sym["v"], f"mass ({names})")
        mass = sum((st.amounts["mass"] for st in own), ca.SX(0))
        force = sum((st.amounts.get("force", 0) for st in own), ca.SX(0)) - sum(flows, ca.SX(0))
        first = own[0].amounts
        x, v = sym["x"], sym["v"]  # the node's own position and velocity become its states
        self.mechanical.append((len(self.states), len(self.states) + 1))
        self._adopt_state(x, ca.SX(first["x0"]), MECHANICAL.across[0].nominal)
        self._adopt_state(v, ca.SX(first["v0"]), MECHANICAL.across[1].nominal)
        self.records.derivatives[x.name()] = Definition(x, v, f"kinematics of {names}")
        self.records.derivatives[v.name()] = Definition(v, force / mass, f"Newton's law: {names}")

    def _balance(self, node: Node, flows: list[ca.SX]) -> None:
        """Kirchhoff sum; solved explicitly for the one through variable nobody defines."""
        undefined = [f for f in flows if f.name() not in self.records.definitions]
        total = sum(flows, ca.SX(0))
        if len(undefined) == 1:
            self.records.define(undefined[0], undefined[0] - total,
                                f"balance of node {node.describe()}")
        else:
            self.records.residuals.append((total, f"balance of node {node.describe()}"))

    def _assemble(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]]) -> Model:
        rec = self.records
        resolved, looped = _resolve_definitions(rec.definitions)
        residuals = [(e, o) for e, o in rec.residuals]
        residuals += [(d.symbol - d.expr, d.origin) for d in looped]
        defined_syms = [rec.definitions[k].symbol for k in resolved]
        defined_vals = [resolved[k] for k in resolved]

        def sub(exprs: list[ca.SX]) -> list[ca.SX]:
            return ca.substitute(exprs, defined_syms, defined_vals) if exprs else []

        missing = [s.name() for s in self.states if s.name() not in rec.derivatives]
        if missing:
            raise CircuitError(f"no derivative given for the state{'s' if len(missing) > 1 else ''} "
                               f"{', '.join(missing)}")
        ders = [rec.derivatives[s.name()] for s in self.states]
        ode = sub([d.expr for d in ders])
        alg = sub([e for e, _ in residuals])
        y_exprs = sub([e for _, e, _ in self.outputs])
        state_names = {s.name() for s in self.states}
        param_names = {s.name() for s in self.params}
        known = state_names | param_names | {self.t.name()}
        unknowns: dict[str, ca.SX] = {}
        for expr in [*ode, *alg, *y_exprs]:
            for s in ca.symvar(expr):
                if s.name() not in known:
                    unknowns.setdefault(s.name(), s)
        z_list = list(unknowns.values())
        check_index_one(alg, [o for _, o in residuals], z_list, self.hints)

        x = _vec(self.states)
        p = _vec(self.params)
        starts = [self.state_start[s.name()] for s in self.states]
        # initial values of storage may depend on other states (a piston's swept volume)
        start_of_x = ca.substitute(_vec(sub(starts)), self.t, ca.SX(0))
        x0 = start_of_x
        for _ in range(3):
            x0 = ca.substitute(x0, x, x0)
        guesses = self._guesses(nodes, across, z_list, x, x0, resolved)
        x_nominal = np.array([self.state_nominal[s.name()] for s in self.states])
        z_nominal = np.array([self.nominal.get(s.name(), 1.0) for s in z_list])
        return Model(
            name=self.circuit.name, t=self.t, x=x, z=_vec(z_list), p=p,
            ode=_vec(ode), alg=_vec(alg), y=_vec(y_exprs),
            x_names=[s.name() for s in self.states], z_names=list(unknowns),
            p_names=[s.name() for s in self.params], y_names=[n for n, _, _ in self.outputs],
            y_units=[u for _, _, u in self.outputs], x0=x0, z_guess=guesses,
            x_nominal=x_nominal, z_nominal=z_nominal, p_default=np.array(self.p_default),
            breakpoints=_vec(rec.breakpoints), settings=dict(self.circuit.settings),
            nodes=nodes, start_of_x=start_of_x, mechanical=self.mechanical,
            storage=self.storage)

    def _guesses(self, nodes: list[Node], across: dict[int, dict[str, ca.SX]],
                 z_list: list[ca.SX], x: ca.SX, x0: ca.SX, resolved: dict[str, ca.SX]) -> ca.SX:
        """Starting guesses for the algebraic unknowns, for the consistent-initialisation solve.

        A node pressure without a guess of its own takes the mean of its hydraulic neighbours'
        (nodes joined to it through one component), so a chain of orifices starts in between.
        """
        guess: dict[str, ca.SX] = dict(self.z_start)
        hyd = [n for n in nodes if n.domain is HYDRAULIC]
        p_name = {n.index: across[n.index]["p"].name() for n in hyd}
        known = [k for k in p_name.values() if k in resolved and k not in guess]
        if known:  # pressures set by sources or storage: their values at t = 0
            at_start = ca.substitute([resolved[k] for k in known], [x, self.t], [x0, ca.SX(0)])
            guess.update(zip(known, at_start))
        neighbours: dict[int, set[int]] = {n.index: set() for n in hyd}
        by_component: dict[str, list[int]] = {}
        for n in hyd:
            for comp, _ in n.ports:
                by_component.setdefault(comp, []).append(n.index)
        for members in by_component.values():
            for i in members:
                neighbours[i].update(j for j in members if j != i)
        for _ in range(len(hyd)):
            missing = [i for i in neighbours if p_name[i] not in guess]
            if not missing:
                break
            for i in missing:
                known = [guess[p_name[j]] for j in neighbours[i] if p_name[j] in guess]
                if known:
                    guess[p_name[i]] = sum(known, ca.SX(0)) / len(known)
        out = [guess.get(z.name(), ca.SX(1e5 if z.name() in p_name.values() else 0.0))
               for z in z_list]
        if not out:
            return ca.SX(0, 1)
        # guesses may refer to other unknowns or states: resolve them to parameters only
        z = ca.vertcat(*z_list)
        vec = ca.substitute(ca.vertcat(*out), x, x0)
        for _ in range(3):
            vec = ca.substitute(vec, z, vec)
        return ca.substitute(vec, z, ca.DM.zeros(z.shape))


def compile_circuit(circuit: Circuit) -> Model:
    """Compile ``circuit`` into a flat index-1 DAE (raises CircuitError / StructureError)."""
    return _Builder(circuit).build()
