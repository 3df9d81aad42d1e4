"""Benchmark 1: our transport solver against TauFactor and PoreSpy on the same voxels.

Volumes: the section of case C of the default study (voxelised at the default
resolution) when ``results/default/section/C.h5`` exists, and random packings of
overlapping AM (radius 8 voxels) and BC (radius 4 voxels) spheres, porosity about
0.4, in cubes of 100, 200 and (memory allowing) 300 voxels. Conventions, read from
the peers' source: TauFactor fixes the potential on ghost layers outside the
first/last voxel layers with a half-cell conductance (the same discrete problem as
ours) and divides the total porosity by D_eff; PoreSpy fixes the potential at the
centres of the first/last layers (length L - 1) and uses the percolating porosity.
So TauFactor's value is compared with our ``tortuosity_factor`` (total porosity),
PoreSpy's with our ``tortuosity_factor_percolating``.

The same volumes also compare our preconditioner with pyamg's smoothed aggregation
and Ruge-Stuben hierarchies inside the same CG (``multigrid.flexible_cg``), on the
same matrix and right-hand side, to the same tolerance: set-up and solve timed
apart. If the better pyamg took at most ``PYAMG_RULE`` times our set-up + solve on
the largest volume, the home-made multigrid would not pay for itself.
"""

from __future__ import annotations

import argparse
import cProfile
import gc
import logging
import os
import pstats
import time
import warnings
from pathlib import Path

import numpy as np
from cathode_dem.properties import multigrid, transport, voxels
from common import ROOT, median, row, timed, versions, write_result

TARGET_AGREEMENT = 0.01
TARGET_SPEEDUP = 3.0
TOLS = {"1e-8": 1e-8, "1e-6": 1e-6, "1e-4": 1e-4}  # ours: reference, production, looser
PROFILE_TOL = 1e-6
AMG_TOL = "1e-6"  # a key of TOLS: the production default (properties.solver_tolerance)
PYAMG_RULE = 1.5  # pyamg within this factor of ours: replace ours by pyamg
#: pyamg hierarchies as preconditioners of our CG: (constructor, keyword arguments).
#: Smoothing: pyamg's defaults (symmetric Gauss-Seidel sweeps, so the V-cycle is
#: symmetric). SA: the prolongator's Jacobi weight from local row sums instead of
#: the default's spectral-radius estimate (Arnoldi on every level), which made the
#: default's set-up several times slower in trials.
PYAMG = {
    "pyamg SA": (
        "smoothed_aggregation_solver",
        {"smooth": ("jacobi", {"omega": 4.0 / 3.0, "weighting": "local"})},
    ),
    "pyamg RS": ("ruge_stuben_solver", {}),
}


def packing(n: int, porosity: float = 0.4, radii: tuple = (8.0, 4.0), seed: int = 0) -> np.ndarray:
    """Pore mask of overlapping spheres at uniform random centres, equal solid volume per radius."""
    rng = np.random.default_rng(seed)
    solid = np.zeros((n, n, n), dtype=bool)
    grid = np.arange(n) + 0.5
    per_radius = -np.log(porosity) * n**3 / len(radii)
    for r in radii:
        for c in rng.random((int(per_radius / (4 / 3 * np.pi * r**3)), 3)) * n:
            lo = np.maximum(np.ceil(c - r - 0.5).astype(int), 0)
            hi = np.minimum(np.floor(c + r - 0.5).astype(int), n - 1) + 1
            d2 = [(grid[lo[k] : hi[k]] - c[k]) ** 2 for k in range(3)]
            ball = d2[0][:, None, None] + d2[1][None, :, None] + d2[2][None, None, :] <= r * r
            solid[lo[0] : hi[0], lo[1] : hi[1], lo[2] : hi[2]] |= ball
    return ~solid


def section_labels() -> np.ndarray | None:
    """Voxel labels of the default study's section of case C, or None if not there."""
    path = ROOT / "results/default/section/C.h5"
    geometry = ROOT / "results/default/geometry/geometry.json"
    if not (path.exists() and geometry.exists()):
        return None
    from cathode_dem.config import preset_configs
    from cathode_dem.io import read_json
    from cathode_dem.section import filament

    default = preset_configs(ROOT)["default"]
    sec = filament.read_section_h5(path)
    grid = voxels.voxelize(
        sec,
        read_json(geometry)["filament"],
        default["properties"]["voxels_per_bc_diameter"],
        default["materials"]["BC"]["diameter"],
    )
    return grid.labels


