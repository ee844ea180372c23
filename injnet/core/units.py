"""Quantities with units: YAML and the Python API accept "280 um", "140 MPa", "40 degC".

Everything inside injnet is SI. A bare number is taken as SI already. Parsing uses pint; the
registry is built once, when this module is imported.
"""

from __future__ import annotations

import math
import re

import pint

from .errors import CircuitError

_UREG = pint.UnitRegistry()
_POWER = re.compile(r"(?<=[A-Za-z])([23])\b")
_NUMBER = re.compile(r"^\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*(.*?)\s*$")


def _si_unit(unit: str) -> pint.Unit:
    return _UREG.Unit("dimensionless" if unit in ("", "1") else unit)


def to_si(value: object, unit: str) -> float:
    """Convert a number or a "number unit" string to a float in the SI unit ``unit``.

    ``unit`` is the SI unit the caller expects ("Pa", "m^3", "K", "1"). Raises CircuitError with a
    message naming the expected dimension when the string has the wrong one or is not a quantity.
    """
    if isinstance(value, bool):
        raise CircuitError(f"expected a number in {unit or '1'}, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if not isinstance(value, str):
        raise CircuitError(f"expected a number or a quantity string in {unit or '1'}, got {value!r}")
    match = _NUMBER.match(value)
    if not match:
        raise CircuitError(f"'{value}' is not a quantity: write a number then a unit, e.g. '140 MPa'")
    number, unit_text = float(match.group(1)), match.group(2)
    if not unit_text:
        return number
    unit_text = _POWER.sub(r"^\1", unit_text)  # "mm3" -> "mm^3", as engineers write it
    target = _si_unit(unit)
    try:
        quantity = _UREG.Quantity(number, unit_text)
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError, AssertionError,
            ValueError, TypeError, AttributeError) as err:
        raise CircuitError(f"unknown unit '{unit_text}' in '{value}'") from err
    if quantity.dimensionality != target.dimensionality:
        raise CircuitError(
            f"'{value}' has dimension {quantity.dimensionality}, expected {unit or '1'} "
            f"({target.dimensionality})"
        )
    return float(quantity.to(target).magnitude)


def engineering(value: float, unit: str) -> str:
    """``value`` (SI, in ``unit``) as an engineer writes it: "249 µm", "140 MPa", "40 mm³",
    "60°"; pressures below 1 MPa in bar, angles in degrees."""
    if unit in ("", "1"):
        return f"{value:.3g}"
    if unit == "rad":
        return f"{math.degrees(value):.3g}°"
    if unit == "Pa" and abs(value) < 1e6:
        return f"{value / 1e5:.3g} bar"
    if unit in ("m^2", "m^3") and abs(value) < 1e-2:  # areas and volumes in mm² and mm³
        power = int(unit[-1])
        return f"{float(f'{value * 1e3 ** power:.4g}'):g} mm{'²³'[power - 2]}"
    if value == 0:
        return f"0 {_UREG.Unit(unit):~P}"
    compact = _UREG.Quantity(value, unit).to_compact()
    return f"{float(f'{compact.magnitude:.4g}'):g} {compact.units:~P}"
