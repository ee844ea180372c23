"""Declarations a component makes once: parameters, states and variables.

Everything else (YAML validation, ``injnet describe``, the catalogue, tolerances) is generated
from these. Each declaration learns its name from the class attribute it is assigned to.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace

import numpy as np

from .errors import CircuitError
from .units import ANY, same_dimension, si_unit_of, to_si


@dataclass(frozen=True)
class Table:
    """A table value(x) piecewise linear through (x_i, v_i), held constant outside; x is the
    time for a time table, or the abscissa of a curve parameter (its ``times`` then hold x)."""

    times: np.ndarray
    values: np.ndarray

    def __post_init__(self) -> None:
        if len(self.times) < 2 or np.any(np.diff(self.times) <= 0):
            raise CircuitError("a table needs at least two rows with strictly increasing first "
                               "column")


@dataclass(frozen=True)
class Ref:
    """A parameter bound to another one, written "@component.parameter" (e.g. a chamber's
    initial pressure that follows the rail pressure in a sweep), or "@name" for a parameter of
    the enclosing (sub)circuit. ``target`` is the dotted path as written; the circuit resolves
    it in its scope before the components are built."""

    target: str

    @staticmethod
    def parse(text: str) -> Ref:
        target = text.strip()[1:]
        if not target or not all(part.isidentifier() for part in target.split(".")):
            raise CircuitError(f"'{text}' is not a reference: write @component.parameter or "
                               "@parameter (a parameter of the enclosing circuit)")
        return Ref(target)


#: the largest magnitude of a parameter by its unit ("" any other): far beyond any injection
#: system, well inside what the integrator can work with (a 1e300 Pa rail made IDAS crawl)
_CEILING = {"Pa": 1e20, "N": 1e12, "m": 1e4, "s": 1e7, "kg": 1e6, "": 1e30}
#: the smallest positive value of a parameter that must be > 0 (a 5e-36 F capacitance did
#: the same)
_FLOOR = 1e-24


@dataclass(frozen=True)
class Parameter:
    """A parameter: SI unit, one-line description, default (None = required), allowed range.

    ``optional`` parameters may be left out (they select a variant of the model);
    ``table`` parameters also accept a time table ``[[t0, v0], [t1, v1], ...]``.
    ``curve`` parameters are a table against another quantity, whose SI unit ``curve`` names
    (e.g. a discharge coefficient against lift, ``curve="m"``); the component evaluates them.
    ``unit=ANY`` (and ``curve=ANY``) take a quantity of any dimension, converted to its SI
    unit (a constant signal of "140 MPa"; a map's values); ``units_of`` says which.
    ``array`` parameters are a list (1) or a list of lists (2) of numbers: a map's grid,
    compiled in as constants like curves.
    ``exclusive_min`` makes ``min`` a strict bound (e.g. a volume must be > 0).
    ``choices`` restricts the value to a few numbers (an orientation of +1 or -1); it is
    checked wherever a value is converted, so a late-bound override cannot slip past it.
    ``structural`` parameters shape the equations (a number of cells): they are numbers at
    compile time, and changing one compiles the circuit anew.
    """

    unit: str
    description: str
    default: float | None = None
    min: float | None = None
    max: float | None = None
    exclusive_min: bool = False
    optional: bool = False
    table: bool = False
    curve: str | None = None
    choices: tuple[float, ...] | None = None
    structural: bool = False
    array: int = 0
    name: str = field(default="", compare=False)

    def __set_name__(self, owner: type, name: str) -> None:
        object.__setattr__(self, "name", name)

    @property
    def required(self) -> bool:
        return self.default is None and not self.optional

    def range_text(self) -> str:
        if self.choices is not None:
            return "one of " + ", ".join(f"{c:+g}" for c in self.choices)
        lo = "" if self.min is None else f"{'>' if self.exclusive_min else '>='} {self.min:g}"
        hi = "" if self.max is None else f"<= {self.max:g}"
        return " and ".join(t for t in (lo, hi) if t)

    def convert(self, raw: object) -> float | Table | Ref | np.ndarray:
        """The SI value of ``raw`` (number, quantity string, table, array, or "@comp.param"
        reference), range-checked."""
        if isinstance(raw, Ref):
            return raw
        if isinstance(raw, str) and raw.strip().startswith("@"):
            if self.curve:
                raise CircuitError(f"a curve takes a table [[x, value], ...], not a reference "
                                   f"('{raw}')")
            if self.array:
                raise CircuitError(f"a grid takes its values [...], not a reference ('{raw}')")
            return Ref.parse(raw)
        if self.array:
            return self._convert_array(raw)
        if isinstance(raw, Table) and (self.table or self.curve):
            return raw
        if (self.table or self.curve) and isinstance(raw, (list, tuple)):
            return self._convert_table(raw)
        if self.curve:
            x_unit = "any unit" if self.curve == ANY else self.curve
            raise CircuitError(f"expected a curve [[x0 ({x_unit}), v0], [x1, v1], ...]")
        value = to_si(raw, self.unit)
        self.check_range(value)
        return value

    def check_range(self, value: float) -> None:
        ceiling = _CEILING.get(self.unit, _CEILING[""])
        if np.isfinite(value) and abs(value) > ceiling:
            unit = "" if self.unit in ("", "1", ANY) else f" {self.unit}"
            raise CircuitError(f"value {value:g}{unit} is beyond any physical use (at most "
                               f"{ceiling:g}{unit} in magnitude)")
        if self.exclusive_min and self.min == 0 and 0 < value < _FLOOR:
            raise CircuitError(f"value {value:g} {self.unit} is too small to compute with (a "
                               f"positive value must be at least {_FLOOR:g})")
        if self.choices is not None and value not in self.choices:
            raise CircuitError(f"value {value:g} is not one of "
                               f"{', '.join(f'{c:+g}' for c in self.choices)}")
        low_bad = self.min is not None and (
            value <= self.min if self.exclusive_min else value < self.min)
        if low_bad or (self.max is not None and value > self.max) or not np.isfinite(value):
            unit = "" if self.unit in ("", "1", ANY) else f" {self.unit}"
            raise CircuitError(f"value {value:g}{unit} is out of range: must be {self.range_text()}")

    def _convert_table(self, rows: list | tuple) -> Table:
        if not all(isinstance(r, (list, tuple)) and len(r) == 2 for r in rows):
            raise CircuitError("a table is a list of [x, value] pairs")
        x_unit = self.curve or "s"
        _one_dimension([t for t, _ in rows], x_unit, "first column")
        _one_dimension([v for _, v in rows], self.unit, "values")
        times = np.array([to_si(t, x_unit) for t, _ in rows])
        values = np.array([to_si(v, self.unit) for _, v in rows])
        for v in values:
            self.check_range(float(v))
        return Table(times, values)

    def _convert_array(self, raw: object) -> np.ndarray:
        shape = "a list of numbers" if self.array == 1 else "a list of rows (lists of numbers)"
        flat: list[object] = []
        if not isinstance(raw, (list, tuple, np.ndarray)) or not len(raw):
            raise CircuitError(f"expected {shape}, got {str(raw)[:40]!r}")
        if self.array == 1:
            flat = list(raw)
        else:
            rows = list(raw)
            if not all(isinstance(r, (list, tuple, np.ndarray)) for r in rows) or \
                    len({len(r) for r in rows}) != 1 or not len(rows[0]):
                raise CircuitError(f"expected {shape} of one length each")
            flat = [v for r in rows for v in r]
        if any(isinstance(v, (list, tuple, dict)) for v in flat):
            raise CircuitError(f"expected {shape}, got a nested value")
        _one_dimension(flat, self.unit, "entries")
        values = np.array([to_si(v, self.unit) for v in flat], dtype=float)
        for v in values:
            self.check_range(float(v))
        return values if self.array == 1 else values.reshape(len(raw), -1)

    def units_of(self, raw: object) -> tuple[str | None, str | None]:
        """The SI units a value of a generic parameter (``unit`` or ``curve`` ``ANY``) is
        written in: (of its values, of a curve's abscissa); None where it is bare numbers."""
        if isinstance(raw, (list, tuple, np.ndarray)):
            if self.curve or self.table:
                rows = [r for r in raw if isinstance(r, (list, tuple)) and len(r) == 2]
                return (_unit_written([v for _, v in rows]) if self.unit == ANY else None,
                        _unit_written([t for t, _ in rows]) if self.curve == ANY else None)
            flat = [v for r in raw for v in (r if isinstance(r, (list, tuple)) else [r])]
            return (_unit_written(flat) if self.unit == ANY else None), None
        return (_unit_written([raw]) if self.unit == ANY else None), None

    def specialised(self, unit: str | None, x_unit: str | None = None) -> Parameter:
        """This declaration with a generic unit replaced by the one a value was given in."""
        changes = {k: v for k, v in (("unit", unit), ("curve", x_unit))
                   if v is not None and getattr(self, k) == ANY}
        if not changes:
            return self
        return replace(self, **changes)


def _unit_written(values: list[object]) -> str | None:
    """The SI unit of the first value written with a unit (None: bare numbers only)."""
    for v in values:
        if isinstance(v, str) and _has_unit(v):
            return si_unit_of(v)
    return None


def _has_unit(text: str) -> bool:
    return bool(re.sub(r"^\s*[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", "", text).strip())


def _one_dimension(values: list[object], unit: str, what: str) -> None:
    """Values of a generic quantity (``ANY``) given with units must share one dimension."""
    if unit != ANY:
        return
    units = [(v, si_unit_of(v)) for v in values if isinstance(v, str) and _has_unit(v)]
    for v, u in units[1:]:
        if not same_dimension(u, units[0][1]):
            raise CircuitError(f"the {what} mix dimensions: '{units[0][0]}' and '{v}' (give "
                               "them in units of one quantity)")


def index_range(spec: str, structural: dict[str, float]) -> range:
    """The indices of an indexed declaration: "0..N", "1..N-1" (ends included), with N a
    structural parameter of the component."""
    def bound(text: str) -> int:
        match = _BOUND.match(text.strip())
        if not match:
            raise ValueError(f"bad index bound '{text}' (write e.g. 0, N, N-1)")
        name, sign, offset = match.groups()
        base = int(structural[name]) if name and not name.isdigit() else int(name or 0)
        return base + (int(offset) if sign == "+" else -int(offset) if sign == "-" else 0)

    low, _, high = spec.partition("..")
    return range(bound(low), bound(high) + 1)


_BOUND = re.compile(r"^([A-Za-z_]\w*|\d+)?\s*(?:([-+])\s*(\d+))?$")


@dataclass(frozen=True)
class _Unknown:
    """Shared fields of what a component solves for: unit, description, nominal magnitude (it
    scales the tolerance), start value and, for an indexed family, its index range. A generic
    block's own quantity (a PID's integrator) names the signal port whose unit it takes
    (``like``); its declared ``unit`` is then ANY. With ``when`` (the name of a structural
    parameter), it exists only when that parameter is not zero (a model option that adds
    states, as a pipe's unsteady friction does)."""

    unit: str
    description: str
    nominal: float = 1.0
    start: float | str = 0.0
    indices: str | None = None
    like: str | None = None
    when: str | None = None
    name: str = field(default="", compare=False)

    def __set_name__(self, owner: type, name: str) -> None:
        object.__setattr__(self, "name", name)

    def column(self, index: int | None = None) -> str:
        return self.name if index is None else f"{self.name}[{index}]"


@dataclass(frozen=True)
class State(_Unknown):
    """A differential state owned by a component; its derivative is set with
    ``s.der.<name> = expr`` (``s.der.<name>[k] = expr`` for an indexed family).

    ``start`` is a number or the name of a parameter giving the initial value.
    """


@dataclass(frozen=True)
class Variable(_Unknown):
    """An output of a component: it must be defined by assignment in ``equations``
    (``s.<name> = expr``); a variable never assigned is an error.
    """


@dataclass(frozen=True)
class Unknown(_Unknown):
    """An algebraic unknown of a component: fixed by its residuals (``s.residual``), by the node
    equations of its ports (a source's current), or by an assignment. ``start`` guesses it for
    the consistent initialisation.
    """