def ours(labels: np.ndarray, tol: float) -> dict:
    out = transport.pore_diffusivity(labels, 1.0, tol)
    return {
        "tau": out["tortuosity_factor"],
        "tau_percolating": out["tortuosity_factor_percolating"],
        "iterations": out["result"].iterations,
    }


def taufactor(pore: np.ndarray, threads: int | None = None) -> dict:
    import taufactor as tf
    import torch

    default = torch.get_num_threads()
    torch.set_num_threads(threads or default)
    solver = tf.Solver(pore.astype(np.uint8), device="cpu")
    tau = solver.solve(verbose=False)
    torch.set_num_threads(default)
    return {"tau": float(np.ravel(tau)[0]), "iterations": solver.iter}


def porespy(pore: np.ndarray) -> dict:
    import porespy as ps

    res = ps.simulations.tortuosity_fd(pore, axis=0)
    return {"tau": float(res.tortuosity), "porosity_effective": float(res.effective_porosity)}


class PoreSystem:
    """The pore problem of a label image exactly as ``transport.pore_diffusivity`` sets it up."""

    def __init__(self, labels: np.ndarray):
        domain = labels != voxels.OUTSIDE
        pore = labels == voxels.PORE
        mask = transport.percolating_mask(pore)
        self.grid, self.fine, self.rhs, self.g_in, _ = transport.system(np.where(mask, 1.0, 0.0))
        self.porosity = float(pore.sum() / domain.sum())
        self.area = float(domain.sum() / labels.shape[0])  # cells per layer
        self.length = labels.shape[0]

    def tortuosity_factor(self, phi: np.ndarray) -> float:
        """Total porosity / D_eff, D_eff from the dissipation (as ``transport`` computes it)."""
        a = self.fine.matrix
        flux = float(self.g_in.sum() - 2.0 * (self.rhs @ phi) + phi @ (a @ phi))
        return self.porosity / (flux * self.length / self.area)


def preconditioned_cg(system: PoreSystem, who: str, tol: float = TOLS[AMG_TOL]) -> dict:
    """Set-up and solve seconds, CG iterations and tau with preconditioner ``who``.

    ``who`` is ``"ours"`` (what ``transport`` builds for the pore problem) or a key of
    ``PYAMG`` (pyamg's V-cycle through ``aspreconditioner``); the CG, matrix,
    right-hand side and stopping rule ``||b - Ax|| <= tol ||b||`` are the same.
    """
    import pyamg

    matrix = system.fine.matrix
    start = time.perf_counter()
    if who == "ours":
        apply, _ = transport._preconditioner(system.grid, system.fine, True)
    else:
        factory, kwargs = PYAMG[who]
        apply = getattr(pyamg, factory)(matrix, **kwargs).aspreconditioner(cycle="V").matvec
    setup = time.perf_counter() - start
    phi, iterations = multigrid.flexible_cg(matrix, system.rhs, apply, tol, 2000)
    solve = time.perf_counter() - start - setup
    residual = np.linalg.norm(system.rhs - matrix @ phi) / np.linalg.norm(system.rhs)
    return {
        "tau": system.tortuosity_factor(phi),
        "iterations": iterations,
        "residual": float(residual),
        "setup": setup,
        "solve": solve,
        "time": setup + solve,
    }


def profile_ours(labels: np.ndarray, tol: float) -> dict[str, float]:
    """Seconds spent in each function that ``effective_conductivity`` calls (cProfile)."""
    prof = cProfile.Profile()
    prof.runcall(transport.pore_diffusivity, labels, 1.0, tol)
    stats = pstats.Stats(prof).stats
    top = [k for k in stats if k[2] == "effective_conductivity"][0]
    parts = {k[2]: v[4][top][3] for k, v in stats.items() if top in v[4]}
    total = stats[top][3]
    parts = {k: t for k, t in sorted(parts.items(), key=lambda kv: -kv[1]) if t > 0.01 * total}
    parts["total"] = total
    return parts


def _available_gib() -> float:
    for line in Path("/proc/meminfo").read_text().splitlines():
        if line.startswith("MemAvailable"):
            return int(line.split()[1]) / 2**20
    return 0.0


def _peer_available(module: str) -> bool:
    try:
        __import__(module)
    except ImportError:
        return False
    return True


