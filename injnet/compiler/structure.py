"""Structural check of the algebraic part: can each residual be matched to one unknown?

A maximum bipartite matching between residual equations and algebraic unknowns tells whether
dg/dz can be nonsingular (index 1). What stays unmatched names the culprits.
"""

from __future__ import annotations

import casadi as ca
import networkx as nx
from networkx.algorithms import bipartite

from ..core.errors import StructureError


def check_index_one(residuals: list[ca.SX], origins: list[str], unknowns: list[ca.SX],
                    hints: dict[str, str]) -> None:
    """Raise StructureError naming equations and variables that cannot be matched."""
    names = [u.name() for u in unknowns]
    graph = nx.Graph()
    eq_nodes = [("eq", i) for i in range(len(residuals))]
    var_nodes = [("var", j) for j in range(len(unknowns))]
    graph.add_nodes_from(eq_nodes, bipartite=0)
    graph.add_nodes_from(var_nodes, bipartite=1)
    if residuals and unknowns:
        z = ca.vertcat(*unknowns)
        sparsity = ca.jacobian(ca.vertcat(*residuals), z).sparsity()
        rows, cols = sparsity.get_triplet()
        graph.add_edges_from((("eq", r), ("var", c)) for r, c in zip(rows, cols))
    matching = bipartite.hopcroft_karp_matching(graph, top_nodes=eq_nodes) if graph else {}
    free_eqs = [i for i in range(len(residuals)) if ("eq", i) not in matching]
    free_vars = [j for j in range(len(unknowns)) if ("var", j) not in matching]
    if not free_eqs and not free_vars:
        return

    def var_text(j: int) -> str:
        return names[j] + (f" ({hints[names[j]]})" if names[j] in hints else "")

    parts = []
    if free_vars:
        parts.append("nothing determines " + ", ".join(var_text(j) for j in free_vars[:6]))
    if free_eqs:
        parts.append("no unknown left for the equation" + ("s" if len(free_eqs) > 1 else "")
                     + " of " + ", ".join(origins[i] for i in free_eqs[:6]))
    if len(residuals) > len(unknowns):
        kind = "over-determined"
    elif len(residuals) < len(unknowns):
        kind = "under-determined"
    else:
        kind = "structurally singular (higher index)"
    raise StructureError(f"the circuit is {kind} ({len(residuals)} algebraic equations, "
                         f"{len(unknowns)} algebraic unknowns): " + "; ".join(parts))
