"""Physical domains and their connectors: the sign conventions of injnet, written once.

Every connection set (node) makes the across variables of its ports equal and the through
variables sum to zero.

Sign convention, for every domain: a positive through variable flows *into the component* at
that port.

- hydraulic: across ``p`` [Pa] pressure; through ``mdot`` [kg/s] mass flow into the component.
  Ports carry *mass* flow, so mass is conserved when the density depends on pressure.
- mechanical (translational, along one global axis ``x``): across ``x`` [m] position and
  ``v`` [m/s] velocity, both positive in +x; through ``F`` [N], the force the node exerts on the
  component in +x. A mass therefore obeys ``m dv/dt = F`` at its flange; a component that pushes
  its node in +x with force f has ``F = -f`` at that port (action and reaction).
- electrical: across ``V`` [V] potential; through ``i`` [A] current into the component.
- magnetic: across ``V_m`` [A] magnetic potential; through ``Phi`` [Wb] flux into the
  component. A flux tube obeys V_m,p - V_m,n = R_m Phi with Phi entering at p.
- signal (causal): across ``u`` (unit of the quantity); no through variable. Exactly one
  component on a signal node defines ``u``; the others read it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Quantity:
    """A port variable: name, SI unit, nominal magnitude (sets its absolute tolerance)."""

    name: str
    unit: str
    nominal: float
    description: str


@dataclass(frozen=True)
class Domain:
    name: str
    across: tuple[Quantity, ...]
    through: Quantity | None


HYDRAULIC = Domain(
    "hydraulic",
    across=(Quantity("p", "Pa", 1e7, "pressure"),),
    through=Quantity("mdot", "kg/s", 1e-2, "mass flow into the component"),
)
MECHANICAL = Domain(
    "mechanical",
    across=(Quantity("x", "m", 1e-4, "position"), Quantity("v", "m/s", 1.0, "velocity")),
    through=Quantity("F", "N", 1e2, "force of the node on the component, +x"),
)
ELECTRICAL = Domain(
    "electrical",
    across=(Quantity("V", "V", 10.0, "electric potential"),),
    through=Quantity("i", "A", 1.0, "current into the component"),
)
MAGNETIC = Domain(
    "magnetic",
    across=(Quantity("V_m", "A", 100.0, "magnetic potential"),),
    through=Quantity("Phi", "Wb", 1e-4, "magnetic flux into the component"),
)
SIGNAL = Domain("signal", across=(Quantity("u", "1", 1.0, "signal value"),), through=None)

DOMAINS = {d.name: d for d in (HYDRAULIC, MECHANICAL, ELECTRICAL, MAGNETIC, SIGNAL)}


@dataclass(frozen=True)
class Port:
    """A connector declared on a component class.

    ``optional`` ports may stay unconnected; then their across variables take ``defaults``
    (a mapping across-name -> value, 0 where not given) and their through variable is zero.
    """

    domain: Domain
    description: str
    optional: bool = False
    defaults: tuple[tuple[str, float], ...] = ()
    name: str = ""

    def __set_name__(self, owner: type, name: str) -> None:
        object.__setattr__(self, "name", name)


def HydraulicPort(description: str, optional: bool = False) -> Port:  # noqa: N802
    return Port(HYDRAULIC, description, optional)


def Flange(description: str, optional: bool = False) -> Port:  # noqa: N802
    return Port(MECHANICAL, description, optional)


def Pin(description: str, optional: bool = False) -> Port:  # noqa: N802
    return Port(ELECTRICAL, description, optional)


def MagneticPort(description: str, optional: bool = False) -> Port:  # noqa: N802
    return Port(MAGNETIC, description, optional)