SKIPPED: list[str] = []
AMG = "CG + "  # keys of the preconditioner comparison runs: AMG + "ours" or a PYAMG key
ASSEMBLY = "CG system assembly"
#: Peak memory per voxel, estimates to skip what does not fit: PoreSpy's pore network
#: (a guess); ours and pyamg's from the peak RSS of a 200^3 solve (TauFactor needs
#: less than ours), all run one after the other.
GIB_PER_VOXEL = {"PoreSpy": 1e-6, "ours": 2e-7, "pyamg": 3.5e-7}


def _memory_note(voxels: int, who: str) -> str:
    return (
        f"{who} ~{voxels * GIB_PER_VOXEL[who]:.0f} GiB estimated, "
        f"{_available_gib():.0f} GiB available"
    )


def _volumes(quick: bool, sizes: list[int], section: bool) -> list[tuple[str, np.ndarray]]:
    volumes: list[tuple[str, np.ndarray]] = []
    labels = section_labels() if section and not quick else None
    if labels is not None:
        volumes.append((f"section C {'x'.join(map(str, labels.shape))}", labels))
    for n in sizes:
        if n**3 * GIB_PER_VOXEL["ours"] > _available_gib():
            SKIPPED.append(f"{n}^3: {_memory_note(n**3, 'ours')}")
            print(f"skipping {SKIPPED[-1]}")
            continue
        volumes.append((f"packing {n}^3", np.where(packing(n), voxels.PORE, voxels.AM)))
    return volumes


#: What-if reruns of our solver in a child process (environment set before start-up).
WHAT_IF = {
    # glibc hands every large array to mmap and back, so each new temporary of the
    # solve pays page faults (expensive in this virtual machine); without mmap and
    # trimming, freed memory is reused
    "what-if: ours tol 1e-6, glibc malloc without mmap": (
        {"GLIBC_TUNABLES": "glibc.malloc.mmap_max=0:glibc.malloc.trim_threshold=68719476736"},
        1e-6,
    ),
}


def diagnose(name: str, quick: bool, sizes: list[int], section: bool, tol: float) -> None:
    """Child process: a warm-up and one timed solve of volume ``name``, printed as JSON."""
    import json

    labels = dict(_volumes(quick, sizes, section))[name]
    ours(labels, tol)  # warm, like the in-process rows: lazy imports, allocator state
    t, res = timed(lambda: ours(labels, tol))
    print("DIAGNOSE " + json.dumps(res | {"time": t}))


def _child(name: str, args: list[str], env: dict, tol: float) -> dict:
    import json
    import subprocess
    import sys

    cmd = [sys.executable, __file__, "--diagnose", name, "--tol", str(tol), *args]
    res = subprocess.run(cmd, env=os.environ | env, capture_output=True, text=True)
    line = [ln for ln in res.stdout.splitlines() if ln.startswith("DIAGNOSE ")]
    if not line:
        raise RuntimeError(f"what-if run failed: {res.stderr[-2000:]}")
    return json.loads(line[-1].split(" ", 1)[1])


