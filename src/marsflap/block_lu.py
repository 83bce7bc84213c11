"""Direct solution of a sparse matrix whose graph splits into many small independent blocks: the
assembled Jacobian of a vectorised Newton loop, one block of a few unknowns per design (the sizing
loop of :class:`~marsflap.groups.hover_sizing.LiftBalanceLoop`: 4 unknowns per design, 4 x 10^4 unknowns
at 10^4 designs).

The blocks are the connected components of the matrix's graph (``scipy.sparse.csgraph``); they are
gathered dense and grouped by size.  Each group is factorised at once: by elimination without row
exchanges over the blocks' common sparsity pattern, each pivot step one numpy operation over all the
blocks (:class:`StaticPatternLU`), or, where a pivot is too small for that, by the blocks' inverses
(``numpy.linalg.inv`` over the stack, :class:`BlockInverse`).  This is exact linear algebra (a
block-diagonal matrix is solved block by block), with the cost of the small blocks instead of a sparse
LU with a fill-reducing ordering of the whole matrix: scipy's SuperLU took ~0.1 s per factorisation at
10^4 designs, a quarter of a HoverSizing solve, and the batched inverses 36 ms (cProfile, 2026-12-21,
9-unknown blocks).

Plain numpy/scipy, no OpenMDAO: :class:`marsflap._openmdao_compat.BlockDiagonalDirectSolver` hands it
the assembled matrix.
"""

import functools

import numpy as np
from scipy.sparse import csc_matrix
from scipy.sparse.csgraph import connected_components

#: the largest block inverted dense; a matrix with a larger connected component is left to a sparse LU
MAX_BLOCK_SIZE = 64


class BlockStructure:
    """Where the non-zeros of a CSC matrix go in its dense blocks: per block size, the global indices of
    the blocks' rows in local order (nb, s) and, per stored entry, its block and local row and column.

    ``BlockStructure.of(matrix)`` returns ``None`` when the largest block exceeds ``max_block``."""

    def __init__(self, indptr, indices, labels):
        n = len(indptr) - 1
        sizes = np.bincount(labels)
        order = np.argsort(labels, kind="stable")               # rows grouped by block
        starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
        local = np.empty(n, dtype=np.intp)
        local[order] = np.arange(n) - np.repeat(starts, sizes)
        rows, cols = indices, np.repeat(np.arange(n), np.diff(indptr))
        entry_block = labels[rows]
        self.indptr, self.indices = indptr.copy(), indices.copy()
        self.shape = (n, n)
        self.groups = []                      # (size, rows (nb, s), entries, slot, local row, local col)
        for size in np.unique(sizes):
            blocks = np.flatnonzero(sizes == size)
            slot_of_block = np.full(len(sizes), -1, dtype=np.intp)
            slot_of_block[blocks] = np.arange(len(blocks))
            # the global rows of each block of this size, in local order
            members = np.flatnonzero(slot_of_block[labels] >= 0)
            rows_by_slot = np.empty((len(blocks), size), dtype=np.intp)
            rows_by_slot[slot_of_block[labels[members]], local[members]] = members
            entries = np.flatnonzero(slot_of_block[entry_block] >= 0)
            self.groups.append((int(size), rows_by_slot, entries, slot_of_block[entry_block[entries]],
                                local[rows[entries]], local[cols[entries]]))

    @classmethod
    def of(cls, matrix, max_block=MAX_BLOCK_SIZE):
        """The block structure of a square CSC ``matrix``, or ``None`` if a block has more than
        ``max_block`` unknowns (or the matrix is not square CSC)."""
        if not isinstance(matrix, csc_matrix) or matrix.shape[0] != matrix.shape[1] or matrix.shape[0] == 0:
            return None
        # the stored pattern, not the values: an entry that is zero now (csgraph drops it) may not be next time
        pattern = csc_matrix((np.ones(matrix.nnz), matrix.indices, matrix.indptr), shape=matrix.shape)
        _, labels = connected_components(pattern, directed=False)
        if np.bincount(labels).max() > max_block:
            return None
        return cls(matrix.indptr, matrix.indices, labels)

    def matches(self, matrix):
        """Whether ``matrix`` has this structure's sparsity pattern (the same stored entries)."""
        return (isinstance(matrix, csc_matrix) and matrix.shape == self.shape
                and np.array_equal(matrix.indptr, self.indptr) and np.array_equal(matrix.indices, self.indices))


