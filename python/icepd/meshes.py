"""Triangle meshes for structures: read STL or OBJ through trimesh, check that the surface is closed
and consistently oriented with outward normals, apply scale and translation, write STL."""
from __future__ import annotations

from pathlib import Path

import numpy as np


class MeshError(ValueError):
    """A mesh file that cannot serve as a closed structure surface (message says why)."""


def read(path: Path, scale: float = 1.0, translate=(0.0, 0.0, 0.0)):
    """Vertices (n, 3) float64 and triangles (m, 3) uint32 of a closed, outward-oriented mesh."""
    import trimesh

    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as e:  # trimesh raises many kinds for unreadable files
        raise MeshError(f"cannot read {path.name} as a triangle mesh: {e}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"{path.name} holds no triangles")
    return check(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces), path.name, scale, translate)


def check(vertices, triangles, name: str, scale: float = 1.0, translate=(0.0, 0.0, 0.0)):
    """Validate a closed oriented surface; return scaled and translated vertices and the triangles."""
    import trimesh

    mesh = trimesh.Trimesh(vertices=vertices, faces=triangles, process=True)
    mesh.remove_unreferenced_vertices()
    if not mesh.is_watertight:
        raise MeshError(f"{name} is not closed (some edges belong to one triangle only, or to more than two)")
    if not mesh.is_winding_consistent:
        raise MeshError(f"{name} is not consistently oriented (neighbouring triangles wind in opposite senses)")
    if not mesh.volume > 0:
        raise MeshError(f"{name} has inward-pointing normals (negative enclosed volume); flip its triangles")
    v = np.asarray(mesh.vertices, dtype=np.float64) * scale + np.asarray(translate, dtype=np.float64)
    return v, np.asarray(mesh.faces, dtype=np.uint32)


def write_stl(path: Path, vertices, triangles):
    """Write a binary STL."""
    import trimesh

    trimesh.Trimesh(vertices=vertices, faces=triangles, process=False).export(str(path), file_type="stl")
