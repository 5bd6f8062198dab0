"""The strengths a body's failure parameters imply at its spacing (docs/theory.md §9b): tensile and
compressive from the first bond to break in uniaxial stress (material/failure.rs
`uniaxial_failure_strain`), flexural from the outermost layer of a body `n` layers thick (§6b)."""
from __future__ import annotations

import math


def strengths(info, material) -> dict:
    """{"tensile", "compressive", "flexural"} in Pa (None where the model sets none), with `notes`
    on what limits each. `info` is the body's model.BodyInfo after the survey or build (its critical
    stretch scaled to its layers), `material` its case.Material."""
    E = material.youngs_modulus
    nu = 0.25 if info.model == "pmb" else material.poissons_ratio
    tension, axial, lateral = info.failure_strain
    notes = {}
    flexural_input = material.flexural_strength is not None and material.critical_stretch is None
    if math.isfinite(info.critical_stretch) and flexural_input:
        # the stretch as built (scaled to the layers): the axial bond takes the strain, the lateral
        # bonds ν of it in compression
        # (raised by α (1 − 2ν) ε under pressure_hardening, docs/theory.md §15d)
        room = nu - material.pressure_hardening * (1 - 2 * nu)
        # held at the face: every bond at σ_f/E, the kernels' scaled stretch only the first test (§6b)
        held = material.flexural_strength / E if material.flexural_failure == "surface" else info.critical_stretch
        tension, lateral = held, held / room if room > 0 else math.inf
    out = {"tensile": E * tension if math.isfinite(tension) else None}
    # compression: the shortened axial bonds at the compressive limit (a given compressive strength
    # at its reference rate), or the stretched lateral ones first (splitting), whichever is lower
    axial_stress = material.compressive_strength if material.compressive_strength is not None else E * axial
    split = E * lateral
    if not (math.isfinite(axial_stress) or math.isfinite(split)):
        out["compressive"] = None
    elif split < axial_stress:
        out["compressive"] = split
        notes["compressive"] = ("the lateral bonds break in tension first (splitting, at the Poisson strain"
                                + (", their stretch raised by pressure_hardening)" if material.pressure_hardening else ")"))
    else:
        out["compressive"] = axial_stress
        notes["compressive"] = ("as given" + (" at the rate law's reference rate" if material.compressive_strength_rate
                                              else "") if material.compressive_strength is not None
                                else "the compressive critical stretch")
    n = info.layers
    if flexural_input:
        out["flexural"] = material.flexural_strength
        notes["flexural"] = (f"as given, held at the face (s0 = σ_f/E at {n} layers, docs/theory.md §6b)"
                             if material.flexural_failure == "surface" else
                             f"as given (s0 scaled to the {n} layers, docs/theory.md §6b)")
    elif out["tensile"] is not None and n >= 2:  # (0: off the lattice, no layer count)
        # the outermost layer sees (1 − 1/n) of the outer fibre's strain (docs/theory.md §6b)
        out["flexural"] = out["tensile"] / (1 - 1 / n)
        notes["flexural"] = (f"tensile / (1 - 1/{n}) for {n} layers" if n <= 16
                             else "within 6.25% of the tensile strength (more than 16 layers)")
    else:
        out["flexural"] = None
        if n == 1:
            notes["flexural"] = "one layer carries no bending"
    out["notes"] = notes
    return out


def fmt(s) -> str:
    """`tensile 0.52 MPa, compressive 2.1 MPa, flexural 0.69 MPa` for `icepd check`."""
    parts = [f"{k} {s[k] / 1e6:.4g} MPa" for k in ("tensile", "compressive", "flexural") if s.get(k) is not None]
    return ", ".join(parts) if parts else "no bond failure"
