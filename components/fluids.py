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
_P_LOW = 1e4  # [Pa] 0.1 bar: D18 is held below it, the storage law's series starts there
_E_CAVITY = 1e6  # [Pa] bulk modulus of a cavitating volume below 0.1 bar
_CAVITATION = (_P_LOW, _BAR)  # [Pa] the ramp from E_CAVITY to the liquid's bulk modulus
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


# ISO 4113 coefficients, Table 2 of Dongiovanni & Coppo (D17–D20 in docs/equations.md):
# K_i = sum_j K_ij T^j, p in bar, T in degC.
_K_RHO = ([8.3636e2, -6.7753e-1], [1.5063e2, -2.4202e-1], [1.7784e-1, 1.4640e-3, 1.5402e-5],
          [7.8109e-1, -8.1893e-4])
_K_E = ([1.7356e3, -1.0908e1, 2.2976e-2], [7.5540e1], [1.5050, -3.7603e-3],
        [9.4448e-1, 3.9441e-4])
_K_NU = ([6.4862, -1.5847e-1, 1.6342e-3, -6.0334e-6], [4.0435e-4, -2.3118e-6],
         [1.4346, -6.2288e-3, 3.3500e-5])
# The liquid's storage law, precomputed (``_storage_coefficients``): a polynomial in
# x = ln(1 + p/_LAW_P_SCALE) mapped onto [-1, 1], with coefficients that are Chebyshev series
# in T. The map is linear in p well below _LAW_P_SCALE and logarithmic above, so the nodes
# stay dense where E bends (exp(-p/K_E2), K_E2 = 75 bar). With these ranges and degrees the
# law is within 1e-8 of the integral in ln rho and its implied E within 1e-5 of D18
# (tests/components/test_fluids.py checks both against a quadrature).
_LAW_P = (_P_LOW, 4e8)  # [Pa] 0.1 bar to twice the fit's upper end; E held beyond
_LAW_P_SCALE = 2e7  # [Pa]
_LAW_T = (283.15, 393.15)  # [K] the fit's range
_LAW_DEGREES = (16, 10)  # in x and in T
_CHEB, _POWERS = np.polynomial.chebyshev, np.polynomial.polynomial


class ISO4113(Fluid):
    """ISO 4113 calibration oil, pressure- and temperature-dependent (D17–D20, Table 2).

    rho(p, T), E(p, T) and nu(p, T) are the fits D17–D19 as published; c = sqrt(E/rho) (D20).
    Chambers store mass with ``rho_storage``, the state equation that agrees with the D18 bulk
    modulus: rho_s(p) = rho_D17(1 bar) * exp(int_{1 bar}^{p} dp'/E(p')). The D17 fit is not
    used for storage because its slope implies a bulk modulus of ~25 GPa at 1 bar (19x the D18
    value), which would make low-pressure chambers far too stiff. Over 0.1–200 MPa at 40 degC
    rho_s stays within 0.21 % of D17, which is D17's own fit error (0.2 %).
    The integral is precomputed once from D18 as a polynomial in ln(1 + p/200 bar) whose
    coefficients are Chebyshev series in T, so the temperature stays a symbol bound late: over
    0.1 bar–400 MPa and 10–120 degC it is within 1e-8 of the integral in ln rho, and the bulk
    modulus it implies, rho_s dp/drho_s, within 1e-5 of D18 (whose own fit error is 1.2 %).
    Everything that depends on T alone (the K_i, the series' coefficients) is built once per
    temperature symbol and shared by every volume and flow of the circuit.

    Fits valid 0.1–200 MPa and 10–120 degC; below 0.001 bar the fits are held at that value.
    ``E`` is the liquid's D18 throughout (held below 0.1 bar). The storage law holds E above
    400 MPa and, below the fit's range, lets a volume cavitate (``_cavitation``): from 1 bar to
    0.1 bar its bulk modulus falls from the liquid's to E_cav = 10 bar along a smooth ramp and
    stays at E_cav below, so an expanding volume holds near 0.1 bar (vapour and released gas)
    instead of going into tension; a pseudo-cavitation law, not a two-phase model. ln rho_s
    is C2 (up to a jump of 2e-20 Pa^-2 in its curvature at 0.1 bar, where the liquid's E is
    held) and |dE/dp| stays below 2 E_liquid / 0.9 bar, so that a volume passing into
    cavitation (an injector's sac while the needle lifts inside its seat) bends its pressure
    history over a fraction of a microsecond (~0.2 us for the sin^2 ramp of E this rational
    one replaced, whose slope peaked 27 % lower), which the step-size controller follows; the
    2 kPa band at 0.1 bar before both bent it within 10 ns.
    The vapour pressure is not in the paper: 2 kPa at 40 degC is assumed, the order of
    magnitude of light mineral oils and diesel fuel (a few hundred Pa to a few kPa).
    """

    model_name = "iso4113"
    valid_pressures = (1e5, 200e6)  # D17–D20: the fits are stated for 0.1–200 MPa
    temperature = Parameter("K", "fluid temperature", default=313.15, min=283.15, max=393.15)
    vapour_pressure = Parameter("Pa", "vapour pressure p_v (assumed, see docstring)",
                                default=2e3, min=0)

    def rho(self, p: ca.SX) -> ca.SX:
        """The D17 density fit [kg/m^3]."""
        return _fit(self._of_temperature(storage=False)["rho"], p)

    def E(self, p: ca.SX) -> ca.SX:  # noqa: N802
        return _fit(self._of_temperature(storage=False)["E"], ca.fmax(p, _P_LOW)) * 1e6

    def rho_storage(self, p: ca.SX) -> ca.SX:
        return ca.exp(self.log_rho_storage(p))

    def log_rho_storage(self, p: ca.SX) -> ca.SX:
        """The liquid's series less the cavitation ramp on 0.1 bar–400 MPa, continued beyond
        both ends with the slope there: E_cav (and the liquid's E) below, E held above."""
        parts = self._of_temperature()
        inside = ca.fmin(ca.fmax(p, _LAW_P[0]), _LAW_P[1])
        below, above = parts["slopes"]
        return (parts["ln_rho_bar"] + _POWERS.polyval(_law_x(inside), parts["series"])
                - _cavitation(inside, parts["cavitation"])
                + ca.fmin(p - _LAW_P[0], 0) * below + ca.fmax(p - _LAW_P[1], 0) * above)

    def nu(self, p: ca.SX) -> ca.SX:
        n1, n2, n3 = self._of_temperature(storage=False)["nu"]
        return (n1 + n2 * _power(ca.fmax(p / _BAR, 1e-3), n3)) * _MM2_S

    def p_v(self) -> ca.SX:
        return self.sym["vapour_pressure"]

    def _of_temperature(self, storage: bool = True) -> dict:
        """The parts that depend on T alone, built from the temperature symbol once: the
        tables of D17–D19, and with ``storage`` the storage law's parts too (they take a fit,
        made only where a model needs them: a density at 1 bar does not)."""
        T = self.sym["temperature"]
        known = self.__dict__
        if known.get("_tables", (None,))[0] is not T:
            known["_tables"] = (T, _temperature_tables(T))
            known.pop("_temperature_parts", None)
        tables = known["_tables"][1]
        if storage and "_temperature_parts" not in known:
            known["_temperature_parts"] = _temperature_parts(T, tables)
        return known["_temperature_parts"] if storage else tables


