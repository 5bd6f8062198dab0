#!/usr/bin/env python3
"""Measure LAMMPS ``peri/pmb`` speed on the blocks icepd benchmarks.

Standard library only (Python 3.11).  Needs Debian's ``lammps`` package
(``apt-get install -y lammps``), which ships an Open MPI-linked ``lmp`` plus
``mpirun`` (openmpi-bin), and GNU time at /usr/bin/time (``apt-get install
-y time``).

Blocks: simple cubic lattice, dx = 1 mm, cubes of n^3 particles
(n = 37, 58, 93 -> 50,653 / 195,112 / 804,357 particles), horizon
delta = 3.015 dx, PMB ice (E = 7 GPa, nu = 0.25 -> k = E / (3 (1 - 2 nu)),
c = 18 k / (pi delta^4)), rho = 900 kg/m^3, s0 = 5e-4 (nothing breaks).
A small linear velocity ramp vx in [-0.01, 0.01] m/s across x stretches
bonds slightly (strain ~1e-5 at most over the runs, far below s0).

Per measurement: one LAMMPS process (or one per MPI rank) runs a warm-up
``run W`` (setup, bond-family build by fix PERI_NEIGH, first steps), then a
timed ``run N``.  We read the timed run's "Loop time of X on P procs for N
steps" line and its "Pair" row, and compute

    bond_updates_per_second = directed_bonds * N / loop_time

with directed_bonds = sum over particles of family size (each bond counted
from both ends), computed exactly in Python from lattice offsets and
cross-checked against LAMMPS's own "total # of bonds" line.

Peak memory: every rank runs under ``/usr/bin/time -v -o FILE``; its
"Maximum resident set size" is read, and for several ranks the per-rank
peaks are summed (the mpirun launcher itself is not counted).

Usage:
    python3 run_lammps.py                    # all three blocks, 1 and 2 ranks, 3 repeats
    python3 run_lammps.py --quick            # 50k block only, 1 repeat
    python3 run_lammps.py --sizes 58 --ranks 1,2 --repeats 3 --json out.json
"""

from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

# --------------------------------------------------------------------------
# Problem definition (must match icepd's benchmark blocks)
# --------------------------------------------------------------------------
DX = 1.0e-3                      # lattice spacing [m]
HORIZON_FACTOR = 3.015           # delta / dx
HORIZON = HORIZON_FACTOR * DX    # [m]
E_YOUNG = 7.0e9                  # [Pa]
NU = 0.25
BULK_K = E_YOUNG / (3.0 * (1.0 - 2.0 * NU))          # 4.667e9 Pa
MICROMODULUS = 18.0 * BULK_K / (math.pi * HORIZON ** 4)
DENSITY = 900.0                  # [kg/m^3]
S0 = 5.0e-4                      # critical stretch
ALPHA = 0.0
TIMESTEP = 1.0e-7                # [s]
V_RAMP = 0.01                    # vx goes from -V_RAMP to +V_RAMP across x [m/s]
SKIN = 1.0e-4                    # neighbor skin [m] (0.1 dx)

# n -> default timed steps (about 5-10 s of loop time on 1 rank of the
# 2-core reference machine; 2 ranks run the same step count).
SIZES = {37: 80, 58: 24, 93: 6}
WARMUP_STEPS = 5
CODE = "lammps peri/pmb"


# --------------------------------------------------------------------------
# Exact bond count
# --------------------------------------------------------------------------
def family_offsets(horizon_factor: float = HORIZON_FACTOR) -> list[tuple[int, int, int]]:
    """Integer lattice offsets o != 0 with |o| * dx <= delta."""
    r = int(math.floor(horizon_factor))
    lim = horizon_factor * horizon_factor
    out = []
    for a in range(-r, r + 1):
        for b in range(-r, r + 1):
            for c in range(-r, r + 1):
                if (a, b, c) != (0, 0, 0) and a * a + b * b + c * c <= lim:
                    out.append((a, b, c))
    return out


