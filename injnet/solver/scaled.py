"""The DAE as IDAS solves it: scaled variables and rows, as CasADi Functions.

An injector mixes pressures of 1e8 Pa, masses of 1e-10 kg and lifts of 1e-5 m, and unscaled
Newton matrices of such a system are too ill-conditioned to solve. IDAS therefore works on
x / x_scale and z / z_scale, with every algebraic residual divided by the largest entry of its
Jacobian row at the start; one rtol then serves every variable (absolute tolerance rtol in
scaled units). The scales are *inputs* of the Functions, computed from each run's own
parameter values (``scales``): a run's numbers never depend on which run came before it in
the process, or on the values the model was compiled with.

The Functions:

- ``residual_code`` ``dae(t, x, z, p, u) -> (ode, alg, quad, zero)``: what IDAS integrates,
  with ``p = [q; derived]``, ``q = [parameters; t_seg; x_scale; z_scale; row_scale]``
  (``pack``) and ``derived`` its parameter-only parts, worked out once per segment
  (``integrator_parameters``); marked differentiable in x and z only, so that its Jacobian
  holds exactly the blocks IDAS's Newton matrix needs (no sensitivities are computed);
  ``residual`` is the same algorithm for CasADi's VM;
- ``jacobian`` ``jac_dae``: that Jacobian;
- ``outputs`` ``y(t, x, z, parameters, t_seg)``: every result column, in unscaled variables
  (the parameters with their parameter-only parts, ``output_parameters``);
- ``machine_code()``: what ``codegen`` compiles, the residual and the Jacobian in the two forms
  IDAS calls (``daeF``, ``jacF``; an integrator built from a compiled library takes them from
  it under these names, so no interpreted glue runs between IDAS and the machine code) and the
  outputs;
- ``differentiable``: the same equations as expressions of (t, x, z, q), differentiable in q as
  well, for the forward sensitivities (``sensitivity``) and the static start (``start``).

``fixed(p)`` derives from this the scaled DAE with the scales of parameter values ``p``
substituted as numbers, for an FMU, whose equations cannot take the scales as inputs.

The residual and the outputs are built with common subexpressions merged (``cse``), which
changes no number.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..compiler.model import Model
from .evaluate import evaluate

RESIDUAL_IN = ["t", "x", "z", "p", "u"]


RESIDUAL_OUT = ["ode", "alg", "quad", "zero"]


def _vec(items: list[ca.SX]) -> ca.SX:
    return ca.vertcat(*items) if items else ca.SX(0, 1)


class ScaledDae:
    """The scaled DAE of a model and the Functions the integrators are built from; made once
    per model (``ScaledDae(model)`` again is the same object: a model keeps its scaled DAE,
    also where it is kept on disk, ``built``)."""

    def __new__(cls, model: Model | None = None) -> ScaledDae:  # (None: when unpickled)
        known = None if model is None else model.__dict__.get("_scaled")
        return known if isinstance(known, cls) else super().__new__(cls)

    def __init__(self, model: Model) -> None:
        if model.__dict__.get("_scaled") is self:
            return
        m = model
        # IDAS needs a state: a purely algebraic circuit gets one that never moves
        if m.x.numel():
            x, ode, x0, self.x_nominal = m.x, m.ode, m.x0, m.x_nominal
            start_of_x = m.start_of_x
        else:
            x, ode, x0, self.x_nominal = ca.SX.sym("static"), ca.SX(0), ca.SX(0), np.ones(1)
            start_of_x = None
        self.z_nominal = m.z_nominal
        self.nx, self.nz, self.np = x.numel(), m.z.numel(), m.p.numel()
        self.t = m.t
        self.x = ca.SX.sym("xs", self.nx)
        self.z = ca.SX.sym("zs", self.nz)
        x_scale, z_scale = ca.SX.sym("x_scale", self.nx), ca.SX.sym("z_scale", self.nz)
        row_scale = ca.SX.sym("row_scale", self.nz)
        self.model, self.states, self._x0 = m, x, x0
        self.scale_symbols = ca.vertcat(x_scale, z_scale, row_scale)
        self.p = ca.vertcat(m.p, m.t_seg, x_scale, z_scale, row_scale)
        unscaled = ca.vertcat(x_scale * self.x, z_scale * self.z)
        self._unscaled = unscaled
        #: the scaled equations as expressions (for the static start and failure reports)
        self.ode = ca.densify(self.scaled(ode) / x_scale)
        self.alg = ca.densify(self.scaled(m.alg) / row_scale)
        self.start_of_x = None if start_of_x is None else self.scaled(start_of_x) / x_scale
        # what depends on the parameters alone is worked out once per segment, not at every
        # residual (a fluid's law at its temperature, areas from diameters, the inputs' pieces)
        # (common subexpressions merged first, so that each such part is worked out once)
        (ode_e, alg_e), derived, values = ca.extract_parametric(ca.cse([self.ode, self.alg]),
                                                                self.p)
        self._derive = ca.Function("derive", [self.p], [_vec(values)], {"cse": True})
        u = ca.SX.sym("u", 0)
        plain = ca.Function("dae", [m.t, self.x, self.z, ca.vertcat(self.p, _vec(derived)), u],
                            [ode_e, alg_e, ca.SX(0, 1), ca.SX(0, 1)],
                            RESIDUAL_IN, RESIDUAL_OUT,
                            {"cse": True, "is_diff_in": [False, True, True, False, False]})
        #: the residual as compiled (``codegen``); ``residual`` is the same for the VM
        self.residual_code = plain
        (y,), derived, values = ca.extract_parametric(ca.cse([m.y]), m.p)  # once per run
        self._derive_outputs = ca.Function("derive_y", [m.p], [_vec(values)], {"cse": True})
        self.outputs = ca.Function("y", [m.t, m.x, m.z, ca.vertcat(m.p, _vec(derived)), m.t_seg],
                                   [y], {"cse": True})
        self._start = ca.Function("start", [m.p], [x0, m.z_guess])
        model.__dict__["_scaled"] = self

    def scaled(self, expr: ca.SX) -> ca.SX:
        """An expression of the model's x and z written in the scaled ones (and the scales)."""
        return ca.substitute(expr, ca.vertcat(self.states, self.model.z), self._unscaled)

    @property
    def x0(self) -> ca.SX:
        """The states' start values, unscaled, as expressions of the model's p."""
        return self._x0

    @property
    def differentiable(self) -> dict[str, ca.SX]:
        """The scaled DAE as ``casadi.integrator`` takes it, differentiable in every input:
        ``p`` is ``q`` (``pack``), the parameter-only parts are not split off."""
        return {"x": self.x, "z": self.z, "p": self.p, "t": self.t, "ode": self.ode,
                "alg": self.alg}

    @functools.cached_property
    def jacobian(self) -> ca.Function:
        """The residual's Jacobian (x and z blocks), ``jac_dae``."""
        return self.residual_code.jacobian()

    @functools.cached_property
    def residual(self) -> ca.Function:
        """The residual for CasADi's VM: the same algorithm, told to take ``jacobian`` (as a
        compiled library does) instead of deriving new Jacobian code for every integrator."""
        plain = self.residual_code
        inputs = plain.sx_in()
        return ca.Function("dae", inputs, plain.call(inputs), RESIDUAL_IN, RESIDUAL_OUT,
                           {"is_diff_in": [False, True, True, False, False],
                            "custom_jacobian": self.jacobian, "jac_penalty": 0})

    def machine_code(self) -> dict[str, list[ca.Function]]:
        """The Functions to compile, by unit (one C file each): ``daeF`` with the ``dae`` that
        calls it (the integrator's oracle), ``jacF``, and ``y``. Each is the same algorithm as
        ``residual_code``, ``jacobian`` and ``outputs`` (traced from them: the same bits)."""
        inputs = self.residual_code.sx_in()
        ode, alg, _, _ = self.residual_code.call(inputs)
        dae_f = ca.Function("daeF", inputs, [ode, alg], RESIDUAL_IN, ["ode", "alg"])
        blocks = dict(zip(self.jacobian.name_out(),
                          self.jacobian.call([*inputs, *self.jacobian.sx_in()[len(inputs):]])))
        wanted = ["jac_ode_x", "jac_alg_x", "jac_ode_z", "jac_alg_z"]
        jac_f = ca.Function("jacF", inputs, [blocks[k] for k in wanted], RESIDUAL_IN, wanted)
        symbols = [ca.MX.sym(n, self.residual_code.sparsity_in(i)) for i, n in enumerate(RESIDUAL_IN)]
        ode_mx, alg_mx = dae_f(*symbols)
        oracle = ca.Function("dae", symbols, [ode_mx, alg_mx, ca.MX(0, 1), ca.MX(0, 1)],
                             RESIDUAL_IN, RESIDUAL_OUT)
        return {"residual": [dae_f, oracle], "jacobian": [jac_f], "outputs": [self.outputs]}

    def identity(self) -> list[str]:
        """The residual and the output map, serialized: what a compiled library is made of
        (the Jacobian follows from the residual); worked out once."""
        return self._identity

    @functools.cached_property
    def _identity(self) -> list[str]:
        return [self.residual_code.serialize(), self.outputs.serialize()]

    def start(self, p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Unscaled initial states and algebraic guesses for parameter values ``p``."""
        (x0, z0), _ = evaluate(self._start, [p], [0, 1])
        return x0[0], z0[0]

    def scales(self, p: np.ndarray, x0: np.ndarray, z0: np.ndarray, jacobian: ca.Function
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """x_scale, z_scale and row_scale of a run with parameter values ``p`` that starts at
        ``x0``, ``z0`` (unscaled, from ``start``).

        A variable's scale is its declared nominal, or the magnitude of its start value where
        the nominal is 0; a row's scale is the largest entry of its row of the Jacobian in
        scaled variables at the start (t = 0), taken with ``jacobian`` (the residual's, compiled
        or not: both give the same bits).
        """
        xn, zn = variable_scales(self.x_nominal, x0), variable_scales(self.z_nominal, z0)
        if not self.nz:
            return xn, zn, np.ones(0)
        q = self.integrator_parameters(np.concatenate([p, [0.0], xn, zn, np.ones(self.nz)]))
        names = jacobian.name_out()
        wanted = [names.index("jac_alg_x"), names.index("jac_alg_z")]
        blocks, _ = evaluate(jacobian, [0.0, x0 / xn, z0 / zn, q], wanted)
        row_scale = np.zeros(self.nz)
        for i, values in zip(wanted, blocks):
            rows = jacobian.sparsity_out(i).get_triplet()[0]
            entries = np.abs(values.reshape(-1))  # nonzeros in CasADi order
            np.maximum.at(row_scale, rows, np.where(np.isfinite(entries), entries, 0))
        return xn, zn, np.where(row_scale > 0, row_scale, 1.0)

    def pack(self, p: np.ndarray, t_seg: float, scales: tuple[np.ndarray, ...]) -> np.ndarray:
        """The scaled DAE's parameters ``q``: [p; t_seg; x_scale; z_scale; row_scale]."""
        return np.concatenate([p, [t_seg], *scales])

    def output_parameters(self, p: np.ndarray) -> np.ndarray:
        """The output map's parameter input: ``p`` and its parameter-only parts."""
        (derived,), _ = evaluate(self._derive_outputs, [p], [0])
        return np.concatenate([p, derived[0]])

    def integrator_parameters(self, q: np.ndarray) -> np.ndarray:
        """The residual's parameter input for ``q`` (from ``pack``): ``q`` and what the
        residual takes worked out from it (its parameter-only parts)."""
        (derived,), _ = evaluate(self._derive, [q], [0])
        return np.concatenate([q, derived[0]])


    def rates(self, t: float, x: np.ndarray, z: np.ndarray, q: np.ndarray) -> np.ndarray:
        """d x / dt of the scaled states at one point (per nominal: times x_scale for SI), for
        ``q`` from ``pack``: what failure reports name, off the hot path."""
        rhs = ca.Function("rhs", [self.t, self.x, self.z, self.p], [self.ode])
        with np.errstate(all="ignore"):
            return np.array(rhs(t, x, z, q)).ravel()

    @functools.cached_property
    def _alg_jacobian(self) -> ca.Function:
        return ca.Function("alg_jacobian", [self.t, self.x, self.z, self.p],
                           [ca.jacobian(self.alg, v) for v in (self.x, self.z, self.p)])

    def consistent_sensitivities(self, t: float, x: np.ndarray, z: np.ndarray, q: np.ndarray,
                                 sx: np.ndarray, sq: np.ndarray) -> np.ndarray:
        """The algebraic sensitivities consistent with those of the states, sx (one column per
        direction), and of ``q``, sq: 0 = g_x sx + g_z sz + g_q sq at (t, x, z)."""
        if not self.nz:
            return np.zeros((0, sx.shape[1]))
        g_x, g_z, g_q = (np.array(v) for v in self._alg_jacobian(t, x, z, q))
        return -np.linalg.solve(g_z, g_x @ sx + g_q @ sq)

    def fixed(self, p: np.ndarray) -> FixedScaledDae:
        """The scaled DAE with the scales of parameter values ``p`` (``scales``) substituted
        as numbers."""
        x0, z0 = self.start(p)
        xn, zn, rows = self.scales(p, x0, z0, self.jacobian)
        numbers = ca.DM(np.concatenate([xn, zn, rows]))
        return FixedScaledDae(self, numbers, xn, zn, self.t, self.x, self.z,
                              ca.vertcat(self.model.p, self.model.t_seg))


def variable_scales(nominal: np.ndarray, value: np.ndarray) -> np.ndarray:
    """The scale of each variable: its declared nominal, or the magnitude of its value where
    the nominal is 0 (never 0)."""
    return np.where(nominal > 0, nominal, np.maximum(np.abs(value), 1e-12))


@dataclass
class FixedScaledDae:
    """The scaled DAE with its scales fixed as numbers (``ScaledDae.fixed``): what an FMU
    carries. Symbols ``t``, ``x``, ``z`` (scaled) and ``p`` (the model's p, then t_seg)."""

    dae: ScaledDae
    numbers: ca.DM  # the scales: x_scale, z_scale, row_scale
    x_nominal: np.ndarray
    z_nominal: np.ndarray
    t: ca.SX
    x: ca.SX
    z: ca.SX
    p: ca.SX

    def _constant(self, expr: ca.SX) -> ca.SX:
        return ca.substitute(expr, self.dae.scale_symbols, self.numbers)

    def scaled(self, expr: ca.SX) -> ca.SX:
        """An expression of the model's x and z written in the scaled ones."""
        return self._constant(self.dae.scaled(expr))

    @property
    def ode(self) -> ca.SX:
        return self._constant(self.dae.ode)

    @property
    def alg(self) -> ca.SX:
        return self._constant(self.dae.alg)

    @property
    def x0(self) -> ca.SX:
        """The scaled start values, expressions of the model's p."""
        return self.dae.x0 / ca.DM(self.x_nominal)

    @property
    def z0(self) -> ca.SX:
        """The scaled guesses of the algebraic unknowns, expressions of the model's p."""
        return self.dae.model.z_guess / ca.DM(self.z_nominal)
