"""Small synthetic study outputs (same files and keys as the pipeline's) for tests and demos.

Nothing here is physics: particles spiral down two tapered screws into a
filament so every figure and movie has something of the right shape to draw.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

from cathode_dem.io import write_json
from cathode_dem.section import extract_section, write_section_h5, write_section_vtk
from cathode_dem.snapshots import write_snapshots

#: Cases like the study's matrix (config/cases.tsv).
SYNTHETIC_CASES = [
    {"case": "A", "feeding": "premix", "cohesion": "low", "rpm": 500.0, "description": "premix"},
    {
        "case": "B",
        "feeding": "sequential",
        "cohesion": "low",
        "rpm": 500.0,
        "description": "sequential",
    },
    {
        "case": "C",
        "feeding": "side_by_side",
        "cohesion": "low",
        "rpm": 500.0,
        "description": "side by side (reference)",
    },
    {
        "case": "D",
        "feeding": "side_by_side",
        "cohesion": "high",
        "rpm": 500.0,
        "description": "side by side, high cohesion",
    },
    {
        "case": "E",
        "feeding": "side_by_side",
        "cohesion": "low",
        "rpm": 50.0,
        "description": "side by side, low screw speed",
    },
]

H = 600e-6  # screw length
R_TOP, R_TIP = 120e-6, 40e-6  # screw radii
X_TOP, X_TIP = 150e-6, 45e-6  # screw axis offsets from the centre plane
FILAMENT = {"origin": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, -1.0], "radius": 30e-6, "length": 180e-6}
R_AM, R_BC = 5e-6, 2.5e-6


def _screw_mesh(sign: float):
    import pyvista as pv

    top = np.array([sign * X_TOP, 0.0, H])
    tip = np.array([sign * X_TIP, 0.0, 0.0])
    axis = (tip - top) / np.linalg.norm(tip - top)
    core = pv.Cone(
        center=(top + tip) / 2,
        direction=axis,
        height=float(np.linalg.norm(tip - top)),
        radius=R_TOP * 0.6,
        resolution=24,
    )
    s = np.linspace(0.0, 1.0, 200)
    turns = 3.0
    radius = (R_TOP + (R_TIP - R_TOP) * s) * 0.8
    e1 = np.array([0.0, 1.0, 0.0])
    e2 = np.cross(axis, e1)
    centre = top[None, :] + s[:, None] * (tip - top)[None, :]
    angle = 2 * np.pi * turns * s * sign
    pts = centre + radius[:, None] * (np.cos(angle)[:, None] * e1 + np.sin(angle)[:, None] * e2)
    flight = pv.Spline(pts, 400).tube(radius=12e-6, n_sides=8)
    mesh = core.triangulate() + flight.triangulate()
    return mesh, top, axis


def write_geometry(folder: Path) -> Path:
    """STL meshes and ``geometry.json`` of a small conical twin-screw extruder."""
    import pyvista as pv

    folder.mkdir(parents=True, exist_ok=True)
    screws, meshes = {}, {}
    for name, sign in (("screw_left", -1.0), ("screw_right", 1.0)):
        mesh, top, axis = _screw_mesh(sign)
        mesh.save(str(folder / f"{name}.stl"))
        meshes[name] = f"{name}.stl"
        screws[name] = {
            "mesh": f"{name}.stl",
            "origin": top.tolist(),
            "axis": axis.tolist(),
            "sense": 1,
        }
    barrel = pv.Cylinder(
        center=(0, 0, H / 2),
        direction=(0, 0, 1),
        radius=2.2 * R_TOP,
        height=H,
        capping=False,
        resolution=48,
    ).triangulate()
    barrel.save(str(folder / "barrel.stl"))
    meshes["barrel"] = "barrel.stl"
    geometry = {"meshes": meshes, "screws": screws, "filament": FILAMENT, "scale_factor": 0.03}
    write_json(folder / "geometry.json", geometry)
    return folder / "geometry.json"


def _positions(t: np.ndarray, t0: np.ndarray, side: np.ndarray, phase: np.ndarray, speed: float):
    """Particles spiral down around their screw, then fall straight through the filament."""
    age = np.clip(t - t0, 0.0, None)
    z = H - (H + FILAMENT["length"]) / 5e-3 * age
    s = np.clip(1.0 - z / H, 0.0, 1.0)
    centre_x = side * (X_TOP + (X_TIP - X_TOP) * s)
    rad = np.where(z > 0, R_TOP + (R_TIP - R_TOP) * s, FILAMENT["radius"] * 0.8 * phase / 6.3)
    angle = phase + speed * age
    x = np.where(z > 0, centre_x + rad * np.cos(angle), rad * np.cos(angle))
    y = rad * np.sin(angle)
    return np.stack([x, y, z], axis=1)


def write_case(root: Path, case: dict, n_particles: int, n_snapshots: int, seed: int = 0) -> None:
    """run.json, snapshots.h5, section, structure and properties of one synthetic case."""
    rng = np.random.default_rng(seed)
    name = case["case"]
    types = np.where(rng.random(n_particles) < 0.2, 1, 2).astype(np.int8)
    radius = np.where(types == 1, R_AM, R_BC)
    t_end = 8e-3
    t0 = np.sort(rng.random(n_particles)) * t_end * 0.8
    side = np.where(rng.random(n_particles) < 0.5, -1.0, 1.0)
    phase = rng.random(n_particles) * 2 * np.pi
    speed = 2 * np.pi * case["rpm"] / 60.0
    times = np.linspace(t_end / n_snapshots, t_end, n_snapshots)
    snaps, series = [], []
    for k, t in enumerate(times):
        x = _positions(np.full(n_particles, t), t0, side, phase, speed)
        alive = (t0 <= t) & (x[:, 2] > -FILAMENT["length"])
        ids = np.nonzero(alive)[0] + 1
        snaps.append(
            {
                "id": ids.astype(np.int64),
                "type": types[alive],
                "x": x[alive],
                "v": np.zeros((alive.sum(), 3), np.float32),
                "radius": radius[alive],
                "step": (k + 1) * 1000,
                "time": float(t),
                "segment": k,
                "screw_angles": json.dumps({"screw_left": speed * t, "screw_right": -speed * t}),
            }
        )
        series.append(
            {
                "index": k,
                "step_end": (k + 1) * 1000,
                "atoms": int(alive.sum()),
                "n_am": int((types[alive] == 1).sum()),
                "n_bc": int((types[alive] == 2).sum()),
                "mass_in": 1e-9 * k,
                "mass_out": 1e-10 * k,
                "count_out": 5 * k,
                "wall_time": 1.0 * k,
                "feed": "both",
            }
        )
    sim = root / "sim" / name
    sim.mkdir(parents=True, exist_ok=True)
    write_snapshots(sim / "snapshots.h5", snaps, {"case": name})
    run = {
        "case": name,
        "study": "synthetic",
        "preset": "synthetic",
        "feeding": case["feeding"],
        "cohesion": case["cohesion"],
        "rpm": case["rpm"],
        "stop_reason": "max_revolutions",
        "steady_state": {"stationary": False},
        "particles": {
            "fed": {"AM": int((types == 1).sum()), "BC": int((types == 2).sum())},
            "out": {"AM": 3, "BC": 9},
            "inside": int(len(snaps[-1]["id"])),
            "lost": 0,
            "mass_fed": 1e-9,
            "mass_out": 1e-10,
        },
        "fed_am_volume_fraction": 0.35,
        "outlet_am_volume_fraction": 0.33,
        "simulated_time": t_end,
        "wall_time": 60.0,
        "particle_steps_per_second": 1e6,
        "time_step": 1e-8,
        "time_step_over_rayleigh_time": 0.2,
        "reductions": {
            "stiffness_divisor": 1e6,
            "density_factor": 1.0,
            "dimensionless_groups": {"cohesion_number": 0.02},
            "measured_in_final_state": {},
            "notes": "synthetic",
        },
        "series": series,
    }
    write_json(sim / "run.json", run)
    final = {
        "id": snaps[-1]["id"],
        "type": snaps[-1]["type"],
        "x": snaps[-1]["x"],
        "v": snaps[-1]["v"],
        "radius": snaps[-1]["radius"],
    }
    particles = {
        "ids": final["id"],
        "types": final["type"],
        "x": final["x"],
        "v": final["v"],
        "radius": final["radius"],
    }
    sec = extract_section(particles, FILAMENT, 10e-6)
    (root / "section").mkdir(parents=True, exist_ok=True)
    write_section_h5(root / "section" / f"{name}.h5", sec, FILAMENT, {"time": t_end})
    write_section_vtk(root / "section" / f"{name}.vtp", sec)
    r = np.linspace(1e-6, 40e-6, 80)
    bump = lambda c, w: 1 + 0.8 * np.exp(-(((r - c) / w) ** 2)) * (1 - np.exp(-r / 5e-6))  # noqa: E731
    structure = {
        "case": name,
        "snapshots": [
            {
                "index": k,
                "time": s["time"],
                "particles_inside": len(s["id"]),
                "n_am": int((s["type"] == 1).sum()),
                "n_bc": int((s["type"] == 2).sum()),
                "fill_fraction": len(s["id"]) / n_particles * 0.6,
                "mixing_index": 0.5 + 0.05 * k,
            }
            for k, s in enumerate(snaps)
        ],
        "rdf": {
            "time": t_end,
            "r": r.tolist(),
            "AM-AM": bump(10e-6, 3e-6).tolist(),
            "AM-BC": bump(7.5e-6, 2e-6).tolist(),
            "BC-BC": bump(5e-6, 1.5e-6).tolist(),
        },
        "units": {"time": "s", "r": "m"},
    }
    write_json(root / "structure" / f"{name}.json", structure)
    counts = rng.multinomial(max(int((sec["types"] == 2).sum()), 50), np.ones(9) / 9).tolist()
    properties = {
        "case": name,
        "porosity": 0.3 + 0.02 * seed,
        "porosity_percolating": 0.28,
        "electrical_conductivity": 0.05 * (1 + seed),
        "effective_diffusivity": 0.1 + 0.01 * seed,
        "tortuosity_factor": 3.0 - 0.1 * seed,
        "macmullin_number": 10.0 + seed,
        "bc_coordination_number": 4.0 + 0.2 * seed,
        "bc_coordination_distribution": {"coordination_number": list(range(9)), "count": counts},
        "units": {"electrical_conductivity": "S/m"},
    }
    write_json(root / "properties" / f"{name}.json", properties)


def write_properties_tsv(root: Path, cases: list[dict]) -> Path:
    """``properties.tsv`` of all synthetic cases (one row per case, scalar keys only)."""
    rows = []
    for case in cases:
        props = json.loads((root / "properties" / f"{case['case']}.json").read_text())
        rows.append({k: v for k, v in props.items() if not isinstance(v, (dict, list))})
    path = root / "properties.tsv"
    with open(path, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]), delimiter="\t")
        writer.writeheader()
        writer.writerows(rows)
    return path


def write_synthetic_study(
    root: Path, cases: list[dict] | None = None, n_particles: int = 1500, n_snapshots: int = 5
) -> Path:
    """All inputs of the figure rules under ``root`` (like ``results/{study}``)."""
    cases = cases or SYNTHETIC_CASES
    root = Path(root)
    write_geometry(root / "geometry")
    for k, case in enumerate(cases):
        write_case(root, case, n_particles, n_snapshots, seed=k)
    write_properties_tsv(root, cases)
    return root