def directed_bonds(n: int, horizon_factor: float = HORIZON_FACTOR) -> int:
    """Sum of family sizes over an n x n x n simple-cubic block.

    Offset (a, b, c) connects (n-|a|)(n-|b|)(n-|c|) ordered particle pairs
    inside the cube (clipping at the faces), so the total is exact.
    """
    total = 0
    for a, b, c in family_offsets(horizon_factor):
        total += max(n - abs(a), 0) * max(n - abs(b), 0) * max(n - abs(c), 0)
    return total


# --------------------------------------------------------------------------
# LAMMPS input
# --------------------------------------------------------------------------
def lammps_input(n: int, warmup: int, steps: int) -> str:
    hi = n - 0.5
    length = (n - 1) * DX
    return f"""# icepd comparison block: {n}^3 = {n ** 3} particles, PMB ice
units           si
boundary        s s s
atom_style      peri
atom_modify     map array
neighbor        {SKIN:.6g} bin
neigh_modify    every 1 delay 0 check yes

lattice         sc {DX:.6g}
region          blk block -0.5 {hi} -0.5 {hi} -0.5 {hi} units lattice
create_box      1 blk
create_atoms    1 region blk

# pair_coeff * * c horizon s00 alpha
pair_style      peri/pmb
pair_coeff      * * {MICROMODULUS:.10e} {HORIZON:.10e} {S0:.6g} {ALPHA:.6g}
set             group all density {DENSITY:.6g}
set             group all volume {DX ** 3:.10e}

velocity        all ramp vx {-V_RAMP:.6g} {V_RAMP:.6g} x 0.0 {length:.10e} sum no units box
fix             1 all nve
compute         dmg all damage/atom
compute         maxdmg all reduce max c_dmg
thermo_style    custom step ke pe etotal
timestep        {TIMESTEP:.6g}
thermo          0

# warm-up: setup + bond family build (fix PERI_NEIGH) + first steps
run             {warmup}
# timed run
run             {steps}
# untimed check afterwards that no bond broke (damage stays 0)
thermo_style    custom step etotal c_maxdmg
run             0
"""