def run(
    quick: bool,
    repeats: int,
    sizes: list[int],
    out: Path,
    child_args: list[str],
    torch_threads: list[int],
    section: bool = True,
) -> None:
    logging.getLogger("porespy").setLevel(logging.ERROR)
    logging.getLogger("openpnm").setLevel(logging.ERROR)
    warnings.filterwarnings("ignore")
    os.environ.setdefault("TQDM_DISABLE", "1")
    has_tf, has_ps = _peer_available("taufactor"), _peer_available("porespy")
    volumes = _volumes(quick, sizes, section)
    if has_tf:
        taufactor(np.ones((8, 8, 8), bool))  # torch start-up outside the timings
    rows, profiles = [], {}
    decisions: dict[str, tuple[int, dict]] = {}
    for name, labels in volumes:
        pore = labels == voxels.PORE
        runs = {f"ours tol {k}": lambda lab=labels, t=v: ours(lab, t) for k, v in TOLS.items()}
        for k in torch_threads if has_tf else []:
            runs[f"TauFactor {k} thread{'s' if k > 1 else ''}"] = lambda p=pore, k=k: taufactor(
                p, k
            )
        if has_ps and pore.size * GIB_PER_VOXEL["PoreSpy"] > _available_gib():
            SKIPPED.append(f"PoreSpy on {name}: {_memory_note(pore.size, 'PoreSpy')}")
            print(f"skipping {SKIPPED[-1]}")
        elif has_ps:
            runs["PoreSpy"] = lambda p=pore: porespy(p)
        for key, (env, tol) in WHAT_IF.items():
            runs[key] = lambda n=name, e=env, t=tol: _child(n, child_args, e, t)
        held: dict[str, PoreSystem | None] = {}
        if pore.size * GIB_PER_VOXEL["pyamg"] > _available_gib():
            SKIPPED.append(f"pyamg on {name}: {_memory_note(pore.size, 'pyamg')}")
            print(f"skipping {SKIPPED[-1]}")
        else:  # the system is assembled in each repeat, then shared by the three CG runs
            runs[ASSEMBLY] = lambda lab=labels, h=held: _assemble(h, lab)
            for who in ("ours", *PYAMG):
                runs[AMG + who] = lambda w=who, h=held: preconditioned_cg(h["system"], w)
        times: dict[str, list[float]] = {k: [] for k in runs}
        parts: dict[str, dict[str, list[float]]] = {k: {"setup": [], "solve": []} for k in runs}
        results: dict[str, dict] = {}
        for _ in range(repeats):  # interleaved, so load changes hit every solver alike
            for key, fn in runs.items():
                gc.collect()
                t, results[key] = timed(fn)
                times[key].append(results[key].pop("time", t))  # a child's own solve time
                for part, values in parts[key].items():
                    if part in results[key]:
                        values.append(results[key].pop(part))
                print(f"{name}: {key} {times[key][-1]:.2f} s {results[key]}", flush=True)
            held.clear()  # the system is not kept through the other solvers' runs
        profiles[name] = profile_ours(labels, PROFILE_TOL)
        split = {k: {p: median(v) for p, v in d.items() if v} for k, d in parts.items()}
        rows += _rows(name, {k: median(v) for k, v in times.items()}, results, repeats)
        if ASSEMBLY in runs:
            rows += _amg_rows(name, {k: median(v) for k, v in times.items()}, split, results)
            decisions[name] = (pore.size, rows[-1])
    peers = versions(["taufactor", "torch", "porespy", "openpnm"])
    threads = "?"
    if has_tf:
        import torch

        threads = torch.get_num_threads()
    setup = {
        "volumes": [n for n, _ in volumes],
        "skipped_for_memory": SKIPPED,
        "repeats": repeats,
        "timing": "median wall time of the whole call (labelling, assembly, setup, solve); "
        "what-if rows: the solve inside a child process, interleaved with the others; "
        "CG rows: medians of set-up, of solve and of their sum, each apart",
        "conventions": {
            "ours": "Dirichlet on the outer faces of the first/last layers (half-cell "
            "conductance); tau = total porosity / D_eff with D_eff from the dissipation "
            "of the computed potential (error quadratic in the potential error); "
            "tortuosity_factor_percolating uses the percolating porosity; flexible CG "
            "stops at ||b - Ax|| <= tol ||b||; K-cycle of 2x2x2 aggregation multigrid in "
            "float32, Gauss-Seidel smoothing (pyamg kernel), single-threaded; numpy "
            "dot products through OpenBLAS with its default thread count",
            "TauFactor": "Solver(device='cpu'), defaults: ghost layers outside the first/"
            "last layers at +-0.5 with a half-cell conductance (same as ours), tau = total "
            "volume fraction / D_rel; SOR, float32, stops when the layer fluxes differ by "
            "< 1 % and tau changed < 2e-3 over 100 iterations; "
            f"torch threads as in the row names (torch's default here: {threads}; on this "
            "shared 2-core machine 2 threads were many times slower than 1, so 1 thread is "
            "the baseline; --torch-threads 1 2 measures both)",
            "PoreSpy": "tortuosity_fd(axis=0), defaults: concentration fixed at the centres "
            "of the first/last layers (length L - 1), tau = percolating porosity / D_eff; "
            "OpenPNM Fickian diffusion, pyamg Ruge-Stuben, residual tightened until the "
            "inlet/outlet flux mismatch is < 1e-3",
            "pyamg": f"CG rows: our flexible CG (multigrid.flexible_cg) from zero to "
            f"||b - Ax|| <= {AMG_TOL} ||b|| on the pore system as transport assembles it "
            "(the assembly row: labelling, face conductances, CSR matrix, built once per "
            "repeat and timed apart), preconditioned by ours (the K-cycle transport uses) "
            "or by one V-cycle of a pyamg hierarchy through aspreconditioner(cycle='V'), "
            "float64, smoothing by pyamg's defaults (symmetric Gauss-Seidel): "
            + "; ".join(f"{k}: pyamg.{f}(A, **{a})" for k, (f, a) in PYAMG.items())
            + "; set-up = building the hierarchy (ours: coarse grids, float32 copies, "
            "coarsest LU), solve = the CG iterations; tau from the dissipation of the "
            "computed potential, as transport computes it",
        },
        "pyamg_decision": _decision(decisions),
        "error": "relative difference from our tol 1e-8 solve of the same volume "
        "(same discrete problem for ours and TauFactor)",
        f"profile_ours_tol_{PROFILE_TOL:g}_seconds": profiles,
        "peers_missing": [k for k, v in peers.items() if v is None],
        "versions": versions(["numpy", "scipy", "pyamg"]) | peers,
    }
    write_result(out, "solver", "Property solver vs open peers", setup, rows)


