"""Linear analysis at an operating point: state-space model, modes, frequency response.

At an operating point (x*, z*, t*) of the DAE dx/dt = f(t, x, z, p), 0 = g(t, x, z, p),
y = h(t, x, z, p), CasADi's exact Jacobians give, with the algebraic variables eliminated (the
DAE is index 1, so g_z is invertible):

    A = f_x - f_z g_z^-1 g_x     B = f_u - f_z g_z^-1 g_u
    C = h_x - h_z g_z^-1 g_x     D = h_u - h_z g_z^-1 g_u

for small deviations dx/dt = A x + B u, y = C x + D u. Inputs u are late-bound parameters (a
source's pressure, a spring's preload) treated as signals; outputs are result columns.

The operating point is the solver's own: the static start (``simulation: initialize:
static``, every mass at rest in equilibrium under the loads at t = 0; inputs at t = 0) or the
state of a run at time T (inputs at T), both from the public simulate API; the algebraic
variables are then solved at that state by Newton's method on g. An operating point that is not
an equilibrium (a leak still filling a volume) is linearised all the same; ``rate`` says how far
from rest it is.

Modes are the eigenvalues of A, as natural frequencies f = |lambda| / 2 pi and damping ratios
zeta = -Re(lambda) / |lambda| (1 for a real decay, < 0 when unstable), each with the states that
take part: the participation factors |w_ik v_ik| / sum_i |w_ik v_ik| of the right (v) and left
(w) eigenvectors (Perez-Arriaga, Verghese & Schweppe 1982). They do not depend on the units of
the states (a pressure in Pa or MPa, a lift in m or um give the same numbers), which a plain
eigenvector does; they sum to 1 over the states of a mode, a pipe's cells counted together as
the pipe. A node's state is named by the chamber or mass on it. States that nothing depends on
(the counters of mass passed, ``z.m``) give eigenvalues 0 that are no modes: they are listed
apart and left out of the modes.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from ..compiler.model import Model
from ..core.circuit import Circuit
from ..core.errors import CircuitError, SolverError, suggest
from ..core.units import to_si
from ..io.yaml_loader import load_circuit
from ..solver.compiled import CompiledCircuit
from ..solver.config import RunConfig, or_environment
from ..solver.scaled import variable_scales

#: a run this short from the static start leaves the state where it started (to ~1e-9 of a
#: time constant of the fastest injector parts); its first output is the start itself
_START_RUN = 1e-9
_NEWTON_STEPS = 30


@dataclass(frozen=True)
class Mode:
    """One eigenvalue of A (one of a complex pair): natural frequency, damping, participation."""

    eigenvalue: complex
    #: states by participation factor, largest first (the share of each in the mode)
    participation: tuple[tuple[str, float], ...]

    @property
    def frequency(self) -> float:
        """Natural (undamped) frequency |lambda| / 2 pi [Hz]."""
        return abs(self.eigenvalue) / (2 * math.pi)

    @property
    def damping(self) -> float:
        """Damping ratio -Re(lambda) / |lambda| (1: a real decay; < 0: unstable)."""
        size = abs(self.eigenvalue)
        return -self.eigenvalue.real / size if size > 0 else 0.0

    @property
    def oscillatory(self) -> bool:
        return self.eigenvalue.imag != 0

    def states(self, count: int = 3) -> str:
        """The ``count`` states taking part most, as "needle.x 0.48, needle.v 0.48, cv.m 0.02"."""
        return ", ".join(f"{name} {share:.2f}" for name, share in self.participation[:count])


@dataclass
class LinearModel:
    """dx/dt = A x + B u, y = C x + D u about an operating point, with names and modes."""

    name: str
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    states: list[str]  # the model's state names (nodes as "node[first port].m")
    inputs: list[str]  # parameter keys
    outputs: list[str]  # result columns
    input_units: list[str]
    output_units: list[str]
    labels: dict[str, str]  # state -> readable name (a node by the chamber or mass on it)
    time: float  # of the operating point
    point: str  # how it was found: "static start" or "run to t = ..."
    x: np.ndarray  # the operating point's states
    rate: np.ndarray  # dx/dt there (0 at an equilibrium)
    modes: list[Mode]
    integrators: list[str]  # states nothing depends on (eigenvalue 0, not a mode)
    scale: np.ndarray  # of each state, for well-conditioned solves (nominal or |x|)

    def frequency_response(self, frequencies: Sequence[float] | np.ndarray) -> np.ndarray:
        """G(i 2 pi f) = C (i 2 pi f - A)^-1 B + D: complex, shape (outputs, inputs, len(f));
        infinite on an eigenvalue. The integrators (which feed nothing back) are solved apart,
        x_i = (A_i x + B_i u) / (i 2 pi f), so they do not make the response at 0 Hz infinite
        unless an output reads them."""
        f = np.asarray(frequencies, dtype=float)
        s = self.scale
        a = self.A * s[None, :] / s[:, None]  # the same system in x / scale
        b, c = self.B / s[:, None], self.C * s[None, :]
        counters = [self.states.index(n) for n in self.integrators]
        rest = [i for i in range(len(s)) if i not in set(counters)]
        a_r, b_r, c_r = a[np.ix_(rest, rest)], b[rest], c[:, rest]
        read = [i for i in counters if np.any(c[:, i] != 0)]
        out = np.empty((len(self.outputs), len(self.inputs), len(f)), dtype=complex)
        reading = np.any(c[:, read] != 0, axis=1)  # outputs that read an integrator
        for k, fk in enumerate(f):
            jw = 2j * np.pi * fk
            try:
                x = np.linalg.solve(jw * np.eye(len(rest)) - a_r, b_r.astype(complex))
            except np.linalg.LinAlgError:  # on an eigenvalue
                out[:, :, k] = np.inf
                continue
            g = c_r @ x + self.D
            if fk == 0:
                g[reading] = np.inf
            else:
                for i in read:
                    g = g + np.outer(c[:, i], a[i, rest] @ x + b[i]) / jw
            out[:, :, k] = g
        return out

    def default_frequencies(self, points: int = 400) -> np.ndarray:
        """Log-spaced frequencies from a decade below the lowest mode to a decade above the
        highest oscillatory one (1 Hz .. 100 kHz without modes)."""
        found = [m.frequency for m in self.modes if m.frequency > 0]
        ringing = [m.frequency for m in self.modes if m.oscillatory] or found
        low = 10 ** math.floor(math.log10(min(found) / 3)) if found else 1.0
        high = 10 ** math.ceil(math.log10(max(ringing) * 3)) if ringing else 1e5
        return np.logspace(math.log10(low), math.log10(max(high, 10 * low)), points)

    def modes_text(self, count: int | None = None) -> str:
        """The modes as a table, lowest natural frequency first."""
        shown = self.modes if not count else self.modes[:count]
        ringing = sum(m.oscillatory for m in self.modes)
        lines = [f"{self.name}: linearised at the {self.point}; {len(self.states)} states, "
                 f"{len(self.modes)} modes"
                 + (f" ({ringing} ringing, a complex pair counted once)" if ringing else "")]
        if self.integrators:
            names = [self.labels[n] for n in self.integrators]
            listed = ", ".join(names[:8]) + (", ..." if len(names) > 8 else "")
            lines.append(f"  {len(names)} integrators left out (nothing depends on them, "
                         f"eigenvalue 0): {listed}")
        moving = [i for i, n in enumerate(self.states) if n not in self.integrators]
        relative = np.abs(self.rate[moving]) / self.scale[moving]
        worst = moving[int(np.argmax(relative))] if moving else None
        if worst is not None:
            lines.append(f"  rate at the operating point: largest |dx/dt| / scale = "
                         f"{abs(self.rate[worst]) / self.scale[worst]:.3g} 1/s "
                         f"({self.labels[self.states[worst]]}; 0 at an equilibrium)")
        lines.append(f"  {'f [Hz]':>11s} {'zeta':>8s} {'eigenvalue [1/s]':>24s}  states taking "
                     "part (participation)")
        for mode in shown:
            lam = mode.eigenvalue
            value = f"{lam.real:.4g} ± {lam.imag:.4g}i" if mode.oscillatory else f"{lam.real:.4g}"
            lines.append(f"  {mode.frequency:11.5g} {mode.damping + 0.0:8.4f} {value:>24s}  "
                         f"{mode.states()}")
        if count and len(self.modes) > count:
            lines.append(f"  ... {len(self.modes) - count} more (--modes 0 lists them all)")
        return "\n".join(lines)

    def write_modes_csv(self, path: str | Path) -> None:
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["frequency [Hz]", "damping", "real [1/s]", "imag [1/s]", "states"])
            for m in self.modes:
                writer.writerow([f"{m.frequency:.10g}", f"{m.damping:.10g}",
                                 f"{m.eigenvalue.real:.10g}", f"{m.eigenvalue.imag:.10g}",
                                 "; ".join(f"{n} {s:.4f}" for n, s in m.participation[:6])])

    def _pairs(self) -> list[tuple[int, int, str, str]]:
        return [(o, i, f"{out}/{inp}", _ratio_unit(self.output_units[o], self.input_units[i]))
                for o, out in enumerate(self.outputs) for i, inp in enumerate(self.inputs)]

    def write_response_csv(self, path: str | Path, frequencies: np.ndarray) -> None:
        """Magnitude (SI units of output per input) and phase [deg] of every input-output pair."""
        g = self.frequency_response(frequencies)
        pairs = self._pairs()
        with open(path, "w", newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["frequency [Hz]", *(h for _, _, name, unit in pairs
                                               for h in (f"|{name}| [{unit}]",
                                                         f"phase {name} [deg]"))])
            phase = np.degrees(np.unwrap(np.angle(g), axis=-1))
            for k, f in enumerate(frequencies):
                writer.writerow([f"{f:.10g}", *(f"{v:.10g}" for o, i, _, _ in pairs
                                                for v in (abs(g[o, i, k]), phase[o, i, k]))])

    def bode(self, path: str | Path, frequencies: np.ndarray | None = None) -> None:
        """Bode plot of every input-output pair, with the lightly damped modes marked."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        if not self.inputs or not self.outputs:
            raise CircuitError("a Bode plot needs an input and an output (--input comp.param "
                               "--output column)")
        f = self.default_frequencies() if frequencies is None else frequencies
        g = self.frequency_response(f)
        fig = Figure(figsize=(8, 6))
        FigureCanvasAgg(fig)
        mag, pha = fig.subplots(2, 1, sharex=True)
        for o, i, name, unit in self._pairs():
            mag.loglog(f, np.abs(g[o, i]), label=f"{name} [{unit}]")
            pha.semilogx(f, np.degrees(np.unwrap(np.angle(g[o, i]))), label=name)
        for m in self.modes:
            if m.oscillatory and m.damping < 0.3 and f[0] <= m.frequency <= f[-1]:
                for ax in (mag, pha):
                    ax.axvline(m.frequency, color="#d98880", lw=0.7, ls="--", zorder=0)
        mag.set_ylabel("magnitude")
        mag.legend(fontsize=8, loc="best")
        pha.set_ylabel("phase [deg]")
        pha.set_xlabel("frequency [Hz]   (dashed: modes with damping < 0.3)")
        for ax in (mag, pha):
            ax.grid(True, which="both", alpha=0.3)
        mag.set_title(f"{self.name}: frequency response at the {self.point}", fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=110)


