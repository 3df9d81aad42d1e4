"""The cut-plane feed (``feed.inlet_base: cut_plane``) in real LIGGGHTS: its insertion
region, a block less both screws' top cones, never puts a particle within the margin of
a (tilted) cone, and still takes particles."""

import numpy as np
import pytest
from cathode_dem.simulate import deck, feed_layer, runplan

from tests.integration.conftest import run_small_deck

pytestmark = [pytest.mark.integration, pytest.mark.liggghts]


def test_inserted_particles_keep_the_margin_from_the_screw_cones(
    default_config, plan_geometry, tmp_path
):
    default_config["feed"]["inlet_base"] = "cut_plane"
    case = {"case": "A", "feeding": "premix", "cohesion": "low", "rpm": 500}
    plan = runplan.build_plan(default_config, case, plan_geometry)
    feed = plan["feed"]["AM"]
    x0, x1, _, _, z0, z1 = feed["block"]
    mat = plan["materials"]
    radius = 0.5 * mat["diameter"]["AM"]
    run_small_deck(
        tmp_path,
        plan,
        plan_geometry["box"],
        [
            f"fix template all particletemplate/sphere 15485863 atom_type 1 density constant "
            f"{mat['density']['AM']} radius constant {radius} volume_limit 1e-24",
            "fix dist all particledistribution/discrete 32452843 1 template 1.0",
            *deck.inlet_region_lines("inlet_am", feed),
            # far more than the region holds: it is filled as far as LIGGGHTS finds room
            "fix feed all insert/rate/region seed 86028121 distributiontemplate dist "
            "nparticles INF massrate 1e-6 insert_every 10 overlapcheck yes all_in yes "
            "vel constant 0.0 0.0 0.0 region inlet_am ntry_mc 2000",
            "run 50",
            "write_dump all custom inserted.dump id x y z",
        ],
    )
    xyz = np.loadtxt(tmp_path / "inserted.dump", skiprows=9, usecols=(1, 2, 3), ndmin=2)
    assert len(xyz) > 50
    x, y, z = xyz.T
    # all_in: every sphere inside the block
    assert (x >= x0 + radius * 0.999).all() and (x <= x1 - radius * 0.999).all()
    assert (z >= z0 + radius * 0.999).all() and (z <= z1 - radius * 0.999).all()
    # no centre within the margin of either screw's real (tilted) top cone
    scaled = plan_geometry["scaled"]
    margin = scaled["z_throat_top"] - plan_geometry["inlets"]["premix"]["block"][5]
    for screw in plan_geometry["screws"].values():
        axis_x = np.array([feed_layer.axis_x(screw, h) for h in z])
        cone = np.array([feed_layer.cone_radius(scaled, h) for h in z])
        clearance = np.hypot(x - axis_x, y) - cone
        assert clearance.min() >= margin * 0.999
