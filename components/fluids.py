"""Fluids: the circuit's working fluid, declared once and read by every hydraulic component.

Pressure p [Pa] in, SI properties out. Each model's density and bulk modulus agree
(E = rho dp/drho), so a chamber's stored mass rho(p) V has the capacitance E says.
"""

from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from injnet.core.declarations import Parameter
from injnet.core.fluid import Fluid

_BAR = 1e5
_P_LOW = 1e4  # [Pa] lower end of the ISO 4113 state equation (0.1 bar)
_E_CAVITY = 1e6  # [Pa] bulk modulus of a cavitating volume below P_LOW
_CAVITY_BAND = 2e3  # [Pa] width of the smooth onset of cavitation
_MM2_S = 1e-6


class ConstantFluid(Fluid):
    """Fluid with constant bulk modulus and viscosity.

    rho(p) = density * exp((p - p_ref) / E), the state equation of a liquid with constant E
    (it gives E = rho dp/drho exactly), so pressure follows from density in closed form.
    """

    model_name = "constant"
    density = Parameter("kg/m^3", "density at p_ref", default=830.0, min=0, exclusive_min=True)
    bulk_modulus = Parameter("Pa", "isentropic bulk modulus E", default=1.5e9, min=0,
                             exclusive_min=True)
    viscosity = Parameter("m^2/s", "kinematic viscosity nu", default=2.5e-6, min=0,
                          exclusive_min=True)
    vapour_pressure = Parameter("Pa", "vapour pressure p_v", default=2e3, min=0)
    p_ref = Parameter("Pa", "pressure at which the density is given", default=1e5)

    def rho(self, p: ca.SX) -> ca.SX:
        return self.sym["density"] * ca.exp((p - self.sym["p_ref"]) / self.sym["bulk_modulus"])

    def E(self, p: ca.SX) -> ca.SX:  # noqa: N802
        return self.sym["bulk_modulus"] + 0 * p

    def nu(self, p: ca.SX) -> ca.SX:
        return self.sym["viscosity"] + 0 * p

    def p_v(self) -> ca.SX:
        return self.sym["vapour_pressure"]

    def log_rho_storage(self, p: ca.SX) -> ca.SX:
        return ca.log(self.sym["density"]) + (p - self.sym["p_ref"]) / self.sym["bulk_modulus"]

    def p_from_rho(self, rho: ca.SX) -> ca.SX:
        return self.sym["p_ref"] + self.sym["bulk_modulus"] * ca.log(rho / self.sym["density"])


# ISO 4113 coefficients, EQUATIONS.md Table 2: K_i = sum_j K_ij T^j, p in bar, T in degC.
_K_RHO = ([8.3636e2, -6.7753e-1], [1.5063e2, -2.4202e-1], [1.7784e-1, 1.4640e-3, 1.5402e-5],
          [7.8109e-1, -8.1893e-4])
_K_E = ([1.7356e3, -1.0908e1, 2.2976e-2], [7.5540e1], [1.5050, -3.7603e-3],
        [9.4448e-1, 3.9441e-4])
_K_NU = ([6.4862, -1.5847e-1, 1.6342e-3, -6.0334e-6], [4.0435e-4, -2.3118e-6],
         [1.4346, -6.2288e-3, 3.3500e-5])
_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(10)


