"""Pipes: 1-D isothermal compressible flow in a line of finite volumes (D14–D16)."""

from __future__ import annotations

import math

import casadi as ca

from injnet.core.component import Component, Symbol
from injnet.core.declarations import Parameter, State, Unknown, Variable
from injnet.core.errors import CircuitError
from injnet.core.ports import HydraulicPort

from .hydraulic import friction_over_laminar


def wall_friction(mdot: ca.SX, rho: ca.SX, nu: ca.SX, d: float | ca.SX, area: ca.SX) -> ca.SX:
    """Steady wall friction per unit length, as a force on the mass flow [N/m = kg/(s^2)]:
    A 4 tau_w / d with the friction factor f = max(64/Re, 0.316 Re^-0.25) (D6).

    Laminar: 32 nu mdot / d^2; Blasius: f rho u|u| A / (2 d). The laminar force times D6's
    factor over its laminar branch (``friction_over_laminar``, its corner at Re ~ 1190
    rounded): finite at Re = 0, where the laminar slope holds.
    """
    u = mdot / (rho * area)
    laminar = 32 * nu * mdot / d**2
    return laminar * friction_over_laminar(ca.fabs(u) * d / nu)


#: Zielke's weighting function of laminar unsteady friction as a sum of exponentials,
#: W(tau) ~ sum m_i exp(-n_i tau) with tau = nu t / R^2 (Schohl, "Improved approximate method
#: for simulating frequency-dependent friction in transient laminar flow", J. Fluids Eng.
#: 115 (1993) 420-424): within 2.5 % of Zielke's W for 1e-5 <= tau <= 0.2
ZIELKE_M = (1.051, 2.358, 9.021, 29.47, 79.55)
ZIELKE_N = (26.65, 100.0, 669.8, 6497.0, 57990.0)


#: above this ratio of Lamé's compliance to D15's, the wall is called thick
THICK_WALL = 1.25


def thick_wall_ratio(d: float, t: float, poisson: float) -> float:
    """Compliance of a thick-walled tube under internal pressure (Lamé, axial strain held at
    zero) over D15's thin-wall K_p d/(E t): 2 t ((1 - 2 nu) r_i^2 + r_o^2) / ((1 - nu)
    (r_o^2 - r_i^2) d), which tends to 1 as t/d -> 0."""
    r_i, r_o = d / 2, d / 2 + t
    return 2 * t * ((1 - 2 * poisson) * r_i**2 + r_o**2) / ((1 - poisson) * (r_o**2 - r_i**2) * d)


