"""Checkpoints: the complete dynamic state of a run, written atomically into `DIR/checkpoints/`,
so that `icepd run --resume` continues bit-identically after an interruption or a crash.

Families, lattice, regions and material constants are rebuilt from the case (deterministically);
a checkpoint holds only what changes: positions, velocities, forces, bond alive bits, the
boundaries' prescribed displacements and the step. Each `ckpt_STEP.npz` has a sidecar
`ckpt_STEP.json` with its SHA-256, the case fingerprint, the icepd version, and how many history
rows and frames were written at that point. The newest two are kept.
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
import time
from pathlib import Path

import numpy as np

from .. import __version__
from .atomic import atomic_path, write_json
from ..errors import CaseError

KEEP = 2


def fingerprint(case, with_title=False, files=True) -> str:
    """What identifies a case's physics: everything except [output], the title, time.end (a run
    may be resumed with a later end) and time.stop (or without the stop), plus the contents of every
    file it reads: points files, the tables of boundaries, loads and structures, and structure meshes (as read: vertices and
    triangles). `with_title` and `files=False` give the forms written before the title was left out
    and before structure meshes and tables were covered (`accepted`)."""
    raw = {k: v for k, v in case.raw.items() if k != "output" and (with_title or k != "title")}
    if getattr(case, "relaxation", False):
        # a relaxation's load step is time.end / load_steps, so its end is physics; its iteration
        # limits are not (a resume may allow more)
        raw["solver"] = {k: v for k, v in raw["solver"].items() if k not in ("max_iterations", "max_rounds")}
    drop = ("stop",) if getattr(case, "relaxation", False) else ("end", "stop")
    raw["time"] = {k: v for k, v in raw.get("time", {}).items() if k not in drop}
    h = hashlib.sha256(json.dumps(raw, sort_keys=True, default=str).encode())
    for b in case.bodies.values():
        if b.shape.points is not None:
            h.update(np.ascontiguousarray(b.shape.points).tobytes())
    for item in case.boundaries + case.loads + (list(case.structures.values()) if files else []):
        if item.time.kind == "table":
            h.update(repr((item.time.a, item.time.b)).encode())
    for s in case.structures.values() if files else []:
        if s.shape.kind == "mesh":
            for a in s.shape.points:
                h.update(np.ascontiguousarray(a).tobytes())
    return h.hexdigest()


def accepted(case) -> tuple:
    """The fingerprints a checkpoint or a finished run of this case may carry: this one, and the
    older forms (runs made before the title was left out, or before structure files were covered)."""
    return (fingerprint(case), fingerprint(case, files=False), fingerprint(case, with_title=True, files=False))


@functools.cache
def build() -> str:
    """What identifies this icepd's code, beyond its version: a hash of the engine library and of the
    Python files that make a run (`build_files`). `ensure_run` reuses or resumes only runs made by the
    same build."""
    from .. import _core
    h = hashlib.sha256(Path(_core.__file__).read_bytes())
    root = Path(__file__).parent.parent
    for f in build_files(root):
        h.update(f.relative_to(root).as_posix().encode() + f.read_bytes())
    return h.hexdigest()[:16]


def build_files(root):
    """The package's Python files under `root`, every subpackage but validation/: the validation cases
    build their cases (which a run's fingerprint checks) and read its outputs, but make no part of a
    run, so mending how one reports does not redo hours of its runs."""
    return [f for f in sorted(Path(root).rglob("*.py")) if f.relative_to(root).parts[0] != "validation"]


def _sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 22), b""):
            h.update(chunk)
    return h.hexdigest()


def write(folder, sim, case_fp, history_rows, frames, wall_seconds=None):
    """Write a checkpoint of `sim` and prune older ones; returns the seconds it took. `wall_seconds`:
    the run's wall-clock time so far, earlier segments of a resumed run included."""
    t0 = time.perf_counter()
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    state = sim.get_state()
    step = int(state["step"])
    data = folder / f"ckpt_{step:012d}.npz"
    with atomic_path(data) as tmp:
        with open(tmp, "wb") as fh:
            np.savez(fh, **{k: np.asarray(v) for k, v in state.items()})
            fh.flush()
            os.fsync(fh.fileno())
    meta = {"step": step, "time": float(sim.time), "sha256": _sha256(data), "case": case_fp,
            "icepd_version": __version__, "icepd_build": build(), "history_rows": history_rows, "frames": frames,
            "written": time.strftime("%Y-%m-%dT%H:%M:%S"), "wall_seconds": wall_seconds}
    try:
        write_json(data.with_suffix(".json"), meta)
    except OSError:
        data.unlink(missing_ok=True)  # no data without its sidecar (a full disk): the previous pair stays
        raise
    for old in sorted(folder.glob("ckpt_*.json"))[:-KEEP]:
        old.unlink(missing_ok=True)
        old.with_suffix(".npz").unlink(missing_ok=True)
    return time.perf_counter() - t0


def latest(folder, case_fps, case_name, warn=print):
    """The newest valid checkpoint as (meta, state), or None (`candidates`)."""
    return next(candidates(folder, case_fps, case_name, warn), None)


def candidates(folder, case_fps, case_name, warn=print):
    """The valid checkpoints as (meta, state), newest first, if they carry one of `case_fps`
    (`accepted`). A checkpoint of another case or version is refused; a corrupted or truncated one
    is skipped for the one before it."""
    folder = Path(folder)
    metas = sorted(folder.glob("ckpt_*.json"), reverse=True) if folder.is_dir() else []
    for mp in metas:
        try:
            meta = json.loads(mp.read_text())
        except (OSError, ValueError):
            warn(f"warning: checkpoint {mp.name} is unreadable; trying the previous one")
            continue
        if meta.get("icepd_version") != __version__:
            raise CaseError(case_name, None, f"checkpoint {mp.name} was written by icepd {meta.get('icepd_version')}, "
                                             f"this is {__version__}; resume with that version or start afresh")
        if meta.get("case") not in case_fps:
            raise CaseError(case_name, None, f"checkpoint {mp.name} belongs to another case (its materials, bodies, "
                                             "boundaries, loads or time step differ); start afresh in a new --out")
        data = mp.with_suffix(".npz")
        if not data.is_file() or _sha256(data) != meta.get("sha256"):
            warn(f"warning: checkpoint {data.name} is missing or corrupted (checksum); trying the previous one")
            continue
        with np.load(data) as z:
            state = {k: z[k] for k in z.files}
        for k in ("step", "initialised"):
            state[k] = state[k].item()
        state["dt"] = float(state["dt"])
        yield meta, state