def _ratio_unit(out: str, inp: str) -> str:
    out, inp = out or "1", inp or "1"
    if inp == "1":
        return out
    return f"{out}/({inp})" if any(c in inp for c in "*/^") else f"{out}/{inp}"


class Linearizer:
    """The Jacobians of one compiled circuit, built once, evaluated at any operating point."""

    def __init__(self, compiled: CompiledCircuit, inputs: Sequence[str] = (),
                 outputs: Sequence[str] = ()) -> None:
        self.compiled = compiled
        m: Model = compiled.model
        self.model = m
        self.inputs = [self._input(key) for key in inputs]
        self.outputs = [self._output(name) for name in outputs]
        p_index = {n: i for i, n in enumerate(m.p_names)}
        y_index = {n: i for i, n in enumerate(m.y_names)}
        u = ca.vertcat(*[m.p[p_index[k]] for k in self.inputs]) if self.inputs else ca.SX(0, 1)
        y = ca.vertcat(*[m.y[y_index[k]] for k in self.outputs]) if self.outputs else ca.SX(0, 1)
        w = ca.vertcat(m.x, m.z)
        rhs = ca.vertcat(m.ode, m.alg)
        args = [m.x, m.z, m.p, m.t, m.t_seg]
        self._jacobians = ca.Function("linear", args, [
            ca.densify(ca.jacobian(rhs, w)), ca.densify(ca.jacobian(rhs, u)),
            ca.densify(ca.jacobian(y, w)), ca.densify(ca.jacobian(y, u)), m.ode])
        self._newton = ca.Function("newton", args, [m.alg, ca.densify(ca.jacobian(m.alg, m.z))])
        self._labels = _labels(m, compiled.circuit)

    def _input(self, key: str) -> str:
        m, circuit = self.model, self.compiled.circuit
        if key in m.p_names:
            return key
        circuit.declaration(key, "--input")  # an unknown key: a clear error naming the nearest
        root = circuit.root(key)
        if root != key and root in m.p_names:
            raise CircuitError(f"--input {key}: it follows {root}; give --input {root} (one "
                               "symbol moves both)")
        raise CircuitError(f"--input {key}: not a late-bound number of this circuit (a time "
                           "table, a curve or a structural parameter cannot be an input)")

    def _output(self, name: str) -> str:
        if name not in self.model.y_names:
            raise CircuitError(f"--output {name}: no result column '{name}'"
                               f"{suggest(name, self.model.y_names)}")
        return name

    def at(self, time: float | None = None, overrides: Mapping[str, object] | None = None
           ) -> LinearModel:
        """Linearise at the static start (``time`` None) or at the state of a run to ``time``;
        ``overrides`` {"comp.param": value} for late-bound parameters."""
        m = self.model
        circuit = self.compiled.bind(overrides)
        p = m.parameter_values(circuit.late_bound_values())
        if time is None:
            try:
                results = self.compiled.run(circuit, t_end=_START_RUN, dt=_START_RUN,
                                            initialize="static")
            except SolverError as err:
                raise SolverError(f"{err.message}; or linearise at the state of a run at a "
                                  "time T instead (--at T)") from None
            t, point = 0.0, "static start (t = 0)"
            x = np.array([results.columns[n][0] for n in m.x_names])
        else:
            if not time > 0:
                raise CircuitError(f"--at {time:g} s: the time of the operating point must be "
                                   "> 0 (or use --static)")
            results = self.compiled.run(circuit, t_end=time, dt=time)
            t, point = float(time), f"state of a run at t = {time:.6g} s"
            x = np.array([results.final[n] for n in m.x_names])
        z = self._consistent(x, np.array([results.final[n] for n in m.z_names]), p, t)
        jw, ju, hw, hu, rate = (np.array(v) for v in self._jacobians(x, z, p, t, t))
        nx = len(x)
        fx, fz, gx, gz = jw[:nx, :nx], jw[:nx, nx:], jw[nx:, :nx], jw[nx:, nx:]
        fu, gu = ju[:nx], ju[nx:]
        hx, hz = hw[:, :nx], hw[:, nx:]
        # eliminate z: solve g_z [Zx Zu] = [g_x g_u] on equilibrated rows and scaled columns
        z_scale = variable_scales(m.z_nominal, z)
        zx, zu = _eliminate(gz, z_scale, gx, gu)
        A, B = fx - fz @ zx, fu - fz @ zu
        C, D = hx - hz @ zx, hu - hz @ zu
        x_scale = variable_scales(m.x_nominal, x)
        units = dict(zip(m.y_names, m.y_units))
        integrators = _integrators(fx, gx)
        model = LinearModel(
            m.name, A, B, C, D, list(m.x_names), list(self.inputs), list(self.outputs),
            [self.compiled.circuit.declaration(k).unit for k in self.inputs],
            [units[k] for k in self.outputs], self._labels, t, point, x, rate.ravel(), [],
            [m.x_names[i] for i in integrators], x_scale)
        model.modes = _modes(A, x_scale, [self._labels[n] for n in m.x_names], integrators)
        return model

    def _consistent(self, x: np.ndarray, z: np.ndarray, p: np.ndarray, t: float) -> np.ndarray:
        """z with g(x, z) = 0 at the operating point (Newton from the run's values)."""
        if not len(z):
            return z
        scale = variable_scales(self.model.z_nominal, z)
        for _ in range(_NEWTON_STEPS):
            g, gz = (np.array(v) for v in self._newton(x, z, p, t, t))
            step = np.linalg.lstsq(gz * scale[None, :], g.ravel(), rcond=None)[0] * scale
            z = z - step
            if np.all(np.abs(step) <= 1e-10 * np.maximum(np.abs(z), scale)):
                return z
        raise SolverError("the algebraic equations have no solution at the operating point "
                          "(Newton did not converge); try another time")


