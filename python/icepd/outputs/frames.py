"""Frames: one binary VTK XML unstructured-grid file (.vtu, written by meshio) of the particles per
frame, and one polydata file (.vtp) per structure with its surface at its pose, indexed by a ParaView
collection `frames.pvd` (part 0 the particles, part k the k-th structure) so ParaView opens them as
one time series. `read_frames` reads them back (docs/case-format.md "Run folder")."""
from __future__ import annotations

import base64
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import meshio
import numpy as np

from ..run.atomic import atomic_path, write_text

def _full(t):
    """(n, 6) symmetric tensors [xx, yy, zz, xy, yz, xz] as (n, 3, 3)."""
    i = np.array([[0, 3, 5], [3, 1, 4], [5, 4, 2]])
    return t[:, i]


def stress_fields(s):
    """The stress tensor and its invariants (docs/theory.md §17): von Mises, pressure (−tr σ/3,
    positive in compression) and the principal stresses, largest first."""
    full = _full(s)
    p = -(s[:, 0] + s[:, 1] + s[:, 2]) / 3
    dev = full + p[:, None, None] * np.eye(3)
    vm = np.sqrt(1.5 * np.einsum("nij,nij->n", dev, dev))
    return {"stress": s, "von_mises": vm, "pressure": p, "principal_stress": np.linalg.eigvalsh(full)[:, ::-1]}


def field_data(sim, fields):
    out = {"body": sim.body_ids().astype(np.int32)}
    for f in fields:
        if f == "damage":
            out["damage"] = sim.damage()
        elif f == "displacement":
            out["displacement"] = sim.displacements()
        elif f == "velocity":
            out["velocity"] = sim.velocities()
        elif f == "strain_energy_density":
            out["strain_energy_density"] = sim.energy_density()
        elif f == "force":
            out["force"] = sim.forces()
        elif f == "contact_force":  # short-range force density from other bodies (N/m³)
            out["contact_force"] = sim.contact_force_density()
        elif f == "stress":
            out.update(stress_fields(sim.stress()))
        elif f == "strain":  # Green–Lagrange, tensor components
            out["strain"] = sim.strain()
        elif f == "dilatation":
            out["dilatation"] = sim.dilatation()
        elif f == "reference_position":
            out["reference_position"] = sim.reference_positions()
        elif f == "detachment":  # share of interface bonds broken, summed over interfaces (0 off them)
            d = np.zeros(sim.particles)
            for k in range(sim.interface_count):
                d += sim.detachment(k)
            out["detachment"] = d
    return out


def _binary(a):
    """A VTK XML inline binary array: base64 of a UInt32 byte count and the little-endian data."""
    raw = np.ascontiguousarray(a).astype(a.dtype.newbyteorder("<"), copy=False).tobytes()
    return base64.b64encode(np.uint32(len(raw)).tobytes() + raw).decode("ascii")


def write_vtp(path, verts, tris, field):
    """A triangulated surface as VTK XML polydata, with `field` {name: vector} as its field data."""
    root = ET.Element("VTKFile", type="PolyData", version="0.1", byte_order="LittleEndian", header_type="UInt32")
    poly = ET.SubElement(root, "PolyData")
    fd = ET.SubElement(poly, "FieldData")
    for name, vec in field.items():
        vec = np.atleast_1d(np.asarray(vec, dtype=np.float64))
        ET.SubElement(fd, "DataArray", type="Float64", Name=name, NumberOfTuples="1",
                      NumberOfComponents=str(len(vec)), format="ascii").text = " ".join(repr(float(x)) for x in vec)
    piece = ET.SubElement(poly, "Piece", NumberOfPoints=str(len(verts)), NumberOfVerts="0", NumberOfLines="0",
                          NumberOfStrips="0", NumberOfPolys=str(len(tris)))
    pts = ET.SubElement(piece, "Points")
    ET.SubElement(pts, "DataArray", type="Float64", NumberOfComponents="3", format="binary").text = \
        _binary(np.asarray(verts, dtype=np.float64))
    polys = ET.SubElement(piece, "Polys")
    ET.SubElement(polys, "DataArray", type="Int64", Name="connectivity", format="binary").text = \
        _binary(np.asarray(tris, dtype=np.int64).ravel())
    ET.SubElement(polys, "DataArray", type="Int64", Name="offsets", format="binary").text = \
        _binary(np.arange(3, 3 * len(tris) + 1, 3, dtype=np.int64))
    with atomic_path(path) as tmp:
        Path(tmp).write_text(ET.tostring(root, encoding="unicode") + "\n")


def structure_files(frame, names):
    """The .vtp files of a frame `frame_NNNNN.vtu`, one per structure, in case order."""
    stem = frame[:-len(".vtu")]
    return [f"{stem}_{n}.vtp" for n in names]


