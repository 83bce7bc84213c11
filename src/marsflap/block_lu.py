"""Direct solution of a sparse matrix whose graph splits into many small independent blocks: the
assembled Jacobian of a vectorised Newton loop, one block of a few unknowns per design (the sizing
loop of :class:`~marsflap.groups.hover_sizing.LiftBalanceLoop`: 10 unknowns per design, 10^5 unknowns at
10^4 designs).

The blocks are the connected components of the matrix's graph (``scipy.sparse.csgraph``); they are
gathered dense, grouped by size and inverted in batches (``numpy.linalg.inv`` over a stack), and a
solve is one batched matrix-vector product per size.  This is exact linear algebra (the inverse of a
block-diagonal matrix is the block-diagonal of the inverses), with the cost of the small dense blocks
instead of a sparse LU with a fill-reducing ordering of the whole matrix: scipy's SuperLU took
~0.1 s per factorisation at 10^4 designs, a quarter of a HoverSizing solve (cProfile, 2026-12-21).

Plain numpy/scipy, no OpenMDAO: :class:`marsflap._openmdao_compat.BlockDiagonalDirectSolver` hands it
the assembled matrix.
"""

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


class BlockDiagonalLU:
    """The factorised matrix: the inverses of its blocks.  ``solve(b, trans='N')`` solves A x = b
    (``'T'``: A^T x = b), the interface of scipy's ``SuperLU`` that OpenMDAO's DirectSolver calls.

    Raises ``numpy.linalg.LinAlgError`` for a singular block (or one whose inverse is not finite)."""

    def __init__(self, structure, data):
        self.structure = structure
        self.inverses = []
        for size, rows, entries, slot, r, c in structure.groups:
            dense = np.zeros((len(rows), size, size), dtype=data.dtype)
            dense[slot, r, c] = data[entries]
            if size == 1:                       # (an unknown coupled to no other): no LAPACK call per block
                with np.errstate(divide="ignore", invalid="ignore"):
                    inv = 1.0 / dense
            else:
                inv = np.linalg.inv(dense)
            if not np.all(np.isfinite(inv)):
                raise np.linalg.LinAlgError("a block of the matrix is singular")
            self.inverses.append(inv)

    def solve(self, b, trans="N"):
        b = np.asarray(b)
        x = np.empty(b.shape, dtype=np.result_type(b, *(inv.dtype for inv in self.inverses)))
        for (size, rows, *_), inv in zip(self.structure.groups, self.inverses):
            ops = inv if trans == "N" else np.swapaxes(inv, 1, 2)
            x[rows] = np.matmul(ops, b[rows][..., None])[..., 0] if b.ndim == 1 else np.matmul(ops, b[rows])
        return x


def factor(matrix, structure=None):
    """:class:`BlockDiagonalLU` of a CSC ``matrix`` (reusing ``structure`` when the pattern matches), or
    ``None`` if its blocks are too large.  Returns ``(lu, structure)``."""
    if structure is None or not structure.matches(matrix):
        structure = BlockStructure.of(matrix)
    if structure is None:
        return None, None
    return BlockDiagonalLU(structure, matrix.data), structure
