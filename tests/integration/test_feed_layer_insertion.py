"""The cut-plane feed (``feed.inlet_base: cut_plane``) in real LIGGGHTS: its insertion
region, a block less both screws' top cones, never puts a particle within the margin of
a (tilted) cone, and still takes particles; its lid stops a particle moving up."""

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
    output = run_small_deck(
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
            # a BC particle moving up from just below the lid, with nothing else moving
            "unfix feed",
            "group inserted type 1",
            "delete_atoms group inserted",
            f"create_atoms 1 single {0.5 * (x0 + x1)} 0.0 {plan['feed_lid_z'] - 2 * radius} "
            "units box",
            f"set group all diameter {2 * radius} density {mat['density']['AM']} vz 0.05",
            *deck.feed_lid_lines(plan),
            "fix integrate all nve/sphere",
            "variable z_top equal bound(all,zmax)",
            "variable n_left equal count(all)",
            "run 2000",
            'print "top ${z_top} ${n_left}"',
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
    # the lid holds the particle moving up at 0.05 m/s (without it, it leaves the box)
    line = next(ln for ln in output.splitlines() if ln.startswith("top "))
    top, left = float(line.split()[1]), int(float(line.split()[2]))
    assert left == 1
    assert top + radius <= plan["feed_lid_z"] + 0.05 * radius