# --------------------------------------------------------------------------
# Running and parsing
# --------------------------------------------------------------------------
RE_VERSION = re.compile(r"^LAMMPS \((.+?)\)", re.M)
RE_LOOP = re.compile(
    r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
RE_PAIR = re.compile(
    r"^Pair\s*\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)\s*\|\s*([0-9.eE+-]+)", re.M)
RE_BONDS = re.compile(r"total # of bonds = (\d+)")
RE_CREATED = re.compile(r"Created (\d+) atoms")
RE_MEM = re.compile(
    r"Per MPI rank memory allocation \(min/avg/max\) = ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) Mbytes")
RE_NBUILDS = re.compile(r"Neighbor list builds = (\d+)")
RE_GRID = re.compile(r"(\d+ by \d+ by \d+) MPI processor grid")
RE_DAMAGE = re.compile(r"^Step\s+TotEng\s+c_maxdmg\s*\n\s*\d+\s+\S+\s+(\S+)", re.M)
RE_THERMO = re.compile(r"^Step\s+KinEng\s+PotEng\s+TotEng\s*\n((?:\s*\d+(?:\s+\S+){3}\s*\n)+)", re.M)
RE_CPUUSE = re.compile(r"([0-9.]+)% CPU use with (\d+) MPI tasks")
RE_RSS = re.compile(r"Maximum resident set size \(kbytes\): (\d+)")
RE_CPU = re.compile(r"Percent of CPU this job got: (\d+)%")


DEBIAN_PACKAGES = ["lammps", "openmpi-bin", "time"]


def install_lammps():
    """Install Debian's LAMMPS, Open MPI and GNU time when they are missing (needs root)."""
    if os.geteuid() != 0:
        return
    print("installing " + " ".join(DEBIAN_PACKAGES) + " with apt-get ...", file=sys.stderr, flush=True)
    subprocess.run(["apt-get", "update", "-qq"], check=False)
    subprocess.run(["apt-get", "install", "-y", "-qq", *DEBIAN_PACKAGES], check=False,
                   env=dict(os.environ, DEBIAN_FRONTEND="noninteractive"))


def find_tools(args) -> dict:
    def need(name, explicit=None):
        p = explicit or shutil.which(name)
        if not p and not explicit and not args.no_install:
            install_lammps()
            p = shutil.which(name) or (name == "time" and os.path.exists("/usr/bin/time") and "/usr/bin/time")
        if not p:
            sys.exit(f"error: '{name}' not found (apt-get install -y {' '.join(DEBIAN_PACKAGES)})")
        return p

    tools = {"lmp": need("lmp", args.lmp), "time": need("time", "/usr/bin/time"
                                                        if os.path.exists("/usr/bin/time") else None)}
    if any(r > 1 for r in args.ranks):
        tools["mpirun"] = need("mpirun", args.mpirun)
    return tools


def run_env() -> dict:
    env = dict(os.environ)
    env.update({
        "OMP_NUM_THREADS": "1",
        "OMPI_ALLOW_RUN_AS_ROOT": "1",
        "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM": "1",
        # keep Open MPI quiet and local on a container/VM
        "OMPI_MCA_btl_vader_single_copy_mechanism": "none",
    })
    return env


def loadavg() -> list[float] | None:
    try:
        return [float(x) for x in Path("/proc/loadavg").read_text().split()[:3]]
    except OSError:
        return None


def cpu_busy_fraction(interval: float = 1.0) -> float | None:
    """Fraction of all CPUs busy (machine-wide, from /proc/stat) over `interval` s.

    Other users' processes may live in another PID namespace (invisible to ps)
    but still show up here.
    """
    def snap():
        f = [int(x) for x in Path("/proc/stat").read_text().split("\n")[0].split()[1:]]
        idle = f[3] + (f[4] if len(f) > 4 else 0)
        return sum(f[:8]), idle
    try:
        t0, i0 = snap()
        time.sleep(interval)
        t1, i1 = snap()
    except (OSError, ValueError, IndexError):
        return None
    return 1.0 - (i1 - i0) / max(t1 - t0, 1)


def wait_for_idle(max_wait: float, threshold: float = 0.15) -> float | None:
    """Wait (up to max_wait s) until the machine is nearly idle; return last busy fraction."""
    deadline = time.monotonic() + max_wait
    busy = cpu_busy_fraction()
    announced = False
    while busy is not None and busy > threshold and time.monotonic() < deadline:
        if not announced:
            print(f"      machine busy ({busy:.0%} of CPUs used by others); waiting up to "
                  f"{max_wait:.0f} s ...", file=sys.stderr, flush=True)
            announced = True
        time.sleep(4.0)
        busy = cpu_busy_fraction()
    return busy


def run_once(tools: dict, n: int, ranks: int, warmup: int, steps: int,
             workdir: Path, keep: Path | None, tag: str, idle_wait: float = 0.0) -> dict:
    d = workdir / tag
    d.mkdir(parents=True, exist_ok=True)
    inp = d / "in.block"
    inp.write_text(lammps_input(n, warmup, steps))
    log = d / "log.lammps"
    lmp_cmd = [tools["lmp"], "-in", str(inp), "-log", str(log), "-screen", "none", "-nocite"]
    if ranks == 1:
        cmd = [tools["time"], "-v", "-o", str(d / "time.0")] + lmp_cmd
    else:
        # one GNU time per rank, file named by the rank's id, so peaks can be summed
        inner = " ".join(f"'{x}'" for x in lmp_cmd)
        shell = f'exec \'{tools["time"]}\' -v -o \'{d}/time.\'"$OMPI_COMM_WORLD_RANK" {inner}'
        cmd = [tools["mpirun"], "--allow-run-as-root", "-np", str(ranks),
               "--bind-to", "core", "sh", "-c", shell]
    load_before = loadavg()
    busy_before = wait_for_idle(idle_wait) if idle_wait > 0 else cpu_busy_fraction(0.5)
    proc = subprocess.run(cmd, cwd=d, env=run_env(), stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    text = log.read_text() if log.exists() else ""
    if proc.returncode != 0 or not RE_LOOP.search(text):
        sys.stderr.write(proc.stdout[-4000:] + "\n" + text[-4000:] + "\n")
        raise RuntimeError(f"LAMMPS run failed ({tag}, rc={proc.returncode})")

    m = RE_DAMAGE.findall(text)
    max_damage = float(m[-1]) if m else None
    energies = [float(line.split()[3]) for blk in RE_THERMO.findall(text)
                for line in blk.strip().splitlines()]
    # runs: warm-up, timed, and the untimed "run 0" check; the timed run is the
    # last one with steps > 0, and its breakdown follows its "Loop time" line.
    lm = list(RE_LOOP.finditer(text))
    idx = max(i for i, x in enumerate(lm) if int(x.group(3)) > 0)
    section = text[lm[idx].end(): lm[idx + 1].start() if idx + 1 < len(lm) else len(text)]
    before = text[: lm[idx].start()]
    pairs = RE_PAIR.findall(section)
    mems = RE_MEM.findall(before)
    nbuilds = RE_NBUILDS.findall(section)
    cpuuse = RE_CPUUSE.search(section)
    loops = [x.groups() for x in lm[: idx + 1]]
    loop_s, procs, nsteps, natoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2]), int(loops[-1][3])
    assert procs == ranks and nsteps == steps, (procs, nsteps)

    rss_kb, cpu_pct = [], []
    for r in range(ranks):
        t = (d / f"time.{r}").read_text()
        rss_kb.append(int(RE_RSS.search(t).group(1)))
        m = RE_CPU.search(t)
        cpu_pct.append(int(m.group(1)) if m else None)

    res = {
        "lammps_version": RE_VERSION.search(text).group(1) if RE_VERSION.search(text) else None,
        "atoms_created": int(RE_CREATED.search(text).group(1)),
        "atoms": natoms,
        "lammps_bonds": int(RE_BONDS.search(text).group(1)) if RE_BONDS.search(text) else None,
        "loop_seconds": loop_s,
        "warmup_loop_seconds": float(loops[0][0]) if len(loops) > 1 else None,
        "pair_seconds_avg": float(pairs[-1][1]) if pairs else None,
        "pair_seconds_max": float(pairs[-1][2]) if pairs else None,
        "lammps_mem_mbytes_per_rank_max": float(mems[-1][2]) if mems else None,
        "neighbor_builds_timed": int(nbuilds[-1]) if nbuilds else None,
        "proc_grid": RE_GRID.search(text).group(1) if RE_GRID.search(text) else None,
        "rss_kbytes_per_rank": rss_kb,
        "cpu_percent_per_rank": cpu_pct,
        # LAMMPS's own CPU-time / wall-time of the timed loop, averaged over ranks
        "loop_cpu_use_percent": float(cpuuse.group(1)) if cpuuse else None,
        "loadavg_before": load_before,
        "other_cpu_busy_before": busy_before,
        "max_damage_after": max_damage,
        "total_energy_rel_drift": (abs(energies[-1] - energies[0]) / abs(energies[0])
                                   if len(energies) >= 2 and energies[0] else None),
    }
    if keep is not None:
        dest = keep / tag
        dest.mkdir(parents=True, exist_ok=True)
        for f in d.iterdir():
            shutil.copy2(f, dest / f.name)
    return res