def _rows(name: str, t: dict, res: dict, repeats: int) -> list[dict]:
    ref, ref_p = res["ours tol 1e-8"]["tau"], res["ours tol 1e-8"]["tau_percolating"]
    res = {k: v for k, v in res.items() if not k.startswith((AMG, ASSEMBLY))}
    t = {k: v for k, v in t.items() if k in res}
    err = {k: abs(res[k]["tau"] / ref - 1) for k in res if k != "PoreSpy"}
    out = []
    tf_key = next((k for k in res if k.startswith("TauFactor")), None)
    if tf_key:
        tf = res[tf_key]["tau"]
        d = abs(ref / tf - 1)
        out.append(
            row(
                name,
                "tortuosity factor, ours (total porosity)",
                ref,
                "1",
                "TauFactor",
                tf,
                f"|diff| <= {TARGET_AGREEMENT:.0%}",
                d <= TARGET_AGREEMENT,
                f"diff {d:.1e}; TauFactor {res[tf_key]['iterations']} SOR iterations",
            )
        )
    if "PoreSpy" in res:
        ps = res["PoreSpy"]["tau"]
        d = abs(ref_p / ps - 1)
        out.append(
            row(
                name,
                "tortuosity factor, ours (percolating porosity)",
                ref_p,
                "1",
                "PoreSpy",
                ps,
                f"|diff| <= {TARGET_AGREEMENT:.0%}",
                d <= TARGET_AGREEMENT,
                f"diff {d:.1e}, mostly PoreSpy's boundary placement (length L - 1)",
            )
        )
    peers = [k for k in t if k.startswith(("TauFactor", "PoreSpy"))]
    for key in peers:
        note = f"median of {repeats}" + (f"; error {err[key]:.1e}" if key in err else "")
        out.append(row(name, f"time {key}", t[key], "s", note=note))
    ours_keys = [k for k in t if "ours" in k]
    if not peers:
        out += [
            row(
                name,
                f"time {k}",
                t[k],
                "s",
                note="no peer installed (pip install -r envs/bench-requirements.txt)",
            )
            for k in ours_keys
        ]
        return out
    fastest = min(peers, key=t.get)
    for key in ours_keys:
        speedup = t[fastest] / t[key]
        note = f"{res[key]['iterations']} CG iterations; error {err[key]:.1e}"
        if fastest in err:
            note += f" ({'<=' if err[key] <= err[fastest] else '>'} {fastest}'s {err[fastest]:.1e})"
        if key.startswith("what-if"):
            note += "; not the shipped configuration"
        out.append(
            row(
                name,
                f"time {key}",
                t[key],
                "s",
                f"fastest peer ({fastest})",
                t[fastest],
                note=note,
                ratio=speedup,
            )
        )
    # the target: our loosest shipped tolerance that is at least as accurate as the peer
    shipped = [k for k in ours_keys if not k.startswith("what-if")]
    as_good = [k for k in shipped if err[k] <= err.get(fastest, np.inf)]
    key = max(as_good, key=lambda k: TOLS[k.split()[-1]]) if as_good else min(shipped, key=t.get)
    speedup = t[fastest] / t[key]
    ok = speedup >= TARGET_SPEEDUP and bool(as_good)
    note = f"{key} (error {err[key]:.1e}"
    note += f" vs {fastest}'s {err[fastest]:.1e})" if fastest in err else ")"
    if not as_good:
        note += "; no tolerance of ours was as accurate as the peer"
    if speedup < TARGET_SPEEDUP:
        note += f"; target missed: needs {TARGET_SPEEDUP / speedup:.1f}x more speed"
    out.append(
        row(
            name,
            "speed-up at equal accuracy",
            t[key],
            "s",
            f"fastest peer ({fastest})",
            t[fastest],
            f"peer/ours >= {TARGET_SPEEDUP:g}",
            ok,
            note,
            ratio=speedup,
        )
    )
    return out


