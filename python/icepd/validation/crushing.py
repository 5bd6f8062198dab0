"""Ice crushing against a closed form (docs/theory.md §15): an ice cube pressed between rigid
frictionless platens at a constant strain rate reaches the input compressive strength times its
area, rate-independent and under the rate law σ_c = σ_0 (ε̇/ε̇_0)^m at two rates that the law
separates (Jones 1997's fresh-water law, m = 0.15, at 0.1 and 10 1/s, the range he tested)."""
from __future__ import annotations

import numpy as np

from ..case import from_dict
from ..filters import butterworth
from ..validate import Check, figure, register
from .structures import EXAMPLES
from .thin import _table

E, SIGMA0, M = 9.0e9, 8.9e6, 0.15  # Pa; Jones (1997): σ_c = 8.9 MPa (ε̇ / 1 s⁻¹)^0.15, fresh-water ice
JONES = "Jones (1997): σ_c = 8.9 MPa (ε̇/1 s⁻¹)^0.15, fresh-water ice, 0.1 to 10 1/s"


def cube_case(rate, strength, law=None, size=0.02, spacing=1.0e-3, tension=None, hardening=0.0):
    """An ice cube `size` on a side on a rigid floor, pressed by a rigid platen whose speed ramps to
    `rate · size` over 8 wave transits and stays; run to 2.5 times the strain σ_c/E. Bonds break in
    compression only, unless `tension` gives a fracture energy (J/m²), with `pressure_hardening` =
    `hardening`."""
    c = (E / 900.0) ** 0.5
    ramp = 8 * size / c
    speed = rate * size
    end = ramp + 2.5 * strength / E / rate
    mat = {"model": "pmb", "density": 900.0, "youngs_modulus": E, "compressive_strength": strength,
           **({"fracture_energy": tension} if tension else {"critical_stretch": 1.0}),
           **({"pressure_hardening": hardening} if hardening else {})}
    if law:
        mat["compressive_strength_rate"] = law
    return {"title": "ice cube crushed between frictionless platens", "time": {"end": end},
            "output": {"history_every": end / 400},
            "materials": {"ice": mat},
            "bodies": {"ice": {"material": "ice", "spacing": spacing, "horizon": 3.015, "surface_correction": True,
                               "shape": {"box": {"min": [0, 0, 0], "max": [size, size, size]}}}},
            "structures": {"floor": {"shape": {"plane": {"point": [0, 0, 0], "normal": [0, 0, 1]}}},
                           "platen": {"shape": {"box": {"min": [-size, -size, size], "max": [2 * size, 2 * size, 2 * size]}},
                                      "velocity": [0, 0, -speed], "time": {"ramp": {"duration": ramp}}}}}


def _peak(raw, threads):
    from ..run.driver import run

    h = run(from_dict(raw, EXAMPLES / "crushing.toml"), None, threads=threads, progress=False).history
    return float(h["platen.fz"].max())


