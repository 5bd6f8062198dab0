"""Triangle meshes for structures: read STL or OBJ through trimesh, check that the surface is closed
and consistently oriented (a file whose normals all point inward is turned outward), apply scale and
translation, write STL."""
from __future__ import annotations

import codecs
from pathlib import Path

import numpy as np

from . import MAX_MAGNITUDE, OUT_OF_RANGE


class MeshError(ValueError):
    """A mesh file that cannot serve as a closed structure surface (message says why)."""


def _stl_defect(path: Path):
    """Why an .stl file is neither a binary STL whose size matches its triangle count nor UTF-8 text (an
    ASCII STL), or None. trimesh reads such a file as text, failing on a module it may lack."""
    size = path.stat().st_size
    with open(path, "rb") as fh:
        head = fh.read(84)
        count = int.from_bytes(head[80:84], "little") if len(head) == 84 else None
        if count is not None and size == 84 + 50 * count:
            return None
        decoder = codecs.getincrementaldecoder("utf-8")()
        try:
            decoder.decode(head)
            while chunk := fh.read(2**20):
                decoder.decode(chunk)
            decoder.decode(b"", final=True)
            return None
        except UnicodeDecodeError:
            pass
    if count is None:
        return f"{path.name} is neither a binary STL ({size} bytes, under the 84 of its header) nor ASCII text"
    return (f"{path.name} is neither ASCII text nor a binary STL: its header gives {count:,} triangles "
            f"({84 + 50 * count:,} bytes), the file has {size:,} bytes (truncated or corrupted)")


def read(path: Path, scale: float = 1.0, translate=(0.0, 0.0, 0.0)):
    """Vertices (n, 3) float64 and triangles (m, 3) uint32 of a closed, outward-oriented mesh, and
    whether the file's triangles all wound inward (they are then reversed)."""
    import trimesh

    why = _stl_defect(path) if path.suffix.lower() == ".stl" else None
    if why:
        raise MeshError(why)
    try:
        mesh = trimesh.load(str(path), force="mesh", process=True)
    except Exception as e:  # trimesh raises many kinds for unreadable files
        raise MeshError(f"cannot read {path.name} as a triangle mesh: {e}") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise MeshError(f"{path.name} holds no triangles")
    faces = np.asarray(mesh.faces)
    inward = mesh.is_watertight and mesh.is_winding_consistent and mesh.volume < 0
    if inward:  # consistently wound the wrong way: one meaning only, so turn it rather than refuse
        faces = faces[:, ::-1]
    v, t = check(np.asarray(mesh.vertices, dtype=np.float64), faces, path.name, scale, translate)
    return v, t, bool(inward)


def check(vertices, triangles, name: str, scale: float = 1.0, translate=(0.0, 0.0, 0.0)):
    """Validate a closed oriented surface; return scaled and translated vertices and the triangles."""
    import trimesh

    if not np.isfinite(vertices).all():
        raise MeshError(f"{name} has vertex coordinates that are not finite numbers")
    if np.abs(vertices).max(initial=0.0) > MAX_MAGNITUDE:
        raise MeshError(f"{name}: a vertex coordinate {OUT_OF_RANGE}")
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
