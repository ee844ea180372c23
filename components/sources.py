"""Sources and boundaries: what sets a pressure, a flow, a force or a position.

Through variables are positive into the component (see ``injnet.core.ports``), so a source
that delivers flow or force to its node has a negative through variable.
"""

from __future__ import annotations

from injnet.core.component import Component
from injnet.core.declarations import Parameter
from injnet.core.ports import Flange, HydraulicPort


class PressureSource(Component):
    """Imposed pressure, constant or a time table (a rail held by its pressure control).

    Parameters: p [Pa] pressure, or a table [[t, p], ...] (piecewise linear, held outside).
    Ports: port (hydraulic). Delivers whatever mass flow the circuit draws.
    """

    type_name = "pressure_source"
    port = HydraulicPort("the imposed pressure")
    p = Parameter("Pa", "pressure (constant or time table)", min=0, table=True)

    def equations(self, s):
        s.port.p = s.p


class Tank(PressureSource):
    """Tank (low-pressure return) at a fixed pressure.

    Parameters: p [Pa] tank pressure, default 1 bar. Ports: port (hydraulic).
    """

    type_name = "tank"
    p = Parameter("Pa", "tank pressure", default=1e5, min=0)


class FlowSource(Component):
    """Imposed mass flow into the circuit (constant or time table).

    Parameters: mdot [kg/s] mass flow delivered to the node (negative draws from it).
    Ports: port (hydraulic).
    """

    type_name = "flow_source"
    port = HydraulicPort("delivers mdot to its node")
    mdot = Parameter("kg/s", "mass flow delivered (constant or time table)", table=True)

    def equations(self, s):
        s.port.mdot = -s.mdot


class ForceSource(Component):
    """Imposed force on the node, in +x (constant or time table).

    Parameters: F [N] force on the node in +x. Ports: flange (mechanical).
    """

    type_name = "force_source"
    flange = Flange("receives F in +x")
    F = Parameter("N", "force on the node in +x (constant or time table)", table=True)

    def equations(self, s):
        s.flange.F = -s.F


class Fixed(Component):
    """Ground: holds its node at position x0 at rest.

    Parameters: x0 [m] position. Ports: flange (mechanical).
    """

    type_name = "fixed"
    flange = Flange("held at x0")
    x0 = Parameter("m", "position of the ground", default=0.0)

    def equations(self, s):
        s.flange.x = s.x0


class PositionSource(Component):
    """Imposed motion: the node follows x(t), constant or a time table (a cam, a test rig).

    The node's velocity is dx/dt (for a table, the slope of the piece being integrated).
    Delivers whatever force the motion needs: on a node with a mass, m a = sum of forces
    then gives it (the compiler reduces the index, see ``injnet.compiler.index``).

    Parameters: x [m] position (constant or time table). Ports: flange (mechanical).
    """

    type_name = "position_source"
    flange = Flange("moved along x(t)")
    x = Parameter("m", "position (constant or time table)", table=True)

    def equations(self, s):
        s.flange.x = s.x