def _eliminate(gz: np.ndarray, z_scale: np.ndarray, *rhs: np.ndarray) -> list[np.ndarray]:
    """g_z^-1 r for each r, with g_z's rows equilibrated and its columns in z / z_scale."""
    if not gz.size:
        return [np.zeros((0, r.shape[1])) for r in rhs]
    from scipy.linalg import lu_factor, lu_solve

    scaled = gz * z_scale[None, :]
    rows = np.max(np.abs(scaled), axis=1)
    if np.any(rows == 0) or not np.all(np.isfinite(scaled)):
        raise SolverError("the algebraic equations are singular at the operating point: the "
                          "algebraic variables cannot be eliminated there")
    factors = lu_factor(scaled / rows[:, None], check_finite=False)
    if np.min(np.abs(np.diag(factors[0]))) < 1e-14:
        raise SolverError("the algebraic equations are singular at the operating point: the "
                          "algebraic variables cannot be eliminated there")
    return [z_scale[:, None] * lu_solve(factors, r / rows[:, None], check_finite=False)
            for r in rhs]


def _integrators(fx: np.ndarray, gx: np.ndarray) -> list[int]:
    """States that no derivative and no algebraic equation depends on (mass counters)."""
    used = np.any(fx != 0, axis=0) | (np.any(gx != 0, axis=0) if gx.size else False)
    return [i for i in range(fx.shape[1]) if not used[i]]


