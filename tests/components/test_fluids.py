"""Fluids against Table 2 (ISO 4113) evaluated here, and thermodynamic consistency."""

import math

import casadi as ca
import numpy as np
import pytest

from injnet.core.fluid import make_fluid

# Table 2 of EQUATIONS.md, typed in again here: p in bar, T in degC, rho kg/m3, E MPa, nu mm2/s.
TABLE2 = {
    "r1": [8.3636e2, -6.7753e-1], "r2": [1.5063e2, -2.4202e-1],
    "r3": [1.7784e-1, 1.4640e-3, 1.5402e-5], "r4": [7.8109e-1, -8.1893e-4],
    "e1": [1.7356e3, -1.0908e1, 2.2976e-2], "e2": [7.5540e1], "e3": [1.5050, -3.7603e-3],
    "e4": [9.4448e-1, 3.9441e-4],
    "n1": [6.4862, -1.5847e-1, 1.6342e-3, -6.0334e-6], "n2": [4.0435e-4, -2.3118e-6],
    "n3": [1.4346, -6.2288e-3, 3.3500e-5],
}


def table2(p_bar: float, t_c: float) -> dict[str, float]:
    k = {name: np.polyval(coef[::-1], t_c) for name, coef in TABLE2.items()}
    rho = k["r1"] + (1 - math.exp(-p_bar / k["r2"])) * k["r3"] * p_bar ** k["r4"]
    e_mpa = k["e1"] + (1 - math.exp(-p_bar / k["e2"])) * k["e3"] * p_bar ** k["e4"]
    nu = k["n1"] + k["n2"] * p_bar ** k["n3"]
    return {"rho": rho, "E": e_mpa * 1e6, "nu": nu * 1e-6, "c": math.sqrt(e_mpa * 1e6 / rho)}


def bound(model: str, **values):
    fluid = make_fluid(model, **values)
    fluid.bind({k: ca.SX(v) for k, v in fluid.values.items()})
    return fluid


def value(expr) -> float:
    return float(ca.evalf(expr))


@pytest.mark.parametrize("p_bar", [1.0, 1000.0])
def test_iso4113_matches_table2_at_40_degc(p_bar):
    fluid = bound("iso4113", temperature="40 degC")
    ref = table2(p_bar, 40.0)
    p = ca.SX(p_bar * 1e5)
    assert value(fluid.rho(p)) == pytest.approx(ref["rho"], rel=1e-9)
    assert value(fluid.E(p)) == pytest.approx(ref["E"], rel=1e-9)
    assert value(fluid.nu(p)) == pytest.approx(ref["nu"], rel=1e-9)
    assert value(fluid.c(p)) == pytest.approx(ref["c"], rel=1e-9)


def test_iso4113_magnitudes_are_those_of_a_calibration_oil():
    fluid = bound("iso4113", temperature="40 degC")
    p = ca.SX(1e5)
    assert 800 < value(fluid.rho(p)) < 830          # ~820 kg/m3 published for ISO 4113
    assert 2.0e-6 < value(fluid.nu(p)) < 2.9e-6     # 2.5 cSt class at 40 degC
    assert 1200 < value(fluid.c(p)) < 1350          # speed of sound ~1.3 km/s at 1 bar


def test_iso4113_viscosity_falls_with_temperature_and_rises_with_pressure():
    cold, hot = bound("iso4113", temperature="20 degC"), bound("iso4113", temperature="80 degC")
    p_low, p_high = ca.SX(1e5), ca.SX(1e8)
    assert value(cold.nu(p_low)) > value(hot.nu(p_low))
    assert value(cold.nu(p_high)) > value(cold.nu(p_low))


@pytest.mark.parametrize("p_bar", [1.0, 10.0, 100.0, 500.0, 1000.0, 2000.0])
def test_storage_density_has_the_bulk_modulus_of_the_fit(p_bar):
    """E = rho dp/drho of the state equation used for chambers, by central difference."""
    fluid = bound("iso4113", temperature="40 degC")
    p = p_bar * 1e5
    h = 1e-3 * p
    drho_dp = (value(fluid.rho_storage(ca.SX(p + h))) - value(fluid.rho_storage(ca.SX(p - h)))) / (2 * h)
    e_implied = value(fluid.rho_storage(ca.SX(p))) / drho_dp
    assert e_implied == pytest.approx(table2(p_bar, 40.0)["E"], rel=1e-5)
    # and it stays within the D17 fit error band (0.2 %, plus a margin of 0.05 %)
    assert value(fluid.rho_storage(ca.SX(p))) == pytest.approx(table2(p_bar, 40.0)["rho"],
                                                              rel=2.5e-3)


def test_constant_fluid_state_equation_inverts():
    fluid = bound("constant", density=830, bulk_modulus=1.5e9, viscosity=2.5e-6)
    for p in (1e5, 5e7, 2e8):
        rho = value(fluid.rho(ca.SX(p)))
        assert rho == pytest.approx(830 * math.exp((p - 1e5) / 1.5e9), rel=1e-12)
        assert value(fluid.p_from_rho(ca.SX(rho))) == pytest.approx(p, rel=1e-12)
