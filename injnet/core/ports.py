"""Connectors and the sign conventions of injnet, written once.

Every connection set (node) makes the across variables of its ports equal and the through
variables sum to zero (or feed the node's storage, see ``injnet.core.domains``).

Sign convention, for every domain: a positive through variable flows *into the component* at
that port.

- hydraulic: across ``p`` [Pa] pressure; through ``mdot`` [kg/s] mass flow into the component.
  Ports carry *mass* flow, so mass is conserved when the density depends on pressure.
- mechanical (translational, along one global axis ``x``): across ``x`` [m] position and
  ``v`` [m/s] velocity, both positive in +x; through ``F`` [N], the force the node exerts on the
  component in +x. A mass therefore obeys ``m dv/dt = F`` at its flange; a component that pushes
  its node in +x with force f has ``F = -f`` at that port (action and reaction). ``v`` is always
  dx/dt: a component that imposes a motion gives ``x`` only.
- electrical: across ``V`` [V] potential; through ``i`` [A] current into the component.
- magnetic: across ``V_m`` [A] magnetic potential; through ``Phi`` [Wb] flux into the
  component. A flux tube obeys V_m,p - V_m,n = R_m Phi with Phi entering at p.
- signal (causal): across ``u`` (unit of the quantity); no through variable. Exactly one
  component on a signal node defines ``u``; the others read it.
"""

from __future__ import annotations

from dataclasses import dataclass

from .domains import DOMAINS, ELECTRICAL, HYDRAULIC, MAGNETIC, MECHANICAL, SIGNAL, Domain, Quantity

__all__ = ["DOMAINS", "ELECTRICAL", "HYDRAULIC", "MAGNETIC", "MECHANICAL", "SIGNAL", "Domain",
           "Flange", "HydraulicPort", "MagneticPort", "Pin", "Port", "Quantity"]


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
