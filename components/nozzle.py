"""The nozzle of an injector: the holes with the lift-history discharge coefficient (D10–D13)
and the pressure force between the needle and the nozzle (D32, D34)."""

from __future__ import annotations

import math

import casadi as ca

from injnet.core.component import Component, Symbol
from injnet.core.declarations import Parameter, State, Variable
from injnet.core.equations import fourth_root
from injnet.core.errors import CircuitError
from injnet.core.ports import Flange, HydraulicPort

from .hydraulic import FlowPath, _signed_sqrt, choked, vena_contracta


def _smoothstep(u: ca.SX) -> ca.SX:
    r = ca.fmin(ca.fmax(u, 0), 1)
    return r**2 * (3 - 2 * r)


class NozzleHoles(FlowPath):
    """Nozzle holes whose discharge coefficient depends on the needle's lift history (D10–D13).

    xi is the needle–seat clearance, orientation (x - x_body - x_seat): the needle's position
    relative to the nozzle (the optional ``body`` flange, D32: a nozzle that deforms moves the
    seat), so that the deformation of needle and nozzle is in xi. Three phases:
    - opening (lift rising): the transient curve mu_d(xi) (D10), mu_d(xi0) sin(pi xi/(2 xi0))
      below xi0, linear from mu_d(xi0) to mu_d(xi_M) above;
    - dwell (lift not moving, as at the upper stop): mu_h -> mu_s(xi) with time constant tau
      (D13);
    - closing: mu_h stays at the value reached;
    - seated (xi <= 0): mu_h is reset to D10's value at zero clearance (0) with tau_track, so
      that each opening starts anew on the transient curve (the history of D13 is that of
      one lift); the reset takes over over the first xi_seated of clearance.
    A lift that stops part-way counts as a dwell too (D13 names only the maximum; a needle
    stops at its upper stop or, ballistic, only for an instant).
    The state mu_h follows d(mu_h)/dt = w_o (dmu_d/dxi dxi/dt + (mu_d - mu_h)/tau_track)
    + w_d (mu_s - mu_h)/tau, the phase weights w_o (opening) and w_d (dwell) switching
    smoothly over |dxi/dt| < v_eps; tau_track locks mu_h on mu_d while opening. Flow: the
    orifice law with mu_h over n holes of diameter d. The needle seat restriction is a separate
    component (the holes' coefficient does not close the flow).
    xi_M and xi0 are given, or follow the reference rail pressure p_r0 as the paper has them:
    xi_M = K1 p_r0 + K2 (D11; K1 = 1.59 um/MPa, K2 = 364 um measured) and xi0 = K3 p_r0 + K4
    (D12; K3, K4 tuned by the authors, values not in the text).

    With the hole length l, the wall friction of the hole acts in series:
    1/mu^2 = 1/mu_h^2 + f l/d with f = max(64/Re, 0.316 Re^-0.25) (D5–D6).
    With mu_seated, the holes keep passing flow while the needle is seated (xi <= 0): D10's
    coefficient vanishes at zero clearance, which would cut the sac off from the cylinder (a
    sac that drains to nothing before lift-off and traps its pressure after seating); the
    seated coefficient, the holes' own, gives way to the lift-history one over xi_seated.
    With the inlet radius r, the holes cavitate as the orifice of D7–D9 does: the coefficient
    is capped at mu_vc sqrt((p_u - p_v)/(p_u - p_d)), mu_vc from r/d (D7). r is a length, not
    a ratio, so that at one inlet rounding (hydro-erosive grinding) larger holes, with the
    smaller r/d, cavitate first.

    Parameters: n [1] holes, d [m] hole diameter, xi0 [m] and xi_M [m], or p_r0 [Pa] with
    K1 [m/Pa], K2 [m], K3 [m/Pa], K4 [m]; mu_d0 [1] = mu_d(xi0), mu_dM [1] = mu_d(xi_M),
    mu_s [1] steady curve against lift [[xi, mu], ...], tau [s], v_eps [m/s], tau_track [s],
    orientation [1], x_seat [m], dp_lin [Pa], l [m] and r [m] (optional), mu_seated [1]
    (optional) and xi_seated [m].
    Ports: a (sac side), b (outlet), flange (the needle), body (optional: the nozzle).
    Variables: xi [m] clearance, xi_0 [m], xi_max [m] the D10 breakpoints in use, mu_d [1]
    transient curve, mu [1] coefficient of the flow
    (mu_h, with friction when l is given and the cavitation cap when r is), mdot, q, dp, lam.
    State: mu_h [1] discharge coefficient in use, m [kg] mass injected.
    """

    type_name = "nozzle_holes"
    symbol = Symbol("variable_orifice", ("n", "d"))
    flange = Flange("the needle")
    body = Flange("the nozzle that carries the seat (fixed at x = 0 if unconnected)",
                  optional=True)
    n = Parameter("1", "number of holes", min=1)
    d = Parameter("m", "hole diameter", min=0, exclusive_min=True)
    xi0 = Parameter("m", "clearance where the transient curve turns linear (D10)", min=0,
                    exclusive_min=True, optional=True)
    mu_d0 = Parameter("1", "transient coefficient at xi0", min=0, max=1)
    xi_M = Parameter("m", "maximum clearance (D10)", min=0, exclusive_min=True, optional=True)
    p_r0 = Parameter("Pa", "reference rail pressure of D11–D12 (instead of xi0, xi_M)", min=0,
                     optional=True)
    K1 = Parameter("m/Pa", "D11: growth of the maximum clearance with p_r0", min=0,
                   optional=True)
    K2 = Parameter("m", "D11: maximum clearance at p_r0 = 0", min=0, exclusive_min=True,
                   optional=True)
    K3 = Parameter("m/Pa", "D12: growth of xi0 with p_r0", min=0, optional=True)
    K4 = Parameter("m", "D12: xi0 at p_r0 = 0", min=0, optional=True)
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
    mu_seated = Parameter("1", "coefficient of the holes while the needle is seated (the sac "
                          "and the cylinder exchange fluid through them); default 0, D10 as "
                          "written", min=0, max=1, optional=True)
    xi_seated = Parameter("m", "clearance over which the seated coefficient (and the seated "
                          "reset of mu_h) gives way to the lift-history one", default=1e-6,
                          min=0, exclusive_min=True)
    xi = Variable("m", "needle–seat clearance", nominal=1e-4)
    xi_0 = Variable("m", "clearance where the transient curve turns linear, in use (D10, D12)",
                    nominal=1e-4)
    xi_max = Variable("m", "maximum clearance of the transient curve, in use (D10, D11)",
                      nominal=1e-4)
    mu_d = Variable("1", "transient curve mu_d(xi) (D10)")
    mu_h = State("1", "discharge coefficient in use (D13)", nominal=1.0)

    def check(self):
        given = self.exactly_one_of(("xi0", "xi_M"), ("p_r0", "K1", "K2", "K3", "K4"))
        v = self.values
        xi0, xi_m = ((v["xi0"], v["xi_M"]) if given[0] == "xi0" else
                     (v["K3"] * v["p_r0"] + v["K4"], v["K1"] * v["p_r0"] + v["K2"]))
        if xi0 <= 0 or xi_m <= xi0:
            raise CircuitError(f"the maximum clearance xi_M ({xi_m * 1e6:.4g} um) must be larger "
                               f"than xi0 ({xi0 * 1e6:.4g} um), and xi0 > 0")
        if v.get("r", 0.0) > v["d"] / 2:
            raise CircuitError(f"parameter 'r': an inlet radius of {v['r'] * 1e6:.4g} um is more "
                               f"than half the {v['d'] * 1e6:.4g} um hole (r/d above 0.5)")

    @staticmethod
    def transient(s, xi: ca.SX, xi0: ca.SX, xi_m: ca.SX) -> ca.SX:
        """D10."""
        rising = s.mu_d0 * ca.sin(math.pi * ca.fmax(xi, 0) / (2 * xi0))
        linear = s.mu_d0 + (s.mu_dM - s.mu_d0) * (xi - xi0) / (xi_m - xi0)
        return ca.if_else(xi < xi0, rising, linear)

    def equations(self, s):
        if s.p_r0 is not None:
            xi0, xi_m = s.K3 * s.p_r0 + s.K4, s.K1 * s.p_r0 + s.K2  # D12, D11
        else:
            xi0, xi_m = s.xi0, s.xi_M
        s.xi_0, s.xi_max = xi0, xi_m
        xi = s.orientation * (s.flange.x - s.body.x - s.x_seat)
        s.xi = xi
        speed = s.orientation * (s.flange.v - s.body.v)
        s.mu_d = self.transient(s, xi, xi0, xi_m)
        probe = ca.SX.sym("xi")
        slope = ca.substitute(ca.jacobian(self.transient(s, probe, xi0, xi_m), probe), probe, xi)
        opening = _smoothstep(speed / s.v_eps)
        dwell = 1 - opening - _smoothstep(-speed / s.v_eps)
        # seated, there is no lift history: the coefficient is reset to D10's at zero
        # clearance, so that every opening starts on the transient curve and a seated needle
        # that shakes in its seat (speeds of the order of v_eps) does not drift the state
        seated = 1 - _smoothstep(xi / s.xi_seated)
        s.der.mu_h = ((1 - seated) * (opening * (slope * speed + (s.mu_d - s.mu_h) / s.tau_track)
                                      + dwell * (s.mu_s(xi) - s.mu_h) / s.tau)
                      + seated * (s.mu_d - s.mu_h) / s.tau_track)
        area = s.n * math.pi / 4 * s.d**2
        rho, nu, root = self.upstream(s, s.d)
        mu = s.mu_h
        if s.mu_seated is not None:
            # seated, the holes are plain holes between the sac and the cylinder (D10's
            # coefficient, zero at zero clearance, describes the flow that comes through the
            # seat); the seated coefficient fades out over the first xi_seated of clearance,
            # where the seat's own curtain still throttles whatever enters the sac
            mu = ca.fmax(mu, s.mu_seated * (1 - _smoothstep(xi / s.xi_seated)))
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
            turbulent = 1 / ca.sqrt(1 / (mu**2 + 1e-12) + 0.316 / fourth_root(reynolds + 1e-9) * s.l / s.d)
            mu = ca.fmin(laminar, turbulent)
        if s.r is not None:
            mu = choked(mu, vena_contracta(s.r / s.d), ca.fmax(s.a.p, s.b.p), s.fluid.p_v(), s.dp)
        s.mu = mu
        # mu sqrt(2 rho |dp|) sign(dp): with the laminar friction mu ~ sqrt|dp|, the flow is
        # linear through dp = 0; without friction the sqrt law is smoothed over dp_lin
        law = s.dp / root if s.l is not None else _signed_sqrt(s.dp, s.dp_lin)
        self.through(s, mu * area * ca.sqrt(2 * rho) * law, rho)
        s.flange.F = 0
        s.body.F = 0


