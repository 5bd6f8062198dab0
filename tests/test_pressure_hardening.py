"""pressure_hardening (docs/theory.md §15d): a bond-based cube in uniaxial compression splits at the
Poisson strain s0/ν without it and holds with it; tension is untouched; the pass is
thread-independent; bad keys get the one-line error."""

from pathlib import Path

import numpy as np
import pytest

from icepd.case import CaseError, from_dict
from icepd.model import build

S0 = 1e-3


def _cube(alpha, v, s0=S0, **material):
    """An 8 mm PMB cube (Δx = 1 mm, E = 9 GPa) on a floor (z fixed), its top layer moved at v (m/s,
    ramped over 20 µs) for 100 µs: |v| = 0.48 m/s strains it by 5.4e-3."""
    raw = {"title": "cube", "time": {"end": 1.0e-4},
           "materials": {"ice": {"model": "pmb", "density": 900.0, "youngs_modulus": 9e9, "critical_stretch": s0,
                                 "pressure_hardening": alpha, **material}},
           "bodies": {"c": {"material": "ice", "spacing": 1e-3, "horizon": 3.015,
                            "shape": {"box": {"min": [0, 0, 0], "max": [8e-3, 8e-3, 8e-3]}}}},
           "boundaries": [{"body": "c", "region": {"box": {"min": [-1, -1, -1], "max": [1, 1, 1e-3]}}, "fixed": ["z"]},
                          {"body": "c", "region": {"box": {"min": [-1, -1, 7e-3], "max": [1, 1, 1]}},
                           "velocity": {"z": v}, "time": {"ramp": {"duration": 2e-5}}}]}
    return from_dict(raw, Path("cube.toml"))


def _damage_history(case, threads=1, stages=10):
    m = build(case, threads)
    out = []
    for _ in range(stages):
        m.sim.advance(m.steps // stages)
        out.append(m.sim.damage().copy())
    return np.array(out)


def test_compression_splits_without_it_and_holds_with_it():
    # ε = 5.4e-3 is past the splitting strain s0/ν = 4e-3; with α = 1 the lateral bonds need
    # ν ε > s0 + α (1 − 2ν) ε, never
    assert _damage_history(_cube(0.0, -0.48))[-1].mean() > 0.5
    assert _damage_history(_cube(1.0, -0.48))[-1].max() == 0.0


def test_tension_is_untouched():
    # pulled: every end's volumetric strain is positive, so α changes no bond
    plain, hardened = _damage_history(_cube(0.0, 0.48, s0=2e-3)), _damage_history(_cube(1.0, 0.48, s0=2e-3))
    assert plain[-1].mean() > 0.1
    assert np.array_equal(plain, hardened)


def test_thread_independent():
    # α = ½ is where an ideal lattice stops splitting; this dynamic cube still breaks some bonds
    one, two = _damage_history(_cube(0.5, -0.48), 1), _damage_history(_cube(0.5, -0.48), 2)
    assert 0.0 < one[-1].mean() < 1.0
    assert np.array_equal(one, two)


@pytest.mark.parametrize("extra, says", [({"pressure_hardening": -1.0}, "must lie between 0 and 10"),
                                         ({"pressure_hardening": "x"}, "pressure_hardening"),
                                         ({"failure": "energy", "fracture_energy": 10.0}, "not \"energy\"")])
def test_bad_keys(extra, says):
    case = _cube(0.5, -0.48).raw
    mat = case["materials"]["ice"]
    if "fracture_energy" in extra:
        del mat["critical_stretch"]
    mat.update(extra)
    with pytest.raises(CaseError, match="materials.ice.pressure_hardening") as e:
        from_dict(case, Path("cube.toml"))
    assert says in str(e.value)


@pytest.mark.parametrize("alpha, splitting", [(0.0, 36e6), (0.25, 72e6), (0.5, None)])
def test_check_reports_the_raised_splitting_strength(alpha, splitting):
    # icepd check's compressive strength: the splitting stress E s0/(ν − α(1 − 2ν)), none from α = ½
    from icepd.estimate import check_report

    s = check_report(_cube(alpha, -0.48), probe_model=False)["bodies"]["c"]["strength"]
    assert s["tensile"] == pytest.approx(9e6)
    if splitting is None:
        assert s["compressive"] is None
    else:
        assert s["compressive"] == pytest.approx(splitting)
