"""`icepd sweep`: run variants of a case with some keys set to a list of values, each into its own
run folder (resumable: finished variants are reused, cut-off ones resume from their checkpoints),
and tabulate chosen history quantities against the parameter (sweep.csv, sweep.png)."""
from __future__ import annotations

import copy
import csv
import io
import itertools
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .case.toml import tomllib
from .run.atomic import write_json, write_text
from .errors import CaseError

STATS = ("mean", "max", "min", "peak", "final", "rms")
_INDEX = re.compile(r"^([A-Za-z0-9_\-]+)((?:\[\d+\])*)$")


@dataclass
class Parameter:
    key: str
    values: list


@dataclass
class Quantity:
    column: str
    stat: str

    @property
    def label(self):
        return f"{self.column}:{self.stat}"


def parse_set(text: str, file: str) -> Parameter:
    """`KEY=V1,V2,...` with KEY a dotted path (list items as `name[2]`), values as TOML values."""
    if "=" not in text:
        raise CaseError(file, None, f"--set {text!r}: expected KEY=V1,V2,...")
    key, vals = text.split("=", 1)
    try:
        values = tomllib.loads(f"v = [{vals}]")["v"]
    except tomllib.TOMLDecodeError as e:
        raise CaseError(file, key, f"--set values {vals!r} are not TOML values ({e})") from None
    if not values:
        raise CaseError(file, key, "--set needs at least one value")
    for part in key.split("."):
        if not _INDEX.match(part):
            raise CaseError(file, key, f"--set key part {part!r} is not a name or name[INDEX]")
    return Parameter(key, values)


def parse_quantity(text: str, file: str) -> Quantity:
    col, _, stat = text.partition(":")
    stat = stat or "mean"
    if stat not in STATS:
        raise CaseError(file, None, f"--quantity {text!r}: statistic must be one of {', '.join(STATS)}")
    return Quantity(col, stat)


def set_key(raw: dict, key: str, value, file: str):
    """Set a dotted key (creating tables on the way; list items must exist) in a parsed case."""
    node = raw
    parts = key.split(".")
    for n, part in enumerate(parts):
        name, idx = _INDEX.match(part).groups()
        idx = [int(i) for i in re.findall(r"\d+", idx)]
        last = n == len(parts) - 1
        if not isinstance(node, dict):
            raise CaseError(file, key, f"{part!r} is looked up in a list; name the item, e.g. {parts[n - 1]}[0].{part}")
        if not idx:
            if last:
                node[name] = value
                return
            if n == 1 and parts[0] in ("materials", "bodies", "structures") and name not in node:
                # a named table of the case: a new one would be a half-made body or material
                have = ", ".join(node) or "none"
                kind = {"materials": "material", "bodies": "body", "structures": "structure"}[parts[0]]
                raise CaseError(file, key, f"the case has no {kind} {name!r} (it has: {have})")
            node = node.setdefault(name, {})
            if not isinstance(node, (dict, list)):
                raise CaseError(file, key, f"{part!r} is a value, not a table")
        else:
            if name not in node:
                raise CaseError(file, key, f"{name!r} is not in the case, so it has no item {idx}")
            node = node[name]
            for j, i in enumerate(idx):
                if not isinstance(node, list) or i >= len(node):
                    raise CaseError(file, key, f"has no item [{i}]")
                if last and j == len(idx) - 1:
                    node[i] = value
                    return
                node = node[i]
        if not isinstance(node, (dict, list)):
            raise CaseError(file, key, f"{part!r} is a value, not a table")


def variants(params: list, zipped: bool, file: str = "sweep"):
    """Value combinations: the grid of all lists, or (zipped) the lists taken side by side."""
    if zipped:
        n = {len(p.values) for p in params}
        if len(n) != 1:
            raise CaseError(file, None, "--zip needs the same number of values for every --set")
        return [tuple(p.values[i] for p in params) for i in range(n.pop())]
    return list(itertools.product(*[p.values for p in params]))


def folder_name(params, combo) -> str:
    parts = []
    for p, v in zip(params, combo):
        leaf = p.key.split(".")[-1]
        parts.append(f"{leaf}={v}")
    return re.sub(r"[^A-Za-z0-9_.=\-\[\]]", "_", "_".join(parts))


def statistic(t, y, stat, window):
    sel = np.ones(len(t), bool) if window is None else (t >= window[0]) & (t <= window[1])
    if not sel.any():
        return float("nan")
    y = y[sel]
    return float({"mean": np.mean, "max": np.max, "min": np.min, "peak": lambda a: np.max(np.abs(a)),
                  "final": lambda a: a[-1], "rms": lambda a: np.sqrt(np.mean(a * a))}[stat](y))


def default_quantities(columns) -> list:
    """Without --quantity: for each structure the mean of its row-averaged force (`mean_f*`) and the
    peak of its sampled one; for each boundary the mean and peak of its reaction."""
    cols = set(columns)
    out = []
    for c in columns:
        if c.endswith((".fx", ".fy", ".fz")) and not c.split(".")[-1].startswith("contact"):
            name, comp = c.rsplit(".", 1)
            mean = f"{name}.mean_{comp}"
            out += [Quantity(mean if mean in cols else c, "mean"), Quantity(c, "peak")]
    return out