def _modes(A: np.ndarray, scale: np.ndarray, names: list[str], skip: list[int]) -> list[Mode]:
    """Eigenvalues of A without the integrators, one per complex pair, with participation
    factors; sorted by natural frequency."""
    from scipy.linalg import eig

    keep = [i for i in range(len(names)) if i not in set(skip)]
    if not keep:
        return []
    s = scale[keep]
    a = A[np.ix_(keep, keep)] * s[None, :] / s[:, None]  # similar to A: same modes, better posed
    values, left, right = eig(a, left=True, right=True)
    parts = [_part(names[i]) for i in keep]
    modes = []
    for k, lam in enumerate(values):
        if abs(lam.imag) <= 1e-9 * abs(lam):
            lam = complex(lam.real, 0.0)  # real (repeated roots of equal parts split by rounding)
        elif lam.imag < 0:
            continue  # the other of a pair
        share = np.abs(np.conj(left[:, k]) * right[:, k])
        total: dict[str, float] = {}
        for part, value in zip(parts, share / max(share.sum(), 1e-300)):
            total[part] = total.get(part, 0.0) + float(value)
        ranked = sorted(total.items(), key=lambda kv: -kv[1])
        modes.append(Mode(complex(lam), tuple((n, v) for n, v in ranked if v >= 0.005)))
    return sorted(modes, key=lambda m: (m.frequency, m.damping))


