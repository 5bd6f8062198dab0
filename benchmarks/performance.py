"""Write docs/performance.md: icepd bench (median of several runs) beside LAMMPS peri/pmb on the same
blocks, and the memory estimate against the measured peak.

    python benchmarks/performance.py [--repeats 3] [--lammps benchmarks/lammps/results.json]
                                     [--memory MEMORY.json] [--out docs/performance.md]
                                     [--only-contact | --only-widths | --only-full-cases]

Run `python benchmarks/lammps/run_lammps.py --json benchmarks/lammps/results.json` first for the
LAMMPS columns (it installs nothing: `apt-get install lammps` if `lmp` is missing), and
`python benchmarks/memory.py --json MEMORY.json` for the memory table.
"""
from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
import time
from pathlib import Path

from icepd.bench import machine


def contact_section(contact_rows):
    """The contact-heavy step: icepd bench's impact case per thread count, and the side-by-side
    comparisons of changes to the contact lists (benchmarks/contact_share_ab.txt, blocks headed '#')."""
    L = ["", "## Contact-heavy step: the ice cylinder impact", "",
         "The Poisson's-ratio study's ice cylinder (28k particles, Δx = 0.72 mm) hitting the rigid plate at 90 m/s, the first",
         "0.1 ms (crushing and fragmentation from the first step), structure contact and short-range forces on.",
         "Share of step time spent in contact (penalty and friction, short-range pairs, list rebuilds);",
         "issue 4 asks under 25%.", "",
         "| threads | bond-updates/s | contact share of step time (runs) | contact ns per particle and step (runs) |",
         "|---:|---:|---|---|"]
    for t, rs in sorted(contact_rows.items()):
        rate = statistics.median(r["bond_updates_per_second"] for r in rs)
        L.append(f"| {t} | {rate:.3e} | " + ", ".join(f"{100 * r['contact_share']:.0f}%" for r in rs) + " | "
                 + ", ".join(f"{r['contact_ns_per_particle_step']:.0f}" for r in rs) + " |")
    ab = Path("benchmarks/contact_share_ab.txt")
    if ab.exists():  # changes to the contact lists timed side by side with the build before each
        blocks = []
        for line in ab.read_text().splitlines():
            if line.startswith("#"):
                blocks.append([line.lstrip("# ")])
            elif blocks and line.strip():
                blocks[-1].append(line)
        for b in blocks:
            L += ["", f"Side by side ({b[0]}):", "", "```"] + b[1:] + ["```"]
    return L


def widths_section(path="benchmarks/kernel_widths.json"):
    """The bond kernels of each SIMD width timed side by side on one machine (benchmarks/kernel_widths.py)."""
    if not Path(path).exists():
        return []
    d = json.loads(Path(path).read_text())
    m, rows = d["machine"], d["rows"]
    kernels = list(rows[0]["runs"])
    L = ["", "## Bond kernels by SIMD width", "",
         f"`python benchmarks/kernel_widths.py` ({d['when']}, {m['cpu']}, {m['cores']} cores, SIMD: {m['simd'] or 'none'}):",
         "each kernel this processor runs (`ICEPD_KERNEL`), alternating, on the bench blocks; bond-updates/s,",
         "median of the runs (each the median of 5 batches of about 0.5 s), and the ratio to the portable kernel.",
         "The AVX2 kernels use exact square roots and divisions, so their broken bonds are the portable ones.", "",
         "| model | particles | threads | " + " | ".join(kernels) + " | " +
         " | ".join(f"{k} / portable" for k in kernels[1:]) + " |",
         "|---|---:|---:|" + "---:|" * (2 * len(kernels) - 1)]
    for r in rows:
        med = {k: statistics.median(v) for k, v in r["runs"].items()}
        L.append(f"| {r['model'].upper()} | {r['particles']:,} | {r['threads']} | " +
                 " | ".join(f"{med[k]:.3e}" for k in kernels) + " | " +
                 " | ".join(f"{med[k] / med['portable']:.1f}x" for k in kernels[1:]) + " |")
    L += ["", "All runs: " + "; ".join(
        f"{r['model'].upper()} {r['particles']:,}/{r['threads']}: " +
        ", ".join(f"{k} " + " ".join(f"{x:.2e}" for x in v) for k, v in r["runs"].items()) for r in rows)]
    return L


