"""Where a run starts: the start modes (``simulation: initialize:``).

A mode takes the states' start values and the guesses of the algebraic unknowns (scaled, the
model's x0 and z_guess at the run's parameter values) with ``q``, the scaled DAE's parameters
at t = 0 (``ScaledDae.pack``), and returns the states and guesses the integration starts from;
IDAS then makes the algebraic unknowns consistent with the states (its initial-condition
solve). A run with sensitivities also asks the mode how that start moves with the parameters
(``Start.sensitivities``).

- ``given``: the start values as the circuit gives them.
- ``static``: every mass at rest in static equilibrium under the loads at t = 0, found by
  dynamic relaxation, and the electric and magnetic states at rest (the currents of a DC
  drive, the charge of a capacitor on a DC source) with the inputs at t = 0 (``StaticStart``).
- ``steady``: the operating point, every state's derivative zero (pressures, pipe flows,
  masses at rest, electric states at DC, a controller's integrator where it holds its
  setpoint) with the inputs at t = 0, by Newton's method and pseudo-transient continuation
  (``SteadyStart``, ``steady``).

A new mode is a subclass of ``Start`` with its ``name`` (and its ``sensitivities``, or none:
a run with sensitivities from it is then refused by name), listed in ``START_MODES``.
"""

from __future__ import annotations

import functools
import re
from typing import ClassVar

import casadi as ca
import numpy as np

from ..core.errors import NotSupported, SolverError
from . import idas
from .evaluate import evaluate
from .kept_starts import KeptStarts
from .scaled import ScaledDae
from .steady import OperatingPoint, Point

STARTS_KEPT = 64  # starts kept per model and mode, by the numbers they take (_FrozenInputs)


