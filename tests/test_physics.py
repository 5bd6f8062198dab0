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
    corrected = next(c for c in o.checks if "correction on" in c.quantity).measured
    assert o.extra["plain_bar"] < 0.97 * corrected


def test_validate_writes_markdown(tmp_path):
    out = tmp_path / "validation.md"
    assert validate(["critical_stretch"], quick=True, out=out, stream=open("/dev/null", "w"))
    text = out.read_text()
    assert "icepd validate --quick critical_stretch" in text and "PASS" in text
    assert (tmp_path / "validation.json").is_file()