def _labels(m: Model, circuit: Circuit) -> dict[str, str]:
    """Readable state names: a node's state by the parts that store on it (``stores``: its
    chambers or masses, "inj.cv_z.m", "inj.piston.needle.x"), else as a part on it names it
    (``node_label``: a pipe end, "line.m[15]"); every other state as it is."""
    by_name = {node.name: node for node in m.nodes}
    out = {}
    for name in m.x_names:
        label = name
        node_name, _, quantity = name[5:].rpartition("].")
        node = by_name.get(node_name) if name.startswith("node[") else None
        if node is not None:
            parts = [comp for comp, _ in node.ports if circuit.components[comp].stores]
            named = [circuit.components[comp].node_label(port, quantity)
                     for comp, port in node.ports]
            if parts:
                label = f"{'+'.join(parts)}.{quantity}"
            else:
                label = next((text for text in named if text), label)
        out[name] = label
    return out


def _part(label: str) -> str:
    """What a state's participation counts for: a pipe's cells (indexed states) for the pipe
    as a whole ("line.m[3]" -> "line"), every other state for itself."""
    head, _, last = label.rpartition(".")
    return head if "[" in last and head else label


def linearize(circuit: Circuit | CompiledCircuit | str | Path, at: float | str | None = None,
              inputs: Sequence[str] = (), outputs: Sequence[str] = (),
              overrides: Mapping[str, object] | None = None, config: RunConfig | None = None
              ) -> LinearModel:
    """The linear model of ``circuit`` at the static start (``at`` None) or at the state of a
    run to time ``at`` (SI or a unit string, "1.2 ms"): A, B, C, D with the names of states,
    inputs (late-bound parameter keys, e.g. "rail.p") and outputs (result columns), and the
    modes. ``overrides`` {"comp.param": value} change values without a new compile; ``config``
    how a circuit not compiled yet is (``RunConfig``; by default the environment's)."""
    if isinstance(circuit, (str, Path)):
        circuit = load_circuit(circuit)
    compiled = circuit if isinstance(circuit, CompiledCircuit) else \
        CompiledCircuit(circuit, or_environment(config))
    time = None if at is None else to_si(at, "s")
    return Linearizer(compiled, inputs, outputs).at(time, overrides)