def design_notes_section():
    """Why the kernels look as they do: the LAMMPS baseline, the roofline probe and the list of what
    mattered, measured while they were designed (static text; other code cites its items by number)."""
    return DESIGN_NOTES.splitlines() + [""]


DESIGN_NOTES = """\
## Design notes: the baseline and what the PMB step's speed depends on

Measured while icepd's kernels were designed (December 2026, AMD EPYC Zen 4, 2 vCPUs with AVX-512,
1 MiB L2 per core, 32 MiB L3), on the same simple cubic blocks and with the same counting of
bond-updates as the tables above; medians of 0.1-s batches on a shared machine, so ±30% is noise
and only side-by-side ratios count. The sections above are the current measurements; these notes
record why the kernels look as they do, and other code cites them by item number.

**The baseline.** LAMMPS `peri/pmb` (Debian's LAMMPS 20220106; its build has no OpenMP styles, so
two cores means two MPI ranks) reached 5.5–5.9e7 bond-updates/s on one rank and 0.9–1.15e8 on two
on the 50,653-, 195,112- and 804,357-particle blocks (111–118 bonds per particle, the blocks of
`icepd bench`), with a peak memory of 2.6–2.8 kB per particle above 50k particles. `peri/lps`
(ν = 0.33) on the same blocks ran at 2.0–2.2e7 on one rank and 3.8–4.3e7 on two: about 2.9x
slower than its PMB. LAMMPS evaluates every bond from both ends and runs its short-range contact
loop in every step.

**The ceiling.** A throw-away roofline probe of the f64 PMB step: streaming reads reach about
26 GB/s on one core and 45–50 GB/s on both. A plain portable Rust loop (rayon, no intrinsics) ran at
3.5–4.5e8 bond-updates/s on two cores; LLVM did not vectorise it (it does not reassociate
floating-point sums, and hardware gathers do not pay on Zen 4). Hand-written AVX-512 reached
1.2–1.5e9 on two cores, about 4.4 cycles per bond: once neighbours sit close in memory the step
is bound by arithmetic, not by memory bandwidth.

**What mattered**, largest effect first:
1. *Particle order.* Sorting the particles along a space-filling (Morton, Z-order) curve and
   building the families in that order was 6–7x faster than random order at 1M particles.
2. *Explicit SIMD on array-of-structs records.* One 32-byte f64 record `[x, y, z, V]` per particle,
   eight neighbours' records fetched by contiguous loads and transposed in registers: 2.3x over
   scalar code, where hardware gathers from separate x, y, z arrays gave only 1.6x.
3. *Padded rows and alive bits.* Family rows padded to a multiple of the SIMD width with dead
   self-bonds (about 5% more entries), and one alive bit per bond: a further 1.5–1.7x (no loop
   tails, no masked loads, an eighth of a byte of state per bond).
4. *Stored bond lengths.* Keeping `1/|ξ|` (or `|ξ|`) per bond beats recomputing it from reference
   positions: 1.3–1.6x with the data in cache, 3–5x with shuffled particles. Kept as f32 it shifts
   stretches by about 6e-8 (docs/theory.md §1 gives the consequences); f64 where that matters.
5. *Precision of positions.* f32 absolute positions are fast (2.4e9 /s) but not accurate enough:
   the number of broken bonds drifts. f32 displacements with a stretch computed to f64 accuracy,
   `s = (2ξ·η + η·η)/(|ξ| (|Y| + |ξ|))`, are accurate but no faster than f64 with stored lengths;
   they only halve the memory.
6. *A portable path.* Processors without AVX-512 need their own kernel, chosen at run time by
   feature detection, and on every kernel the results must not depend on the thread count.

**On a processor with AVX2 only** (2-core AMD EPYC, 2026-12-18): the AVX2 kernel ran `icepd bench`'s
195k block at 3.2–3.6e8 bond-updates/s on one thread against LAMMPS `peri/pmb` at 3.7–4.4e7 on one
rank (about 8x), and 5.5e8 on two threads against 8.2e7 on two ranks (6.7x); with the second core
busy both fall unevenly (one run gave 3.5x), so such comparisons alternate the two on an otherwise
idle machine and report the range. A stencil probe (neighbours from lattice offsets instead of a
neighbour list, exact square root and division, no alive test) ran at 3.0–4.0e8 per thread, no
faster than the list kernel: the step is bound by one square root and one division per directed
bond. The levers left are evaluating each bond once for both ends (in a fixed order, for
determinism), a refined reciprocal square root, and less data per bond (what a stencil saves is
memory: `|ξ|`, `β` and `ω` depend only on the lattice offset).
"""


