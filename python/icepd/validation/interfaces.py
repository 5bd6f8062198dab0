"""Validation of interfaces (docs/physics.md §7): pulling or shearing an ice layer off a fixed substrate
releases the interfacial fracture energy times the area."""
from __future__ import annotations

import copy
from pathlib import Path

import numpy as np

from ..case import from_dict
from ..model import build
from ..validate import Check, register

# A 3 mm ice layer on a 2 mm aluminium substrate (the EIDI study's stack), 12 x 12 mm, Δx = 0.5 mm.
SPEED = 0.1  # m/s, slow enough that bonds overshoot their critical stretch by little in one step
# Neither body may break (critical stretch 1), so every bond that breaks is an interface bond.
LAYER = {
    "time": {"end": 2.0e-4},
    "materials": {
        "ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 9.0e9, "critical_stretch": 1.0},
        "aluminium": {"model": "pmb", "density": 2700.0, "youngs_modulus": 70.0e9, "critical_stretch": 1.0},
    },
    "bodies": {
        "ice": {"material": "ice", "spacing": 5.0e-4, "horizon": 3.015,
                "shape": {"box": {"min": [0.0, 0.0, 0.002], "max": [0.012, 0.012, 0.005]}}},
        "skin": {"material": "aluminium", "spacing": 5.0e-4, "horizon": 3.015,
                 "shape": {"box": {"min": [0.0, 0.0, 0.0], "max": [0.012, 0.012, 0.002]}}},
    },
    "interfaces": [{"name": "adhesion", "bodies": ["ice", "skin"], "normal": [0.0, 0.0, 1.0],
                    "tensile_fracture_energy": 1.0, "shear_fracture_energy": 0.5}],
    "boundaries": [
        {"name": "base", "body": "skin", "region": {"box": {"min": [-1, -1, -1], "max": [1, 1, 5.0e-4]}},
         "fixed": ["x", "y", "z"]},
        {"name": "grip", "body": "ice", "region": {"box": {"min": [-1, -1, 0.0045], "max": [1, 1, 1]}},
         "velocity": {"z": SPEED}, "time": {"ramp": {"duration": 1.0e-5}}},
    ],
    "contact": {"short_range": False},
}


def _released(raw, done, quick):
    """Step the case, integrating the grip's work; return the energy gone out of the bodies (work in
    minus kinetic and strain energy gained) when `done(sim)` first holds, and what was measured."""
    case = from_dict(raw, Path("interface_layer.toml"))
    m = build(case)
    sim = m.sim
    grip = [k for n, k in m.boundary_names if n == "grip"][0]
    v = np.array(case.boundaries[1].velocity) * np.array(case.boundaries[1].mask)
    obs = sim.observe()
    e0 = obs["kinetic_energy"] + obs["strain_energy"]
    r_prev = np.array(obs["reactions"][grip])
    work, peak, ramp = 0.0, 0.0, case.boundaries[1].time
    while sim.step < m.steps:
        t0 = sim.time
        sim.advance(1)
        obs = sim.observe()
        r = np.array(obs["reactions"][grip])
        # the grip's velocity at both ends of the step, times the mean reaction
        vv = 0.5 * (ramp.value(t0) + ramp.value(sim.time)) * v
        work += 0.5 * float((r_prev + r) @ vv) * m.dt
        r_prev = r
        f = float(r @ v) / np.linalg.norm(v)
        peak = max(peak, f)
        if done(sim, f, peak):
            break
    released = work - (obs["kinetic_energy"] + obs["strain_energy"] - e0)
    return released, m, peak, sim.time


def _layer(quick, shear):
    raw = copy.deepcopy(LAYER)
    if quick:  # 6 x 6 mm at Δx = 1 mm: still three layers across the ice
        for b in raw["bodies"].values():
            b["spacing"] = 1.0e-3
        raw["bodies"]["ice"]["shape"]["box"]["max"] = [0.006, 0.006, 0.005]
        raw["bodies"]["skin"]["shape"]["box"]["max"] = [0.006, 0.006, 0.002]
        raw["boundaries"][0]["region"]["box"]["max"][2] = 1.0e-3
        raw["boundaries"][1]["region"]["box"]["min"][2] = 0.004
    if shear:
        # the whole layer slides rigidly along x (held in y and z): a pure slip of the interface, no
        # tilting that would open it at an edge
        raw["boundaries"][1]["velocity"] = {"x": SPEED, "y": 0.0, "z": 0.0}
        raw["boundaries"][1]["region"]["box"]["min"][2] = -1.0
    return raw