# --------------------------------------------------------------------------
# Machine description
# --------------------------------------------------------------------------
def machine_info(tools: dict) -> dict:
    info: dict = {"hostname": platform.node(), "kernel": platform.release(),
                  "python": platform.python_version()}
    try:
        cpuinfo = Path("/proc/cpuinfo").read_text()
        models = re.findall(r"^model name\s*:\s*(.+)$", cpuinfo, re.M)
        info["cpu_model"] = models[0].strip() if models else platform.processor()
        info["logical_cpus"] = len(re.findall(r"^processor\s*:", cpuinfo, re.M))
        cores = {(p, c) for p, c in re.findall(
            r"physical id\s*:\s*(\d+).*?core id\s*:\s*(\d+)", cpuinfo, re.S)}
        info["physical_cores"] = len(cores) or info["logical_cpus"]
        flags = re.search(r"^flags\s*:\s*(.+)$", cpuinfo, re.M)
        if flags:
            f = flags.group(1).split()
            info["simd"] = [x for x in ("avx2", "avx512f", "fma") if x in f]
        mhz = re.findall(r"^cpu MHz\s*:\s*([0-9.]+)", cpuinfo, re.M)
        if mhz:
            info["cpu_mhz"] = float(mhz[0])
    except OSError:
        pass
    info["cpus_available"] = len(os.sched_getaffinity(0))
    try:
        mem = re.search(r"MemTotal:\s*(\d+) kB", Path("/proc/meminfo").read_text())
        info["mem_total_bytes"] = int(mem.group(1)) * 1024
    except (OSError, AttributeError):
        pass
    try:
        out = subprocess.run([tools["lmp"], "-h"], stdout=subprocess.PIPE,
                             stderr=subprocess.STDOUT, text=True, env=run_env(), timeout=60).stdout
        m = re.search(r"^Compiler: (.+)$", out, re.M)
        info["lammps_compiler"] = m.group(1).strip() if m else None
        m = re.search(r"^MPI v[0-9.]+: (.+?)(,|$)", out, re.M)
        info["lammps_mpi"] = m.group(1).strip() if m else None
    except (OSError, subprocess.SubprocessError):
        pass
    info["lmp"] = tools["lmp"]
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f=${Version}", "lammps"],
                             stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True).stdout
        info["lammps_debian_package"] = out.strip() or None
    except OSError:
        pass
    return info


