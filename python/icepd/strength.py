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
    tension, compression = info.failure_strain
    notes = {}
    flexural_input = material.flexural_strength is not None and material.critical_stretch is None
    if math.isfinite(info.critical_stretch) and flexural_input:
        # the stretch as built (scaled to the layers): the axial bond takes the strain, the lateral
        # bonds ν of it in compression
        tension = info.critical_stretch
        sc = info.compressive_critical_stretch if info.compressive_critical_stretch is not None else math.inf
        compression = min(sc, info.critical_stretch / nu)
    out = {"tensile": E * tension if math.isfinite(tension) else None}
    if material.compressive_strength is not None:
        out["compressive"] = material.compressive_strength
        notes["compressive"] = "as given" + (" at the rate law's reference rate" if material.compressive_strength_rate else "")
    elif math.isfinite(compression):
        out["compressive"] = E * compression
        lateral = info.compressive_critical_stretch is None or compression < info.compressive_critical_stretch * (1 - 1e-12)
        notes["compressive"] = ("lateral bonds break in tension first (splitting), at the Poisson strain" if lateral
                                else "the compressive critical stretch")
    else:
        out["compressive"] = None
    n = info.layers
    if flexural_input:
        out["flexural"] = material.flexural_strength
        notes["flexural"] = f"as given (s0 scaled to the {n} layers, docs/theory.md §6b)"
    elif out["tensile"] is not None and n >= 2:
        # the outermost layer sees (1 − 1/n) of the outer fibre's strain (docs/theory.md §6b)
        out["flexural"] = out["tensile"] / (1 - 1 / n)
        notes["flexural"] = (f"tensile / (1 - 1/{n}) for {n} layers" if n <= 16
                             else "within 6% of the tensile strength (more than 16 layers)")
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