#: pivots of the elimination without row exchanges below this fraction of their block's largest entry,
#: or factors above 1/this times it, send the block group to the pivoting inverse instead
PIVOT_TOLERANCE = 1e-10


@functools.lru_cache(maxsize=64)
def _symbolic(pattern_bytes, size):
    """The symbolic part of :class:`StaticPatternLU` for a boolean (size, size) pattern, computed once per
    pattern (a Newton loop factorises the same pattern at every step): the elimination order (unknowns with a
    diagonal entry first) and, in that order, per column k the rows i > k of L's fill (``below``), per row i
    the columns k < i of L's fill (``lower``) and the columns j > i of U's (``upper``)."""
    pattern = np.frombuffer(pattern_bytes, dtype=bool).reshape(size, size)
    order = np.argsort(~np.diag(pattern), kind="stable")
    fill = pattern[order][:, order] | np.eye(size, dtype=bool)
    later = np.arange(size)[None, :] > np.arange(size)[:, None]          # later[k, i]: i > k
    for k in range(size):                                   # symbolic elimination: where the factors fill in
        fill[np.ix_(fill[:, k] & later[k], fill[k] & later[k])] = True
    below = tuple(np.flatnonzero(fill[:, k] & later[k]) for k in range(size))
    lower = tuple(np.flatnonzero(fill[i, :i]) for i in range(size))
    upper = tuple(np.flatnonzero(fill[i] & later[i]) for i in range(size))
    return order, below, lower, upper


class StaticPatternLU:
    """LU factors (no row exchanges) of a stack of blocks that share one sparsity pattern, computed
    over the pattern's fill only, each step vectorised over the blocks: a few numpy operations per
    pivot instead of one LAPACK call per block.  The Jacobian of a vectorised explicit chain closed by
    one residual (a loop such as the sizing's) is lower triangular but for the closing row, so its fill is
    small; ``numpy.linalg.inv`` of 10^4 such 9x9 blocks took 36 ms, a fifth of a HoverSizing solve (cProfile,
    2026-12-21, when the sizing loop still held the wing geometry and the lift).

    The unknowns without a diagonal entry (an implicit state whose residual does not read it, such as
    the sizing's Re) are eliminated last, after the chain they close: their pivot is then the loop's
    Schur complement.  ``StaticPatternLU.of(dense, pattern)`` returns ``None`` when a pivot is small
    against its block (:data:`PIVOT_TOLERANCE`) or the factors grow: such a group needs row exchanges."""

    def __init__(self, factors, lower, upper, order):
        self.factors = factors            # (s, s, nb): L below the diagonal (unit diagonal), U on and above
        self.lower = lower                # per row i: the columns k < i of L's fill
        self.upper = upper                # per row i: the columns j > i of U's fill
        self.order = order                # the elimination order of the block's unknowns (a symmetric permutation)

    @classmethod
    def of(cls, dense, pattern):
        """Factors of the blocks ``dense`` (s, s, nb: the blocks last, so that an entry of every block is
        one contiguous vector) whose entries lie in ``pattern`` (s, s), or ``None``."""
        order, below, lower, upper = _symbolic(pattern.tobytes(), len(pattern))
        lu = dense[order][:, order]                             # (fancy indexing: a copy)
        size = len(order)
        scale = np.abs(lu).max(axis=(0, 1))
        work = np.empty(lu.shape[2], dtype=lu.dtype)
        for k in range(size):
            pivot = lu[k, k]
            if not np.all(np.abs(pivot) > PIVOT_TOLERANCE * scale):
                return None
            for i in below[k]:
                lu[i, k] /= pivot
                for j in upper[k]:
                    lu[i, j] -= np.multiply(lu[i, k], lu[k, j], out=work)
        if not np.all(np.abs(lu).max(axis=(0, 1)) < scale / PIVOT_TOLERANCE):
            return None
        return cls(lu, lower, upper, order)

    def solve(self, b, trans="N"):
        """x with A x = b (``'T'``: A^T x = b) for a stack b of shape (nb, s) or (nb, s, m)."""
        lu, size = self.factors, len(self.lower)
        x = np.moveaxis(b, 1, 0)[self.order].astype(np.result_type(b, lu))     # (s, nb[, m]), a copy
        lu = lu[..., None] if b.ndim == 3 else lu          # a factor broadcast over right-hand sides
        if trans == "N":                                    # L y = b, then U x = y
            for i in range(size):
                for k in self.lower[i]:
                    x[i] -= lu[i, k] * x[k]
            for i in reversed(range(size)):
                for j in self.upper[i]:
                    x[i] -= lu[i, j] * x[j]
                x[i] /= lu[i, i]
        else:                                               # U^T y = b, then L^T x = y
            for i in range(size):
                x[i] /= lu[i, i]
                for j in self.upper[i]:
                    x[j] -= lu[i, j] * x[i]
            for i in reversed(range(size)):
                for k in self.lower[i]:
                    x[k] -= lu[i, k] * x[i]
        out = np.empty_like(x)
        out[self.order] = x
        return np.moveaxis(out, 0, 1)


