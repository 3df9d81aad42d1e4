"""Transport solver against exact answers: uniform, series, parallel, dead ends, bounds."""

import numpy as np
import pytest
import scipy.sparse.linalg as spla
from cathode_dem.properties import transport
from cathode_dem.properties.voxels import AM, BC, OUTSIDE, PORE

H = 1e-6
TOL = 1e-10


def test_uniform_block_gives_unit_tortuosity():
    labels = np.full((12, 7, 5), PORE, dtype=np.uint8)
    out = transport.pore_diffusivity(labels, H, TOL)
    assert out["effective_diffusivity"] == pytest.approx(1.0, rel=1e-9)
    assert out["tortuosity_factor"] == pytest.approx(1.0, rel=1e-9)
    assert out["macmullin_number"] == pytest.approx(1.0, rel=1e-9)
    assert out["porosity"] == out["porosity_percolating"] == 1.0
    assert out["result"].residual <= TOL

    res = transport.effective_conductivity(np.full((9, 4, 4), 2.5), H, TOL)
    assert res.sigma_eff == pytest.approx(2.5, rel=1e-9)
    # flux = sigma A dV / L for a unit potential difference
    assert res.flux == pytest.approx(2.5 * 16 * H**2 / (9 * H), rel=1e-9)


@pytest.mark.parametrize("contrast", [10.0, 1e9])
def test_series_layers_exact(contrast):
    rng = np.random.default_rng(1)
    layer_sigma = np.where(rng.random(20) < 0.5, 1.0, 1.0 / contrast)
    sigma = np.broadcast_to(layer_sigma[:, None, None], (20, 5, 4)).copy()
    res = transport.effective_conductivity(sigma, H, TOL)
    exact = 1.0 / np.mean(1.0 / layer_sigma)
    # float64 floor: the high-conductivity rows are exact to eps, which moves the
    # low-conductivity potentials by eps * contrast (2e-7 here at 1e9).
    floor = max(TOL, 10 * np.finfo(float).eps * contrast)
    assert res.sigma_eff == pytest.approx(exact, rel=floor)
    assert res.residual <= floor


@pytest.mark.parametrize("contrast", [10.0, 1e9])
def test_parallel_layers_exact(contrast):
    rng = np.random.default_rng(2)
    column_sigma = rng.choice([1.0, 1.0 / contrast], size=(6, 5))
    sigma = np.broadcast_to(column_sigma[None], (15, 6, 5)).copy()
    res = transport.effective_conductivity(sigma, H, TOL)
    assert res.sigma_eff == pytest.approx(column_sigma.mean(), rel=1e-8)
    assert res.residual <= TOL


def test_high_contrast_random_medium_matches_direct_solve():
    rng = np.random.default_rng(3)
    sigma = np.where(rng.random((14, 10, 10)) < 0.55, 1.0, 1e-9)
    res = transport.effective_conductivity(sigma, H, TOL)
    assert res.residual <= TOL
    mask = transport.percolating_mask(sigma > 0)
    _, fine, rhs, g_in, _ = transport.system(np.where(mask, sigma, 0.0))
    phi = spla.spsolve(fine.matrix.tocsc(), rhs)
    exact = g_in @ (1.0 - phi[: g_in.size]) * 14 / 100
    assert res.sigma_eff == pytest.approx(exact, rel=1e-7)
    assert res.flux_imbalance < 1e-7


def test_dead_end_branch_carries_no_flux():
    labels = np.full((20, 9, 9), AM, dtype=np.uint8)
    labels[:, 4, 4] = PORE  # straight channel
    straight = transport.pore_diffusivity(labels, H, TOL)
    labels[10, 4, 5:9] = PORE  # side branch ending in solid
    labels[3:9, 1, 1] = PORE  # island touching neither end
    branched = transport.pore_diffusivity(labels, H, TOL)
    assert branched["effective_diffusivity"] == pytest.approx(
        straight["effective_diffusivity"], rel=1e-9
    )
    assert straight["effective_diffusivity"] == pytest.approx(1.0 / 81.0, rel=1e-9)
    phi = branched["result"].potential
    assert np.ptp(phi[10, 4, 4:9]) < 1e-9  # no potential drop, so no flux along the branch
    assert np.isnan(phi[3:9, 1, 1]).all()  # the island is not in the system
    assert branched["porosity_percolating"] < branched["porosity"]


def test_pore_open_at_one_end_only_gives_zero():
    labels = np.full((10, 5, 5), BC, dtype=np.uint8)
    labels[:7, 2, 2] = PORE
    out = transport.pore_diffusivity(labels, H, TOL)
    assert out["effective_diffusivity"] == 0.0
    assert out["result"].flux == 0.0
    assert out["tortuosity_factor"] is None and out["macmullin_number"] is None
    assert out["porosity_percolating"] == 0.0 and out["porosity"] > 0
    assert "note" in out


def test_cross_section_is_the_domain_not_the_box():
    labels = np.full((8, 6, 6), OUTSIDE, dtype=np.uint8)
    labels[:, 1:5, 1:5] = PORE
    out = transport.pore_diffusivity(labels, H, TOL)
    assert out["effective_diffusivity"] == pytest.approx(1.0, rel=1e-9)
    assert out["result"].cross_section_area == pytest.approx(16 * H**2)


def _overlapping_spheres(n_cells, n_spheres, radius_cells, seed):
    rng = np.random.default_rng(seed)
    grid = (np.indices((n_cells,) * 3).reshape(3, -1).T + 0.5).astype(float)
    solid = np.zeros(len(grid), dtype=bool)
    for c in rng.random((n_spheres, 3)) * n_cells:
        solid |= ((grid - c) ** 2).sum(axis=1) <= radius_cells**2
    return solid.reshape((n_cells,) * 3)


def test_random_spheres_respect_hashin_shtrikman():
    solid = _overlapping_spheres(36, 120, 4.0, seed=4)
    labels = np.where(solid, AM, PORE).astype(np.uint8)
    pore = transport.pore_diffusivity(labels, H, TOL)
    eps = pore["porosity"]
    assert 0.3 < eps < 0.7
    assert 0 < pore["effective_diffusivity"] <= 2 * eps / (3 - eps)
    assert pore["tortuosity_factor"] >= 1.0
    phi_s = 1 - eps
    elec = transport.electrical_conductivity(labels, H, 4.0, 0.0, TOL)
    assert 0 < elec.sigma_eff <= 4.0 * 2 * phi_s / (3 - phi_s)


def test_channel_converges_with_resolution():
    """A cylindrical pore of radius a in a square block: D_eff -> pi a^2 / A."""
    errors = []
    for n in (8, 16, 32):
        yz = (np.indices((n, n)) + 0.5) / n - 0.5
        channel = (yz**2).sum(axis=0) <= 0.3**2
        labels = np.where(np.broadcast_to(channel, (4, n, n)), PORE, BC).astype(np.uint8)
        d_eff = transport.pore_diffusivity(labels, 1.0 / n, TOL)["effective_diffusivity"]
        errors.append(abs(d_eff - np.pi * 0.3**2))
    assert errors[2] < errors[0] and errors[2] < 0.01


def test_rejects_bad_input():
    with pytest.raises(ValueError):
        transport.effective_conductivity(-np.ones((3, 3, 3)), H)
    with pytest.raises(ValueError):
        transport.effective_conductivity(np.ones((3, 3)), H)