class ISO4113(Fluid):
    """ISO 4113 calibration oil, pressure- and temperature-dependent (D17–D20, Table 2).

    rho(p, T), E(p, T) and nu(p, T) are the fits D17–D19 as published; c = sqrt(E/rho) (D20).
    Chambers store mass with ``rho_storage``, the state equation that agrees with the D18 bulk
    modulus: rho_s(p) = rho_D17(1 bar) * exp(int_{1 bar}^{p} dp'/E(p')), the integral by
    10-point Gauss–Legendre quadrature. The D17 fit is not used for storage because its slope
    implies a bulk modulus of ~25 GPa at 1 bar (19x the D18 value), which would make
    low-pressure chambers far too stiff. Over 0.1–200 MPa at 40 degC rho_s stays within 0.21 %
    of D17, which is D17's own fit error (0.2 %).

    Fits valid 0.1–200 MPa and 10–120 degC; below 0.001 bar the fits are held at that value.
    Below 0.1 bar a volume cavitates: its stored density follows a bulk modulus of 10 bar, so an
    expanding volume holds near 0.1 bar (vapour and released gas) instead of going into
    tension; a pseudo-cavitation law, not a two-phase model.
    The vapour pressure is not in the paper: 2 kPa at 40 degC is assumed, the order of
    magnitude of light mineral oils and diesel fuel (a few hundred Pa to a few kPa).
    """

    model_name = "iso4113"
    temperature = Parameter("K", "fluid temperature", default=313.15, min=283.15, max=393.15)
    vapour_pressure = Parameter("Pa", "vapour pressure p_v (assumed, see docstring)",
                                default=2e3, min=0)

    def rho(self, p: ca.SX) -> ca.SX:
        """The D17 density fit [kg/m^3]."""
        return _iso4113_functions()["rho"](p, self.sym["temperature"])

    def E(self, p: ca.SX) -> ca.SX:  # noqa: N802
        return _iso4113_functions()["E"](p, self.sym["temperature"])

    def rho_storage(self, p: ca.SX) -> ca.SX:
        return ca.exp(self.log_rho_storage(p))

    def log_rho_storage(self, p: ca.SX) -> ca.SX:
        return _iso4113_functions()["log_rho_storage"](p, self.sym["temperature"])

    def nu(self, p: ca.SX) -> ca.SX:
        return _iso4113_functions()["nu"](p, self.sym["temperature"])

    def p_v(self) -> ca.SX:
        return self.sym["vapour_pressure"]


@functools.cache
def _iso4113_functions() -> dict[str, ca.Function]:
    """D17–D19 as CasADi functions of (p [Pa], T [K]), built once: calling them on symbols
    inlines the expressions in one C++ call instead of rebuilding them in Python."""
    p, T = ca.SX.sym("p"), ca.SX.sym("T")
    t_c = T - 273.15

    def k(coefficients: list[float]) -> ca.SX:
        return sum(c * t_c**j for j, c in enumerate(coefficients))

    def fit(coefs: tuple, pressure: ca.SX) -> ca.SX:
        k1, k2, k3, k4 = (k(c) for c in coefs)
        pb = ca.fmax(pressure / _BAR, 1e-3)
        return k1 + (1 - ca.exp(-pb / k2)) * k3 * pb**k4

    def bulk(pressure: ca.SX) -> ca.SX:
        return fit(_K_E, pressure) * 1e6

    # below P_LOW a volume that keeps expanding fills with vapour and released gas: the
    # stored density then follows the tiny bulk modulus E_CAVITY, which holds the pressure
    # near P_LOW (a pseudo-cavitation law) instead of letting the liquid go into tension
    p_fit = ca.fmax(p, _P_LOW)
    half = (p_fit - _BAR) / 2
    integral = sum(w * half / bulk(_BAR + half * (x + 1)) for x, w in zip(_GAUSS_X, _GAUSS_W))
    # ln of the extension below P_LOW, a smooth softplus so that the capacitance changes
    # over a band of width _CAVITY_BAND rather than with a kink
    u = (_P_LOW - p) / _CAVITY_BAND
    cavity = -_CAVITY_BAND / _E_CAVITY * (ca.fmax(u, 0) + ca.log1p(ca.exp(-ca.fabs(u))))
    n1, n2, n3 = (k(c) for c in _K_NU)
    exprs = {
        "rho": fit(_K_RHO, p),
        "E": bulk(p_fit),
        "log_rho_storage": ca.log(fit(_K_RHO, ca.SX(_BAR))) + integral + cavity,
        "nu": (n1 + n2 * ca.fmax(p / _BAR, 1e-3) ** n3) * _MM2_S,
    }
    return {name: ca.Function(name, [p, T], [e]) for name, e in exprs.items()}