# --------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------
def parse_list(s: str) -> list[int]:
    return [int(x) for x in s.replace(" ", "").split(",") if x]


def parse_sizes(s: str) -> list[int]:
    """Accept cube edges (37,58,93), particle counts (50653) or 50k/200k/800k."""
    alias = {"50k": 37, "200k": 58, "195k": 58, "800k": 93}
    out = []
    for tok in s.replace(" ", "").split(","):
        if not tok:
            continue
        if tok.lower() in alias:
            out.append(alias[tok.lower()])
            continue
        v = int(tok)
        edge = round(v ** (1 / 3)) if v > 1000 else v
        if v > 1000 and edge ** 3 != v:
            sys.exit(f"error: {v} is not a cube number")
        out.append(edge)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", default="37,58,93",
                    help="cube edges n (or particle counts, or 50k/200k/800k); default 37,58,93")
    ap.add_argument("--ranks", default="1,2", help="MPI rank counts; default 1,2")
    ap.add_argument("--repeats", type=int, default=3, help="repeats per measurement (median reported)")
    ap.add_argument("--repeats-large", type=int, default=None,
                    help="repeats for blocks with n >= 90 (default: same as --repeats)")
    ap.add_argument("--steps", type=int, default=None, help="override timed steps for every block")
    ap.add_argument("--warmup", type=int, default=WARMUP_STEPS, help="warm-up steps (default 5)")
    ap.add_argument("--quick", action="store_true", help="only the 50k block, 1 repeat")
    ap.add_argument("--json", metavar="OUT", help="write JSON here")
    ap.add_argument("--keep-logs", metavar="DIR", help="copy LAMMPS inputs/logs here")
    ap.add_argument("--idle-wait", type=float, default=180.0,
                    help="before each run wait up to this many s for the machine to be idle (0: don't)")
    ap.add_argument("--contended-retries", type=int, default=2,
                    help="rerun a measurement whose timed loop got < --min-cpu %% CPU per rank "
                         "(LAMMPS's '%% CPU use' line; default 2 times)")
    ap.add_argument("--min-cpu", type=int, default=90,
                    help="timed-loop CPU%% below which a run counts as contended (default 90)")
    ap.add_argument("--no-install", action="store_true", help="do not apt-get install lammps when it is missing")
    ap.add_argument("--lmp", help="LAMMPS binary (default: lmp on PATH)")
    ap.add_argument("--mpirun", help="mpirun binary (default: mpirun on PATH)")
    args = ap.parse_args(argv)

    args.ranks = parse_list(args.ranks)
    sizes = parse_sizes(args.sizes)
    repeats = args.repeats
    if args.quick:
        sizes, repeats = [37], 1
    tools = find_tools(args)
    keep = Path(args.keep_logs).resolve() if args.keep_logs else None

    machine = machine_info(tools)
    started = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    results = []
    with tempfile.TemporaryDirectory(prefix="lammps_peri_") as tmp:
        work = Path(tmp)
        for n in sizes:
            steps = args.steps or SIZES.get(n) or max(1, int(80 * (37 / n) ** 3))
            bonds = directed_bonds(n)
            reps = repeats
            if args.repeats_large is not None and n >= 90 and not args.quick:
                reps = args.repeats_large
            for ranks in args.ranks:
                runs = []
                for rep in range(reps):
                    tag = f"n{n}_r{ranks}_{rep}"
                    print(f"[run] n={n} ({n ** 3} particles) ranks={ranks} steps={steps} "
                          f"repeat {rep + 1}/{reps} ...", file=sys.stderr, flush=True)
                    for attempt in range(args.contended_retries + 1):
                        r = run_once(tools, n, ranks, args.warmup, steps, work, keep, tag,
                                     args.idle_wait)
                        r["contended"] = (r["loop_cpu_use_percent"] is not None
                                          and r["loop_cpu_use_percent"] < args.min_cpu)
                        r["attempts"] = attempt + 1
                        if not r["contended"]:
                            break
                        print(f"      contended (timed loop got {r['loop_cpu_use_percent']}% CPU, loop "
                              f"{r['loop_seconds']:.3f} s)"
                              + ("; retrying" if attempt < args.contended_retries else "; keeping it"),
                              file=sys.stderr, flush=True)
                    if r["atoms"] != n ** 3:
                        raise RuntimeError(f"LAMMPS created {r['atoms']} atoms, expected {n ** 3}")
                    if r["max_damage_after"] not in (None, 0.0):
                        print(f"warning: bonds broke (max damage {r['max_damage_after']})",
                              file=sys.stderr)
                    if r["lammps_bonds"] is not None and r["lammps_bonds"] != bonds:
                        print(f"warning: LAMMPS bond count {r['lammps_bonds']} != computed {bonds}",
                              file=sys.stderr)
                    r["bond_updates_per_second"] = bonds * steps / r["loop_seconds"]
                    print(f"      loop {r['loop_seconds']:.3f} s, "
                          f"{r['bond_updates_per_second']:.3e} bond-updates/s, "
                          f"rss {sum(r['rss_kbytes_per_rank']) / 1024:.1f} MiB, "
                          f"loop cpu {r['loop_cpu_use_percent']}%, others busy before "
                          f"{r['other_cpu_busy_before']}",
                          file=sys.stderr, flush=True)
                    runs.append(r)
                med = lambda key: statistics.median(x[key] for x in runs)  # noqa: E731
                peak = statistics.median(sum(x["rss_kbytes_per_rank"]) for x in runs) * 1024
                results.append({
                    "code": CODE,
                    "particles": n ** 3,
                    "cube_edge": n,
                    "bonds": bonds,
                    "bonds_lammps_reported": runs[0]["lammps_bonds"],
                    "ranks": ranks,
                    "steps": steps,
                    "warmup_steps": args.warmup,
                    "repeats": reps,
                    "loop_seconds": med("loop_seconds"),
                    "loop_seconds_all": [x["loop_seconds"] for x in runs],
                    "pair_seconds": statistics.median(x["pair_seconds_avg"] for x in runs)
                    if all(x["pair_seconds_avg"] is not None for x in runs) else None,
                    "seconds_per_step": med("loop_seconds") / steps,
                    "bond_updates_per_second": med("bond_updates_per_second"),
                    "bond_updates_per_second_all": [x["bond_updates_per_second"] for x in runs],
                    "peak_rss_bytes": int(peak),
                    "peak_rss_bytes_method": ("GNU time -v max RSS of the single lmp process"
                                              if ranks == 1 else
                                              f"sum over {ranks} ranks of per-rank GNU time -v max RSS "
                                              "(mpirun launcher excluded)"),
                    "peak_rss_bytes_per_rank": [k * 1024 for k in runs[0]["rss_kbytes_per_rank"]],
                    "peak_rss_bytes_per_particle": peak / n ** 3,
                    "lammps_mem_mbytes_per_rank_max": runs[0]["lammps_mem_mbytes_per_rank_max"],
                    "neighbor_builds_timed": runs[0]["neighbor_builds_timed"],
                    "proc_grid": runs[0]["proc_grid"],
                    "cpu_percent_per_rank": [x["cpu_percent_per_rank"] for x in runs],
                    "loop_cpu_use_percent": [x["loop_cpu_use_percent"] for x in runs],
                    "loadavg_before": [x["loadavg_before"] for x in runs],
                    "other_cpu_busy_before": [x["other_cpu_busy_before"] for x in runs],
                    "contended_runs_kept": sum(1 for x in runs if x["contended"]),
                    "attempts": [x["attempts"] for x in runs],
                    "max_damage_after": max(x["max_damage_after"] or 0.0 for x in runs),
                    "total_energy_rel_drift": runs[0]["total_energy_rel_drift"],
                    "lammps_version": runs[0]["lammps_version"],
                })
    finished = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")

    doc = {
        "machine": machine,
        "started": started,
        "finished": finished,
        "problem": {
            "lattice": "simple cubic", "dx_m": DX, "horizon_m": HORIZON,
            "horizon_over_dx": HORIZON_FACTOR, "youngs_modulus_pa": E_YOUNG, "poisson": NU,
            "bulk_modulus_pa": BULK_K, "micromodulus": MICROMODULUS, "density": DENSITY,
            "critical_stretch": S0, "alpha": ALPHA, "timestep_s": TIMESTEP,
            "initial_velocity": f"vx ramp {-V_RAMP}..{V_RAMP} m/s across x",
            "neighbor_skin_m": SKIN, "bulk_family_size": len(family_offsets()),
            "bond_updates_definition": "directed bonds (family sizes summed) * steps / loop time",
        },
        "results": results,
    }

    # readable table
    hdr = (f"{'particles':>10} {'bonds':>12} {'ranks':>5} {'steps':>5} {'loop s':>8} "
           f"{'pair s':>8} {'s/step':>8} {'bond-upd/s':>11} {'peak RSS MiB':>12} {'B/particle':>10}")
    print(f"# {CODE}, LAMMPS {results[0]['lammps_version'] if results else '?'}; "
          f"{machine.get('cpu_model')} x{machine.get('logical_cpus')}; median of repeats")
    print(hdr)
    print("-" * len(hdr))
    for r in results:
        print(f"{r['particles']:>10} {r['bonds']:>12} {r['ranks']:>5} {r['steps']:>5} "
              f"{r['loop_seconds']:>8.3f} {r['pair_seconds'] or float('nan'):>8.3f} "
              f"{r['seconds_per_step']:>8.4f} {r['bond_updates_per_second']:>11.3e} "
              f"{r['peak_rss_bytes'] / 2 ** 20:>12.1f} {r['peak_rss_bytes_per_particle']:>10.0f}"
              + ("  *" if r["contended_runs_kept"] else ""))
    if any(r["contended_runs_kept"] for r in results):
        print("# * a repeat was still contended (timed loop < --min-cpu % CPU) after the retries; "
              "see loop_cpu_use_percent in the JSON")

    text = json.dumps(doc, indent=2)
    if args.json:
        Path(args.json).write_text(text + "\n")
        print(f"# wrote {args.json}", file=sys.stderr)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
