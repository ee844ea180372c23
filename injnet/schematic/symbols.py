"""The symbols: the geometry of each kind of ISO 1219-1 symbol, and a component's label.

A component type names the *kind* of its symbol and the parameters its label shows
(``Component.symbol``, a ``Symbol``; a type without one gets a labelled box and its given
parameters); the drawing code is all here. The geometry of a kind is a list of primitives in millimetres,
local to the symbol body (origin at its centre, y pointing down), built for the sides the
layout gave its ports: the renderer only translates and strokes them.

Conventions: hydraulic symbols after ISO 1219-1 (pump/source circle with a filled triangle,
open tank, throttle arcs, ball or cone on a seat, accumulator-like capsule, cylinder with rod,
solenoid box with a diagonal, pressure gauge); mechanical parts after the usual mechanics
sketch (mass block, zigzag spring, dashpot, end stop, hatched frame); electrical parts after
IEC 60617 (resistor box, coil humps, plate capacitor, earth); magnetic parts as filled flux
tubes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ..core.component import Component
from ..core.declarations import Parameter, Ref, Table
from ..core.units import ANY, engineering

Point = tuple[float, float]


@dataclass(frozen=True)
class Stroke:
    """A polyline (closed if ``closed``), drawn with the body line or filled."""

    points: tuple[Point, ...]
    closed: bool = False
    fill: str | None = None  # None, "black", "grey", "white"
    width: float = 1.0  # relative to the body line
    dashed: bool = False


@dataclass(frozen=True)
class Circle:
    center: Point
    radius: float
    fill: str | None = None


@dataclass(frozen=True)
class Glyph:
    """A short text inside a symbol (the "m" of a mass, a block's port names, "PID")."""

    at: Point
    text: str
    align: str = "center"  # or "left", "right": which end of the text sits at ``at``
    scale: float = 1.0  # of the symbol text size


Primitive = Stroke | Circle | Glyph


@dataclass(frozen=True)
class Kind:
    """A symbol: body size [mm], the function drawing it for given port positions, and how
    far its outline reaches sideways (the renderer runs each wire on to it)."""

    width: float
    height: float
    draw: Callable[[float, float, dict[str, Point]], list[Primitive]]
    reach: float | None = None  # half-width of the drawn outline; None: the whole body
    inline: bool = False  # a two-terminal part drawn from one end to the other (a spring)

    def outline(self, width: float) -> float:
        """Half-width of the drawn outline of a body ``width`` wide."""
        return width / 2 if self.reach is None else self.reach


def _box(w: float, h: float, fill: str | None = None, width: float = 1.0) -> Stroke:
    return Stroke(((-w / 2, -h / 2), (w / 2, -h / 2), (w / 2, h / 2), (-w / 2, h / 2)),
                  closed=True, fill=fill, width=width)


def _arc(cx: float, cy: float, r: float, start: float, stop: float, n: int = 14) -> tuple:
    """Points on a circular arc, angles in degrees (y down: 90 deg points down)."""
    return tuple((cx + r * math.cos(math.radians(start + (stop - start) * k / n)),
                  cy + r * math.sin(math.radians(start + (stop - start) * k / n)))
                 for k in range(n + 1))


def _through(w: float) -> Stroke:
    return Stroke(((-w / 2, 0), (w / 2, 0)))


def _side(ports: dict[str, Point], names: tuple[str, ...], default: float) -> float:
    """-1 if the first named port present sits on the left, +1 on the right."""
    for name in names:
        if name in ports:
            return -1.0 if ports[name][0] < 0 else 1.0
    return default


def _source(w, h, ports):
    s = _side(ports, ("port",), 1.0)
    r = 4.0
    tip = (s * r * 0.95, 0.0)
    return [Circle((0, 0), r), Stroke((tip, (s * 0.8, -2.2), (s * 0.8, 2.2)), closed=True,
                                      fill="black")]


def _flow_source(w, h, ports):
    return [*_source(w, h, ports), Stroke(((-3.5, 3.5), (3.5, -3.5)), width=0.8),
            Stroke(((3.5, -3.5), (1.6, -3.2), (3.2, -1.6)), closed=True, fill="black")]


def _tank(w, h, ports):
    s = _side(ports, ("port",), -1.0)
    return [Stroke(((s * w / 2, 0), (0, 0), (0, 3.2))),
            Stroke(((-4, 0.8), (-4, 4), (4, 4), (4, 0.8)), width=1.2)]


def _orifice(w, h, ports, variable: bool = False):
    out = [_through(w), Stroke(_arc(0, -5.2, 4.0, 45, 135)), Stroke(_arc(0, 5.2, 4.0, -45, -135))]
    if variable:
        out += [Stroke(((-3.6, 3.6), (3.6, -3.6)), width=0.8),
                Stroke(((3.6, -3.6), (1.6, -3.3), (3.3, -1.6)), closed=True, fill="black")]
    return out


def _laminar(w, h, ports):
    # a long narrow passage: two close walls along the line
    return [_through(w), Stroke(((-4, -1.3), (4, -1.3)), width=1.4),
            Stroke(((-4, 1.3), (4, 1.3)), width=1.4)]


def _seat(o: float) -> Stroke:
    """The V of a valve seat, its apex upstream and opening towards ``o`` (ISO 1219)."""
    return Stroke(((o * 2.0, -3.4), (-o * 2.4, 0), (o * 2.0, 3.4)), width=1.2)


def _actuated(ports) -> list[Primitive]:
    """The dashed stub of a valve's mechanical actuation, to its flange port."""
    if "flange" not in ports:
        return []
    x, y = ports["flange"]
    return [Stroke(((x, y), (x * 0.55, y), (x * 0.55, 0), (0, 0)), dashed=True, width=0.7)]


def _seated(w: float, o: float, closer: list[Primitive], far: float) -> list[Primitive]:
    """A seat opening towards ``o`` with its closing element, the line through both."""
    return [Stroke(((-o * w / 2, 0), (-o * 2.4, 0))), Stroke(((o * far, 0), (o * w / 2, 0))),
            _seat(o), *closer]


def _ball_valve(w, h, ports):
    o = -_side(ports, ("a",), -1.0)  # the seat opens away from a, towards b
    return [*_seated(w, o, [Circle((o * 0.55, 0), 1.8, fill="white")], 2.35), *_actuated(ports)]


def _cone_valve(w, h, ports):
    o = -_side(ports, ("a",), -1.0)
    cone = Stroke(((-o * 1.0, 0), (o * 2.8, -2.2), (o * 2.8, 2.2)), closed=True, fill="white")
    return [*_seated(w, o, [cone], 2.8), *_actuated(ports)]


def _plate_valve(w, h, ports):
    s = _side(ports, ("a",), -1.0)
    return [Stroke(((-w / 2, 0), (w / 2, 0))),
            Stroke(((-s * 1.2, -3.2), (-s * 1.2, -1.0)), width=1.2),
            Stroke(((-s * 1.2, 3.2), (-s * 1.2, 1.0)), width=1.2),
            Stroke(((s * 0.2, -2.6), (s * 0.2, 2.6)), width=2.2), *_actuated(ports)]


def _chamber(w, h, ports, gauge: bool = False):
    r = 3.0
    top = -h / 2 + (6.0 if gauge else 0.0)
    outline = (*_arc(0, top + r, r, 180, 360), *_arc(0, h / 2 - r, r, 0, 180))
    out: list[Primitive] = [Stroke(outline, closed=True, width=1.1)]
    if gauge:  # ISO 1219 pressure gauge on the chamber: where the result is reported
        gy = -h / 2 + 2.6
        out += [Stroke(((0, gy + 2.4), (0, top))), Circle((0, gy), 2.4, fill="white"),
                Stroke(((-1.5, gy + 1.5), (1.5, gy - 1.5)), width=0.7),
                Stroke(((1.5, gy - 1.5), (0.4, gy - 1.1), (1.1, gy - 0.4)), closed=True,
                       fill="black")]
    return out


def _gauge(w, h, ports):
    """ISO 1219 pressure gauge: a circle with a needle arrow, on its line from the port."""
    s = _side(ports, ("port",), -1.0)
    r = 3.0
    return [Stroke(((s * w / 2, 0), (s * r, 0))), Circle((0, 0), r, fill="white"),
            Stroke(((-1.9, 1.9), (1.9, -1.9)), width=0.7),
            Stroke(((1.9, -1.9), (0.6, -1.4), (1.4, -0.6)), closed=True, fill="black")]


def _piston(w, h, ports):
    s = _side(ports, ("flange",), 1.0)  # the rod leaves towards the flange, at its height
    rod = ports["flange"][1] if "flange" in ports else 0.0
    # fluid on the rod side (both wires on one side): the piston sits at the far end
    plate = -s * (3.0 if _side(ports, ("port",), -s) == s else 0.5)
    return [_box(9, 8, width=1.1), Stroke(((plate, -4), (plate, 4)), width=2),
            Stroke(((plate, rod), (s * w / 2, rod)), width=1.6)]


def _pipe(w, h, ports):
    return [_through(w), Stroke(((-6, -1.6), (6, -1.6)), width=1.1),
            Stroke(((-6, 1.6), (6, 1.6)), width=1.1), Stroke(((-6, -1.6), (-6, 1.6)), width=0.7),
            Stroke(((6, -1.6), (6, 1.6)), width=0.7)]


def _mass(w, h, ports):
    return [_box(8, 6, fill="grey", width=1.2), Glyph((0, 0), "m")]


def _spring(w, h, ports):
    zig = [(-w / 2, 0), (-4, 0)]
    zig += [(-4 + 8 * (k + 0.5) / 6, -2.5 if k % 2 == 0 else 2.5) for k in range(6)]
    return [Stroke((*zig, (4, 0), (w / 2, 0)))]


def _damper(w, h, ports):
    return [Stroke(((-w / 2, 0), (-1, 0))), Stroke(((-1, -2.2), (-1, 2.2)), width=1.6),
            Stroke(((3.5, -3), (-2.5, -3), (-2.5, 3), (3.5, 3))), Stroke(((3.5, -3), (3.5, 3))),
            Stroke(((3.5, 0), (w / 2, 0)))]


def _stop(w, h, ports):
    return [Stroke(((-w / 2, 0), (-1.2, 0))), Stroke(((-1.2, -3), (-1.2, 3)), width=1.8),
            Stroke(((1.2, -3), (1.2, 3)), width=1.8), Stroke(((1.2, 0), (w / 2, 0)))]


def _rod(w, h, ports):
    return [Stroke(((-w / 2, 0), (w / 2, 0))), _box(9, 2.2, fill="grey")]


def _frame(w, h, ports):
    s = _side(ports, ("flange", "m", "pin"), 1.0)
    out: list[Primitive] = [Stroke(((s * w / 2, 0), (0, 0))), Stroke(((0, -3.5), (0, 3.5)), width=1.4)]
    out += [Stroke(((0, -3 + 1.5 * k), (-s * 1.6, -1.8 + 1.5 * k)), width=0.7) for k in range(5)]
    return out


def _force(w, h, ports, text: str = "F"):
    s = _side(ports, ("flange",), 1.0)
    return [Stroke(((-s * 4, 0), (s * w / 2, 0))),
            Stroke(((s * 3.5, 0), (s * 1.5, -1.4), (s * 1.5, 1.4)), closed=True, fill="black"),
            Glyph((-s * 1.5, -2.6), text)]


def _solenoid(w, h, ports):
    return [_box(8, 8, width=1.1), Stroke(((-4, 4), (4, -4)))]


def _piezo(w, h, ports):
    return [_box(8, 8, width=1.1), *(Stroke(((-3 + 1.2 * k, -4), (-3 + 1.2 * k, 4)), width=0.6)
                                     for k in range(6))]


def _coil(w, h, ports):
    """A winding between its pins; a coil that also has magnetic ports (an electromagnetic
    converter) shows its iron core above the winding, joined to them."""
    loops: list[Point] = []
    for k in range(4):
        loops += _arc(-3 + 2 * k, 0, 1.0, 180, 360, 8)
    out: list[Primitive] = [Stroke(loops)]
    ends = {"p": (-4.0, 0.0), "n": (4.0, 0.0)}
    if {"p", "n"} <= set(ports) and ports["p"][0] > 0 > ports["n"][0]:
        ends = {"p": (4.0, 0.0), "n": (-4.0, 0.0)}
    if not ({"m_p", "m_n"} & set(ports)):
        return [*out, *(_lead(ports[p], ends[p]) for p in ends if p in ports)]
    out.append(Stroke(((-4, -2.8), (4, -2.8)), width=2.2))
    for port in ("m_p", "m_n"):
        if port in ports:
            x, y = ports[port]
            out.append(_lead((x, y), (math.copysign(4.0, x), -2.8)))
    return [*out, *(_lead(ports[p], ends[p]) for p in ends if p in ports)]


def _lead(port: Point, end: Point) -> Stroke:
    """A wire inside a symbol from a port to the terminal it belongs to: across, then up or
    down."""
    return Stroke((port, (end[0], port[1]), end), width=0.8)


def _resistor(w, h, ports):
    return [_through(w), _box(7, 2.6, fill="white")]


def _capacitor(w, h, ports):
    return [Stroke(((-w / 2, 0), (-0.8, 0))), Stroke(((-0.8, -3), (-0.8, 3)), width=1.6),
            Stroke(((0.8, -3), (0.8, 3)), width=1.6), Stroke(((0.8, 0), (w / 2, 0)))]


def _voltage_source(w, h, ports):
    return [_through(w), Circle((0, 0), 3.5, fill="white"), Stroke(((0, -3.5), (0, 3.5)))]


def _current_source(w, h, ports):
    return [_through(w), Circle((0, 0), 3.5, fill="white"), Stroke(((-3.5, 0), (3.5, 0))),
            Stroke(((0, -3.5), (0, 3.5)))]


def _driver(w, h, ports):
    pulse = ((-4, 2), (-3, 2), (-3, -2.6), (-1.6, -2.6), (-1.6, -1.2), (2.6, -1.2), (2.6, 2),
             (4, 2))
    return [_box(11, 7, width=1.1), Stroke(pulse, width=0.8)]


def _earth(w, h, ports):
    s = _side(ports, ("pin", "m"), 1.0)
    return [Stroke(((s * w / 2, 0), (0, 0), (0, 1))), Stroke(((-3, 1), (3, 1)), width=1.2),
            Stroke(((-2, 2.2), (2, 2.2)), width=1.2), Stroke(((-1, 3.4), (1, 3.4)), width=1.2)]


def _flux_tube(w, h, ports):
    return [_through(w), _box(7, 3, fill="grey")]


def _air_gap(w, h, ports):
    return [Stroke(((-w / 2, 0), (-1, 0))), _box(1.2, 6, fill="grey"),
            Stroke(((1, 0), (w / 2, 0))), Stroke(((1.8, -3), (1.8, 3)), width=2.0)]


# --- control blocks (signal domain): a box with its function, as in control diagrams ----
_CONTROL_W, _CONTROL_H = 12.0, 9.0
#: short names of signal ports drawn inside a block (setpoint and process value, map axes)
_PORT_TAGS = {"setpoint": "SP", "measurement": "PV", "u1": "1", "u2": "2", "u3": "3",
              "u4": "4"}


def _tags(ports: dict[str, Point], w: float) -> list[Primitive]:
    """The short names of a block's tagged ports, just inside its edge."""
    return [Glyph((math.copysign(w / 2 - 0.7, x), y), _PORT_TAGS[port],
                  "right" if x > 0 else "left", 0.8)
            for port, (x, y) in ports.items() if port in _PORT_TAGS]


def _sketch(points: tuple[Point, ...], width: float = 0.9) -> Stroke:
    """A curve drawn in a block, in a unit square (0..1, y up) mapped onto the box."""
    sx, sy = _CONTROL_W * 0.62, _CONTROL_H * 0.62
    return Stroke(tuple((sx * (x - 0.5), -sy * (y - 0.5)) for x, y in points), width=width)


def _axes() -> list[Primitive]:
    return [_sketch(((0, 1.05), (0, 0), (1.05, 0)), 0.5)]


def _function_box(*inside: Callable[[], list[Primitive]] | str):
    """A control block: a box with a text ("PID", "min") or sketches of its function."""
    def draw(w, h, ports):
        out: list[Primitive] = [_box(w, h, fill="white", width=1.1)]
        for item in inside:
            out += [Glyph((0, 0), item, scale=1.25)] if isinstance(item, str) else item()
        return [*out, *_tags(ports, w)]
    return draw


def _circle_block(text: str):
    """A summing or multiplying point: a circle with its operator."""
    def draw(w, h, ports):
        return [Circle((0, 0), 3.6, fill="white"), Glyph((0, 0.1), text, scale=1.5),
                *_tags(ports, 7.2)]
    return draw


def _gain(w, h, ports):
    """A gain: the triangle of control diagrams, pointing from its input to its output."""
    s = _side(ports, ("y",), 1.0)
    return [Stroke(((-s * w / 2, -h / 2), (s * w / 2, 0), (-s * w / 2, h / 2)), closed=True,
                   fill="white", width=1.1), Glyph((-s * w / 8, 0), "K", scale=1.2)]


_CURVES = {
    "level": lambda: [*_axes(), _sketch(((0, 0.6), (1, 0.6)), 1.2)],
    "step": lambda: [*_axes(), _sketch(((0, 0.15), (0.4, 0.15), (0.4, 0.85), (1, 0.85)), 1.2)],
    "ramp": lambda: [*_axes(), _sketch(((0, 0.15), (0.25, 0.15), (0.75, 0.85), (1, 0.85)), 1.2)],
    "sine": lambda: [*_axes(), _sketch(tuple((x / 16, 0.5 + 0.35 * math.sin(2 * math.pi * x / 16))
                                            for x in range(17)), 1.2)],
    "table": lambda: [*_axes(), _sketch(((0, 0.2), (0.3, 0.8), (0.55, 0.55), (0.8, 0.7),
                                         (1, 0.3)), 1.2)],
    "cycle": lambda: [*_axes(), _sketch(((0, 0.1), (0.15, 0.75), (0.3, 0.1), (0.5, 0.1),
                                         (0.65, 0.75), (0.8, 0.1), (1, 0.1)), 1.2)],
    "curve": lambda: [*_axes(), _sketch(tuple((x / 8, 0.1 + 0.8 * math.sqrt(x / 8))
                                               for x in range(9)), 1.2)],
    "family": lambda: [*_axes(), *(_sketch(tuple((x / 8, b + (0.85 - b) * (x / 8) ** 1.5)
                                                   for x in range(9)), 0.9)
                                   for b in (0.1, 0.35, 0.6))],
    "limits": lambda: [*_axes(), _sketch(((0, 0.2), (0.3, 0.2), (0.7, 0.8), (1, 0.8)), 1.2)],
    "slew": lambda: [*_axes(), Stroke(((-2.2, 2.5), (-2.2, -2.5), (3.7, -2.5)), width=0.6,
                                      dashed=True),
                     _sketch(((0, 0.1), (0.2, 0.1), (0.7, 0.9), (1, 0.9)), 1.2)],
    "lag": lambda: [*_axes(), _sketch(tuple((x / 10, 0.85 * (1 - math.exp(-3.5 * x / 10)))
                                             for x in range(11)), 1.2)],
}


def _leads(w: float, reach: float) -> list[Primitive]:
    """The line of an in-line instrument, from each end to its body."""
    return [Stroke(((-w / 2, 0), (-reach, 0))), Stroke(((reach, 0), (w / 2, 0)))]


def _line_arrow(s: float, length: float = 2.2) -> list[Primitive]:
    """An open arrow along the line, pointing to +x (s = 1) or -x."""
    return [Stroke(((-s * length, 0), (s * length, 0))),
            Stroke(((s * (length - 1.1), -1.0), (s * length, 0), (s * (length - 1.1), 1.0)))]


def _meter(text: str, inline: bool):
    """A measuring instrument (IEC 60617 ammeter, voltmeter): a circle with its letter, on
    its line (in-line) or beside it."""
    def draw(w, h, ports):
        out: list[Primitive] = [Circle((0, 0), 3.2, fill="white"), Glyph((0, 0), text, scale=1.2)]
        return [*_leads(w, 3.2), *out] if inline else out
    return draw


def _flow_meter(w, h, ports):
    """ISO 1219-1 flow meter: a circle on the line, an arrow through it in the flow sense."""
    s = -_side(ports, ("a",), -1.0)
    return [*_leads(w, 3.2), Circle((0, 0), 3.2, fill="white"), *_line_arrow(s)]


def _controlled(current: bool):
    """IEC 60617 controlled (dependent) source: a diamond, with an arrow (current) or + and -
    (voltage)."""
    def draw(w, h, ports):
        s = -_side(ports, ("p",), -1.0)
        out: list[Primitive] = [*_leads(w, 3.6), Stroke(((-3.6, 0), (0, -3.6), (3.6, 0), (0, 3.6)),
                                                        closed=True, fill="white", width=1.1)]
        if current:  # the current leaves the source at n
            return [*out, *_line_arrow(s, 1.7)]
        return [*out, Glyph((-s * 1.6, 0), "+", scale=0.9), Glyph((s * 1.6, 0), "−", scale=0.9)]
    return draw

# --- the library's assemblies (ISO 1219-1) ------------------------------------------------
def _zigzag(start: Point, end: Point, amplitude: float = 1.3, n: int = 6) -> Stroke:
    """A spring between two points: a zigzag across the line joining them."""
    (x0, y0), (x1, y1) = start, end
    length = math.hypot(x1 - x0, y1 - y0)
    ux, uy = (x1 - x0) / length, (y1 - y0) / length
    points = [start]
    for k in range(n):
        t, side = (k + 0.5) / n, amplitude if k % 2 == 0 else -amplitude
        points.append((x0 + ux * t * length - uy * side, y0 + uy * t * length + ux * side))
    return Stroke((*points, end))


def _arrow_head(tip: Point, towards: Point, size: float = 1.3) -> Stroke:
    """A filled arrow head at ``tip``, pointing away from ``towards``."""
    (x, y), (fx, fy) = tip, towards
    length = math.hypot(x - fx, y - fy) or 1.0
    ux, uy = (x - fx) / length, (y - fy) / length
    back = (x - ux * size * 1.6, y - uy * size * 1.6)
    return Stroke((tip, (back[0] - uy * size * 0.6, back[1] + ux * size * 0.6),
                   (back[0] + uy * size * 0.6, back[1] - ux * size * 0.6)), closed=True,
                  fill="black")


def _arrow(start: Point, end: Point, width: float = 0.8) -> list[Primitive]:
    return [Stroke((start, end), width=width), _arrow_head(end, start)]


def _adjustable(centre: Point, half: float = 3.0) -> list[Primitive]:
    """The oblique arrow through a spring or throttle that marks it adjustable."""
    x, y = centre
    return _arrow((x - half * 0.8, y + half), (x + half * 0.8, y - half), width=0.7)


def _magnet(x0: float, y: float, outward: float, proportional: bool) -> list[Primitive]:
    """A solenoid actuator: a box with a diagonal (and, proportional, an oblique arrow across
    it), its inner face at ``x0``, towards ``outward`` (-1 left, +1 right)."""
    x1 = x0 + outward * 3.2
    box = Stroke(((x0, y - 2.2), (x1, y - 2.2), (x1, y + 2.2), (x0, y + 2.2)), closed=True)
    out: list[Primitive] = [box, Stroke(((x0, y + 2.2), (x1, y - 2.2)), width=0.8)]
    if proportional:
        out += _adjustable(((x0 + x1) / 2, y), 2.6)
    return out


def _signal_lead(ports: dict[str, Point], names: tuple[str, ...], end: Point) -> list[Primitive]:
    """The dashed control line from a signal port to the actuator it drives."""
    for name in names:
        if name in ports:
            x, y = ports[name]
            return [Stroke(((x, y), (end[0], y), end), width=0.7, dashed=True)]
    return []


def _route(port: Point, entry: Point, clear: float, margin: float) -> Stroke:
    """A line from a port on the body's side to a port of an envelope (``entry``), around it:
    along its side at ``margin`` from the edge to the level ``clear``, then across."""
    (x, y), (ex, ey) = port, entry
    edge = math.copysign(abs(x) - margin, x)
    return Stroke(((x, y), (edge, y), (edge, clear), (ex, clear), (ex, ey)))


def _check_valve(w, h, ports):
    """ISO 1219 spring-loaded check valve: ball in a seat, the spring behind it."""
    o = -_side(ports, ("a",), -1.0)
    return [Stroke(((-o * w / 2, 0), (-o * 2.4, 0))), _seat(o),
            Circle((o * 0.55, 0), 1.8, fill="white"),
            _zigzag((o * 2.4, 0), (o * 5.4, 0), 1.1, 5), Stroke(((o * 5.4, 0), (o * w / 2, 0)))]


def _envelope(cx: float, cy: float, size: float = 7.0) -> Stroke:
    half = size / 2
    return Stroke(((cx - half, cy - half), (cx + half, cy - half), (cx + half, cy + half),
                   (cx - half, cy + half)), closed=True, width=1.1)


def _pressure_valve(w, h, ports, actuator: str):
    """ISO 1219 pressure relief valve: one envelope, the flow arrow held out of line by the
    spring (``actuator`` "spring": adjustable) or by spring and proportional magnet, and the
    pilot line from the inlet to the opposite face."""
    o = -_side(ports, ("a",), -1.0)  # flow a -> b along o
    cy, half = 2.0, 3.5
    out: list[Primitive] = [_envelope(0, cy)]
    for port, sense in (("a", -o), ("b", o)):  # leads into the envelope's sides at mid height
        x, y = ports.get(port, (sense * w / 2, 0.0))
        out.append(Stroke(((x, y), (sense * (half + 1.2), y), (sense * (half + 1.2), cy),
                           (sense * half, cy))))
    out += _arrow((-o * 2.4, cy + 1.8), (o * 2.4, cy + 1.8))  # out of line: closed
    # pilot: from the inlet line round to the face under the arrow
    px = -o * (half + 1.2)
    out += [Stroke(((px, cy), (px, cy + half + 1.6), (0, cy + half + 1.6), (0, cy + half)),
                   width=0.7, dashed=True),
            _arrow_head((0, cy + half), (0, cy + half + 1.0), 0.9)]
    top = cy - half
    if actuator == "spring":
        out += [_zigzag((0, top), (0, top - 4.6), 1.3, 6), *_adjustable((0, top - 2.3), 2.6)]
    else:  # spring and proportional magnet side by side on the face
        out += [_zigzag((-1.8, top), (-1.8, top - 4.4), 0.9, 5),
                Stroke(((-3.0, top - 4.4), (-0.6, top - 4.4)), width=1.2),
                Stroke(((0.4, top), (3.4, top), (3.4, top - 4.4), (0.4, top - 4.4)), closed=True),
                Stroke(((0.4, top), (3.4, top - 4.4)), width=0.8),
                *_adjustable((1.9, top - 2.2), 1.9)]
        out += _signal_lead(ports, ("i",), (3.4, top - 2.2))
    return out


def _way_valve(w, h, ports, ways: str, rest: str, proportional: bool = False):
    """ISO 1219 directional (or metering) valve: one envelope per position, the rest position
    beside the spring, the magnet on the other end; the ports join the rest envelope."""
    size, cy = 7.0, 0.0
    actuated, rested = -size / 2, size / 2  # envelope centres: the spring acts on the right
    half = size / 2
    out: list[Primitive] = [_envelope(actuated, cy, size), _envelope(rested, cy, size)]
    if proportional:  # continuously variable: the two lines along the envelopes
        out += [Stroke(((-size, cy - half - 1.0), (size, cy - half - 1.0)), width=0.8),
                Stroke(((-size, cy + half + 1.0), (size, cy + half + 1.0)), width=0.8)]
    bottom, top = cy + half, cy - half

    def blocked(x: float, y: float, down: bool) -> list[Primitive]:
        stub = y - 1.6 if down else y + 1.6
        return [Stroke(((x, y), (x, stub))), Stroke(((x - 1.1, stub), (x + 1.1, stub)), width=1.2)]

    if ways == "3/2":
        p_x, t_x = -1.8, 1.8  # P and T on the bottom, A on the top of each envelope
        for centre, state in ((rested, "rest"), (actuated, "on")):
            if state == "rest":  # A -> T open, P blocked
                out += [*_arrow((centre, top), (centre + t_x, bottom)),
                        *blocked(centre + p_x, bottom, True)]
            else:
                out += [*_arrow((centre + p_x, bottom), (centre, top)),
                        *blocked(centre + t_x, bottom, True)]
        entries = {"P": (rested + p_x, bottom), "T": (rested + t_x, bottom), "A": (rested, top)}
    else:
        open_state = "rest" if rest == "open" else "on"
        for centre, state in ((rested, "rest"), (actuated, "on")):
            if state == open_state:
                out += _arrow((centre, bottom), (centre, top))
            else:
                out += [*blocked(centre, bottom, True), *blocked(centre, top, False)]
        entries = {"P": (rested, bottom), "A": (rested, top),
                   "inlet": (rested, bottom), "outlet": (rested, top)}
    clear = half + (2.6 if proportional else 1.6)
    for port, (x, y) in ports.items():
        if port in entries:
            ex, ey = entries[port]
            out.append(_route((x, y), (ex, ey), cy + (clear if ey > cy else -clear), 0.6))
    # actuators: the return spring on the right end, the magnet on the left
    out += [_zigzag((size, cy), (size + 3.4, cy), 1.3, 5),
            Stroke(((size + 3.4, cy - 1.6), (size + 3.4, cy + 1.6)), width=1.2)]
    out += _magnet(-size, cy, -1.0, proportional)
    out += _signal_lead(ports, ("i", "command"), (-size - 3.2, cy))
    return out


def _pump(w, h, ports):
    """ISO 1219 hydraulic pump, fixed displacement: a circle with the filled triangle of the
    delivery pointing out at the outlet, the drive shaft with its sense of rotation."""
    s = _side(ports, ("outlet",), 1.0)
    r = 4.0
    out: list[Primitive] = [Circle((0, 0), r),
                            Stroke(((s * r, 0), (s * (r - 2.3), -1.4), (s * (r - 2.3), 1.4)),
                                   closed=True, fill="black")]
    for port, sense in (("inlet", -s), ("outlet", s)):
        if port in ports:
            x, y = ports[port]
            out.append(Stroke(((x, y), (sense * (r + 1.0), y), (sense * (r + 1.0), 0),
                               (sense * r, 0))))
    # the drive shaft below, and the arc arrow of its rotation round it
    out += [Stroke(((-0.5, r), (-0.5, r + 2.2)), width=0.9),
            Stroke(((0.5, r), (0.5, r + 2.2)), width=0.9)]
    arc = _arc(0, r + 1.1, 1.9, 150, 30, 10)
    out += [Stroke(arc, width=0.7), _arrow_head(arc[-1], arc[-3], 0.7)]
    return out


def _accumulator(w, h, ports):
    """ISO 1219 gas-loaded accumulator: a capsule with its separator across, the gas above;
    the fluid joins at its foot."""
    rx, top, bottom = 2.6, -h / 2 + 0.8, h / 2 - 4.0
    outline = (*_arc(0, top + rx, rx, 180, 360), *_arc(0, bottom - rx, rx, 0, 180))
    out: list[Primitive] = [Stroke(outline, closed=True, width=1.1),
                            Stroke(((-rx, (top + bottom) / 2), (rx, (top + bottom) / 2)),
                                   width=1.0),
                            Stroke(((0, top + 1.2), (-1.0, top + 2.8), (1.0, top + 2.8)),
                                   closed=True)]
    for x, y in ports.values():
        side = math.copysign(rx + 1.0, x)
        out.append(Stroke(((x, y), (side, y), (side, h / 2 - 1.5), (0, h / 2 - 1.5),
                           (0, bottom))))
    return out


def _plain(w, h, ports):
    return [_box(w, h, width=1.0)]


def _block(w, h, ports):
    """A subcircuit instance: a box naming each port where it leaves."""
    names = [Glyph((x - math.copysign(0.8, x), y), port, "right" if x > 0 else "left")
             for port, (x, y) in ports.items()]
    return [_box(w, h, width=1.3), *names]


KINDS: dict[str, Kind] = {
    "pressure_source": Kind(10, 10, _source, 4.0),
    "flow_source": Kind(10, 10, _flow_source, 4.0),
    "tank": Kind(10, 9, _tank),
    "orifice": Kind(10, 8, _orifice, inline=True),
    "variable_orifice": Kind(10, 9, lambda w, h, p: [*_orifice(w, h, p, variable=True),
                                                     *_actuated(p)]),
    "laminar": Kind(10, 6, lambda w, h, p: [*_laminar(w, h, p), *_actuated(p)], inline=True),
    "ball_valve": Kind(10, 8, _ball_valve),
    "cone_valve": Kind(10, 8, _cone_valve),
    "plate_valve": Kind(10, 8, _plate_valve),
    "chamber": Kind(8, 12, _chamber, 3.0),
    "chamber_gauge": Kind(8, 18, lambda w, h, p: _chamber(w, h, p, gauge=True), 3.0),
    "gauge": Kind(8, 7, _gauge),
    "piston": Kind(14, 9, _piston, 4.5),
    "pipe": Kind(16, 6, _pipe, inline=True),
    "mass": Kind(10, 8, _mass, 4.0),
    "spring": Kind(12, 6, _spring, inline=True),
    "damper": Kind(12, 7, _damper, inline=True),
    "stop": Kind(10, 7, _stop, inline=True),
    "rod": Kind(12, 4, _rod, inline=True),
    "frame": Kind(8, 8, _frame),
    "force": Kind(10, 6, _force),
    "position": Kind(10, 6, lambda w, h, p: _force(w, h, p, "x")),
    "solenoid": Kind(12, 10, _solenoid, 4.0),
    "piezo": Kind(12, 10, _piezo, 4.0),
    "coil": Kind(12, 8, _coil),
    "resistor": Kind(10, 4, _resistor, inline=True),
    "capacitor": Kind(10, 7, _capacitor, inline=True),
    "voltage_source": Kind(10, 8, _voltage_source, inline=True),
    "current_source": Kind(10, 8, _current_source, inline=True),
    "driver": Kind(13, 9, _driver, 5.5),
    "earth": Kind(8, 7, _earth),
    "flux_tube": Kind(10, 5, _flux_tube, inline=True),
    "air_gap": Kind(10, 7, _air_gap, inline=True),
    "check_valve": Kind(13, 8, _check_valve),
    "relief_valve": Kind(14, 18, lambda w, h, p: _pressure_valve(w, h, p, "spring")),
    "pressure_control_valve": Kind(14, 18, lambda w, h, p: _pressure_valve(w, h, p, "magnet")),
    "metering_valve": Kind(26, 16, lambda w, h, p: _way_valve(w, h, p, "2/2", "open", True)),
    "valve_2_2_closed": Kind(26, 14, lambda w, h, p: _way_valve(w, h, p, "2/2", "closed")),
    "valve_2_2_open": Kind(26, 14, lambda w, h, p: _way_valve(w, h, p, "2/2", "open")),
    "valve_3_2": Kind(26, 14, lambda w, h, p: _way_valve(w, h, p, "3/2", "")),
    "pump": Kind(14, 15, _pump),
    "accumulator": Kind(9, 16, _accumulator),
    "box": Kind(14, 8, _plain),
    "block": Kind(24, 12, _block),
    "pid": Kind(_CONTROL_W, _CONTROL_H, _function_box("PID")),
    "minimum": Kind(_CONTROL_W, _CONTROL_H, _function_box("MIN")),
    "maximum": Kind(_CONTROL_W, _CONTROL_H, _function_box("MAX")),
    "gain": Kind(10, 8, _gain),
    "sum": Kind(8, 8, _circle_block("Σ"), 3.6),
    "product": Kind(8, 8, _circle_block("×"), 3.6),
    **{f"signal_{name}": Kind(_CONTROL_W, _CONTROL_H, _function_box(curve))
       for name, curve in _CURVES.items()},
    "sensor_x": Kind(9, 7, _function_box("x")),
    "sensor_v": Kind(9, 7, _function_box("v")),
    "load_cell": Kind(10, 7, lambda w, h, p: [_through(w), *_function_box("F")(7, 6, p)], 3.5,
                      inline=True),
    "flow_meter": Kind(10, 8, _flow_meter, 3.2, inline=True),
    "ammeter": Kind(10, 8, _meter("A", inline=True), 3.2, inline=True),
    "voltmeter": Kind(8, 8, _meter("V", inline=False), 3.2),
    "controlled_current": Kind(10, 8, _controlled(current=True), 3.6, inline=True),
    "controlled_voltage": Kind(10, 8, _controlled(current=False), 3.6, inline=True),
}

#: compound units that ``engineering`` writes well
_ENGINEERING = ("m/s", "kg/s", "m^3/s", "N/m", "N*s/m", "kg/m^3", "m^2/s", "rad/s", "V/A")

INLINE_HALF = 4.0  # half the length of an in-line part drawn upright


def geometry(kind: str, width: float, height: float, ports: dict[str, Point]) -> list[Primitive]:
    """The primitives of a symbol of ``kind`` for its ports (local coordinates). An in-line
    part whose two wires leave on one side is drawn upright between them."""
    spec = KINDS[kind]
    if not (spec.inline and len(ports) == 2 and len({x > 0 for x, _ in ports.values()}) == 1):
        return spec.draw(width, height, ports)
    scale = 2 * INLINE_HALF / width
    (xa, ya), (xb, yb) = sorted(ports.values(), key=lambda p: p[1])
    upright = {"a": (-width / 2, 0.0), "b": (width / 2, 0.0)}

    def turn(p: Point) -> Point:  # the left end goes to the top
        return (-p[1] * scale, p[0] * scale)

    out: list[Primitive] = [Stroke(((xa, ya), (0, ya), (0, -INLINE_HALF))),
                            Stroke(((xb, yb), (0, yb), (0, INLINE_HALF)))]
    for prim in spec.draw(width, height, upright):
        if isinstance(prim, Stroke):
            out.append(Stroke(tuple(map(turn, prim.points)), prim.closed, prim.fill, prim.width,
                              prim.dashed))
        elif isinstance(prim, Circle):
            out.append(Circle(turn(prim.center), prim.radius * scale, prim.fill))
        else:
            out.append(Glyph(turn(prim.at), prim.text, prim.align, prim.scale))
    return out


def symbol_kind(component: Component) -> str:
    """The kind of symbol a component is drawn with (``Component.drawn_as``; a box without)."""
    symbol = component.drawn_as()
    return "box" if symbol is None else symbol.kind


def key_parameters(component: Component, limit: int = 3) -> list[str]:
    """The label's parameter texts, e.g. ["⌀249 µm"] for an orifice, in engineering units.

    The parameters its symbol lists are shown when given and different from their default; a
    type without a symbol shows its first given parameters.
    """
    symbol = component.drawn_as()
    names = symbol.label if symbol is not None else tuple(component.parameters)
    texts = []
    for name in names:
        par = component.parameters.get(name)
        if par is None or name not in component.values:
            continue
        value = component.values[name]
        if isinstance(value, float) and par.default is not None and value == par.default:
            continue
        texts.append(_parameter_text(name, par, value))
    return texts[:limit]


def _parameter_text(name: str, par: Parameter, value: object) -> str:
    if isinstance(value, Ref):
        return f"{name} = {value.target}"
    if isinstance(value, Table):
        return f"{name} curve" if par.curve else f"{name}(t)"
    if isinstance(value, np.ndarray):
        return f"{name} map {' × '.join(str(n) for n in value.shape)}"
    if par.unit != ANY and ("/" in par.unit or "*" in par.unit) and \
            par.unit not in _ENGINEERING:  # a gain in "kg/s/Pa": as SI, not prefixed
        return f"{name} {float(value):.3g} {par.unit}"
    shown = engineering(float(value), par.unit)
    if "diameter" in par.description:
        return f"⌀{shown}" if name == "d" else f"{name} ⌀{shown}"
    return f"{name} {shown}"