def sweep(case_path, params, out, quantities=None, window=None, zipped=False, threads=0, progress=True):
    """Run every variant and write sweep.csv, sweep.json and sweep.png into `out`; return the rows."""
    from .outputs import history
    from .case import Case, from_dict, load
    from .errors import SimulationFailed
    from .run.driver import check_out, ensure_run, make_folder

    if isinstance(case_path, Case):  # a case built in Python (validations)
        base, case_path = case_path, case_path.path
    else:
        case_path = Path(case_path)
        base = load(case_path)  # the unchanged case must be valid too
    out = Path(out)
    check_out(out, case_path.name)
    keys = [p.key for p in params]
    for k in keys:
        if keys.count(k) > 1:
            raise CaseError(case_path.name, None, f"--set {k}: given more than once (list its values in one --set)")
    combos = variants(params, zipped, case_path.name)
    cases = []
    for combo in combos:
        raw = copy.deepcopy(base.raw)
        for p, v in zip(params, combo):
            set_key(raw, p.key, v, case_path.name)
        cases.append((combo, from_dict(raw, case_path)))  # validated before any variant runs
    for _, case in cases:  # and so are the quantities: history's columns follow from the case
        have = history.columns(case)
        for q in quantities or []:
            if q.column not in have:
                raise CaseError(case_path.name, None, f"--quantity {q.label}: no history column {q.column!r} "
                                f"(have: {', '.join(have)})")
    seen, folders = {}, [folder_name(params, combo) for combo, _ in cases]
    for (combo, _), name in zip(cases, folders):  # distinct variants must not share a folder
        if name in seen and seen[name] != combo:
            raise CaseError(case_path.name, None, f"--set: variants {seen[name]} and {combo} both make the folder "
                                                  f"{name!r}; give values that differ in their folder names")
        seen[name] = combo
    make_folder(out, case_path.name)
    rows, qs = [], quantities
    for n, (combo, case) in enumerate(cases):
        folder = out / folders[n]
        if progress:
            print(f"[{n + 1}/{len(cases)}] {folder.name}", flush=True)
        row = {p.key: v for p, v in zip(params, combo)}
        row["folder"] = folder.name
        try:
            s = ensure_run(case, folder, threads=threads, progress=progress)
        except (SimulationFailed, CaseError) as e:
            # one variant that fails (unstable, or refused when its model is built) does not stop the
            # others; its row says why and has no statistics
            row["status"] = f"{'unstable' if isinstance(e, SimulationFailed) else 'invalid'}: {e}"
            rows.append(row)
            continue
        h = history.read(folder / "history.csv")
        qs = qs or default_quantities(h.keys())
        row["status"] = "completed"
        for q in qs:
            if q.column not in h:
                raise CaseError(case_path.name, None, f"--quantity {q.label}: no history column {q.column!r} "
                                f"(have: {', '.join(h)})")
            row[q.label] = statistic(h["time"], h[q.column], q.stat, window)
        row["wall_seconds"] = s.get("wall_seconds")
        rows.append(row)
    labels = [q.label for q in qs or []] + ["wall_seconds"]
    for r in rows:
        for k in labels:
            r.setdefault(k, float("nan"))
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([p.key for p in params] + ["folder", "status"] + labels)
    for r in rows:
        w.writerow([r[p.key] for p in params] + [r["folder"], r["status"]] + [f"{r[k]:.9g}" for k in labels])
    write_text(out / "sweep.csv", buf.getvalue())
    plain = [{k: (None if isinstance(v, float) and v != v else v) for k, v in r.items()} for r in rows]  # NaN → null
    write_json(out / "sweep.json", {"case": str(case_path), "window": window, "rows": plain})
    plot(rows, params, labels, out / "sweep.png", base.title, window)
    return rows


def plot(rows, params, labels, path, title, window):
    import matplotlib.pyplot as plt

    from .outputs.plots import _save

    qs = [k for k in labels if k != "wall_seconds"]
    x = [r[params[0].key] for r in rows]
    numeric = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in x)
    if numeric:  # points joined in order of the parameter, not of the runs
        order = sorted(range(len(rows)), key=lambda i: x[i])
        rows, x = [rows[i] for i in order], [x[i] for i in order]
    n = max(1, len(qs))
    fig, axes = plt.subplots(1, n, figsize=(4 * n, 3.4), squeeze=False)
    for ax, q in zip(axes[0], qs):
        y = [r[q] for r in rows]
        if numeric:
            ax.plot(x, y, "o-")
        else:
            ax.bar([str(v) for v in x], y)
        ax.set_xlabel(params[0].key)
        ax.set_title(q, fontsize=9)
        ax.grid(alpha=0.3)
    win = f", t in [{window[0]:g}, {window[1]:g}] s" if window else ""
    fig.suptitle(f"{title}{win}", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