class Pipe(Component):
    """1-D isothermal compressible pipe, staggered finite volumes (D14–D16).

    N segments of length L/N carry the mass flows (momentum, D14 without the convective term,
    which is of the order of the Mach number): d(mdot)/dt = A (p_k - p_k+1)/dx - A 4 tau_w/d,
    tau_w from steady friction (``wall_friction``, D6), and with ``unsteady_friction`` the
    frequency-dependent part of laminar flow (Zielke, "Frequency-dependent friction in
    transient pipe flow", J. Basic Eng. 90 (1968) 109-115): tau_u = (2 mu/R) int W(t - t')
    du/dt' dt', W by its five-exponential fit (Schohl 1993), so that each segment carries five
    states w_i [kg/s] with dw_i/dt = -n_i (nu/R^2) w_i + m_i d(mdot)/dt and the force
    16 nu sum(w_i)/d^2 per unit length. In steady flow the w_i vanish (only the steady friction
    is left); a wave of angular frequency omega is damped as the laminar boundary layer damps it
    (growing as sqrt(omega), where steady friction stays flat), which is what keeps the
    finite-volume line from ringing on at its cell frequencies after a valve closes. Zielke's W is
    exact for laminar flow; in turbulent flow (Re above 2300) it still holds at high
    frequency (the boundary layer is laminar there; Vardy & Brown) but overstates the part at
    low frequency, below about 1000 nu/R^2. N + 1 pressure points hold the mass
    (d m_k/dt = inflow - outflow, m_k = rho(p_k) V_k); the two end points are half cells that
    sit on the ports' nodes, so a chamber joined to an end merges with it (a reservoir is a
    large chamber). Wall elasticity (D15–D16, ends held: K_p = 1 - nu_p^2) makes each cell's
    volume grow with pressure, V = V0 (1 + K_p d/(E_p t) (p - p0)), which gives the wave speed
    c = c_l / sqrt(1 + K_p (E_l/E_p)(d/t)). Rigid wall when the thickness is left out.
    Single phase: not valid with cavitation.

    With ``cell_damping`` beta > 0, a numerical, scale-selective viscosity damps the waves the
    cells cannot resolve: with d_k = mdot[k-1] - mdot[k] the flow difference that inner point k
    stores (held flat beyond the first and last: the ends sit on the ports' nodes), a viscous
    pressure q_k = -beta c0 (d_k-1 - 2 d_k + d_k+1) / (4 A) (c0 the wave speed at p0) adds to
    p_k in the segments' momentum; it vanishes in steady flow and only takes energy. A wave of
    wavenumber k_w then decays at (2 beta c0 / dx) sin^4(k_w dx / 2) more: the highest mode of
    the grid, which rings at about c/(pi dx) and which the continuous line does not have, at
    2 beta c0 / dx (beta = 0.1 on 20 mm cells: in 0.08 ms), a mode of ten cells a wavelength
    at a hundredth of that, a line's fundamental at about beta c0 dx^3 k_w^4 / 8 (a
    hyperviscosity beta c0 dx^3 / 4, which vanishes as dx^3). Without it the cell modes of a
    steady-friction line decay over tens of milliseconds (damping ratios near 1e-4), and an
    integrator follows them long after the flow that excited them stopped.

    Parameters: L [m] length, d [m] inner diameter, N [1] segments, wall_thickness [m]
    (optional), E_wall [Pa] Young's modulus (steel), poisson [1] Poisson ratio (steel),
    p0 [Pa] initial pressure, mdot0 [kg/s] initial mass flow a -> b in every segment,
    unsteady_friction [1] 1 to add Zielke's frequency-dependent friction (default 0),
    cell_damping [1] beta of the cells' numerical viscosity (default 0: none).
    Ports: a, b (hydraulic).
    Unknowns: p[k] [Pa] pressure at point k = 0..N (0 at a, N at b).
    States: m[k] [kg] mass of inner cell k = 1..N-1, mdot[j] [kg/s] mass flow of segment
    j = 0..N-1 (a -> b); with unsteady friction w1[j] ... w5[j] [kg/s], the history terms
    of segment j. Variables: u[j] [m/s] mean velocity of segment j.
    """

    type_name = "pipe"
    symbol = Symbol("pipe", ("L", "d", "N"))
    a = HydraulicPort("end at x = 0")
    b = HydraulicPort("end at x = L")
    L = Parameter("m", "length", min=0, exclusive_min=True)
    d = Parameter("m", "inner diameter", min=0, exclusive_min=True)
    N = Parameter("1", "number of segments", default=20, min=1, max=2000, structural=True)
    wall_thickness = Parameter("m", "wall thickness (rigid wall if left out)", min=0,
                               exclusive_min=True, optional=True)
    E_wall = Parameter("Pa", "Young's modulus of the wall (default: steel)", default=2.1e11,
                       min=0, exclusive_min=True)
    poisson = Parameter("1", "Poisson ratio of the wall (default: steel)", default=0.3, min=0,
                        max=0.5)
    p0 = Parameter("Pa", "initial pressure", default=1e5, min=0)
    mdot0 = Parameter("kg/s", "initial mass flow a -> b", default=0.0)
    unsteady_friction = Parameter("1", "1: add Zielke's frequency-dependent (unsteady) "
                                  "friction", default=0.0, choices=(0.0, 1.0), structural=True)
    cell_damping = Parameter("1", "numerical viscosity beta c0 dx^3 / 4 of the cells, beta (0: "
                             "none; 0.1 damps the cell modes in a tenth of a millisecond)",
                             default=0.0, min=0, max=1, structural=True)
    p = Unknown("Pa", "pressure at point k (0 at a, N at b)", nominal=1e7, start="p0",
                indices="0..N")
    m = State("kg", "fluid mass of inner cell k", nominal=0.0, indices="1..N-1")
    mdot = State("kg/s", "mass flow a -> b of segment j", nominal=1e-2, start="mdot0",
                 indices="0..N-1")
    u = Variable("m/s", "mean velocity of segment j", indices="0..N-1")
    w1, w2, w3, w4, w5 = (
        State("kg/s", f"unsteady friction: history term {i} of segment j (Zielke, Schohl)",
              nominal=1e-2, indices="0..N-1", when="unsteady_friction") for i in range(1, 6))

    def check(self):
        if int(self.values["N"]) != self.values["N"]:
            raise CircuitError("N must be a whole number of segments")

    def warnings(self) -> list[str]:
        """D15 takes the wall as thin: its compliance against the thick-walled (Lamé) one."""
        v = self.values
        if "wall_thickness" not in v:
            return []
        ratio = thick_wall_ratio(v["d"], v["wall_thickness"], v["poisson"])
        if ratio > THICK_WALL:
            return [f"the wall ({v['wall_thickness'] * 1e3:.3g} mm on a {v['d'] * 1e3:.3g} mm bore) is "
                    f"thick: a thick-walled tube (Lamé, ends held) is {ratio:.3g} times as compliant "
                    "as D15's thin wall, which this pipe uses (the wave speed changes far less, "
                    "by the ratio of the oil's modulus to the steel's)"]
        return []

    def node_label(self, port, quantity):
        return f"{self.name}.{quantity}[{0 if port == 'a' else int(self.values['N'])}]"

    def equations(self, s):
        n = int(s.N)
        area = math.pi / 4 * s.d**2
        dx = s.L / n
        if s.wall_thickness is not None:
            compliance = (1 - s.poisson**2) * s.d / (s.E_wall * s.wall_thickness)  # D15–D16
        else:
            compliance = 0

        def volume(length, p):
            return area * length * (1 + compliance * (p - s.p0))

        fluid, p, mdot = s.fluid, s.p, s.mdot
        p[0], p[n] = s.a.p, s.b.p
        for k in range(1, n):
            s.initial(s.m[k], fluid.rho_storage(s.p0) * volume(dx, s.p0))
            # the cell's state equation, written as a pressure (as for node storage)
            s.residual(fluid.storage_residual(s.m[k], volume(dx, p[k]), p[k]))
            s.der.m[k] = mdot[k - 1] - mdot[k]
        history = ("w1", "w2", "w3", "w4", "w5") if s.unsteady_friction else ()
        q = [0] * (n + 1)  # the viscous pressures of the inner points (cell_damping)
        if s.cell_damping and n > 2:
            # c0^2 = 1 / (rho (1/E + wall compliance)) at p0: D15's wave speed
            c0 = 1 / ca.sqrt(fluid.rho(s.p0) * (1 / fluid.E(s.p0) + compliance))
            stored = [mdot[k - 1] - mdot[k] for k in range(1, n)]
            d = [stored[0], *stored, stored[-1]]  # d[k] for k = 0..n, held flat at the ends
            for k in range(1, n):
                q[k] = -s.cell_damping * c0 * (d[k - 1] - 2 * d[k] + d[k + 1]) / (4 * area)
        for j in range(n):
            p_mean = (p[j] + p[j + 1]) / 2
            rho, nu = fluid.rho(p_mean), fluid.nu(p_mean)
            accelerating = area * (p[j] + q[j] - p[j + 1] - q[j + 1]) / dx \
                - wall_friction(mdot[j], rho, nu, s.d, area)
            if history:
                w = [getattr(s, name)[j] for name in history]
                accelerating -= 16 * nu / s.d**2 * sum(w)
                for name, w_i, m_i, n_i in zip(history, w, ZIELKE_M, ZIELKE_N):
                    # R^2 = d^2/4: the history of segment j fades at n_i nu/R^2
                    getattr(s.der, name)[j] = -n_i * 4 * nu / s.d**2 * w_i + m_i * accelerating
            s.der.mdot[j] = accelerating
            s.u[j] = mdot[j] / (rho * area)
        s.store(s.a, volume=volume(dx / 2, s.a.p), p0=s.p0, mdot=mdot[0])
        s.store(s.b, volume=volume(dx / 2, s.b.p), p0=s.p0, mdot=-mdot[n - 1])
