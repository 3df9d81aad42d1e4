"""Aggregation multigrid for cell-centred conduction problems on voxel grids.

A level is a grid of cells joined by face conductances (``Grid``): the conductance
from each cell to its + neighbour along each axis, plus Dirichlet conductances on
the first and last layers of axis 0. Cells without any conductance are inactive
and carry no unknown. Coarsening merges 2 x 2 x 2 blocks of cells and sums the
conductances crossing each coarse face: this is exactly the Galerkin operator
``P^T A P`` of piecewise-constant aggregation, obtained from array sums instead of
sparse matrix products, and every level stays a 7-point grid. Unsmoothed
aggregation alone gives a weak V-cycle; the K-cycle (two flexible-CG steps per
coarse level, preconditioned by the next level; Notay & Vassilevski, "Recursive
Krylov-based multigrid cycles", Numer. Linear Algebra Appl. 2008) restores a
convergence rate that does not degrade with the number of levels (iteration counts
per volume and tolerance, and the comparison with pyamg's hierarchies, are in
BENCHMARKS.md). Smoothing is Gauss-Seidel (pyamg's compiled kernel). The outer
solver is flexible CG, because the K-cycle is not a fixed linear operator.

Geometric aggregates ignore the conductance, so the method suits images with one
conductivity value: where phases of very different conductivity meet, aggregates
straddle the boundaries and the iterations grow many-fold; ``transport`` uses
classical AMG for such images.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from pyamg.amg_core import gauss_seidel

COARSEST_CELLS = 4000
K_CYCLE_REDUCTION = 0.25  # a coarse level's second FCG step is skipped below this residual ratio


@dataclass
class Grid:
    """Face conductances of one level on an ``(n0, n1, n2)`` cell grid.

    ``plus[a]`` holds, for each cell, the conductance to its neighbour at +1 along
    axis ``a`` (zero on the last layer of that axis); ``inlet`` and ``outlet`` (shape
    ``(n1, n2)``) the Dirichlet conductances of the first and last layers of axis 0.
    """

    plus: tuple[np.ndarray, np.ndarray, np.ndarray]
    inlet: np.ndarray
    outlet: np.ndarray

    @property
    def shape(self) -> tuple[int, int, int]:
        return self.plus[0].shape

    def diagonal(self) -> np.ndarray:
        """Sum of the conductances around each cell (the matrix diagonal)."""
        d = np.zeros(self.shape)
        for axis, g in enumerate(self.plus):
            d += g
            lo = [slice(None)] * 3
            hi = [slice(None)] * 3
            lo[axis], hi[axis] = slice(1, None), slice(None, -1)
            d[tuple(lo)] += g[tuple(hi)]
        d[0] += self.inlet
        d[-1] += self.outlet
        return d


def face_grid(sigma: np.ndarray) -> Grid:
    """Harmonic-mean face conductances of a cell conductivity image, unit voxels.

    The potential is fixed on the outer faces of the first and last layers of axis 0
    (half a cell from the cell centres: conductance ``2 sigma``); the other sides
    are insulated. ``2 / (1/a + 1/b)`` is zero when either cell is zero.
    """
    with np.errstate(divide="ignore"):
        resistivity = 1.0 / sigma
    plus = []
    for axis in range(3):
        g = np.zeros(sigma.shape)
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(None, -1), slice(1, None)
        out = g[tuple(lo)]
        np.add(resistivity[tuple(lo)], resistivity[tuple(hi)], out=out)
        np.divide(2.0, out, out=out)
        plus.append(g)
    return Grid(tuple(plus), 2.0 * sigma[0], 2.0 * sigma[-1])


def _pair_sum(a: np.ndarray, axis: int) -> np.ndarray:
    """Sum neighbouring pairs along ``axis`` (a trailing zero layer pads odd lengths)."""
    if a.shape[axis] % 2:
        pad = [(0, 0)] * a.ndim
        pad[axis] = (0, 1)
        a = np.pad(a, pad)
    shape = list(a.shape)
    shape[axis : axis + 1] = [shape[axis] // 2, 2]
    return a.reshape(shape).sum(axis=axis + 1)


def coarsen(grid: Grid) -> Grid:
    """The grid of 2 x 2 x 2 blocks: each coarse face sums the fine faces crossing it."""
    plus = []
    for axis, g in enumerate(grid.plus):
        take = [slice(None)] * 3
        take[axis] = slice(1, None, 2)
        crossing = g[tuple(take)]
        if g.shape[axis] % 2:  # the padded block's last face: zero
            pad = [(0, 0)] * 3
            pad[axis] = (0, 1)
            crossing = np.pad(crossing, pad)
        for other in range(3):
            if other != axis:
                crossing = _pair_sum(crossing, other)
        plus.append(crossing)
    inlet = _pair_sum(_pair_sum(grid.inlet, 0), 1)
    outlet = _pair_sum(_pair_sum(grid.outlet, 0), 1)
    return Grid(tuple(plus), inlet, outlet)


@dataclass
class Level:
    """One level's matrix over its active cells and the map to the next level."""

    matrix: sp.csr_matrix
    active: np.ndarray  # bool grid: cells with an unknown
    aggregate: np.ndarray | None = None  # coarse unknown of each unknown