def _report(quick, shear, calibration="all"):
    raw = _layer(quick, shear)
    raw["interfaces"][0]["shear_calibration"] = calibration
    if calibration == "slip":
        raw["interfaces"][0]["shear_fracture_energy"] = 0.3  # "slip" needs G_T > G_S / slip share
    if shear:
        # sheared off: the shear bonds the slip stretches have broken; read just before the first
        # tensile bond (along the normal, stretched only to second order by the slip) breaks
        def done(sim, f, peak):
            return sim.interface_broken(0)[0] > 0
    else:
        def done(sim, f, peak):
            return sim.observe()["interfaces"][0] >= 1.0
    released, m, peak, t_end = _released(raw, done, quick)
    cal = m.interfaces["adhesion"]
    g = raw["interfaces"][0]["shear_fracture_energy" if shear else "tensile_fracture_energy"]
    tb, sb = m.sim.interface_broken(0)
    area = cal["area"]
    kind = "shear" if shear else "tensile"
    spacing = raw["bodies"]["ice"]["spacing"]
    ice = raw["bodies"]["ice"]["shape"]["box"]
    setup = (f"A {1e3 * (ice['max'][0] - ice['min'][0]):g} x {1e3 * (ice['max'][1] - ice['min'][1]):g} x 3 mm ice layer "
             f"(E = 9 GPa) on a 2 mm aluminium substrate (E = 70 GPa), Δx = {1e3 * spacing:g} mm, {m.sim.particles:,} "
             f"particles, bodies unbreakable; substrate base fixed, "
             f"{'the whole ice layer slid along x' if shear else f'the top {1e3 * spacing:g} mm of the ice pulled up'} at {SPEED:g} m/s (10 µs start ramp). G_T = {raw['interfaces'][0]['tensile_fracture_energy']:g}, "
             f"G_S = {raw['interfaces'][0]['shear_fracture_energy']:g} J/m², "
             f"interface area {1e6 * area:.4g} mm² ({cal['tensile_bonds']:,} tensile, {cal['shear_bonds']:,} shear "
             f"bonds; critical stretch {cal['tensile_critical_stretch']:.4g} tensile, "
             f"{cal['shear_critical_stretch']:.4g} shear). Released energy = work of the grip − gain of kinetic "
             f"and strain energy (interface bonds included), read when "
             f"{'the first tensile bond breaks (the slip-stretched shear bonds have broken)' if shear else 'the layer is fully detached'} (t = {1e6 * t_end:.3g} µs; "
             f"then {100 * tb:.1f}% of tensile and {100 * sb:.1f}% of shear bonds broken); peak grip force {peak:.4g} N.")
    setup += (f" Shear calibration {calibration!r} (the slip stretches {100 * cal['slip_share']:.1f}% of the shear "
              f"bonds' energy coefficient).")
    checks = [Check(f"released energy / ({'G_S' if shear else 'G_T'} · area)", released / (g * area), 1.0, 0.10,
                    f"docs/physics.md §7 calibration ({kind} fracture energy)")]
    return setup, checks, "", {}, released / (g * area), cal


@register("interface_tensile", "Pulling an ice layer straight off a substrate releases G_T · A (docs/physics.md §7)")
def interface_tensile(quick=False, threads=0):
    return _report(quick, shear=False)[:4]


@register("interface_shear", "Shearing an ice layer off a substrate releases G_S · A (docs/physics.md §7)")
def interface_shear(quick=False, threads=0):
    setup, checks, notes, extra, _, _ = _report(quick, shear=True, calibration="slip")
    _, _, _, _, ratio, cal = _report(quick, shear=True, calibration="all")
    notes = (f"With the EIDI study's calibration (`shear_calibration = \"all\"`, the default, G_S spread over all shear "
             f"bonds) the same test releases {ratio:.3f} G_S·A: a slip stretches only the shear bonds leaning along "
             f"it ({100 * cal['slip_share']:.1f}% of their energy coefficient); the others shorten or turn and "
             f"break only at large slip, with the tensile ones. `shear_calibration = \"slip\"` spreads G_S over the "
             f"stretched ones, so that a shear-off releases G_S; it needs G_T > G_S / slip share.")
    return setup, checks, notes, extra