@register("crushing", "Ice cube crushed between frictionless platens: peak force against σ_c A, with and without a rate law")
def crushing(quick=False, threads=0):
    area = 0.02 ** 2
    law = {"exponent": M, "reference_rate": 1.0, "lowest_rate": 1e-3, "highest_rate": 1e3}
    rates = (10.0,) if quick else (10.0, 0.1)
    s10 = SIGMA0 * 10.0 ** M
    fixed = _peak(cube_case(10.0, s10), threads) / (s10 * area)
    rows = [["none", "none", "10", f"{s10 / 1e6:.2f}", f"{fixed:.3f}"]]
    checks = [Check("peak / σ_c A, rate-independent σ_c = 12.6 MPa", fixed, 1.0, 0.10,
                    "uniaxial compression: F = σ_c A")]
    if not quick:
        split = _peak(cube_case(10.0, s10, tension=10.0), threads) / (s10 * area)
        rows.append(["none", "G0 = 10 J/m²", "10", f"{s10 / 1e6:.2f}", f"{split:.3f}"])
    # tension too, with the critical stretch raised under compression (docs/theory.md §15d)
    held = _peak(cube_case(10.0, s10, tension=10.0, hardening=1.0), threads) / (s10 * area)
    rows.append(["none", "G0 = 10 J/m², pressure_hardening = 1", "10", f"{s10 / 1e6:.2f}", f"{held:.3f}"])
    checks.append(Check("peak / σ_c A, tension (G0 = 10 J/m²) with pressure_hardening = 1", held, 1.0, 0.10,
                        "uniaxial compression: F = σ_c A"))
    peaks = {}
    for rate in rates:
        sc = SIGMA0 * rate ** M
        peaks[rate] = _peak(cube_case(rate, SIGMA0, law), threads)
        rows.append([f"m = {M}", "none", f"{rate:g}", f"{sc / 1e6:.2f}", f"{peaks[rate] / (sc * area):.3f}"])
        checks.append(Check(f"peak / σ_c(ε̇) A at {rate:g} 1/s, rate law", peaks[rate] / (sc * area), 1.0, 0.10, JONES))
    if len(peaks) == 2:
        checks.append(Check("peak at 10 1/s / peak at 0.1 1/s", peaks[10.0] / peaks[0.1], 100 ** M, 0.10,
                            f"{JONES}: 100^{M} = {100 ** M:.3f}"))
    setup = ("A 20 mm ice cube (PMB, E = 9 GPa, ρ = 900 kg/m³, Δx = 1 mm, 20 layers, surface correction) on a "
             "rigid floor, pressed by a rigid frictionless platen whose speed ramps over 8 wave transits to ε̇ H; "
             "peak platen force against σ_c times the 20 x 20 mm face. Bonds break in compression only (the "
             "closed form's assumption); the row with G0 = 10 J/m² lets them break in tension too, and the cube "
             "splits at its loaded edges first; with `pressure_hardening` = 1 as well (docs/theory.md §15d) the "
             "stretched lateral bonds of compressed particles hold past s0, and compression decides again.\n\n"
             + _table(["rate law", "tension", "ε̇ (1/s)", "σ_c(ε̇) (MPa)", "peak / σ_c A"], rows))
    return setup, checks, "", {}


# the crushing ice of the impact: Jones's fresh-water law (extrapolated: the impact loads at about
# 700 1/s, Jones measured 0.1 to 10), fragments that collide inelastically and rub
CRUSHING = {"compressive_strength": SIGMA0, "compressive_strength_rate": {"exponent": M}}
GRANULAR = {"restitution": 0.5, "friction": 0.3}


@register("impact_crushing", "Ice cylinder at 30 m/s crushing on a rigid plate: the experiment's peak, "
                             "and loads that neither the contact penalty nor the step decides")