def _table(coefficients: tuple, T):
    """K_i(T) of Table 2 (T [K], a number or a CasADi expression)."""
    return [_POWERS.polyval(T - 273.15, row) for row in coefficients]


def _fit(k: list, p):
    """The form of D17 and D18 [kg/m^3, MPa] at p [Pa] (CasADi SX or DM), held below 0.001 bar."""
    k1, k2, k3, k4 = k
    pb = ca.fmax(p / _BAR, 1e-3)
    return k1 + (1 - ca.exp(-pb / k2)) * k3 * _power(pb, k4)


def _power(base, exponent):
    """base^exponent for base > 0 as exp(exponent ln base): a flow path's density and viscosity
    at its upstream pressure share the logarithm, and an exp costs a third of a pow()."""
    return ca.exp(exponent * ca.log(base))


def _temperature_tables(T: ca.SX) -> dict:
    """K_i(T) of D17–D19."""
    return {"rho": _table(_K_RHO, T), "E": _table(_K_E, T), "nu": _table(_K_NU, T)}


def _temperature_parts(T: ca.SX, tables: dict) -> dict:
    """The ``tables`` of T with ln rho_D17(1 bar), the storage series' coefficients in x and
    its slopes d/dp = 1/E at the ends of its range, the constants of the cavitation ramp."""
    parts = dict(tables)
    a = _storage_coefficients()
    y = (2 * T - sum(_LAW_T)) / (_LAW_T[1] - _LAW_T[0])
    series = np.empty(a.shape[1], dtype=object)  # object array: CasADi entries for polyval
    series[:] = [_CHEB.chebval(y, a[:, j]) for j in range(a.shape[1])]
    slope = _POWERS.polyder(a, axis=1)
    below, above = (_CHEB.chebval(y, _POWERS.polyval(x, slope.T)) * _law_dx_dp(end)
                    for x, end in zip((-1, 1), _LAW_P))
    cavitation = _cavitation_constants(_fit(parts["E"], _BAR) * 1e6)
    parts |= {"ln_rho_bar": ca.log(_fit(parts["rho"], _BAR)), "series": series,
              "slopes": (below + cavitation["extra"], above), "cavitation": cavitation}
    return parts


def _law_x(p):
    """x of the storage series at p [Pa] (CasADi or numpy)."""
    lo, hi = np.log1p(np.array(_LAW_P) / _LAW_P_SCALE)
    log1p = np.log1p if isinstance(p, np.ndarray) else ca.log1p
    return 2 / (hi - lo) * log1p(p * (1 / _LAW_P_SCALE)) - (lo + hi) / (hi - lo)