class BlockInverse:
    """The dense inverses of a stack of blocks (``numpy.linalg.inv``, with row exchanges): the group's
    factorisation where :class:`StaticPatternLU` declines."""

    def __init__(self, dense):
        if dense.shape[1] == 1:                 # (an unknown coupled to no other): no LAPACK call per block
            with np.errstate(divide="ignore", invalid="ignore"):
                self.inverse = 1.0 / dense
        else:
            self.inverse = np.linalg.inv(dense)
        if not np.all(np.isfinite(self.inverse)):
            raise np.linalg.LinAlgError("a block of the matrix is singular")

    def solve(self, b, trans="N"):
        ops = self.inverse if trans == "N" else np.swapaxes(self.inverse, 1, 2)
        return np.matmul(ops, b[..., None])[..., 0] if b.ndim == 2 else np.matmul(ops, b)


class BlockDiagonalLU:
    """The factorised matrix, one factorisation per group of equal-sized blocks: elimination over the
    blocks' common pattern (:class:`StaticPatternLU`) where its pivots allow, else the blocks' inverses
    (:class:`BlockInverse`).  ``solve(b, trans='N')`` solves A x = b (``'T'``: A^T x = b), the interface
    of scipy's ``SuperLU`` that OpenMDAO's DirectSolver calls.

    Raises ``numpy.linalg.LinAlgError`` for a singular block (or one whose inverse is not finite)."""

    def __init__(self, structure, data):
        self.structure = structure
        self.factors = []
        for size, rows, entries, slot, r, c in structure.groups:
            dense = np.zeros((size, size, len(rows)), dtype=data.dtype)
            dense[r, c, slot] = data[entries]
            pattern = np.zeros((size, size), dtype=bool)
            pattern[r, c] = True
            factors = StaticPatternLU.of(dense, pattern) if size > 1 else None
            self.factors.append(factors if factors is not None else BlockInverse(np.moveaxis(dense, 2, 0)))

    def solve(self, b, trans="N"):
        b = np.asarray(b)
        x = np.empty(b.shape, dtype=np.result_type(b, *(f.factors if isinstance(f, StaticPatternLU) else f.inverse
                                                       for f in self.factors)))
        for (size, rows, *_), factors in zip(self.structure.groups, self.factors):
            x[rows] = factors.solve(b[rows], trans)
        return x


def factor(matrix, structure=None):
    """:class:`BlockDiagonalLU` of a CSC ``matrix`` (reusing ``structure`` when the pattern matches), or
    ``None`` if its blocks are too large.  Returns ``(lu, structure)``."""
    if structure is None or not structure.matches(matrix):
        structure = BlockStructure.of(matrix)
    if structure is None:
        return None, None
    return BlockDiagonalLU(structure, matrix.data), structure