def _band_share(xi: ca.SX, width: ca.SX) -> tuple[ca.SX, ca.SX]:
    """gamma(xi) of D34, 0 seated and 1 open, rising along the smoothstep over 0 <= xi <= width,
    and its integral G(xi) = int_0^xi gamma (so that G' = gamma exactly)."""
    u = ca.fmin(ca.fmax(xi / width, 0), 1)
    gamma = _smoothstep(u)
    integral = width * (u**3 - u**4 / 2) + ca.fmax(xi - width, 0)
    return gamma, integral


class NeedlePressure(Component):
    """Pressure force between needle and nozzle, with the seat band open or closed (D32, D34).

    F_S = p_S S_S + p_D S_D + (gamma p_S + (1 - gamma) p_D)(S_n - S_D - S_S) (D34): the sac
    pressure p_S acts inside the seat band (S_S = pi d_seat^2/4), the delivery pressure p_D
    between the band and the guide (S_D = S_n - pi d_band^2/4, S_n = pi d_guide^2/4), and the
    band itself sees p_D while the needle is seated (gamma = 0) and p_S once it is open
    (gamma = 1). F_S pushes the needle up and, as the nozzle's reaction, the nozzle down (D32:
    F_n = ... + F_S, F_N = -F_S + ...). The paper switches gamma at the opening; here it rises
    along a smoothstep over the first ``xi_gamma`` of clearance xi = x_needle - x_nozzle (a jump
    of the force would stop the integrator). The swept volumes follow the same areas, so that
    the pressure forces do exactly the work p dV: V_sac = S_S xi + S_band G(xi) and
    V_delivery = S_D xi + S_band (xi - G(xi)), G = int gamma dxi; the needle's guide section
    leaving the nozzle adds S_n xi between the two.

    Parameters: d_guide [m] needle guide (S_n), d_band [m] outer diameter of the seat band
    (delivery side), d_seat [m] inner diameter (sac side, the sealing line), xi_gamma [m].
    Ports: delivery, sac (hydraulic); needle, nozzle (mechanical; nozzle optional, fixed if
    unconnected).
    Variables: F_S [N] force on the needle, +x; gamma [1]; xi [m] clearance.
    """

    type_name = "needle_pressure"
    delivery = HydraulicPort("the delivery chamber around the needle (p_D)")
    sac = HydraulicPort("the sac below the seat (p_S)")
    needle = Flange("the needle (pushed in +x)")
    nozzle = Flange("the nozzle (pushed in -x; fixed at x = 0 if unconnected)", optional=True)
    d_guide = Parameter("m", "needle guide diameter (S_n)", min=0, exclusive_min=True)
    d_band = Parameter("m", "seat band, outer (delivery-side) diameter", min=0,
                       exclusive_min=True)
    d_seat = Parameter("m", "seat band, inner (sac-side) diameter: the sealing line", min=0,
                       exclusive_min=True)
    xi_gamma = Parameter("m", "clearance over which the band passes from p_D to p_S",
                         default=1e-6, min=0, exclusive_min=True)
    F_S = Variable("N", "pressure force on the needle, +x (D34)", nominal=1e3)
    gamma = Variable("1", "share of the seat band at the sac pressure (D34)")
    xi = Variable("m", "needle-nozzle clearance", nominal=1e-4)

    def check(self):
        v = self.values
        if not v["d_seat"] < v["d_band"] < v["d_guide"]:
            raise CircuitError(f"parameter 'd_band': the seat line ({v['d_seat'] * 1e3:.4g} mm), the "
                               f"band ({v['d_band'] * 1e3:.4g} mm) and the needle's section "
                               f"({v['d_guide'] * 1e3:.4g} mm) must widen in that order")

    def equations(self, s):
        s_n = math.pi / 4 * s.d_guide**2
        s_s = math.pi / 4 * s.d_seat**2
        s_band = math.pi / 4 * s.d_band**2 - s_s
        s_d = s_n - s_s - s_band
        s.xi = s.needle.x - s.nozzle.x
        gamma, integral = _band_share(s.xi, s.xi_gamma)
        s.gamma = gamma
        p_s, p_d = s.sac.p, s.delivery.p
        s.F_S = p_s * s_s + p_d * s_d + (gamma * p_s + (1 - gamma) * p_d) * s_band  # D34
        s.store(s.sac, volume=s_s * s.xi + s_band * integral, p0=None)
        s.store(s.delivery, volume=s_d * s.xi + s_band * (s.xi - integral), p0=None)
        s.needle.F = -s.F_S
        s.nozzle.F = s.F_S
