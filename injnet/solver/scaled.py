"""The compiled DAE in scaled variables, as injnet's solvers integrate it.

An injector mixes pressures of 1e8 Pa, masses of 1e-10 kg and lifts of 1e-5 m; unscaled Newton
matrices of such a system are too ill-conditioned to solve. The scaled DAE works on
x / x_nominal and z / z_nominal (a nominal of 0 is taken from the magnitude of the start
value), with every algebraic residual divided by the largest entry of its Jacobian row at the
start, so one tolerance serves every variable. Its parameters are p and the segment time t_seg.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from ..compiler.dae import Model


@dataclass
class ScaledDAE:
    """Symbols ``t``, ``x``, ``z`` (scaled) and ``p`` (the model's p, then t_seg); expressions
    ``ode`` (d x_scaled / dt), ``alg`` (row-scaled residuals), ``x0`` and ``z0`` (scaled start
    values and guesses, expressions of the model's p)."""

    model: Model
    #: the model's states (or the one that never moves), which ``x`` scales
    states: ca.SX
    x_nominal: np.ndarray
    z_nominal: np.ndarray
    t: ca.SX = field(init=False)
    x: ca.SX = field(init=False)
    z: ca.SX = field(init=False)
    p: ca.SX = field(init=False)
    ode: ca.SX = field(init=False)
    alg: ca.SX = field(init=False)
    x0: ca.SX = field(init=False)
    z0: ca.SX = field(init=False)
    #: start values of the states as expressions of the scaled states and p (None: none)
    start_of_x: ca.SX | None = field(init=False)

    def __post_init__(self) -> None:
        m = self.model
        self.t = m.t
        self.x = ca.SX.sym("xs", self.states.numel())
        self.z = ca.SX.sym("zs", m.z.numel())
        self.p = ca.vertcat(m.p, m.t_seg)

    def scaled(self, expr: ca.SX) -> ca.SX:
        """An expression of the model's x and z written in the scaled ones."""
        return ca.substitute(expr, ca.vertcat(self.states, self.model.z),
                             ca.vertcat(ca.DM(self.x_nominal) * self.x,
                                        ca.DM(self.z_nominal) * self.z))

    def dae(self) -> dict[str, ca.SX]:
        """The problem ``casadi.integrator`` takes."""
        return {"x": self.x, "z": self.z, "p": self.p, "t": self.t, "ode": self.ode,
                "alg": self.alg}


def scale(model: Model) -> ScaledDAE:
    """The scaled DAE of ``model``; a purely algebraic circuit gets one state that never moves
    (IDAS needs a state)."""
    m = model
    p0 = m.p_default
    if m.x.numel():
        x, ode, x0, nominal = m.x, m.ode, m.x0, m.x_nominal
    else:
        x, ode, x0, nominal = ca.SX.sym("static"), ca.SX(0), ca.SX(0), np.ones(1)
    x0_default = np.array(ca.Function("x0", [m.p], [x0])(p0)).ravel()
    z0_default = np.array(ca.Function("z0", [m.p], [m.z_guess])(p0)).ravel()
    xn = np.where(nominal > 0, nominal, np.maximum(np.abs(x0_default), 1e-12))
    zn = np.where(m.z_nominal > 0, m.z_nominal, np.maximum(np.abs(z0_default), 1e-12))
    s = ScaledDAE(m, x, xn, zn)
    alg = s.scaled(m.alg)
    if m.z.numel():
        jac = ca.Function("rows", [s.x, s.z, s.p, m.t], [ca.jacobian(alg, ca.vertcat(s.x, s.z))])
        entries = np.abs(np.array(jac(x0_default / xn, z0_default / zn, np.append(p0, 0.0), 0.0)))
        row_scale = np.max(np.where(np.isfinite(entries), entries, 0), axis=1)
        alg = alg / ca.DM(np.where(row_scale > 0, row_scale, 1.0))
    s.alg = alg
    s.ode = s.scaled(ode) / ca.DM(xn)
    s.x0 = x0 / ca.DM(xn)
    s.z0 = m.z_guess / ca.DM(zn)
    s.start_of_x = None if m.start_of_x is None or not m.x.numel() else \
        s.scaled(m.start_of_x) / ca.DM(xn)
    return s
