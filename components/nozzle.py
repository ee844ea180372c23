"""Injector nozzle holes with the lift-history discharge coefficient (D10–D13)."""

from __future__ import annotations

import math

import casadi as ca

from injnet.core.declarations import Parameter, State, Variable
from injnet.core.errors import CircuitError
from injnet.core.ports import Flange

from .hydraulic import FlowPath, _signed_sqrt, choked, vena_contracta


def _smoothstep(u: ca.SX) -> ca.SX:
    r = ca.fmin(ca.fmax(u, 0), 1)
    return r**2 * (3 - 2 * r)


class NozzleHoles(FlowPath):
    """Nozzle holes whose discharge coefficient depends on the needle's lift history (D10–D13).

    xi is the needle–seat clearance, orientation (x - x_seat) of the flange (deformation is
    in x already when the needle mass sits on compliant parts). Three phases:
    - opening (lift rising): the transient curve mu_d(xi) (D10), mu_d(xi0) sin(pi xi/(2 xi0))
      below xi0, linear from mu_d(xi0) to mu_d(xi_M) above;
    - dwell (lift not moving, as at the upper stop): mu_h -> mu_s(xi) with time constant tau
      (D13);
    - closing: mu_h stays at the value reached.
    A lift that stops part-way counts as a dwell too (D13 names only the maximum; a needle
    stops at its upper stop or, ballistic, only for an instant).
    The state mu_h follows d(mu_h)/dt = w_o (dmu_d/dxi dxi/dt + (mu_d - mu_h)/tau_track)
    + w_d (mu_s - mu_h)/tau, the phase weights w_o (opening) and w_d (dwell) switching
    smoothly over |dxi/dt| < v_eps; tau_track locks mu_h on mu_d while opening. Flow: the
    orifice law with mu_h over n holes of diameter d. The needle seat restriction is a separate
    component (the holes' coefficient does not close the flow).
    D11–D12 give xi_M = K1 p_r0 + K2 (K1 = 1.59 um/MPa, K2 = 364 um) and xi0 = K3 p_r0 + K4.

    With the hole length l, the wall friction of the hole acts in series:
    1/mu^2 = 1/mu_h^2 + f l/d with f = max(64/Re, 0.316 Re^-0.25) (D5–D6).
    With the inlet radius r, the holes cavitate as the orifice of D7–D9 does: the coefficient
    is capped at mu_vc sqrt((p_u - p_v)/(p_u - p_d)), mu_vc from r/d (D7). r is a length, not
    a ratio, so that at one inlet rounding (hydro-erosive grinding) larger holes, with the
    smaller r/d, cavitate first.

    Parameters: n [1] holes, d [m] hole diameter, xi0 [m], mu_d0 [1] = mu_d(xi0), xi_M [m],
    mu_dM [1] = mu_d(xi_M), mu_s [1] steady curve against lift [[xi, mu], ...], tau [s],
    v_eps [m/s], tau_track [s], orientation [1], x_seat [m], dp_lin [Pa], l [m] and r [m]
    (optional).
    Ports: a (sac side), b (outlet), flange (the needle).
    Variables: xi [m] clearance, mu_d [1] transient curve, mu [1] coefficient of the flow
    (mu_h, with friction when l is given and the cavitation cap when r is), mdot, q, dp, lam.
    State: mu_h [1] discharge coefficient in use, m [kg] mass injected.
    """

    type_name = "nozzle_holes"
    flange = Flange("the needle")
    n = Parameter("1", "number of holes", min=1)
    d = Parameter("m", "hole diameter", min=0, exclusive_min=True)
    xi0 = Parameter("m", "clearance where the transient curve turns linear (D10, D12)", min=0,
                    exclusive_min=True)
    mu_d0 = Parameter("1", "transient coefficient at xi0", min=0, max=1)
    xi_M = Parameter("m", "maximum clearance (D11)", min=0, exclusive_min=True)
    mu_dM = Parameter("1", "transient coefficient at xi_M", min=0, max=1)
    mu_s = Parameter("1", "steady coefficient against clearance [[xi, mu], ...]", curve="m")
    tau = Parameter("s", "time constant of the approach to the steady curve (D13)", min=0,
                    exclusive_min=True)
    v_eps = Parameter("m/s", "lift speed below which the lift counts as stopped", default=1e-3,
                      min=0, exclusive_min=True)
    tau_track = Parameter("s", "time constant locking mu_h on mu_d while opening", default=1e-6,
                          min=0, exclusive_min=True)
    orientation = Parameter("1", "+1: the needle opens in +x", default=1.0, choices=(-1.0, 1.0))
    x_seat = Parameter("m", "needle position when seated", default=0.0)
    dp_lin = Parameter("Pa", "half-width of the smoothed band around dp = 0", default=1e3,
                       min=0, exclusive_min=True)
    l = Parameter("m", "hole length: adds wall friction f l/d (D5–D6)", min=0,  # noqa: E741
                  optional=True)
    r = Parameter("m", "inlet radius of the holes: adds cavitation (D7–D9)", min=0, optional=True)
    xi = Variable("m", "needle–seat clearance", nominal=1e-4)
    mu_d = Variable("1", "transient curve mu_d(xi) (D10)")
    mu_h = State("1", "discharge coefficient in use (D13)", nominal=1.0)

    def check(self):
        if self.values["xi_M"] <= self.values["xi0"]:
            raise CircuitError("xi_M must be larger than xi0")

    def transient(self, s, xi: ca.SX) -> ca.SX:
        """D10."""
        rising = s.mu_d0 * ca.sin(math.pi * ca.fmax(xi, 0) / (2 * s.xi0))
        linear = s.mu_d0 + (s.mu_dM - s.mu_d0) * (xi - s.xi0) / (s.xi_M - s.xi0)
        return ca.if_else(xi < s.xi0, rising, linear)

    def equations(self, s):
        xi = s.orientation * (s.flange.x - s.x_seat)
        s.xi = xi
        speed = s.orientation * s.flange.v
        s.mu_d = self.transient(s, xi)
        slope = ca.jacobian(self.transient(s, xi), s.flange.x)  # d(mu_d)/dx
        opening = _smoothstep(speed / s.v_eps)
        dwell = 1 - opening - _smoothstep(-speed / s.v_eps)
        s.der.mu_h = (opening * (slope * s.flange.v + (s.mu_d - s.mu_h) / s.tau_track)
                      + dwell * (s.mu_s(xi) - s.mu_h) / s.tau)
        area = s.n * math.pi / 4 * s.d**2
        rho, nu, root = self.upstream(s, s.d)
        mu = s.mu_h
        if s.l is not None:
            # wall friction of the hole in series with the lift-dependent losses (D5–D6):
            # 1/mu^2 = 1/mu_h^2 + f l/d. Laminar, f = 64/Re with Re = mu U d/nu of the flow
            # itself (U the ideal jet velocity): a quadratic in mu, solved exactly, which gives
            # Poiseuille's flow, linear in dp, as dp -> 0; turbulent (Blasius), Re of the mu_h
            # jet. The larger friction holds (the smaller mu). At equal total area the small
            # holes, with the larger l/d, lose more.
            velocity = ca.sqrt(2 / rho) * root
            a = 64 * nu * s.l / (velocity * s.d**2)
            laminar = 2 / (a + ca.sqrt(a**2 + 4 / (mu**2 + 1e-12)))
            reynolds = ca.fabs(mu) * velocity * s.d / nu
            turbulent = 1 / ca.sqrt(1 / (mu**2 + 1e-12) + 0.316 * (reynolds + 1e-9) ** -0.25 * s.l / s.d)
            mu = ca.fmin(laminar, turbulent)
        if s.r is not None:
            mu = choked(mu, vena_contracta(s.r / s.d), ca.fmax(s.a.p, s.b.p), s.fluid.p_v(), s.dp)
        s.mu = mu
        # mu sqrt(2 rho |dp|) sign(dp): with the laminar friction mu ~ sqrt|dp|, the flow is
        # linear through dp = 0; without friction the sqrt law is smoothed over dp_lin
        law = s.dp / root if s.l is not None else _signed_sqrt(s.dp, s.dp_lin)
        self.through(s, mu * area * ca.sqrt(2 * rho) * law, rho)
        s.flange.F = 0
