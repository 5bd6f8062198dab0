"""Physics checks against analytical values (the quick variants of `icepd validate`)."""
import pytest

from icepd.validate import run_case, validate


@pytest.mark.parametrize("name", ["critical_stretch", "elastic_modulus", "energy_conservation", "momentum"])
def test_validation_case_passes(name):
    o = run_case(name, quick=True)
    failed = [(c.quantity, c.measured, c.reference) for c in o.checks if not c.passed]
    assert not failed, failed


def test_wave_speeds():
    o = run_case("wave_speed", quick=True)
    failed = [(c.quantity, c.measured, c.reference) for c in o.checks if not c.passed]
    assert not failed, failed
    # the uncorrected free bar is measurably slower (the surface effect the correction removes)
    corrected = next(c for c in o.checks if c.quantity == "bar wave speed, pulse, surface correction on").measured
    assert o.extra["plain_bar"] < 0.97 * corrected


def test_validate_writes_markdown(tmp_path):
    out = tmp_path / "validation.md"
    assert validate(["critical_stretch"], quick=True, out=out, stream=open("/dev/null", "w"))
    text = out.read_text()
    assert "icepd validate --quick critical_stretch" in text and "PASS" in text
    assert (tmp_path / "validation.json").is_file()


def test_lps_poisson_ratio_coarse():
    """The Poisson's-ratio study's uniaxial compression at Δx = 2.5 mm: ν = 0.33 comes back within 3% (the full
    Δx = 1 mm table is in docs/validation.md)."""
    from icepd.validation.cases import compression_poisson

    nu, spread, _ = compression_poisson(0.33, 0.0025)
    assert abs(nu / 0.33 - 1) < 0.03, nu
    assert spread < 0.01


def test_lps_runs_from_a_case_file(tmp_path):
    from conftest import SMALL, run_cli

    p = tmp_path / "lps.toml"
    p.write_text(SMALL.replace('model = "pmb"', 'model = "lps"\npoissons_ratio = 0.33\ninfluence = "inverse_length"'))
    rc, so, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    import json
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert s["bodies"]["plate"]["model"] == "lps" and s["peaks"]["broken_bond_fraction"] > 0


def test_energy_failure_runs_and_breaks_bonds(tmp_path):
    from conftest import SMALL, run_cli

    p = tmp_path / "energy.toml"
    p.write_text(SMALL.replace('fracture_energy = 10.0', 'fracture_energy = 10.0\nfailure = "energy"'))
    rc, so, err = run_cli("run", p, "--out", tmp_path / "run", "--quiet")
    assert rc == 0, err
    import json
    s = json.loads((tmp_path / "run" / "summary.json").read_text())
    # w_c = G0 / (Δx⁴ Σ_cross n_z β): the crossing sum is 56.337583 at δ = 3.015 Δx (an independent
    # numpy sum over the lattice offsets, failure.rs), G0 = 10 J/m², Δx = 2 mm
    wc = s["bodies"]["plate"]["critical_bond_energy"]
    assert wc == pytest.approx(10.0 / (56.337583 * 0.002 ** 4), rel=1e-6) and s["bodies"]["plate"]["critical_stretch"] is None
    assert s["peaks"]["broken_bond_fraction"] > 0
