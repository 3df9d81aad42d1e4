"""The partial RDFs of the extruder contents (``structure.final_rdfs``) tend to 1 in bulk.

Packings are random sequential addition (RSA) of non-overlapping AM (10 um) and
BC (5 um) spheres, AM first, equal solid volumes, solid fraction about 0.35: no
order beyond a few diameters, so every partial RDF must level off at 1. The
domain used to be the union of 10 um cells holding a centre, which levelled the
RDFs off at 1.2 (AM-AM, walls) to 1.65 (a dense bed under sparse particles).
"""

import numpy as np
import pytest
from cathode_dem.properties import structure
from cathode_dem.vocabulary import PARTICLE_PAIRS
from scipy.spatial import cKDTree

AM_D = 10e-6
RADII = (5e-6, 2.5e-6)  # AM, BC


def rsa(centre_ok, lower, upper, solid_volume, seed, batch=500):
    """Non-overlapping spheres of RADII, each size ``solid_volume / 2``, largest first.

    ``centre_ok(p, r)`` says where a centre of radius ``r`` may go (containers
    keep it ``r`` from their walls). Gives up on a size after 50 empty batches.
    """
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(lower, float), np.asarray(upper, float)
    x, radius = np.zeros((0, 3)), np.zeros(0)
    for r in RADII:
        wanted = round(0.5 * solid_volume / (4 / 3 * np.pi * r**3))
        placed, misses = 0, 0
        while placed < wanted and misses < 50:
            cand = lower + (upper - lower) * rng.random((batch, 3))
            cand = cand[centre_ok(cand, r)]
            if len(x):
                near = cKDTree(x).query_ball_point(cand, r + radius.max())
                free = [
                    not np.any(np.linalg.norm(x[n] - c, axis=1) < radius[n] + r)
                    for c, n in zip(cand, near, strict=True)
                ]
                cand = cand[np.asarray(free, dtype=bool)]
            keep = np.ones(len(cand), dtype=bool)  # the batch in order: RSA among itself
            for i, j in sorted(map(tuple, cKDTree(cand).query_pairs(2 * r, output_type="ndarray"))):
                keep[j] &= not keep[i]
            cand = cand[keep][: wanted - placed]
            misses += len(cand) == 0
            x, radius = np.vstack([x, cand]), np.concatenate([radius, np.full(len(cand), r)])
            placed += len(cand)
    return x, radius


def in_box(top):
    def ok(p, r):
        return np.all((p >= r) & (p <= np.array([110e-6, 110e-6, top]) - r), axis=1)

    return ok


def in_cylinder(radius, z0, z1):
    def ok(p, r):
        return (
            (np.hypot(p[:, 0], p[:, 1]) <= radius - r) & (p[:, 2] >= z0 + r) & (p[:, 2] <= z1 - r)
        )

    return ok


def snapshot(x, radius):
    """A snapshot the way ``mixing`` reads it (type 1 = AM, 2 = BC)."""
    return {"x": x, "type": np.where(radius > 3e-6, 1, 2), "radius": radius, "time": 0.5}


def plateau(out, pair):
    """Mean g over r in two to three AM diameters."""
    r = np.asarray(out["r"])
    return float(np.mean(np.asarray(out[pair], dtype=float)[(r >= 2 * AM_D) & (r <= 3 * AM_D)]))


@pytest.fixture(scope="module")
def box():
    """A 110 um cube filled to 0.35 (about 4000 particles)."""
    return rsa(in_box(110e-6), [0] * 3, [110e-6] * 3, 0.35 * 110e-6**3, seed=1)


@pytest.fixture(scope="module")
def cylinder():
    """A cylinder of 50 um radius and 130 um height filled to 0.35."""
    lower, upper = [-50e-6, -50e-6, 0], [50e-6, 50e-6, 130e-6]
    volume = np.pi * 50e-6**2 * 130e-6
    return rsa(in_cylinder(50e-6, 0, 130e-6), lower, upper, 0.35 * volume, seed=2)


@pytest.mark.parametrize("packing", ["box", "cylinder"])
def test_uniform_packing_levels_off_at_one(packing, request):
    x, radius = request.getfixturevalue(packing)
    out = structure.final_rdfs(snapshot(x, radius), AM_D, 60, seed=0)
    for pair in PARTICLE_PAIRS:
        assert plateau(out, pair) == pytest.approx(1.0, abs=0.05), pair
    assert 0.3 * len(x) < out["particles_counted"] < len(x)
    assert "bulk" in out["domain"]