class Start:
    """A start mode for one scaled DAE; made once per simulator and mode, reused by its runs.
    The modes that solve keep their starts in ``kept`` (by default in memory only)."""

    name: ClassVar[str] = ""

    def __init__(self, dae: ScaledDae, kept: KeptStarts | None = None) -> None:
        self.dae = dae
        self._known = kept if kept is not None else KeptStarts(STARTS_KEPT)

    def states(self, x: np.ndarray, z: np.ndarray, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        """The scaled states and algebraic guesses the run starts from."""
        raise NotImplementedError

    def sensitivities(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, sx: np.ndarray,
                      sq: np.ndarray) -> np.ndarray:
        """The sensitivities of the start states (one column per direction), from those of the
        start values ``sx`` and of the parameters ``sq`` (of ``q``), at the start values
        ``x``, ``z`` (as ``states`` takes them)."""
        raise NotSupported(f"sensitivities of a run that starts '{self.name}'")


class GivenStart(Start):
    """The start values as the circuit gives them."""

    name = "given"

    def states(self, x: np.ndarray, z: np.ndarray, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        return x, z

    def sensitivities(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, sx: np.ndarray,
                      sq: np.ndarray) -> np.ndarray:
        return sx


class _FrozenInputs:
    """The numbers a start's solve at t = 0 takes from ``q``, and its key for them.

    A start mode freezes the inputs at t = 0, so a parameter can be part of ``q`` without
    changing the numbers its solve works with: an energising time that begins after t = 0
    enters only through a switch that is off then (0 > t_start). The solve's equations
    (``expressions``, of the scaled states, t and q) are split into the parameter-only parts
    they take (CasADi's ``extract_parametric``) and the entries of q they read directly;
    with the same values of both at t = 0, and the same start values, the solve does the same
    operations on the same numbers, so it finds the same start, bit for bit (its Jacobians
    are made of the same parts). The rail pressure changes the forces at t = 0: a new key.
    """

    def __init__(self, dae: ScaledDae, expressions: list[ca.SX]) -> None:
        rest, _, parts = ca.extract_parametric(ca.vertcat(*expressions),
                                               ca.vertcat(dae.t, dae.p))
        read = [i for i, used in enumerate(ca.which_depends(rest, dae.p, 1, False)) if used]
        self._numbers = ca.Function("frozen_inputs", [dae.t, dae.p],
                                    [ca.vertcat(dae.p[read], *parts)])

    def key(self, x: np.ndarray, z: np.ndarray, *qs: np.ndarray) -> bytes:
        """The key of a solve from ``x``, ``z`` (scaled) with the parameters ``qs`` at t = 0
        (each ``q`` the solve evaluates its equations with)."""
        numbers = [evaluate(self._numbers, [0.0, q], [0])[0][0] for q in qs]
        return b"".join(a.tobytes() for a in (x, z, *numbers))


class StaticStart(Start):
    """Positions of static equilibrium at t = 0, by dynamic relaxation; electric and magnetic
    states at rest.

    The masses move under the forces at t = 0 with a strong artificial damping ``RATE`` while
    the electric and magnetic states (``Model.electric``: capacitor voltages, coil fluxes) follow
    their own equations and every other state keeps its start value for the current positions
    (a chamber keeps its initial pressure as a piston settles into it); the inputs are frozen at
    t = 0. The electric states are brought to rest before the relaxation (at the start
    positions) and after it (at the positions found), by the steady-point solver
    (``steady.OperatingPoint``, the other states held): a coil on a DC drive starts at its DC
    current. An electric state that cannot rest (a capacitor on a DC current source) is a
    SolverError naming it. The end state, with the velocities set to 0, is the start of the
    run; it is kept for the numbers it takes from the parameters (``_FrozenInputs``: a sweep of
    a drive time that begins after t = 0 relaxes once). Its sensitivities are those of the relaxation
    (its forward derivative), and of the electric rest by the implicit-function theorem.
    """

    name = "static"
    RATE = 2e4  # [1/s] artificial damping of the masses
    TIME = 0.03  # [s] of relaxation: many time constants 1 / RATE
    TOLERANCE = 1e-8
    STEPS = 20000
    SETTLED = 1e-6  # [m/s] the largest speed left at the end

    def __init__(self, dae: ScaledDae, kept: KeptStarts | None = None) -> None:
        super().__init__(dae, kept)
        m = dae.model
        self.relaxing = bool(m.mechanical) and dae.start_of_x is not None
        self.electric = np.array(m.electric, dtype=int) if m.x.numel() else np.zeros(0, int)
        self.active = self.relaxing or bool(len(self.electric))
        self._point = OperatingPoint(dae)
        self._velocities = [j for _, j in m.mechanical]
        self._integrators: dict[int, ca.Function] = {}

    @functools.cached_property
    def _inputs(self) -> _FrozenInputs:
        """What of q the relaxation and the electric rest take (the latter evaluates the
        rows of the steady search at t = 0)."""
        system = self._system
        rest = [self._point.equations[0]] if len(self.electric) else []
        return _FrozenInputs(self.dae, [system["ode"], system["alg"], *rest])

    @functools.cached_property
    def _system(self) -> dict[str, ca.SX]:
        """The relaxation as a DAE: the masses' positions move as the model says, their
        velocities are damped, the other states follow their start values for the current
        positions exactly."""
        m, dae = self.dae.model, self.dae
        xs, frozen = dae.x, ca.vertcat(m.t, m.t_seg)  # inputs frozen at t = 0
        start = ca.substitute(dae.start_of_x, frozen, ca.DM.zeros(2))
        ode = ca.substitute(dae.ode, frozen, ca.DM.zeros(2))
        positions = sorted(i for i, _ in m.mechanical)
        velocities = set(self._velocities)
        electric = set(self.electric.tolist())
        moving = ca.vertcat(*[xs[i] for i in positions])
        speeds = ca.vertcat(*[ode[i] for i in positions])
        follow = ca.mtimes(ca.jacobian(start, moving), speeds)
        rates = []
        for i in range(xs.numel()):
            if i in positions or i in electric:
                rates.append(ode[i])
            elif i in velocities:
                rates.append(ode[i] - self.RATE * xs[i])
            else:
                rates.append(follow[i])
        return {"x": xs, "z": dae.z, "p": dae.p, "ode": ca.vertcat(*rates),
                "alg": ca.substitute(dae.alg, frozen, ca.DM.zeros(2))}

    def _integrator(self, directions: int = 0) -> ca.Function:
        """The relaxation's integrator (outputs at 0, its consistent start, and at the end),
        or its forward derivative in ``directions``; each built once."""
        if directions not in self._integrators:
            self._integrators[directions] = idas.integrator(
                "relax", self._system, 0.0, [0.0, self.TIME], self.TOLERANCE,
                directions=directions, max_num_steps=self.STEPS)
        return self._integrators[directions]

    def states(self, x: np.ndarray, z: np.ndarray, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        if not self.active:
            return x, z
        x_eq, z_eq = self._settled(x, z, q)[:2]
        return x_eq.copy(), z_eq.copy()

    def _settled(self, x: np.ndarray, z: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, ...]:
        """(equilibrium states, its algebraic values, the consistent ones at the start, the
        states at electric rest before it), kept by the numbers the relaxation takes."""
        key = self._inputs.key(x, z, q)
        known = self._known.get(key)
        if known is None:
            known = self._settle(x, z, q)
            self._known.put(key, known)
        return known

    def _at_rest(self, x: np.ndarray, z: np.ndarray, q: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray]:
        """The electric states at rest with every other state held (``x``, ``z`` scaled)."""
        if not len(self.electric):
            return x, z
        point = self._point.solve(x, z, q, self.electric)
        if point.converged:
            return point.x, point.z
        if point.worst is not None and point.worst < self.dae.nx:
            raise SolverError("static initialisation: " + no_rest(self.dae, point, q))
        # the algebraic rows fail, not an electric state: the start is the relaxation's to
        # judge (it names the mass that cannot settle), with the electric states as given
        return x, z

    def _settle(self, x: np.ndarray, z: np.ndarray, q: np.ndarray) -> tuple[np.ndarray, ...]:
        m, dae = self.dae.model, self.dae
        x, z = self._at_rest(x, z, q)
        if not self.relaxing:
            return x, z, z.copy(), x
        x_scale = q[dae.np + 1:dae.np + 1 + dae.nx]
        try:
            with idas.quiet():
                (xf, zf), _ = evaluate(self._integrator(), [x, z, q], [0, 1])
        except RuntimeError as err:
            code = re.search(r"IDA_[A-Z_]+", str(err))
            raise SolverError("static initialisation failed: the masses found no equilibrium at "
                              f"t = 0 ({code.group(0) if code else 'IDAS failed'}; are the "
                              "loads on some mass unbalanced or beyond its stops?); "
                              f"{self._unbalanced(x, z, q, x_scale)}") from None
        x_eq, z_eq = xf[-1].copy(), zf[-1].copy()
        speeds = [abs(x_eq[j] * x_scale[j]) for j in self._velocities]
        if max(speeds) > self.SETTLED:
            worst = m.x_names[self._velocities[int(np.argmax(speeds))]]
            raise SolverError(f"static initialisation did not settle: {worst} still moves at "
                              f"{max(speeds):.3g} m/s (an unstable or unsupported mass?)")
        x_eq[self._velocities] = 0.0
        x_eq, z_eq = self._at_rest(x_eq, z_eq, q)
        return x_eq, z_eq, zf[0].copy(), x

    def _unbalanced(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, x_scale: np.ndarray
                    ) -> str:
        """The masses with the largest accelerations at the start (the loads the relaxation
        could not balance), non-finite ones first: what a static-start failure names."""
        names = self.dae.model.x_names
        rate = self.dae.rates(0.0, x, z, q) * x_scale
        order = sorted(self._velocities,
                       key=lambda j: (np.isfinite(rate[j]), -abs(np.nan_to_num(rate[j]))))
        return "largest accelerations at the start: " + ", ".join(
            f"d/dt {names[j]} = {rate[j]:.3g} m/s^2" for j in order[:3])

    def sensitivities(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, sx: np.ndarray,
                      sq: np.ndarray) -> np.ndarray:
        if not self.active or not sx.shape[1]:
            return sx
        x_eq, z_eq, z_start, x_rest = self._settled(x, z, q)  # z_start: consistent at t = 0
        if len(self.electric):
            sx = self._point.moved(x_rest, z_start, q, self.electric, sx, sq)
        if not self.relaxing:
            return sx
        sz = self.dae.consistent_sensitivities(0.0, x_rest, z_start, q, sx, sq)
        try:
            with idas.quiet():
                out = self._integrator(sx.shape[1])(x0=x_rest, z0=z_start, p=q, fwd_x0=sx,
                                                    fwd_z0=sz, fwd_p=sq)
        except RuntimeError as err:
            code = re.search(r"IDA_[A-Z_]+", str(err))
            raise SolverError("the sensitivities of the static initialisation failed "
                              f"({code.group(0) if code else 'IDAS failed'})") from None
        moved = np.array(out["fwd_xf"]).reshape(len(x), sx.shape[1], 2)[:, :, -1]
        moved[self._velocities] = 0.0
        if len(self.electric):
            moved = self._point.moved(x_eq, z_eq, q, self.electric, moved, sq)
        return moved


class SteadyStart(Start):
    """The operating point: every state's derivative zero with the inputs at t = 0.

    Found by Newton's method on [ode; alg] = 0 from the circuit's start values (its pressures,
    flows, positions and guesses), with pseudo-transient continuation where Newton alone does
    not converge (``steady.OperatingPoint``): pipe flows at the flow their ends pass, masses at
    rest where their forces balance, coils at their DC current, a PID's integrator at the value
    that holds its setpoint. States that count what passes (a tank's delivered mass) keep their
    start values. A circuit with no such point is a SolverError in one line naming the state
    that cannot settle: one whose rate nothing brings to zero (an unbalanced force on a mass, a
    DC current into a capacitor), or one that a clock-driven input still moves at t = 0 (a cam,
    a ramp). The point is kept for the numbers it takes from the parameters
    (``_FrozenInputs``); its sensitivities follow from the implicit-function theorem.
    """

    name = "steady"

    def __init__(self, dae: ScaledDae, kept: KeptStarts | None = None) -> None:
        super().__init__(dae, kept)
        self._point = OperatingPoint(dae)

    @functools.cached_property
    def _inputs(self) -> _FrozenInputs:
        return _FrozenInputs(self.dae, list(self._point.equations))

    def _solved(self, x: np.ndarray, z: np.ndarray, q: np.ndarray) -> Point:
        """The operating point, kept (its states and algebraic values) by the numbers the
        search takes."""
        key = self._inputs.key(x, z, q, *self._point.drift_inputs(q))
        known = self._known.get(key)
        if known is not None:
            return Point(*known, converged=True)
        point = self._point.solve(x, z, q)
        if not point.converged:
            raise SolverError("steady start: " + no_rest(self.dae, point, q))
        if point.moving:
            name = self.dae.model.x_names[point.moving[0]] if self.dae.model.x.numel() \
                else "the circuit"
            raise SolverError(f"steady start: no steady state: {name} cannot settle, an "
                              "input still moves it at t = 0 (a clock-driven source: a cam, "
                              "a ramp, a time table); start 'static' or 'given' instead")
        self._known.put(key, (point.x, point.z))
        return point

    def states(self, x: np.ndarray, z: np.ndarray, q: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        if not self.dae.model.x.numel():
            return x, z
        point = self._solved(x, z, q)
        return point.x.copy(), point.z.copy()

    def sensitivities(self, x: np.ndarray, z: np.ndarray, q: np.ndarray, sx: np.ndarray,
                      sq: np.ndarray) -> np.ndarray:
        if not self.dae.model.x.numel() or not sx.shape[1]:
            return sx
        point = self._solved(x, z, q)
        return self._point.moved(point.x, point.z, q, None, sx, sq)


def no_rest(dae: ScaledDae, point: Point, q: np.ndarray) -> str:
    """The line that says which state of a failed steady solve cannot come to rest."""
    m = dae.model
    k = point.worst if point.worst is not None else 0
    if k >= dae.nx:
        z_name = m.z_names[k - dae.nx] if m.z_names else "?"
        return ("no steady state: the algebraic equations cannot all be met at rest (the "
                f"residual nearest {z_name} stays at {point.residual:.3g})")
    velocities = {j for _, j in m.mechanical}
    k = dict(m.mechanical).get(k, k)  # a position that runs away: its body's unbalanced force
    name = m.x_names[k] if m.x.numel() else "the circuit"
    if k in velocities:
        speed = point.x[k] * q[dae.np + 1 + k]
        return (f"no steady state: {name} cannot settle, the body still moves at {speed:.3g} "
                "m/s where the search ends (an unbalanced force: nothing holds the mass)")
    rate = point.residual * q[dae.np + 1 + k]
    unit = dict(zip(m.y_names, m.y_units)).get(name, "")
    why = ("a DC current into a capacitor, a voltage across a coil with no resistance"
           if k in m.electric else "nothing in the circuit brings it to rest")
    return (f"no steady state: {name} cannot settle, d/dt {name} stays at {rate:.3g} "
            f"{unit + '/s' if unit else 'per s'} ({why})")


#: the start modes by the name ``simulation: initialize:`` gives
START_MODES: dict[str, type[Start]] = {mode.name: mode for mode in
                                       (GivenStart, StaticStart, SteadyStart)}
