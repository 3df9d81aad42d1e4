"""Steady conduction/diffusion through a voxel image along grid axis 0.

Finite volumes, cell-centred, cubic voxels. Face conductance between two cells is
the harmonic mean ``2 s_i s_j / (s_i + s_j)`` (zero if either cell is zero, so
non-conducting phases and the cylinder wall carry no flux). Potential 1 and 0 are
imposed on the outer faces of the first and last layers through a half-cell
conductance ``2 s``. Only cells of face-connected clusters touching both ends
enter the system (dead ends and islands carry no flux and would make it
singular). The SPD system is solved by flexible CG in float64. With one
conductivity value (the pore problem) it is preconditioned by a K-cycle of
2 x 2 x 2 aggregation multigrid in float32 (``cathode_dem.properties.multigrid``: the coarse
levels are built by summing face conductances, so set-up costs a few array
passes); with several phases by classical AMG (see ``_preconditioner``). CG stops
on ``||b - A x|| / ||b|| <= tol``; float64 limits the accuracy to about machine
epsilon times the conductivity contrast.

The flux is the dissipation ``sum g (phi_i - phi_j)^2`` of the computed potential
(over all faces, boundary faces included) for the unit potential difference,
``sum g_in - 2 b.phi + phi.A phi``. By the minimum-dissipation principle it bounds
the exact flux from above and its error is ``e.A e``, quadratic in the potential
error ``e``: far smaller than the error of the inlet or outlet flux alone
(BENCHMARKS.md lists the error per tolerance).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pyamg
from scipy import ndimage

from cathode_dem.properties import multigrid
from cathode_dem.properties.voxels import AM, BC, OUTSIDE, PORE

METHOD = (
    "flexible CG (float64), preconditioned by a K-cycle of 2x2x2 aggregation multigrid "
    "(Gauss-Seidel smoothing, float32)"
)
METHOD_MULTIPHASE = (
    "flexible CG (float64), preconditioned by a pyamg Ruge-Stuben AMG V-cycle "
    "(symmetric Gauss-Seidel)"
)


@dataclass(frozen=True)
class TransportResult:
    """Effective conductivity of the image along axis 0 (same units as the input).

    ``sigma_eff = I L / (A dV)`` with ``A`` the area of the domain cross-section
    (the non-OUTSIDE cells of a layer, i.e. the filament cross-section), ``L`` the
    grid length, ``dV = 1``. ``flux`` is the total flux ``I`` (input units x m)
    for a unit potential difference (the dissipation estimate), ``flux_imbalance``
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
    clusters, count = ndimage.label(conducting)
    spanning = np.zeros(count + 1, dtype=bool)
    spanning[np.intersect1d(clusters[0], clusters[-1])] = True
    spanning[0] = False
    return spanning[clusters]


def system(
    sigma: np.ndarray,
) -> tuple[multigrid.Grid, multigrid.Level, np.ndarray, np.ndarray, np.ndarray]:
    """Face grid, fine level (matrix), right-hand side and inlet/outlet conductances.

    ``sigma`` must be zero outside the percolating cells, which are then exactly the
    fine level's unknowns in C order: the first-layer cells come first (their inlet
    conductances ``g_in`` are the right-hand side), the last-layer cells last
    (``g_out``).
    """
    grid = multigrid.face_grid(sigma)
    fine = multigrid.assemble(grid)
    g_in, g_out = grid.inlet[fine.active[0]], grid.outlet[fine.active[-1]]
    rhs = np.zeros(fine.matrix.shape[0])
    rhs[: g_in.size] = g_in
    return grid, fine, rhs, g_in, g_out


def _preconditioner(grid: multigrid.Grid, fine: multigrid.Level, uniform: bool):
    """The preconditioner's ``apply`` and its description.

    One conductivity value (the pore problem): the aggregation K-cycle, which
    BENCHMARKS.md compares with pyamg's hierarchies in the same CG. Several phases
    (the electrical problem, large contrasts): geometric 2 x 2 x 2 aggregates
    straddle the phase boundaries and converge slowly, so a classical AMG V-cycle
    (pyamg Ruge-Stuben, symmetric Gauss-Seidel), whose coarsening follows the
    strong couplings, is used instead.
    """
    if uniform:
        kcycle = multigrid.KCyclePreconditioner(multigrid.hierarchy(grid, fine))
        return kcycle.apply, METHOD
    smoother = ("gauss_seidel", {"sweep": "symmetric"})
    amg = pyamg.ruge_stuben_solver(
        fine.matrix, presmoother=smoother, postsmoother=smoother, max_coarse=500
    ).aspreconditioner(cycle="V")
    return amg.matvec, METHOD_MULTIPHASE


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
    values = sigma[mask]
    scale = values.max()
    grid, fine, rhs, g_in, g_out = system(np.where(mask, sigma / scale, 0.0))
    matrix = fine.matrix
    preconditioner, method = _preconditioner(grid, fine, values.min() == values.max())
    phi, iterations = multigrid.flexible_cg(matrix, rhs, preconditioner, tol, maxiter)
    a_phi = matrix @ phi
    residual = float(np.linalg.norm(rhs - a_phi) / np.linalg.norm(rhs))
    flux_in = float(g_in @ (1.0 - phi[: g_in.size]))
    flux_out = float(g_out @ phi[phi.size - g_out.size :])
    flux = float(g_in.sum() - 2.0 * (rhs @ phi) + phi @ a_phi)
    potential[fine.active] = phi
    return TransportResult(
        sigma_eff=float(scale * flux * length / (area / voxel_size)),
        flux=float(scale * voxel_size * flux),
        flux_imbalance=abs(flux_in - flux_out) / flux_in,
        residual=residual,
        iterations=iterations,
        method=method,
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