def impact_crushing(quick=False, threads=0):
    from .structures import impact

    dx = 1.44e-3 if quick else 7.2e-4
    run = lambda **kw: impact(30.0, spacing=dx, material=CRUSHING, contact=GRANULAR, threads=threads, **kw)  # noqa: E731
    runs = {"constraint": run(stiffness="constraint"), "constraint, step / 2": run(stiffness="constraint", dt_scale=0.35)}
    runs["penalty k"] = run()
    k = runs["penalty k"]["stiffness"]
    runs["penalty k / 2"] = run(stiffness=0.5 * k)
    runs["penalty 2 k"] = run(stiffness=2.0 * k)
    runs["elastic-brittle (no crushing), constraint"] = impact(30.0, spacing=dx, stiffness="constraint", threads=threads)
    base = runs["constraint"]
    # through a load cell's low-pass (the test's is unknown): 2-pole Butterworth, the force padded
    # with 1 ms at rest so the filter rings out
    chain = []
    for name in ("constraint", "elastic-brittle (no crushing), constraint"):
        r = runs[name]
        dt = float(r["t"][1] - r["t"][0])
        f = np.concatenate([r["mean"], np.zeros(int(1e-3 / dt))])
        for fc in (3000.0, 5000.0):
            y = butterworth(f, dt, fc)
            chain.append([name, f"{fc / 1e3:g} kHz", f"{y.max() / 1e3:.2f}", f"{np.argmax(y) * dt * 1e3:.3f}"])
    checks = [
        Check("20 µs-mean peak force, 30 m/s, constraint contact", base["peak_smooth"], 3400.0, 0.15,
              "experiment (Fasanella et al. via the Poisson's-ratio study): 3.4 kN", unit="N"),
        Check("time of the 20 µs-mean peak, 30 m/s", base["t_peak_smooth"] * 1e3, 0.095, 0.20,
              "experiment: 0.095 ms", unit="ms"),
    ]
    for a, b in (("constraint, step / 2", "constraint"), ("penalty k / 2", "penalty k"), ("penalty 2 k", "penalty k")):
        for key, label in (("peak_smooth", "20 µs-mean peak"), ("t_peak_smooth", "its time"), ("impulse", "impulse")):
            checks.append(Check(f"{label}, {a} / {b}", runs[a][key] / runs[b][key], 1.0, 0.05,
                                "issue 26: less than 5% change"))
    rows = [[name, f"{r['dt']:.3g}", f"{r['peak'] / 1e3:.2f}", f"{r['peak_smooth'] / 1e3:.3f}",
             f"{r['t_peak_smooth'] * 1e3:.4f}", f"{r['impulse']:.4f}", f"{r['impulse'] / r['mv']:.3f}"]
            for name, r in runs.items()]
    setup = (f"examples/ice_cylinder_impact.toml (D 18 mm, H 42 mm, E = 1.8 GPa, G0 = 11.14 J/m², PMB) at 30 m/s, "
             f"Δx = {dx * 1e3:g} mm ({base['particles']:,} particles), 0.3 ms, with crushing: compressive_strength "
             f"8.9 MPa at 1/s rising as ε̇^0.15 (Jones 1997, fresh-water ice; the impact loads at about 700 1/s, "
             "beyond the 0.1 to 10 1/s he measured), fragments with restitution 0.5 and friction 0.3 "
             "(docs/theory.md §14, §15). The plate's contact is the constraint (no penalty) or the penalty at "
             "0.5, 1 and 2 times its automatic stiffness. Forces are the plate's impulse per 1 µs; the peak is "
             "that of a trailing 20 µs mean (the filter of the existing impact check: the test's own filter "
             "is not stated in what we could read of its reports). The raw peak is the first touch of the "
             "bottom layer.\n\n"
             + _table(["contact", "dt (s)", "raw peak (kN)", "20 µs-mean peak (kN)", "at (ms)", "impulse (N s)",
                       "impulse / m v0"], rows)
             + "\n\nThe same forces through a causal 2-pole Butterworth low-pass (a load cell's bandwidth; "
               "icepd.filters), against the experiment's 3.4 kN at 0.095 ms:\n\n"
             + _table(["model", "low-pass", "peak (kN)", "at (ms)"], chain))
    return setup, checks, "", {}


@register("impact_crushing_speeds", "Ice cylinder with crushing at 30, 90 and 150 m/s and three Poisson's ratios: "
                                    "the Poisson's-ratio study's trends, impulse and fragments")
