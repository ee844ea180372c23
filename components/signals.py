"""Signal blocks: sources of a signal, lookup maps and static math (a control diagram's boxes).

A signal is a real value with a unit (``injnet.core.ports``): an output defines it, inputs
read it. These blocks are generic: their values take any quantity ("140 MPa", "2 A"; a bare
number is SI), and their ports carry the unit their parameters or neighbours give them, so
``<block>.y`` reaches the results in its unit where one is known.

Sources with corners (step, ramp, time table, crank-angle table) declare each corner as a
breakpoint, so the integration restarts there instead of stepping across the kink. Maps are
linear between their points and held at the edge values outside (clamped), as Amesim's and
GT-SUITE's tables are by default; their corners move with the input, so the integrator's
error control steps across them.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from injnet.core.component import Component, Symbol
from injnet.core.declarations import Parameter, Table, Variable
from injnet.core.equations import piecewise_linear
from injnet.core.errors import CircuitError
from injnet.core.ports import SignalInput, SignalOutput
from injnet.core.units import ANY, same_dimension, unit_product


class _Source(Component):
    """Partial base: a block with one output y in the unit of its values."""

    y = SignalOutput("the signal")


class Constant(_Source):
    """A constant signal y = value: a setpoint, a bias, a command held fixed.

    Parameters: value [any] the value, in any unit ("140 MPa", "1.5 A"; a bare number is SI).
    Ports: y (signal out, in the unit of value).
    """

    type_name = "constant"
    symbol = Symbol("signal_level", ("value",))
    value = Parameter(ANY, "the value (any quantity, e.g. '140 MPa')")
    unit_groups = (("y", "value"),)

    def equations(self, s):
        s.y.u = s.value


class Step(_Source):
    """A step: y = y0 before t_start, y1 after it (a setpoint step, a switched command).

    The instant is a breakpoint: the integration restarts at t_start.

    Parameters: y0 [any] value before the step (default 0), y1 [any] value after it,
    t_start [s] instant of the step.
    Ports: y (signal out, in the unit of the values).
    """

    type_name = "step"
    symbol = Symbol("signal_step", ("y0", "y1", "t_start"))
    y0 = Parameter(ANY, "value before the step", default=0.0)
    y1 = Parameter(ANY, "value after the step")
    t_start = Parameter("s", "instant of the step", default=0.0, min=0)
    unit_groups = (("y", "y0", "y1"),)

    def equations(self, s):
        s.y.u = s.y0 + (s.y1 - s.y0) * s.after(s.t_start)


class Ramp(_Source):
    """A ramp from y0 to y1: y = y0 until t_start, then linear over duration, then y1.

    Both corners are breakpoints.

    Parameters: y0 [any] value before the ramp (default 0), y1 [any] value after it, t_start
    [s] start of the ramp, duration [s] its length (slope (y1 - y0) / duration).
    Ports: y (signal out, in the unit of the values).
    """

    type_name = "ramp"
    symbol = Symbol("signal_ramp", ("y0", "y1", "duration"))
    y0 = Parameter(ANY, "value before the ramp", default=0.0)
    y1 = Parameter(ANY, "value at the end of the ramp")
    t_start = Parameter("s", "start of the ramp", default=0.0, min=0)
    duration = Parameter("s", "length of the ramp", min=0, exclusive_min=True)
    unit_groups = (("y", "y0", "y1"),)

    def equations(self, s):
        end = s.after(s.t_start + s.duration)
        rising = s.after(s.t_start) * (1 - end) * (s.time - s.t_start) / s.duration
        s.y.u = s.y0 + (s.y1 - s.y0) * (rising + end)


class Sine(_Source):
    """A sine: y = offset + amplitude sin(2 pi frequency (t - t_start) + phase) from t_start
    on, offset before it (a test signal: the frequency response of a line or a valve).

    The start is a breakpoint when it is after t = 0.

    Parameters: amplitude [any], offset [any] (default 0), frequency [Hz], phase [rad]
    (default 0), t_start [s] (default 0).
    Ports: y (signal out, in the unit of amplitude and offset).
    """

    type_name = "sine"
    symbol = Symbol("signal_sine", ("amplitude", "frequency"))
    amplitude = Parameter(ANY, "amplitude")
    offset = Parameter(ANY, "value the sine swings about", default=0.0)
    frequency = Parameter("Hz", "frequency", min=0, exclusive_min=True)
    phase = Parameter("rad", "phase at t_start", default=0.0)
    t_start = Parameter("s", "start of the sine", default=0.0, min=0)
    unit_groups = (("y", "amplitude", "offset"),)

    def equations(self, s):
        angle = 2 * math.pi * s.frequency * (s.time - s.t_start) + s.phase
        s.y.u = s.offset + s.amplitude * s.after(s.t_start) * ca.sin(angle)


class TimeTable(_Source):
    """A signal against time: y(t) piecewise linear through the rows [[t, y], ...].

    Held at the first and last values outside the rows. Every row is a breakpoint.

    Parameters: table [any] rows [[t, y], ...] (t in s, y in any unit; at least two rows, t
    strictly increasing).
    Ports: y (signal out, in the unit of the values).
    """

    type_name = "time_table"
    symbol = Symbol("signal_table", ("table",))
    table = Parameter(ANY, "rows [[t, value], ...] (values in any unit)", table=True)
    unit_groups = (("y", "table"),)

    def equations(self, s):
        s.y.u = s.table


class CrankTable(_Source):
    """A signal against crank angle: y(theta) piecewise linear through [[theta, y], ...].

    theta = angle0 + engine_speed t (as ``peak_and_hold`` times a command in crank angle:
    theta = 0 at t = 0 by default). Held at the first and last values outside the rows; with
    ``period`` (720 degCA for a four-stroke cycle) the table repeats every period.

    The instant of every row is a breakpoint (and of every period's start), for the first
    ``cycles`` periods; later ones are stepped across by the integrator's error control (the
    values stay right, the steps get smaller there).

    Parameters: table [any] rows [[theta, y], ...] (theta with its unit, '30 degCA' or
    '0.5 rad'; y in any unit),
    engine_speed [rad/s] (e.g. '2000 rpm'), angle0 [rad] crank angle at t = 0, period [rad]
    (optional) length of a cycle, cycles [1] periods whose corners are breakpoints.
    Ports: y (signal out, in the unit of the values).
    Variables: angle [rad] crank angle theta (not wrapped).
    """

    type_name = "crank_table"
    symbol = Symbol("signal_cycle", ("table", "engine_speed", "period"))
    table = Parameter(ANY, "rows [[crank angle, value], ...] (e.g. [[0 degCA, 0], ...])",
                      curve=ANY)
    engine_speed = Parameter("rad/s", "engine (crank) speed, e.g. '2000 rpm'", min=0,
                             exclusive_min=True)
    angle0 = Parameter("rad", "crank angle at t = 0", default=0.0)
    period = Parameter("rad", "the table repeats every period (e.g. 720 degCA)", min=0,
                       exclusive_min=True, optional=True)
    cycles = Parameter("1", "periods whose corners are breakpoints", default=100.0, min=1,
                       max=10000, structural=True)
    angle = Variable("rad", "crank angle angle0 + engine_speed t", nominal=10.0)
    unit_groups = (("y", "table"),)

    def check(self):
        table = self.values["table"]
        angle = self.units.get("table.x")
        if angle != "1" and (angle is not None or np.any(table.times != 0)):
            raise CircuitError("give the table's crank angles with their unit, e.g. "
                               "[[0 degCA, 0], [30 degCA, 1.5 A]]" + (
                                   f" (they are in {angle}, not an angle)" if angle else
                                   " (a bare number would be read in rad)"))
        period = self.values.get("period")
        if period is not None and (table.times[0] < 0 or table.times[-1] > period):
            raise CircuitError(f"the table's crank angles ({math.degrees(table.times[0]):g} to "
                               f"{math.degrees(table.times[-1]):g} degCA) must lie within one "
                               f"period (0 to {math.degrees(period):g} degCA)")

    def equations(self, s):
        table: Table = self.values["table"]  # type: ignore[assignment]
        s.angle = s.angle0 + s.engine_speed * s.time
        theta, middle = s.angle, s.at_segment(s.angle)
        if s.period is None:
            for row in table.times:
                s.breakpoint((float(row) - s.angle0) / s.engine_speed)
            s.y.u = piecewise_linear(theta, table, middle)
            return
        first = ca.floor(s.angle0 / s.period)  # the cycle running at t = 0
        corners = [0.0, *(float(r) for r in table.times)]
        for cycle in range(int(s.cycles)):
            for row in corners:
                s.breakpoint((row + (first + cycle) * s.period - s.angle0) / s.engine_speed)
        # past the declared corners the pieces are chosen by the angle itself
        late = s.after(((first + int(s.cycles)) * s.period - s.angle0) / s.engine_speed)
        chosen = middle + late * (theta - middle)
        start = s.period * ca.floor(chosen / s.period)
        s.y.u = piecewise_linear(theta - start, table, chosen - start)


class _SISO(Component):
    """Partial base: one input u, one output y."""

    u = SignalInput("input")
    y = SignalOutput("output")


class Map1D(_SISO):
    """A 1-D lookup map y = f(u): linear between the rows [[u, y], ...], clamped outside.

    Parameters: table [any] rows [[u, y], ...] (each column in any unit, u strictly
    increasing).
    Ports: u (signal in, in the unit of the first column), y (signal out, in the unit of the
    values).
    """

    type_name = "map_1d"
    symbol = Symbol("signal_curve", ("table",))
    table = Parameter(ANY, "rows [[input, output], ...] (any units)", curve=ANY)

    def signal_units(self, known):
        return {port: self.units[key] for port, key in (("u", "table.x"), ("y", "table"))
                if key in self.units}

    def equations(self, s):
        s.y.u = s.table(s.u.u)


class Map2D(Component):
    """A 2-D lookup map y = f(u1, u2) on a grid: bilinear in each cell, clamped outside.

    A setpoint over engine speed and load, a flow area over current and pressure.

    z[i][j] is the value at (x1[i], x2[j]): one row of z per value of x1. Within a cell the
    value is bilinear (exact at the grid points, linear along each edge); outside the grid
    each input is held at the grid's edge.

    Parameters: x1 [any] grid of u1 (strictly increasing, at least two values), x2 [any] grid
    of u2, z [any] the values, len(x1) rows of len(x2).
    Ports: u1 (signal in, in the unit of x1), u2 (signal in, in the unit of x2), y (signal
    out, in the unit of z).
    """

    type_name = "map_2d"
    symbol = Symbol("signal_family", ("z",))
    u1 = SignalInput("first input (the rows of z)")
    u2 = SignalInput("second input (the columns of z)")
    y = SignalOutput("the map's value")
    x1 = Parameter(ANY, "grid of u1, strictly increasing", array=1)
    x2 = Parameter(ANY, "grid of u2, strictly increasing", array=1)
    z = Parameter(ANY, "values z[i][j] at (x1[i], x2[j]): one row per x1", array=2)
    unit_groups = (("u1", "x1"), ("u2", "x2"), ("y", "z"))

    def check(self):
        x1, x2, z = (self.values[k] for k in ("x1", "x2", "z"))
        for name, grid in (("x1", x1), ("x2", x2)):
            if len(grid) < 2 or np.any(np.diff(grid) <= 0):
                raise CircuitError(f"the grid {name} needs at least two strictly increasing "
                                   "values")
        if z.shape != (len(x1), len(x2)):
            raise CircuitError(f"z has {z.shape[0]} rows of {z.shape[1]}; the grid needs "
                               f"{len(x1)} rows (one per x1) of {len(x2)} values (one per x2)")

    def equations(self, s):
        x1, x2, z = s.x1, s.x2, s.z
        along = [piecewise_linear(s.u1.u, Table(x1, z[:, j])) for j in range(len(x2))]
        # the clamped hat functions of the x2 grid: linear between neighbours, summing to 1
        hats = [piecewise_linear(s.u2.u, Table(x2, np.eye(len(x2))[j])) for j in range(len(x2))]
        s.y.u = sum((a * h for a, h in zip(along, hats)), ca.SX(0))


class Gain(_SISO):
    """y = K u: a gain, a unit conversion, a proportional path.

    K may carry a unit ("2 A/MPa"): the output's unit is then the input's times K's.

    Parameters: K [any] gain.
    Ports: u (signal in), y (signal out).
    """

    type_name = "gain"
    symbol = Symbol("gain", ("K",))
    K = Parameter(ANY, "gain (any unit, e.g. '0.02 A/MPa')")

    def signal_units(self, known):
        return _scaled(self, known, "u", "y", self.units.get("K"), "K")

    def equations(self, s):
        s.y.u = s.K * s.u.u


def _scaled(block: Component, known: dict[str, str], u: str, y: str, k: str | None,
            name: str) -> dict[str, str]:
    """The units of y = k u (a gain, a controller's proportional gain) where two of the three
    are known; all three known and not matching is an error."""
    if k is None:
        return {}
    if u in known and y in known:
        if not same_dimension(known[y], unit_product(known[u], k)):
            raise CircuitError(f"{block.name} ({block.type_name}): {name} in {k} turns {u} in "
                               f"{known[u]} into {unit_product(known[u], k)}, but {y} is in "
                               f"{known[y]} (give {name} in {unit_product(known[y], known[u], -1)})")
        return {}
    if u in known:
        return {y: unit_product(known[u], k)}
    return {u: unit_product(known[y], k, -1)} if y in known else {}


class Sum(Component):
    """A summing point y = k1 u1 + k2 u2 + k3 u3 + k4 u4, with signs or weights.

    Signs +1 or -1 (an error signal setpoint - measurement is k2 = -1), or any weights; u3
    and u4 may stay unconnected (0).

    Parameters: k1, k2, k3, k4 [1] sign or weight of each input (default +1).
    Ports: u1, u2 (signal in), u3, u4 (signal in, optional), y (signal out); all in one
    unit.
    """

    type_name = "sum"
    symbol = Symbol("sum", ("k1", "k2", "k3", "k4"))
    u1 = SignalInput("first input")
    u2 = SignalInput("second input")
    u3 = SignalInput("third input", default=0.0)
    u4 = SignalInput("fourth input", default=0.0)
    y = SignalOutput("the sum")
    k1 = Parameter("1", "sign or weight of u1", default=1.0)
    k2 = Parameter("1", "sign or weight of u2", default=1.0)
    k3 = Parameter("1", "sign or weight of u3", default=1.0)
    k4 = Parameter("1", "sign or weight of u4", default=1.0)
    unit_groups = (("u1", "u2", "u3", "u4", "y"),)

    def equations(self, s):
        s.y.u = s.k1 * s.u1.u + s.k2 * s.u2.u + s.k3 * s.u3.u + s.k4 * s.u4.u


class Product(Component):
    """y = u1 u2 (a flow from an area and a velocity, a power from a current and a voltage).

    Parameters: none.
    Ports: u1, u2 (signal in), y (signal out, in the product of their units).
    """

    type_name = "product"
    symbol = Symbol("product")
    u1 = SignalInput("first factor")
    u2 = SignalInput("second factor")
    y = SignalOutput("the product")

    def signal_units(self, known):
        if "u1" in known and "u2" in known:
            return {"y": unit_product(known["u1"], known["u2"])}
        for a, b in (("u1", "u2"), ("u2", "u1")):
            if a in known and "y" in known:
                return {b: unit_product(known["y"], known[a], -1)}
        return {}

    def equations(self, s):
        s.y.u = s.u1.u * s.u2.u


class _Select(Component):
    """Partial base: y chosen from u1 and u2, all in one unit."""

    u1 = SignalInput("first input")
    u2 = SignalInput("second input")
    y = SignalOutput("the one chosen")
    unit_groups = (("u1", "u2", "y"),)


class Min(_Select):
    """y = min(u1, u2) (a torque or a flow limit, the lower of two demands).

    Parameters: none. Ports: u1, u2 (signal in), y (signal out); all in one unit.
    """

    type_name = "min"
    symbol = Symbol("minimum")

    def equations(self, s):
        s.y.u = ca.fmin(s.u1.u, s.u2.u)


class Max(_Select):
    """y = max(u1, u2).

    Parameters: none. Ports: u1, u2 (signal in), y (signal out); all in one unit.
    """

    type_name = "max"
    symbol = Symbol("maximum")

    def equations(self, s):
        s.y.u = ca.fmax(s.u1.u, s.u2.u)


class Saturation(_SISO):
    """y = u held within [y_min, y_max] (a driver's current range, a valve's travel).

    Parameters: y_min [any] lower limit, y_max [any] upper limit (y_min < y_max).
    Ports: u (signal in), y (signal out); in the unit of the limits.
    """

    type_name = "saturation"
    symbol = Symbol("signal_limits", ("y_min", "y_max"))
    y_min = Parameter(ANY, "lower limit")
    y_max = Parameter(ANY, "upper limit")
    unit_groups = (("u", "y", "y_min", "y_max"),)

    def check(self):
        if not self.values["y_min"] < self.values["y_max"]:
            raise CircuitError(f"y_min ({self.values['y_min']:g}) must be below y_max "
                               f"({self.values['y_max']:g})")

    def equations(self, s):
        s.y.u = ca.fmin(ca.fmax(s.u.u, s.y_min), s.y_max)