class FrameWriter:
    def __init__(self, folder, fields, surfaces=None):
        """`surfaces`: the case's structures (surfaces.Surfaces), drawn in every frame."""
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.fields = fields
        self.surfaces = surfaces
        self.entries = []

    def write(self, sim):
        name = f"frame_{len(self.entries):05d}.vtu"
        pts = sim.positions()
        cells = [("vertex", np.arange(len(pts), dtype=np.int64).reshape(-1, 1))]
        mesh = meshio.Mesh(pts, cells, point_data=field_data(sim, self.fields))
        if self.surfaces:
            res = sim.structure_resultants()
            now = self.surfaces.now(sim)
            for file, (_, verts, tris, pose), r in zip(structure_files(name, self.surfaces.names), now, res):
                write_vtp(self.folder / file, verts, tris, {
                    "force": r[:3], "moment": r[3:], "displacement": pose[2], "rotation": pose[3],
                    "velocity": pose[4], "angular_velocity": pose[5], "pivot": pose[1], "time": [sim.time]})
        with atomic_path(self.folder / name) as tmp:
            meshio.write(tmp, mesh, file_format="vtu", binary=True)
        self.entries.append((sim.time, name))
        self._index()

    def restore(self, entries):
        """Continue after a checkpoint: keep its frames, remove any written after it."""
        self.entries = [(float(t), name) for t, name in entries]
        names = self.surfaces.names if self.surfaces else []
        keep = {f for _, name in self.entries for f in [name] + structure_files(name, names)}
        for f in list(self.folder.glob("frame_*.vtu")) + list(self.folder.glob("frame_*.vtp")):
            if f.name not in keep:
                f.unlink()
        self._index()

    def _index(self):
        root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
        coll = ET.SubElement(root, "Collection")
        names = self.surfaces.names if self.surfaces else []
        for t, name in self.entries:
            ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=name)
            for k, f in enumerate(structure_files(name, names)):
                ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part=str(k + 1), file=f)
        write_text(self.folder / "frames.pvd", ET.tostring(root, encoding="unicode") + "\n")


class Frame:
    """One frame read back: `time`, `points` (n, 3) and `fields` {name: array} of the particles, and
    `structures` {name: {"points", "triangles", and each field-data vector}}."""

    def __init__(self, time, points, fields, structures):
        self.time, self.points, self.fields, self.structures = time, points, fields, structures

    def __getitem__(self, name):
        return self.fields[name]

    def __repr__(self):
        return (f"Frame(time={self.time:.6g}, {len(self.points):,} particles, fields {sorted(self.fields)}, "
                f"structures {sorted(self.structures)})")


def read_vtp(path):
    """A polydata file of `write_vtp` as {"points", "triangles", field-data names...}."""
    root = ET.parse(path).getroot()
    out = {}
    for a in root.iter("DataArray"):
        if a.get("format") == "ascii":
            out[a.get("Name")] = np.array([float(x) for x in (a.text or "").split()])
    piece = root.find("PolyData/Piece")

    def binary(el, dtype):
        raw = base64.b64decode(el.text.strip())
        return np.frombuffer(raw[4:4 + int(np.frombuffer(raw[:4], "<u4")[0])], dtype=dtype)

    out["points"] = binary(piece.find("Points/DataArray"), "<f8").reshape(-1, 3)
    conn = next(a for a in piece.find("Polys") if a.get("Name") == "connectivity")
    out["triangles"] = binary(conn, "<i8").reshape(-1, 3)
    return out


def read_frames(run, frames=None):
    """The frames of a run folder (or its frames/ folder, or a frames.pvd), oldest first, as `Frame`s;
    `frames` picks some by index (an int, a slice or a list). Reads every file with meshio and the
    polydata reader above, so the arrays are those a VTK reader sees."""
    p = Path(run)
    pvd = p if p.suffix == ".pvd" else (p / "frames.pvd" if (p / "frames.pvd").exists() else p / "frames" / "frames.pvd")
    if not pvd.is_file():
        raise FileNotFoundError(f"{pvd}: no frames.pvd (was the run given output.frame_every?)")
    steps = {}  # NNNNN of frame_NNNNN -> (time, [(part, file)])
    for d in ET.parse(pvd).getroot().iter("DataSet"):
        f = d.get("file")
        entry = steps.setdefault(int(re.match(r"frame_(\d+)", f).group(1)), (float(d.get("timestep")), []))
        entry[1].append((int(d.get("part", "0")), f))
    items = [steps[k] for k in sorted(steps)]
    if frames is not None:
        items = [items[frames]] if isinstance(frames, int) else (
            items[frames] if isinstance(frames, slice) else [items[k] for k in frames])
    out = []
    for t, parts in items:
        parts = sorted(parts)  # part 0, the particles, first
        mesh = meshio.read(pvd.parent / parts[0][1])
        structures = {}
        for _, f in parts[1:]:
            stem = Path(f).stem
            structures[stem.split("_", 2)[2]] = read_vtp(pvd.parent / f)
        out.append(Frame(t, mesh.points, dict(mesh.point_data), structures))
    return out