def impact_crushing_speeds(quick=False, threads=0):
    from .structures import _plot_impact, impact

    dx = 1.44e-3 if quick else 7.2e-4
    speeds = (30.0, 150.0) if quick else (30.0, 90.0, 150.0)
    nus = (0.25, 0.33, 0.42)
    runs = [impact(v, nu, dx, stiffness="constraint", material=CRUSHING, contact=GRANULAR, threads=threads)
            for v in speeds for nu in nus]
    by = {(r["v"], r["nu"]): r for r in runs}
    checks = [Check(f"impulse / (m v0 − m v_end) at {r['v']:g} m/s, ν = {r['nu']}", r["impulse"] / r["dp"], 1.0, 0.05,
                    "momentum balance (issue 26: within 5%)") for r in runs]
    fast = [by[(150.0, nu)] for nu in nus]
    falls = all(a["peak_smooth"] >= b["peak_smooth"] for a, b in zip(fast, fast[1:]))
    checks.append(Check("20 µs-mean peak falls with ν at 150 m/s (1 = yes)", float(falls), 1.0, 0.0,
                        "the Poisson's-ratio study Fig. 10: higher ν, lower peak", absolute=True))
    finer = all(a["fragments"]["largest_mass_share"] >= b["fragments"]["largest_mass_share"]
                for a, b in zip(fast, fast[1:]))
    checks.append(Check("largest fragment's mass share falls with ν at 150 m/s (1 = yes)", float(finer), 1.0, 0.0,
                        "the study Fig. 11: higher ν, more distributed fragmentation", absolute=True))
    slow = [by[(30.0, nu)]["peak_smooth"] for nu in nus]
    checks.append(Check("spread of the 20 µs-mean peaks over ν at 30 m/s, (max − min)/mean", (max(slow) - min(slow))
                        / (sum(slow) / len(slow)), 0.0, 0.10, "the study: ν has minimal influence at 30 m/s",
                        absolute=True))
    rows = []
    for r in runs:
        fr = r["fragments"]
        rows.append([f"{r['v']:g}", f"{r['nu']}", "PMB" if r["nu"] == 0.25 else "LPS", f"{r['peak'] / 1e3:.2f}",
                     f"{r['peak_smooth'] / 1e3:.2f}", f"{r['t_peak_smooth'] * 1e3:.3f}", f"{r['impulse'] / r['mv']:.3f}",
                     f"{r['impulse'] / r['dp']:.4f}", f"{r['damage']:.3f}", f"{fr['pieces_2_or_more_particles']:,}",
                     f"{fr['single_particles']:,}", f"{fr['largest_mass_share']:.3f}",
                     "-" if fr["median_diameter_broken_off"] is None else f"{fr['median_diameter_broken_off'] * 1e3:.2f}"])
    fig = figure("figures/impact_crushing_speeds.png")
    _plot_impact(runs, fig, f"Ice cylinder with crushing (constraint contact), Δx = {dx * 1e3:g} mm")
    setup = (f"The ice cylinder of examples/ice_cylinder_impact.toml (D 18 mm, H 42 mm, E = 1.8 GPa, G0 = 11.14 J/m²) "
             f"at Δx = {dx * 1e3:g} mm ({runs[0]['particles']:,} particles), 0.3 ms, with crushing as in "
             "impact_crushing (compressive_strength 8.9 MPa at 1/s rising as ε̇^0.15, fragments with restitution 0.5 "
             "and friction 0.3, constraint contact with the plate); ν = 0.25 is PMB, 0.33 and 0.42 LPS. The peak is "
             "the plate's impulse per 1 µs through a trailing 20 µs mean; fragments are the connected pieces of "
             "intact bonds at the end (docs/theory.md §13): pieces of 2 particles or more, loose single particles, "
             "the largest piece's share of the mass and the mass-weighted median diameter of the pieces broken off.\n\n"
             + _table(["v (m/s)", "ν", "model", "raw peak (kN)", "20 µs peak (kN)", "at (ms)", "impulse / m v0",
                       "impulse / Δp", "mean damage", "pieces ≥ 2", "single", "largest share", "median d (mm)"], rows)
             + "\n\n![plate force](figures/impact_crushing_speeds.png)")
    loose = {v: sum(by[(v, nu)]["fragments"]["single_particles"] for nu in nus) / (len(nus) * runs[0]["particles"])
             for v in speeds}
    # P-wave modulus over E: the stiffness of laterally confined (uniaxial-strain) compression
    confined = [(1 - nu) / ((1 + nu) * (1 - 2 * nu)) for nu in nus]
    peaks = ", ".join(f"{r['peak_smooth'] / 1e3:.1f}" for r in fast)
    note = (f"At 150 m/s the 20 µs-mean peaks are {peaks} kN for "
            f"ν = {', '.join(str(nu) for nu in nus)}: they {'fall' if falls else 'rise or stay'} with ν, where the "
            "study's elastic-brittle state-based runs fall (its Fig. 10). A likely reason: the compressive "
            "strength is a bond's critical shortening σ_c/E, so ice compressed without room to spread sideways "
            "(uniaxial strain, as at an impact face) crushes at up to σ_c M/E, with the P-wave modulus "
            f"M/E = {', '.join(f'{c:.2f}' for c in confined)} at these ν: the strength the model gives rises with ν. "
            "With crushing every run ends pulverised: loose single particles are "
            + ", ".join(f"{100 * loose[v]:.0f}%" for v in speeds) + f" of the particles at {', '.join(f'{v:g}' for v in speeds)} "
            "m/s, and the pieces broken off have the diameter of one particle, so fragment sizes here are the "
            "lattice's, and the finer fragments with higher ν of the study's Fig. 11 cannot show: crushed ice "
            "keeps no cohesion in this model (its fragments interact by granular contact only).")
    return setup, checks, note, {}