def _law_dx_dp(p):
    lo, hi = np.log1p(np.array(_LAW_P) / _LAW_P_SCALE)
    return 2 / ((hi - lo) * (_LAW_P_SCALE + p))


def _cavitation_constants(e_liquid: ca.SX) -> dict:
    """The numbers of ``_cavitation``, from the liquid's bulk modulus at 1 bar."""
    width = _CAVITATION[1] - _CAVITATION[0]
    total, root = e_liquid + _E_CAVITY, ca.sqrt(e_liquid * _E_CAVITY)
    share = (e_liquid - _E_CAVITY) / total
    c = {"per_t": width * (1 / e_liquid - 2 / total), "per_log": width * share / total,
         "per_atan": -width * share**2 / root, "a": total / root, "b": -_E_CAVITY / root}
    # zero at 1 bar (t = 1), where the denominator D(1) is the liquid's E
    c["offset"] = -(c["per_t"] + c["per_log"] * ca.log(e_liquid)
                    + c["per_atan"] * ca.atan(c["a"] + c["b"]))
    return c | {"e_liquid": e_liquid, "extra": 1 / _E_CAVITY - 1 / e_liquid}


def _cavitation(p: ca.SX, c: dict) -> ca.SX:
    """What a volume at p >= 0.1 bar lacks in ln rho_s against the liquid as it cavitates:
    int_p^{1 bar} beta dp', 0 from 1 bar up.

    beta = 1/E_b - 1/E_liquid is the compressibility added to the liquid's, with
    E_b = E_cav + (E_liquid - E_cav) S(t), S(t) = t^2 / (t^2 + (1 - t)^2), t = (p - 0.1 bar)/
    (0.9 bar), in the band 0.1–1 bar (E_liquid at 1 bar; E_b = E_cav below, where the storage
    law continues with the slope ``extra`` added): a volume that keeps expanding fills with
    vapour and released gas, and the tiny bulk modulus holds its pressure near 0.1 bar instead
    of letting the liquid go into tension. S is flat at both ends, so beta and its slope are
    continuous, and dE_b/dp stays below 2 E_liquid/0.9 bar (at t = 1/2). S is rational so
    that the integral is too: with D(t) = E_liquid t^2 + E_cav (1 - t)^2 and
    Sigma = E_liquid + E_cav, int dt (t^2 + (1 - t)^2)/D = 2t/Sigma + (E_liquid - E_cav)/Sigma
    (-ln D / Sigma + (E_liquid - E_cav)/Sigma atan((Sigma t - E_cav)/sqrt(E_liquid E_cav))
    / sqrt(E_liquid E_cav)): a logarithm and an arctangent, where a sin^2 ramp needs a sine, a
    cosine and an atan2 in every volume at every residual.
    """
    bottom, top = _CAVITATION
    t = (ca.fmin(p, top) - bottom) * (1 / (top - bottom))
    d = c["e_liquid"] * t**2 + _E_CAVITY * (1 - t) ** 2
    return (c["offset"] + c["per_t"] * t + c["per_log"] * ca.log(d)
            + c["per_atan"] * ca.atan(c["a"] * t + c["b"]))


@functools.cache
def _storage_coefficients() -> np.ndarray:
    """a[i, j] with ln rho_s(p, T) - ln rho_D17(1 bar, T) = sum_ij a_ij T_i(y) x^j, for
    x = ``_law_x(p)`` and y mapping ``_LAW_T`` linearly onto [-1, 1].

    At each Chebyshev node in T the integrand of the storage law in x, (dp/dx) / E(p) of D18,
    is interpolated by a Chebyshev series (it is smooth in x) and integrated term by term from
    1 bar; each coefficient is then interpolated in T. The series in x is stored as powers of
    x for Horner's rule (2 operations a degree): its power coefficients stay below 0.1, so
    nothing is lost to cancellation on [-1, 1].
    """
    lo, hi = np.log1p(np.array(_LAW_P) / _LAW_P_SCALE)
    degree_x, degree_t = _LAW_DEGREES
    nodes = _CHEB.chebpts1(degree_t + 1)
    rows = []
    for y in nodes:
        k = _table(_K_E, ((_LAW_T[1] - _LAW_T[0]) * y + sum(_LAW_T)) / 2)

        def integrand(x: np.ndarray, k: list = k) -> np.ndarray:
            p = _LAW_P_SCALE * np.expm1((lo + hi + x * (hi - lo)) / 2)
            bulk = np.array(_fit(k, ca.DM(p))).ravel() * 1e6
            return 1 / (bulk * _law_dx_dp(p))

        series = _CHEB.chebint(_CHEB.chebinterpolate(integrand, degree_x - 1))
        series[0] -= _CHEB.chebval(_law_x(np.array(_BAR)), series)
        rows.append(_CHEB.cheb2poly(series))
    return _CHEB.chebfit(nodes, np.array(rows), degree_t)
