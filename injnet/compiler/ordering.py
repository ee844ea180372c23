"""The order of a DAE's unknowns and equations that the integrator's sparse LU factorizes best.

IDAS solves, at every Newton iteration, a linear system in the states x and the algebraic
unknowns z, in that order, with the rows of the ODE (one per state) and then the algebraic
equations. CasADi's sparse LU (CSparse) takes that matrix as it comes: it computes no
fill-reducing ordering of its own (its symbolic analysis runs with the natural order) and keeps
the diagonal as pivot wherever it can. The order the compiler leaves is the order of the
components and the nodes, in which the algebraic equations do not sit on the diagonal of the
unknowns they determine, and the LU then fills in: on a rail with eight injectors, 16,000
nonzeros in the factors of a 3,400-nonzero matrix, growing faster than the circuit.

This module gives the order that keeps the fill near linear in the size of the circuit: each
algebraic equation paired with the unknown it determines (a maximum matching of the equations'
incidence, which exists for an index-1 system), so that the diagonal is structurally full, and
then the unknowns in minimum-degree order of the matched matrix's symmetric pattern (SuperLU's
MMD on A + A^T), the states kept before the algebraic unknowns as the integrator lays them out.
The eight-injector rail then factorizes with 6,100 nonzeros (four injectors: 3,200 instead
of 6,300). The numbers of a run change only in
their rounding.
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import scipy.sparse as sparse
from scipy.sparse.csgraph import maximum_bipartite_matching
from scipy.sparse.linalg import splu

#: below this many unknowns the order is left as it is (nothing to gain)
SMALL = 24


def solver_order(x: ca.SX, z: ca.SX, ode: ca.SX, alg: ca.SX
                 ) -> tuple[list[int], list[int], list[int]]:
    """The new order of the states (and their ODE rows), of the algebraic unknowns and of the
    algebraic equations, as index lists into ``x``, ``z`` and ``alg``: equation
    ``alg[rows[k]]`` is the one matched to unknown ``z[zs[k]]``. Identity when the system is
    small or has no complete matching (the compiler refuses a singular one elsewhere)."""
    nx, nz = x.numel(), z.numel()
    same = (list(range(nx)), list(range(nz)), list(range(alg.numel())))
    n = nx + nz
    if n < SMALL or alg.numel() != nz:
        return same
    unknowns = ca.vertcat(x, z)
    rows, cols = ca.jacobian_sparsity(ca.vertcat(ode, alg), unknowns).get_triplet()
    incidence = sparse.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    # the ODE row of each state is its own (its Newton matrix has c_j on the diagonal)
    incidence = (incidence + sparse.diags(np.r_[np.ones(nx), np.zeros(nz)])).tocsr()
    matched = maximum_bipartite_matching(incidence[nx:, nx:].tocsc(), perm_type="row")
    if np.any(matched < 0):
        return same
    row_of = np.r_[np.arange(nx), nx + matched]  # the row paired with each unknown
    paired = incidence[row_of].tocsc()  # its diagonal is structurally full
    pattern = (abs(paired) + abs(paired.T)).tocsc()
    pattern.data[:] = 1.0
    pattern = (pattern + n * sparse.identity(n)).tocsc()  # diagonally dominant: pivots kept
    # perm_c[j] is where column j goes: the elimination order is its inverse
    order = np.argsort(splu(pattern, permc_spec="MMD_AT_PLUS_A", diag_pivot_thresh=0.0).perm_c)
    xs = [int(j) for j in order if j < nx]
    zs = [int(j) - nx for j in order if j >= nx]
    return xs, zs, [int(matched[k]) for k in zs]
