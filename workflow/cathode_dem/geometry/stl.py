"""ASCII STL, the mesh format LIGGGHTS reads: a mesh's text, and the mesh that text holds.

The text rounds coordinates to 11 significant digits; parsing it back gives the
mesh as LIGGGHTS sees it, which is the one rule geometry checks and measures.
"""

from __future__ import annotations

import re

import numpy as np

from cathode_dem.geometry import GeometryError
from cathode_dem.geometry.meshcheck import Mesh


def stl_text(name: str, vertices: np.ndarray, faces: np.ndarray) -> str:
    """ASCII STL of a triangle mesh (LIGGGHTS reads ASCII only)."""
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    lines = [f"solid {name}"]
    for t, n in zip(tri, normal, strict=True):
        lines.append(f"  facet normal {n[0]:.6e} {n[1]:.6e} {n[2]:.6e}")
        lines.append("    outer loop")
        lines += [f"      vertex {x:.10e} {y:.10e} {z:.10e}" for x, y, z in t]
        lines += ["    endloop", "  endfacet"]
    lines.append(f"endsolid {name}")
    return "\n".join(lines) + "\n"


_VERTEX = re.compile(r"^\s*vertex\s+(\S+)\s+(\S+)\s+(\S+)", re.MULTILINE)


def parse_stl(name: str, text: str) -> Mesh:
    """Mesh from ASCII STL text; identical coordinates become one vertex."""
    coords = np.array(_VERTEX.findall(text), dtype=float)
    if len(coords) == 0 or len(coords) % 3:
        raise GeometryError(f"mesh '{name}': not an ASCII STL of triangles")
    vertices, inverse = np.unique(coords, axis=0, return_inverse=True)
    return Mesh(name, vertices, inverse.reshape(-1, 3))