def _assemble(held: dict, labels: np.ndarray) -> dict:
    held["system"] = None  # the previous repeat's system goes before the new one is built
    held["system"] = PoreSystem(labels)
    return {"unknowns": held["system"].rhs.size}


def _amg_rows(name: str, t: dict, split: dict, res: dict) -> list[dict]:
    """Ours vs each pyamg hierarchy in the same CG: set-up, solve, both; then the rule."""
    ref = res["ours tol 1e-8"]["tau"]
    ours = res[AMG + "ours"]
    out = [
        row(
            name,
            "CG rows: assembly of the system (not in their times)",
            t[ASSEMBLY],
            "s",
            note=f"{res[ASSEMBLY]['unknowns']} unknowns; labelling, face conductances, matrix",
        )
    ]
    for who in PYAMG:
        key, peer = AMG + who, res[AMG + who]
        for part, label in (("setup", "set-up"), ("solve", "solve")):
            note = f"{ours['iterations']} (ours) vs {peer['iterations']} CG iterations"
            note = "building the hierarchy" if part == "setup" else note
            out.append(
                row(
                    name,
                    f"CG tol {AMG_TOL} {label}, ours vs {who}",
                    split[AMG + "ours"][part],
                    "s",
                    who,
                    split[key][part],
                    note=note,
                    ratio=split[key][part] / split[AMG + "ours"][part],
                )
            )
        d_ours, d_peer = abs(ours["tau"] / ref - 1), abs(peer["tau"] / ref - 1)
        out.append(
            row(
                name,
                f"CG tol {AMG_TOL} set-up + solve, ours vs {who}",
                t[AMG + "ours"],
                "s",
                who,
                t[key],
                note=f"tau error vs ours tol 1e-8: ours {d_ours:.1e}, {who} {d_peer:.1e}; "
                f"relative residual ours {ours['residual']:.1e}, {who} {peer['residual']:.1e}",
                ratio=t[key] / t[AMG + "ours"],
            )
        )
    best = min(PYAMG, key=lambda w: t[AMG + w])
    ratio = t[AMG + best] / t[AMG + "ours"]
    keep = ratio > PYAMG_RULE
    out.append(
        row(
            name,
            "keep our multigrid: better pyamg's set-up + solve / ours",
            t[AMG + "ours"],
            "s",
            f"better pyamg ({best})",
            t[AMG + best],
            f"pyamg/ours > {PYAMG_RULE:g}",
            keep,
            f"ours {ratio:.1f}x faster" if keep else f"pyamg within {PYAMG_RULE:g}x: use it",
            ratio=ratio,
        )
    )
    return out


def _decision(decisions: dict[str, tuple[int, dict]]) -> str:
    """The 1.5x rule on the largest volume with CG rows."""
    if not decisions:
        return "no volume with CG rows"
    name, (_, r) = max(decisions.items(), key=lambda kv: kv[1][0])
    verdict = (
        "the home-made multigrid stays"
        if r["met"]
        else "pyamg is within the rule: replace the home-made multigrid"
    )
    return (
        f"largest volume {name}: {r['baseline']} takes {r['ratio']:.1f}x our set-up + solve "
        f"({'>' if r['met'] else '<='} {PYAMG_RULE:g}x): {verdict}"
    )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one 40^3 packing, one repeat")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument(
        "--sizes", type=int, nargs="*", default=[100, 200, 300], help="none: the section only"
    )
    ap.add_argument("--out", type=Path, default=ROOT / "bench/out/solver.json")
    ap.add_argument("--torch-threads", type=int, nargs="+", default=[1])
    ap.add_argument(
        "--no-section", action="store_true", help="packings only, not the default study's section"
    )
    ap.add_argument("--diagnose", help=argparse.SUPPRESS)
    ap.add_argument("--tol", type=float, default=1e-8, help=argparse.SUPPRESS)
    args = ap.parse_args()
    sizes = [40] if args.quick else args.sizes
    repeats = 1 if args.quick else args.repeats
    if args.diagnose:
        diagnose(args.diagnose, args.quick, sizes, not args.no_section, args.tol)
        return
    child = ["--quick"] if args.quick else ["--sizes", *map(str, sizes)]
    child += ["--no-section"] if args.no_section else []
    run(args.quick, repeats, sizes, args.out, child, args.torch_threads, not args.no_section)


if __name__ == "__main__":
    main()
