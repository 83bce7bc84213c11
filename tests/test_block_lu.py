"""marsflap.block_lu: the block-diagonal factorisation against scipy's sparse LU, and the DirectSolver
that uses it (marsflap._openmdao_compat.BlockDiagonalDirectSolver) against OpenMDAO's own."""

import numpy as np
import openmdao.api as om
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from openmdao.utils.assert_utils import assert_check_totals

from marsflap import block_lu
from marsflap._openmdao_compat import BlockDiagonalDirectSolver
from marsflap.groups.hover_sizing import LiftBalanceLoop
from marsflap.problems import build_problem, set_inputs


def _scrambled_block_matrix(sizes, seed=0, dtype=float):
    """A CSC matrix of random dense blocks of the given sizes, rows and columns scrambled by one
    permutation (as a model's variable-major layout scatters each design's unknowns)."""
    rng = np.random.default_rng(seed)
    blocks = [rng.normal(size=(s, s)) + s * np.eye(s) for s in sizes]
    if dtype is complex:
        blocks = [b + 1e-3j * rng.normal(size=b.shape) for b in blocks]
    A = sp.block_diag(blocks, format="csr")
    perm = rng.permutation(A.shape[0])
    return sp.csc_matrix(A[perm][:, perm])


@pytest.mark.parametrize("dtype", [float, complex])
def test_blocks_of_mixed_sizes_solve_as_the_sparse_lu(dtype):
    M = _scrambled_block_matrix([1, 3, 9, 9, 1, 3, 2] * 5, dtype=dtype)
    lu, structure = block_lu.factor(M)
    assert sorted(g[0] for g in structure.groups) == [1, 2, 3, 9]
    ref = sla.splu(M)
    b = np.random.default_rng(1).normal(size=M.shape[0])
    for trans in "NT":
        x = lu.solve(b, trans)
        np.testing.assert_allclose(x, ref.solve(b.astype(M.dtype), trans), rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose((M if trans == "N" else M.T) @ x, b, atol=1e-12)
    B = np.random.default_rng(2).normal(size=(M.shape[0], 3))                 # several right-hand sides
    np.testing.assert_allclose(M @ lu.solve(B), B, atol=1e-12)


def test_the_structure_is_reused_while_the_pattern_is_the_same():
    M = _scrambled_block_matrix([4] * 10)
    _, structure = block_lu.factor(M)
    M2 = M.copy()
    M2.data = M2.data * 2.0
    lu2, structure2 = block_lu.factor(M2, structure)
    assert structure2 is structure
    b = np.ones(M.shape[0])
    np.testing.assert_allclose(M2 @ lu2.solve(b), b, atol=1e-12)
    other = _scrambled_block_matrix([4] * 10, seed=3)
    assert not structure.matches(other)
    assert block_lu.factor(other, structure)[1] is not structure


def test_large_blocks_are_left_to_the_sparse_lu_and_singular_blocks_raise():
    big = _scrambled_block_matrix([block_lu.MAX_BLOCK_SIZE + 1, 2])
    assert block_lu.factor(big) == (None, None)
    M = _scrambled_block_matrix([3, 3]).tolil()
    M[:, 0] = 0.0                                       # one block loses a column's entries
    M = sp.csc_matrix(M)
    with pytest.raises(np.linalg.LinAlgError):
        block_lu.factor(M)


def test_blocks_that_need_row_exchanges_take_the_inverse_and_the_rest_elimination():
    """[[0, 1], [1, 0]] has no LU without row exchanges: its group is inverted, the 3x3 group eliminated."""
    rng = np.random.default_rng(4)
    swaps = [np.array([[0.0, 1.0], [1.0, 0.0]]) + 1e-14 * rng.normal(size=(2, 2)) for _ in range(4)]
    dominant = [rng.normal(size=(3, 3)) + 3 * np.eye(3) for _ in range(4)]
    M = sp.csc_matrix(sp.block_diag(swaps + dominant))
    lu, _ = block_lu.factor(M)
    kinds = {size: type(f) for (size, *_), f in zip(lu.structure.groups, lu.factors)}
    assert kinds == {2: block_lu.BlockInverse, 3: block_lu.StaticPatternLU}
    b = rng.normal(size=M.shape[0])
    for trans in "NT":
        np.testing.assert_allclose((M if trans == "N" else M.T) @ lu.solve(b, trans), b, atol=1e-12)


def test_elimination_over_a_sparse_pattern_fills_in_only_where_it_must():
    """An explicit chain x1 <- x0, x2 <- x1, closed by r(x2) on x0 (the sizing loop's shape): the
    elimination fills in the closing row only, and solves like a dense solve."""
    n, rng = 50, np.random.default_rng(5)
    dense = np.zeros((n, 3, 3))
    dense[:, [0, 1, 2], [0, 1, 2]] = [0.0, 1.0, 1.0]      # the closing residual has no diagonal entry
    dense[:, 1, 0], dense[:, 2, 1], dense[:, 0, 2] = rng.normal(size=(3, n)) + 2.0
    pattern = np.abs(dense).max(axis=0) > 0
    lu = block_lu.StaticPatternLU.of(np.moveaxis(dense, 0, 2), pattern)
    assert lu is not None and list(lu.order) == [1, 2, 0]        # the residual without diagonal last
    assert sum(len(k) for k in lu.lower) + sum(len(j) for j in lu.upper) == 4     # 3 entries + 1 fill
    B = rng.normal(size=(n, 3, 2))
    np.testing.assert_allclose(lu.solve(B), np.linalg.solve(dense, B), rtol=1e-10)
    np.testing.assert_allclose(lu.solve(B, "T"), np.linalg.solve(np.swapaxes(dense, 1, 2), B), rtol=1e-10)
    singular = dense.copy()
    singular[0, 0, 2] = 0.0                               # one block's loop does not close: declined
    assert block_lu.StaticPatternLU.of(np.moveaxis(singular, 0, 2), pattern) is None


def _sizing(n, solver=None):
    rng = np.random.default_rng(7)
    prob = build_problem("sizing", n)
    prob.setup(force_alloc_complex=True)
    if solver is not None:
        loop = next(s for s in prob.model.system_iter(recurse=True, typ=LiftBalanceLoop))
        loop.linear_solver = solver
        prob.setup(force_alloc_complex=True)
    set_inputs(prob, {"mass": 10 ** rng.uniform(-3, 0, n), "aspect_ratio": rng.uniform(2, 6, n),
                      "reduced_frequency": rng.uniform(0.2, 0.6, n)})
    prob.run_model()
    return prob


def test_the_sizing_loop_uses_the_block_solver_and_agrees_with_the_sparse_lu():
    n = 40
    block, direct = _sizing(n), _sizing(n, om.DirectSolver(assemble_jac=True))
    loop = next(s for s in block.model.system_iter(recurse=True, typ=LiftBalanceLoop))
    assert isinstance(loop.linear_solver, BlockDiagonalDirectSolver)
    assert isinstance(loop.linear_solver.block_structure, block_lu.BlockStructure)
    assert max(g[0] for g in loop.linear_solver.block_structure.groups) < 20     # per design, not the whole
    lu = loop.linear_solver._lu                   # each design's block (Re, CL, CL_std) eliminated, not inverted
    assert {size: type(f) for (size, *_), f in zip(lu.structure.groups, lu.factors)}[3] is block_lu.StaticPatternLU
    for name in ("Re", "R", "f", "Phi"):
        np.testing.assert_allclose(block.get_val(name), direct.get_val(name), rtol=1e-12)
    of, wrt = ["R", "f"], ["mass", "aspect_ratio", "reduced_frequency"]
    t_block = block.compute_totals(of, wrt)
    t_direct = direct.compute_totals(of, wrt)
    for key, val in t_direct.items():
        np.testing.assert_allclose(t_block[key], val, rtol=1e-10, atol=1e-14)
    assert_check_totals(block.check_totals(of, wrt, method="cs", out_stream=None), atol=1e-8, rtol=1e-7)


@pytest.mark.filterwarnings("ignore:The top level group has a nonlinear solver")
def test_the_block_solver_falls_back_to_directsolver_on_a_coupled_matrix():
    """One dense unknown vector of 70 entries coupled to each other: a single block over the limit."""
    p = om.Problem()
    n = block_lu.MAX_BLOCK_SIZE + 6
    A = np.random.default_rng(0).normal(size=(n, n)) + n * np.eye(n)
    p.model.add_subsystem("lin", om.LinearSystemComp(size=n, vec_size=1), promotes=["*"])
    p.model.linear_solver = BlockDiagonalDirectSolver(assemble_jac=True)
    p.model.options["assembled_jac_type"] = "csc"
    p.setup()
    p.set_val("A", A)
    p.set_val("b", np.ones(n))
    p.run_model()
    totals = p.compute_totals("x", "b")
    np.testing.assert_allclose(totals["x", "b"], np.linalg.inv(A), rtol=1e-10, atol=1e-12)
    assert p.model.linear_solver.block_structure is None
