"""Steady conduction/diffusion through a voxel image along grid axis 0.

Finite volumes, cell-centred, cubic voxels. Face conductance between two cells is
the harmonic mean ``2 s_i s_j / (s_i + s_j)`` (zero if either cell is zero, so
non-conducting phases and the cylinder wall carry no flux). Potential 1 and 0 are
imposed on the outer faces of the first and last layers through a half-cell
conductance ``2 s``. Only cells of face-connected clusters touching both ends
enter the system (dead ends and islands carry no flux and would make it
singular). The SPD system is solved by conjugate gradients preconditioned with
one V-cycle of classical (Ruge-Stuben) AMG from pyamg, symmetric Gauss-Seidel
smoothing. Classical strength (relative to a row's largest coupling) and
Gauss-Seidel do not see the absolute conductivity of a region, so contrasts up
to 1e9 cost no extra iterations (17-35 on filament images, measured; smoothed
aggregation, even Jacobi-scaled, needed 16 to 190 depending on the contrast).
CG stops on ``||b - A x|| / ||b|| <= tol``; float64 limits the accuracy to
about machine epsilon times the contrast.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyamg
import scipy.sparse as sp
from scipy import ndimage

from cathode_dem.voxels import AM, BC, OUTSIDE, PORE

METHOD = (
    "PCG, preconditioned by one pyamg Ruge-Stuben AMG V-cycle (symmetric Gauss-Seidel), float64"
)


@dataclass(frozen=True)
class TransportResult:
    """Effective conductivity of the image along axis 0 (same units as the input).

    ``sigma_eff = I L / (A dV)`` with ``A`` the area of the domain cross-section
    (the non-OUTSIDE cells of a layer, i.e. the filament cross-section), ``L`` the
    grid length, ``dV = 1``. ``flux`` is the total flux ``I`` (input units x m)
    through the inlet face for a unit potential difference, ``flux_imbalance``
    ``|I_in - I_out| / I_in``. ``potential`` is NaN outside the percolating cells.
    """

    sigma_eff: float
    flux: float
    flux_imbalance: float
    residual: float
    iterations: int
    method: str
    percolating_fraction: float
    percolating_cells: int
    cross_section_area: float
    length: float
    potential: np.ndarray = field(repr=False)


def percolating_mask(conducting: np.ndarray) -> np.ndarray:
    """Cells of face-connected clusters of ``conducting`` that touch both end layers."""
    clusters, _ = ndimage.label(conducting)
    both = np.intersect1d(clusters[0], clusters[-1])
    return np.isin(clusters, both[both > 0])


def _assemble(sigma: np.ndarray, mask: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray, tuple]:
    """Matrix, right-hand side and the inlet/outlet boundary terms (conductances / voxel size)."""
    n = int(mask.sum())
    index = np.full(sigma.shape, -1, dtype=np.int64)
    index[mask] = np.arange(n)
    s = np.where(mask, sigma, 0.0)
    rows, cols, vals = [], [], []
    diag = np.zeros(n)
    for axis in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(None, -1), slice(1, None)
        a, b = s[tuple(lo)], s[tuple(hi)]
        connected = (a > 0) & (b > 0)
        g = 2.0 * a[connected] * b[connected] / (a[connected] + b[connected])
        i, j = index[tuple(lo)][connected], index[tuple(hi)][connected]
        rows += [i, j]
        cols += [j, i]
        vals += [-g, -g]
        diag += np.bincount(i, g, n) + np.bincount(j, g, n)
    inlet, outlet = index[0][mask[0]], index[-1][mask[-1]]
    g_in, g_out = 2.0 * s[0][mask[0]], 2.0 * s[-1][mask[-1]]
    diag += np.bincount(inlet, g_in, n) + np.bincount(outlet, g_out, n)
    rhs = np.bincount(inlet, g_in, n)
    rows.append(np.arange(n))
    cols.append(np.arange(n))
    vals.append(diag)
    matrix = sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
    )
    return matrix, rhs, (inlet, g_in, outlet, g_out)


def _pcg(matrix, rhs, preconditioner, tol, maxiter):
    """Preconditioned CG from zero; stop when ``||r|| <= tol ||rhs||`` (recursive residual)."""
    x = np.zeros_like(rhs)
    r = rhs.copy()
    target = tol * np.linalg.norm(rhs)
    z = preconditioner @ r
    p = z.copy()
    rz = r @ z
    for iteration in range(1, maxiter + 1):
        q = matrix @ p
        alpha = rz / (p @ q)
        x += alpha * p
        r -= alpha * q
        if np.linalg.norm(r) <= target:
            return x, iteration
        z = preconditioner @ r
        rz_new = r @ z
        p = z + (rz_new / rz) * p
        rz = rz_new
    return x, maxiter


def effective_conductivity(
    conductivity: np.ndarray,
    voxel_size: float,
    tol: float = 1e-8,
    domain: np.ndarray | None = None,
    maxiter: int = 2000,
) -> TransportResult:
    """Effective conductivity along axis 0 of a 3D float64 conductivity image.

    ``domain`` (bool, default all cells) defines the cross-section area used for
    normalisation: the mean number of domain cells per layer times ``voxel_size**2``.
    """
    sigma = np.asarray(conductivity, dtype=np.float64)
    if sigma.ndim != 3 or np.any(sigma < 0) or not np.all(np.isfinite(sigma)):
        raise ValueError("conductivity must be a finite, non-negative 3D array")
    domain = np.ones(sigma.shape, dtype=bool) if domain is None else np.asarray(domain, bool)
    n0 = sigma.shape[0]
    area = domain.sum() / n0 * voxel_size**2
    length = n0 * voxel_size
    conducting = sigma > 0
    mask = percolating_mask(conducting)
    n = int(mask.sum())
    fraction = n / conducting.sum() if conducting.any() else 0.0
    potential = np.full(sigma.shape, np.nan)
    if n == 0:
        return TransportResult(
            0.0, 0.0, 0.0, 0.0, 0, "none: no percolating cluster", 0.0, 0, area, length, potential
        )
    scale = sigma[mask].max()
    matrix, rhs, (inlet, g_in, outlet, g_out) = _assemble(sigma / scale, mask)
    smoother = ("gauss_seidel", {"sweep": "symmetric"})
    amg = pyamg.ruge_stuben_solver(
        matrix, presmoother=smoother, postsmoother=smoother, max_coarse=500
    )
    phi, iterations = _pcg(matrix, rhs, amg.aspreconditioner(cycle="V"), tol, maxiter)
    residual = float(np.linalg.norm(rhs - matrix @ phi) / np.linalg.norm(rhs))
    flux_in = float(g_in @ (1.0 - phi[inlet]))
    flux_out = float(g_out @ phi[outlet])
    flux = 0.5 * (flux_in + flux_out)
    potential[mask] = phi
    return TransportResult(
        sigma_eff=float(scale * flux * length / (area / voxel_size)),
        flux=float(scale * voxel_size * flux),
        flux_imbalance=abs(flux_in - flux_out) / flux_in,
        residual=residual,
        iterations=iterations,
        method=METHOD,
        percolating_fraction=float(fraction),
        percolating_cells=n,
        cross_section_area=float(area),
        length=float(length),
        potential=potential,
    )


def pore_diffusivity(labels: np.ndarray, voxel_size: float, tol: float = 1e-8) -> dict:
    """Ionic transport through the pore phase of a label image (pore 1, solids 0).

    Porosities are fractions of the non-OUTSIDE cells: ``porosity`` counts all pore
    cells, ``porosity_percolating`` only pore clusters touching both ends.
    ``tortuosity_factor = porosity / (D_eff/D0)`` (total porosity),
    ``tortuosity_factor_percolating`` uses the percolating porosity,
    ``macmullin_number = D0/D_eff``. Without a percolating path D_eff = 0 and the
    three ratios are None, with a ``note``.
    """
    domain = labels != OUTSIDE
    pore = labels == PORE
    result = effective_conductivity(pore.astype(np.float64), voxel_size, tol, domain=domain)
    porosity = float(pore.sum() / domain.sum())
    porosity_percolating = float(result.percolating_cells / domain.sum())
    out = {
        "effective_diffusivity": result.sigma_eff,
        "porosity": porosity,
        "porosity_percolating": porosity_percolating,
        "tortuosity_factor": None,
        "tortuosity_factor_percolating": None,
        "macmullin_number": None,
        "porosity_convention": "fractions of the cylinder volume (non-OUTSIDE voxels); "
        "tortuosity_factor uses the total porosity, tortuosity_factor_percolating the "
        "porosity of pore clusters connected to both ends",
        "result": result,
    }
    if result.sigma_eff > 0:
        out["tortuosity_factor"] = porosity / result.sigma_eff
        out["tortuosity_factor_percolating"] = porosity_percolating / result.sigma_eff
        out["macmullin_number"] = 1.0 / result.sigma_eff
    else:
        out["note"] = "no pore path connects the two ends: D_eff = 0, tortuosity infinite"
    return out


def electrical_conductivity(
    labels: np.ndarray,
    voxel_size: float,
    conductivity_am: float,
    conductivity_bc: float,
    tol: float = 1e-8,
) -> TransportResult:
    """Electronic conductivity (S/m) of the solids: AM and BC as given, pore 0."""
    sigma = np.zeros(labels.shape)
    sigma[labels == AM] = conductivity_am
    sigma[labels == BC] = conductivity_bc
    return effective_conductivity(sigma, voxel_size, tol, domain=labels != OUTSIDE)