def test_structure_survives_the_normalisation(box):
    """No overlaps inside contact, a contact peak, finite errors where pairs exist."""
    out = structure.final_rdfs(snapshot(*box), AM_D, 60, seed=0)
    r = np.asarray(out["r"])
    for pair, contact in (("AM-AM", 10e-6), ("AM-BC", 7.5e-6), ("BC-BC", 5e-6)):
        g = np.asarray(out[pair], dtype=float)
        assert np.all(g[r < contact - 0.5e-6] == 0), pair
        assert g[np.argmin(np.abs(r - contact - 0.5e-6))] > 1.5, pair
        stderr = np.asarray(out["stderr"][pair], dtype=float)[r > contact + 1e-6]
        assert np.all((stderr > 0) & (stderr < 0.3)), pair


def test_domain_keeps_off_the_walls(box):
    """Kept cells lie inside the box by more than an AM radius (the AM centres' reach)."""
    x, radius = box
    domain = structure.occupied_cells(x, radius, 0.5 * AM_D, margin=AM_D)
    lo = domain["origin"] + domain["keys"] * domain["cell"]
    assert len(lo) > 0
    assert lo.min() > RADII[0] and (lo + domain["cell"]).max() < 110e-6 - RADII[0]
    assert domain["volume"] == pytest.approx(len(domain["keys"]) * domain["cell"] ** 3)
    assert domain["bulk_solid_fraction"] == pytest.approx(0.35, abs=0.05)
    ref = structure.occupied_domain_points(domain, 5000, seed=0)
    assert ref.min() > RADII[0] and ref.max() < 110e-6 - RADII[0]


def test_lower_half_filled_box_levels_off_at_one():
    """A free surface at mid-height: the empty upper half is no part of the domain."""
    x, radius = rsa(in_box(55e-6), [0] * 3, [110e-6, 110e-6, 55e-6], 0.35 * 110e-6**2 * 55e-6, 3)
    out = structure.final_rdfs(snapshot(x, radius), AM_D, 60, seed=0)
    for pair in PARTICLE_PAIRS:
        assert plateau(out, pair) == pytest.approx(1.0, abs=0.05), pair
    assert out["domain_volume"] < 110e-6**2 * 55e-6


def test_dense_bed_under_sparse_particles_levels_off_at_one():
    """Starve-fed: a bed filled to 0.35 under particles at 0.03; only the bed counts."""
    bed_top, top, r_cyl = 100e-6, 220e-6, 60e-6
    lo, hi = [-r_cyl, -r_cyl, 0], [r_cyl, r_cyl, bed_top]
    x_bed, r_bed = rsa(in_cylinder(r_cyl, 0, bed_top), lo, hi, 0.35 * np.pi * r_cyl**2 * bed_top, 4)
    lo, hi = [-r_cyl, -r_cyl, bed_top], [r_cyl, r_cyl, top]
    sparse = 0.03 * np.pi * r_cyl**2 * (top - bed_top)
    x_gas, r_gas = rsa(in_cylinder(r_cyl, bed_top, top), lo, hi, sparse, 5)
    free = cKDTree(x_bed).query(x_gas)[0] > 7.5e-6  # no overlaps across the bed's top
    x, radius = np.vstack([x_bed, x_gas[free]]), np.concatenate([r_bed, r_gas[free]])
    out = structure.final_rdfs(snapshot(x, radius), AM_D, 60, seed=0)
    for pair in PARTICLE_PAIRS:
        assert plateau(out, pair) == pytest.approx(1.0, abs=0.05), pair
    domain = structure.occupied_cells(x, radius, 0.5 * AM_D, margin=AM_D)
    assert x[domain["inside"], 2].max() < bed_top
    assert domain["inside"].sum() == out["particles_counted"]


def test_too_few_particles_give_no_rdf():
    rng = np.random.default_rng(0)
    x = 100e-6 * rng.random((6, 3))
    radius = np.array([5e-6, 2.5e-6] * 3)
    out = structure.final_rdfs(snapshot(x, radius), AM_D, 10, seed=0)
    assert len(out["r"]) == 10
    for pair in PARTICLE_PAIRS:
        assert all(v is None or v == 0 for v in out[pair]), pair
    empty = structure.final_rdfs(snapshot(np.zeros((0, 3)), np.zeros(0)), AM_D, 10, seed=0)
    assert all(v is None for v in empty["AM-AM"]) and empty["particles_counted"] == 0
