"""Engineering units for people: the unit each SI quantity is shown in, and its name.

Data stay SI everywhere; plots, sweep tables and metric columns convert on the way out, all
through this one table, so a pressure reads MPa and a lift mm on every figure and in every
file. A unit not in the table is shown as it is.
"""

from __future__ import annotations

from dataclasses import dataclass

import pint

from .units import _UREG, to_si


@dataclass(frozen=True)
class Shown:
    """How a quantity is shown: ``value_si * factor`` in ``unit``, called ``quantity``."""

    unit: str
    factor: float
    quantity: str

    def label(self) -> str:
        return f"{self.quantity} [{self.unit}]" if self.unit else self.quantity


# SI unit -> (engineering unit, factor, quantity)
_TABLE = {
    "Pa": ("MPa", 1e-6, "pressure"),
    "m": ("mm", 1e3, "position"),
    "m/s": ("m/s", 1.0, "velocity"),
    "kg/s": ("g/s", 1e3, "mass flow"),
    "m^3/s": ("mm³/ms", 1e6, "volume flow"),
    "kg": ("mg", 1e6, "mass"),
    "m^3": ("mm³", 1e9, "volume"),
    "m^2": ("mm²", 1e6, "area"),
    "N": ("N", 1.0, "force"),
    "A": ("A", 1.0, "current"),
    "V": ("V", 1.0, "voltage"),
    "s": ("µs", 1e6, "time"),
    "H": ("µH", 1e6, "inductance"),
    "Wb": ("mWb", 1e3, "magnetic flux"),
    "K": ("K", 1.0, "temperature"),
    "C": ("µC", 1e6, "charge"),
    "W": ("W", 1.0, "power"),
    "J": ("mJ", 1e3, "energy"),
    "1": ("", 1.0, "dimensionless"),
    "": ("", 1.0, "dimensionless"),
}


def shown(si_unit: str) -> Shown:
    """The engineering unit of a quantity whose SI unit is ``si_unit``."""
    unit, factor, quantity = _TABLE.get(si_unit, (si_unit, 1.0, si_unit or "value"))
    return Shown(unit, factor, quantity)


def shown_in(si_unit: str, unit: str) -> Shown:
    """``si_unit`` shown in a unit the user chose ("bar", "us", "mm^3"); a clear error when
    its dimension is not that of ``si_unit``."""
    factor = 1.0 / to_si(f"1 {unit}", si_unit)
    return Shown(unit, factor, shown(si_unit).quantity)


def times_second(si_unit: str) -> str:
    """The SI unit of the time integral of a quantity in ``si_unit`` ("kg/s" -> "kg",
    "m^3/s" -> "m^3"); "<unit>*s" when it is none of the table's."""
    product = _base(f"({si_unit or '1'})*s")
    for unit in _TABLE:
        if unit and _base(unit) == product:
            return unit
    return f"{si_unit}*s" if si_unit not in ("", "1") else "s"


def _base(unit: str) -> str:
    try:
        return f"{_UREG.Quantity(1, unit.replace('^', '**')).to_base_units().units:~C}"
    except (pint.errors.UndefinedUnitError, pint.errors.DefinitionSyntaxError):
        return unit
