"""The order of the unknowns and equations the compiler hands to the integrator: every
algebraic equation on the diagonal of the unknown it determines, and the sparse LU's fill (in
that order, diagonal pivots, as CSparse factorizes it) growing in proportion to the circuit,
not faster. A rail with K branches (an orifice, a 10-cell line, an injector-sized chamber and its
hole); the fill measured with SuperLU in the matrix's own order, keeping the diagonal."""

import casadi as ca
import numpy as np
import scipy.sparse as sparse
from scipy.sparse.linalg import splu

import injnet
from tests.conftest import CONSTANT_FLUID, circuit


def rail_with_branches(k: int) -> injnet.Model:
    parts = "\n".join(
        f"      z{i}: {{type: orifice, d: 0.3 mm, cd: 0.7}}\n"
        f"      line{i}: {{type: pipe, L: 0.3, d: 2 mm, N: 10, p0: 10 MPa}}\n"
        f"      sac{i}: {{type: chamber, volume: 1 mm^3, p0: 10 MPa}}\n"
        f"      hole{i}: {{type: orifice, d: 0.1 mm, cd: 0.7}}" for i in range(k))
    links = "\n".join(f"      - [z{i}.b, line{i}.a]\n      - [line{i}.b, sac{i}.port, hole{i}.a]\n"
                      f"      - [hole{i}.b, tank.port]" for i in range(k))
    rail = ", ".join(f"z{i}.a" for i in range(k))
    return injnet.compile_circuit(circuit(f"""
    {CONSTANT_FLUID}
    components:
      feed: {{type: pressure_source, p: 10 MPa}}
      pipe: {{type: orifice, d: 1 mm, cd: 0.7}}
      rail: {{type: chamber, volume: 20 cm^3, p0: 10 MPa}}
      tank: {{type: tank, p: 1 bar}}
{parts}
    connections:
      - [feed.port, pipe.a]
      - [pipe.b, rail.port, {rail}]
{links}
    """))


def newton_pattern(model: injnet.Model) -> sparse.csc_matrix:
    """The pattern of the integrator's Newton matrix in the model's order: the ODE rows with
    c_j on their state's diagonal, then the algebraic rows as they are (ones on the pattern)."""
    unknowns = ca.vertcat(model.x, model.z)
    rows, cols = ca.jacobian_sparsity(ca.vertcat(model.ode, model.alg), unknowns).get_triplet()
    n, nx = unknowns.numel(), model.x.numel()
    pattern = sparse.csc_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    return (pattern + sparse.diags(np.r_[np.full(nx, 1e3), np.zeros(n - nx)])).tocsc()


def fill(matrix: sparse.csc_matrix) -> int:
    """Nonzeros of the LU factors in the matrix's own order, pivoting only where a diagonal
    is missing or small (a threshold of 0.1, as a sparse LU that keeps the diagonal)."""
    lu = splu(matrix, permc_spec="NATURAL", diag_pivot_thresh=0.1)
    return lu.L.nnz + lu.U.nnz


def test_algebraic_equations_sit_on_the_diagonal_of_their_unknowns():
    model = rail_with_branches(3)
    rows, cols = ca.jacobian_sparsity(model.alg, model.z).get_triplet()
    assert set(range(model.z.numel())) <= {r for r, c in zip(rows, cols) if r == c}


def test_the_fill_grows_with_the_circuit_not_faster(monkeypatch):
    small, large = rail_with_branches(2), rail_with_branches(16)
    sizes = [m.x.numel() + m.z.numel() for m in (small, large)]
    per_unknown = [fill(newton_pattern(m)) / n for m, n in zip((small, large), sizes)]
    # against the order the compiler assembles the equations in
    monkeypatch.setattr("injnet.compiler.dae.solver_order",
                        lambda x, z, ode, alg: (list(range(x.numel())), list(range(z.numel())),
                                                list(range(alg.numel()))))
    assembled = [fill(newton_pattern(rail_with_branches(k))) / n for k, n in zip((2, 16), sizes)]
    # fill per unknown from 2 to 16 branches: about +17 % in the solver's order, about +100 %
    # in the assembled one (5.9 against 10.0 nonzeros per unknown at 16 branches)
    assert per_unknown[1] < 1.25 * per_unknown[0]
    assert assembled[1] > 1.5 * assembled[0]
    assert per_unknown[1] < 0.7 * assembled[1]