def assemble(grid: Grid) -> Level:
    """CSR matrix over the active cells (positive diagonal), columns in grid order.

    The 7-point stencil of the whole grid is laid out as diagonals (scipy DIA, where
    ``data[k, j]`` is the entry of column ``j``) and converted to CSR by scipy's
    compiled kernel, which drops the zero couplings; inactive cells are then empty
    rows, removed by renumbering the columns and keeping their row pointers.
    """
    shape = grid.shape
    size = int(np.prod(shape))
    diag = grid.diagonal().ravel()
    axes = [axis for axis in range(3) if shape[axis] > 1]  # a length-1 axis has no faces
    data = np.zeros((1 + 2 * len(axes), size))
    data[0] = diag
    offsets = [0]
    for row, axis in enumerate(axes):
        g = grid.plus[axis].ravel()
        stride = int(np.prod(shape[axis + 1 :]))
        # row r couples to r + stride through r's + face: column r + stride holds it
        # (offset +stride), column r holds the same face for row r + stride (-stride)
        np.negative(g, out=data[1 + 2 * row])
        np.negative(g[:-stride], out=data[2 + 2 * row, stride:])
        offsets += [-stride, stride]
    full = sp.dia_matrix((data, offsets), shape=(size, size)).tocsr()
    del data
    active = diag > 0
    cells = np.flatnonzero(active)
    index = np.cumsum(active, dtype=full.indices.dtype) - 1
    indptr = np.append(full.indptr[cells], full.indptr[-1])
    matrix = sp.csr_matrix((full.data, index[full.indices], indptr), shape=(cells.size,) * 2)
    matrix.has_sorted_indices = True
    return Level(matrix, active.reshape(shape))