def only_widths(a):
    """Rewrite only the SIMD-width section of --out from benchmarks/kernel_widths.json (no benches run)."""
    text = Path(a.out).read_text()
    head, rest = text.split("\n## Contact-heavy step", 1)
    head = head.split("\n## Bond kernels by SIMD width", 1)[0].rstrip("\n")
    Path(a.out).write_text(head + "\n" + "\n".join(widths_section()) + "\n\n## Contact-heavy step" + rest)
    print(f"wrote {a.out}")


def only_contact(a):
    """Rerun only icepd bench's contact case and rewrite that section of --out."""
    import os

    from icepd.bench import contact_bench
    rows = {}
    for _ in range(a.repeats):
        for t in sorted({1, os.cpu_count() or 1}):
            rows.setdefault(t, []).append(contact_bench(t))
    text = Path(a.out).read_text()
    head, rest = text.split("\n## Contact-heavy step", 1)
    tail = rest[rest.index("\nicepd B/particle counts"):]
    m = machine()
    stamp = (f"(this section measured {time.strftime('%Y-%m-%d')} on {m['cpu']}, {m['cores']} cores, SIMD: "
             f"{m['simd'] or 'none'}, bond kernel: {m['kernel']}; `--only-contact`)")
    sec = contact_section(rows)
    sec[3:3] = [stamp, ""]
    Path(a.out).write_text(head.rstrip("\n") + "\n" + "\n".join(sec) + "\n" + tail)
    print(f"wrote {a.out}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--lammps", default="benchmarks/lammps/results.json")
    ap.add_argument("--memory")
    ap.add_argument("--checkpoint", default="benchmarks/checkpoint_results.json")
    ap.add_argument("--out", default="docs/performance.md")
    ap.add_argument("--full-cases", default="benchmarks/full_cases.json")
    ap.add_argument("--only-full-cases", action="store_true",
                    help="rewrite only the full-case section of --out (no benches run)")
    ap.add_argument("--only-contact", action="store_true",
                    help="rerun only the contact-heavy bench and rewrite its section of --out")
    ap.add_argument("--only-widths", action="store_true",
                    help="rewrite only the SIMD-width section of --out from benchmarks/kernel_widths.json")
    a = ap.parse_args()
    if a.only_widths:
        only_widths(a)
        return
    if a.only_contact:
        only_contact(a)
        return
    if a.only_full_cases:
        text = Path(a.out).read_text()
        head = text.split("## Full cases")[0].rstrip("\n") + "\n\n"
        Path(a.out).write_text(head + "\n".join(full_cases_section(a.full_cases)) + "\n")
        print(f"wrote {a.out}")
        return
    runs = []
    for _ in range(a.repeats):
        out = subprocess.run([sys.executable, "-m", "icepd", "bench", "--json"], capture_output=True, text=True, check=True)
        runs.append(json.loads(out.stdout))
    rows, lps_rows, contact_rows = {}, {}, {}
    for run in runs:
        for r in run:
            if "case" in r:
                contact_rows.setdefault(r["threads"], []).append(r)
                continue
            (rows if r.get("model", "pmb") == "pmb" else lps_rows).setdefault((r["particles"], r["threads"]), []).append(r)
    lam = {}
    if Path(a.lammps).exists():
        for r in json.loads(Path(a.lammps).read_text())["results"]:
            lam[(r["particles"], r["ranks"])] = r
    m = machine()
    L = ["# Performance", "",
         f"Measured {time.strftime('%Y-%m-%d')} on {m['cpu']}, {m['cores']} cores, SIMD: {m['simd'] or 'none'}, "
         f"bond kernel: {m['kernel']} (the widest of AVX-512, AVX2 and portable is chosen at run time).",
         "",
         "## PMB step: icepd bench beside LAMMPS peri/pmb",
         "",
         "Simple cubic blocks, Δx = 1 mm, δ = 3.015 Δx (122 bonds per bulk particle), f64. Bond-updates/s",
         "counts directed bond evaluations per step (i→j and j→i both count) over the whole step (update",
         f"and force passes). icepd: median of {a.repeats} runs of `icepd bench --json`, each itself the median",
         "of 5 timed batches of about 0.5 s. LAMMPS: `benchmarks/lammps/run_lammps.py` (Debian's lammps",
         "package; 2 ranks = 2 MPI processes), median of 3. The machine is shared: treat ±30% as noise.",
         "",
         "| particles | bonds | threads / ranks | icepd bond-updates/s | LAMMPS bond-updates/s | icepd / LAMMPS | icepd B/particle | LAMMPS peak B/particle |",
         "|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for (n, t), rs in sorted(rows.items()):
        rate = statistics.median(r["bond_updates_per_second"] for r in rs)
        bpp = rs[0]["bytes_per_particle"]
        lr = lam.get((n, t))
        lrate = lr["bond_updates_per_second"] if lr else None
        lbpp = lr["peak_rss_bytes"] / n if lr else None
        L.append(f"| {n:,} | {rs[0]['bonds']:,} | {t} | {rate:.3e} | {lrate:.3e} | {rate / lrate:.1f}x | {bpp:.0f} | {lbpp:.0f} |"
                 if lr else f"| {n:,} | {rs[0]['bonds']:,} | {t} | {rate:.3e} | – | – | {bpp:.0f} | – |")
    L += ["", "All runs of this table (bond-updates/s):", ""]
    for (n, t), rs in sorted(rows.items()):
        L.append(f"- {n:,} particles, {t} thread(s): " + ", ".join(f"{r['bond_updates_per_second']:.3e}" for r in rs))
    ab = Path("benchmarks/kernel_ab.txt")
    if ab.exists():  # kernel changes timed side by side with the build before them (benchmarks/kernel_ab.py)
        lines = ab.read_text().splitlines()
        L += ["", f"Kernel changes side by side ({lines[0].lstrip('# ')}):", "", "```"] + lines[1:] + ["```"]
    if lps_rows:
        L += ["", "## LPS beside PMB", "",
              "The same blocks with the state-based model (ν = 0.33, ω = 1): two passes per step (dilatation,",
              "then forces). Time per step relative to PMB on the same block and threads (issue 3 asks ≤ 2.5x);",
              "LAMMPS's `peri/lps` is about 2.9x slower than its `peri/pmb` (\"Design notes\" below).", "",
              "| particles | threads | LPS bond-updates/s | PMB bond-updates/s | LPS time per step / PMB |",
              "|---:|---:|---:|---:|---:|"]
        for (n, t), rs in sorted(lps_rows.items()):
            lr = statistics.median(r["bond_updates_per_second"] for r in rs)
            pr = statistics.median(r["bond_updates_per_second"] for r in rows[(n, t)])
            L.append(f"| {n:,} | {t} | {lr:.3e} | {pr:.3e} | {pr / lr:.2f} |")
    L += widths_section()
    if contact_rows:
        L += contact_section(contact_rows)
    L += ["", "icepd B/particle counts the model's arrays (positions and volume, reference positions, velocity,",
          "force, body id, CSR offsets, u32 neighbours, one-byte length classes (f32 lengths for a body off its lattice), alive bits, rows padded to 8).", ""]
    L += design_notes_section()
    if a.memory and Path(a.memory).exists():
        mem = json.loads(Path(a.memory).read_text())
        L += ["## Memory estimate of `icepd check` against the measured peak", "",
              "`python benchmarks/memory.py`: a block case is checked (`icepd check --json`, `memory_bytes`) and",
              "then run (`icepd run`, two steps and two frames) in a child process whose peak RSS is read",
              "from `getrusage`.", "",
              "| case | particles | bonds | estimate (MiB) | measured peak (MiB) | estimate / peak |",
              "|---|---:|---:|---:|---:|---:|"]
        for r in mem:
            L.append(f"| {r.get('case', 'block')} | {r['particles']:,} | {r['bonds']:,} | {r['estimate_bytes'] / 2**20:.1f} | "
                     f"{r['peak_rss_bytes'] / 2**20:.1f} | {r['ratio']:.3f} |")
        L.append("")
    if a.checkpoint and Path(a.checkpoint).exists():
        c = json.loads(Path(a.checkpoint).read_text())
        L += ["## Checkpoint cost", "",
              "`python benchmarks/checkpoint_cost.py --json benchmarks/checkpoint_results.json`: a checkpoint of a",
              "PMB block (positions, velocities, forces, alive bits, step) written with fsync and its SHA-256,",
              "then read back and verified; medians of 3.", "",
              "| particles | bonds | checkpoint size (MiB) | write (s) | read and verify (s) |",
              "|---:|---:|---:|---:|---:|",
              f"| {c['particles']:,} | {c['bonds']:,} | {c['bytes'] / 2**20:.1f} | {c['write_seconds']:.2f} | "
              f"{c['read_seconds']:.2f} |", ""]
    L += full_cases_section(a.full_cases)
    Path(a.out).write_text("\n".join(L) + "\n")
    print(f"wrote {a.out}")


def full_cases_section(path):
    """The full-size example cases run by benchmarks/full_cases.py (kept last in the file)."""
    if not path or not Path(path).exists():
        return []
    L = ["## Full cases", "",
         "`python benchmarks/full_cases.py CASE [--end T]`: the example run as a user runs it (`icepd run`, in a",
         "child process whose peak RSS is read from `getrusage`), or `--from-run DIR --peak-rss-kib N` for a run",
         "made by hand (its peak RSS read from /proc while it ran); `--end` cuts the simulated time short, and",
         "the table says how much of the case's own end was run. One run each (these take long).", "",
         "| case | particles | bonds | threads | steps (simulated / case end) | wall (s) | bond-updates/s | "
         "peak RSS (MiB) | `icepd check` estimate (MiB) | machine |",
         "|---|---:|---:|---:|---|---:|---:|---:|---:|---|"]
    for name, r in json.loads(Path(path).read_text()).items():
        est = f"{r['estimated_bytes'] / 2**20:,.0f}" if r.get("estimated_bytes") else "—"
        k, unit = (1.0, "s") if r["case_end"] >= 1.0 else (1e3, "ms")
        L.append(f"| `{r['case']}` | {r['particles']:,} | {r['bonds']:,} | {r['threads']} | {r['steps']:,} "
                 f"({k * r['simulated']:.3g} / {k * r['case_end']:.3g} {unit}) | {r['wall_seconds']:.0f} | "
                 f"{r['bond_updates_per_second']:.3e} | {r['peak_rss_bytes'] / 2**20:,.0f} | {est} | "
                 f"{r['machine'].get('cpu', '')}, {r['when']} |")
    L += [""] + [f"- `{r['case']}`: {r['note']}" for r in json.loads(Path(path).read_text()).values() if r.get("note")]
    return L + [""]


if __name__ == "__main__":
    main()
