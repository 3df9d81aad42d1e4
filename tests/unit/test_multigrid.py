"""Aggregation multigrid: assembly, Galerkin coarsening, K-cycle convergence."""

import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from cathode_dem.properties import multigrid, transport
from cathode_dem.properties.voxels import AM, BC, PORE


def reference_matrix(sigma: np.ndarray) -> np.ndarray:
    """Dense finite-volume matrix over all cells, face by face (harmonic means)."""
    shape = sigma.shape
    size = sigma.size
    a = np.zeros((size, size))
    flat = np.arange(size).reshape(shape)
    for axis in range(3):
        for cell in np.ndindex(*shape):
            other = list(cell)
            other[axis] += 1
            if other[axis] == shape[axis]:
                continue
            s, t = sigma[cell], sigma[tuple(other)]
            g = 2 * s * t / (s + t) if s > 0 and t > 0 else 0.0
            i, j = flat[cell], flat[tuple(other)]
            a[i, i] += g
            a[j, j] += g
            a[i, j] -= g
            a[j, i] -= g
    for layer in (0, -1):
        for i, s in zip(flat[layer].ravel(), sigma[layer].ravel(), strict=True):
            a[i, i] += 2 * s
    return a


def random_sigma(shape, seed=0, values=(1.0,)):
    rng = np.random.default_rng(seed)
    return np.where(rng.random(shape) < 0.7, rng.choice(values, size=shape), 0.0)


@pytest.mark.parametrize("shape", [(7, 6, 5), (4, 1, 3), (1, 5, 2), (6, 3, 1), (1, 1, 1)])
def test_assemble_matches_face_by_face_reference(shape):
    sigma = random_sigma(shape, values=(1.0, 0.3, 2e-3))
    level = multigrid.assemble(multigrid.face_grid(sigma))
    ref = reference_matrix(sigma)
    active = np.flatnonzero(level.active)
    np.testing.assert_array_equal(active, np.flatnonzero(np.diag(ref) > 0))
    np.testing.assert_allclose(level.matrix.toarray(), ref[np.ix_(active, active)], rtol=1e-14)
    assert level.matrix.has_canonical_format or level.matrix.nnz == 0


@pytest.mark.parametrize("shape", [(9, 7, 6), (5, 4, 1), (3, 8, 5)])
def test_coarse_levels_are_the_galerkin_operator(shape):
    """Summed face conductances equal P^T A P with piecewise-constant aggregation."""
    sigma = random_sigma(shape, seed=1, values=(1.0, 0.5))
    levels = multigrid.hierarchy(multigrid.face_grid(sigma), coarsest=1)
    assert len(levels) >= 3
    for fine, coarse in zip(levels[:-1], levels[1:], strict=True):
        n, nc = fine.matrix.shape[0], coarse.matrix.shape[0]
        p = sp.csr_matrix((np.ones(n), fine.aggregate, np.arange(n + 1)), shape=(n, nc))
        galerkin = (p.T @ fine.matrix @ p).toarray()
        np.testing.assert_allclose(coarse.matrix.toarray(), galerkin, rtol=1e-13, atol=1e-15)
        # every coarse unknown aggregates at least one fine unknown, each exactly once
        assert np.array_equal(np.unique(fine.aggregate), np.arange(nc))


def packing_pore(n: int, seed: int = 0) -> np.ndarray:
    """Pore space between random overlapping spheres of radius 4, porosity ~0.45."""
    rng = np.random.default_rng(seed)
    grid = np.indices((n, n, n)).reshape(3, -1).T + 0.5
    solid = np.zeros(n**3, dtype=bool)
    for c in rng.random((int(0.8 * n**3 / (4 / 3 * np.pi * 64)), 3)) * n:
        solid |= ((grid - c) ** 2).sum(axis=1) <= 16
    return ~solid.reshape(n, n, n)


def test_kcycle_fcg_converges_fast_and_matches_direct_solve():
    pore = packing_pore(40)
    sigma = np.where(transport.percolating_mask(pore), 1.0, 0.0)
    grid, fine, rhs, _, _ = transport.system(sigma)
    levels = multigrid.hierarchy(grid, fine)
    assert len(levels) >= 3  # a real multilevel cycle, not just the direct coarse solve
    kcycle = multigrid.KCyclePreconditioner(levels)
    phi, iterations = multigrid.flexible_cg(fine.matrix, rhs, kcycle.apply, 1e-10, 100)
    exact = spla.spsolve(fine.matrix.tocsc(), rhs)
    assert np.linalg.norm(rhs - fine.matrix @ phi) <= 1e-10 * np.linalg.norm(rhs)
    np.testing.assert_allclose(phi, exact, atol=1e-8)
    assert iterations <= 20  # 2x2x2 aggregation with a K-cycle: level-independent rate


def test_pore_and_multiphase_problems_take_their_preconditioners():
    pore = packing_pore(24, seed=3)
    labels = np.where(pore, PORE, AM).astype(np.uint8)
    labels[::2][~pore[::2]] = BC
    diffusion = transport.pore_diffusivity(labels, 1.0, 1e-10)["result"]
    assert diffusion.method == transport.METHOD
    electrical = transport.electrical_conductivity(labels, 1.0, 1e-7, 1.0, 1e-10)
    assert electrical.method == transport.METHOD_MULTIPHASE
    assert electrical.residual <= 1e-10 and electrical.iterations <= 60


def test_dissipation_flux_is_quadratically_accurate():
    """At a loose tolerance the dissipation estimate beats the inlet flux by orders."""
    pore = packing_pore(40, seed=5)
    labels = np.where(pore, PORE, AM).astype(np.uint8)
    tight = transport.pore_diffusivity(labels, 1.0, 1e-12)["result"]
    loose = transport.pore_diffusivity(labels, 1.0, 1e-4)["result"]
    error = abs(loose.flux / tight.flux - 1)
    assert error < 1e-5
    assert loose.flux >= tight.flux * (1 - 1e-12)  # an upper bound (minimum dissipation)
    assert loose.flux_imbalance > 10 * error  # the inlet and outlet fluxes are not as good