def hierarchy(grid: Grid, fine: Level | None = None, coarsest: int = COARSEST_CELLS) -> list[Level]:
    """Levels from the fine grid (``fine``, if already assembled) down to at most
    ``coarsest`` unknowns (solved directly)."""
    levels = [fine or assemble(grid)]
    while levels[-1].matrix.shape[0] > coarsest and max(grid.shape) > 1:
        fine = levels[-1]
        grid = coarsen(grid)
        coarse = assemble(grid)
        number = np.cumsum(coarse.active, dtype=np.int32).reshape(coarse.active.shape) - 1
        blocks = np.ix_(*(np.arange(n) // 2 for n in fine.active.shape))
        fine.aggregate = number[blocks][fine.active]
        levels.append(coarse)
    return levels


class KCyclePreconditioner:
    """One K-cycle of the aggregation hierarchy: ``apply(r)`` approximates ``A^-1 r``.

    The cycle runs in ``dtype`` (float32 by default: it halves the memory traffic of
    the smoothing sweeps, and a preconditioner needs no more precision than its
    convergence rate; the outer CG keeps float64).
    """

    def __init__(self, levels: list[Level], dtype: type = np.float32):
        self.dtype = dtype
        self.matrices = [_with_dtype(lv.matrix, dtype) for lv in levels[:-1]]
        # piecewise-constant prolongation; its transpose (a CSC view) restricts
        self.prolongations = [
            sp.csr_matrix(
                (np.ones(lv.aggregate.size, dtype), lv.aggregate, np.arange(lv.aggregate.size + 1)),
                shape=(lv.aggregate.size, coarse.matrix.shape[0]),
            )
            for lv, coarse in zip(levels[:-1], levels[1:], strict=True)
        ]
        self.coarsest = spla.splu(levels[-1].matrix.tocsc())

    def apply(self, r: np.ndarray) -> np.ndarray:
        return self._cycle(0, r.astype(self.dtype)).astype(r.dtype)

    def _cycle(self, depth: int, b: np.ndarray) -> np.ndarray:
        if depth == len(self.matrices):
            return self.coarsest.solve(b.astype(np.float64)).astype(self.dtype)
        a, prolongation = self.matrices[depth], self.prolongations[depth]
        n = a.shape[0]
        # no pre-smoothing (the residual is b itself: no matrix product), then a
        # forward and a backward Gauss-Seidel sweep after the coarse correction:
        # in trials fewer outer iterations and less time than one sweep before and
        # one after
        if depth + 1 == len(self.matrices):
            correction = self._cycle(depth + 1, prolongation.T @ b)
        else:
            correction = self._two_step_fcg(depth + 1, prolongation.T @ b)
        x = prolongation @ correction
        gauss_seidel(a.indptr, a.indices, a.data, x, b, 0, n, 1)
        gauss_seidel(a.indptr, a.indices, a.data, x, b, n - 1, -1, -1)
        return x

    def _two_step_fcg(self, depth: int, r: np.ndarray) -> np.ndarray:
        """Up to two flexible-CG steps on level ``depth``, each preconditioned by its cycle."""
        a = self.matrices[depth]
        v = self._cycle(depth, r)
        w = a @ v
        rho = float(v @ w)
        alpha = float(v @ r) / rho
        r2 = r - alpha * w
        if np.linalg.norm(r2) <= K_CYCLE_REDUCTION * np.linalg.norm(r):
            return alpha * v
        v2 = self._cycle(depth, r2)
        w2 = a @ v2
        gamma = float(v @ w2)
        rho2 = float(v2 @ w2) - gamma * gamma / rho
        if rho2 <= 0.0:  # v2 adds nothing new within rounding
            return alpha * v
        alpha2 = float(v2 @ r2) / rho2
        v *= alpha - gamma * alpha2 / rho
        v += alpha2 * v2
        return v


def _with_dtype(matrix: sp.csr_matrix, dtype: type) -> sp.csr_matrix:
    """The same CSR structure (shared index arrays) with values in ``dtype``."""
    return sp.csr_matrix(
        (matrix.data.astype(dtype), matrix.indices, matrix.indptr), shape=matrix.shape
    )


def flexible_cg(
    matrix: sp.csr_matrix,
    rhs: np.ndarray,
    preconditioner: Callable[[np.ndarray], np.ndarray],
    tol: float,
    maxiter: int,
) -> tuple[np.ndarray, int]:
    """Flexible CG, FCG(1), from zero; stop when ``||b - A x|| <= tol ||b||`` (recursive).

    Each direction is the preconditioned residual made A-orthogonal to the previous
    direction, which keeps CG's convergence with a preconditioner that varies.
    """
    x = np.zeros_like(rhs)
    r = rhs.copy()
    target = tol * np.linalg.norm(rhs)
    p = q = None
    pq = 1.0
    for iteration in range(1, maxiter + 1):
        z = preconditioner(r)
        p = z if p is None else z - (z @ q) / pq * p
        q = matrix @ p
        pq = p @ q
        alpha = (p @ r) / pq
        x += alpha * p
        r -= alpha * q
        if np.linalg.norm(r) <= target:
            return x, iteration
    return x, maxiter
