"""Every bundled example is a valid case file (parsed and validated, not built: some are millions of
particles), so a contract change cannot silently break the README's examples table."""
import pytest

from conftest import EXAMPLES
from icepd.case import load

CASES = sorted(EXAMPLES.glob("*.toml"))


def test_examples_exist():
    assert len(CASES) >= 6, CASES


@pytest.mark.parametrize("path", CASES, ids=[p.stem for p in CASES])
def test_example_is_valid(path):
    case = load(path)
    assert case.bodies and case.end > 0
    text = (EXAMPLES.parent / "README.md").read_text()
    assert f"examples/{path.name}" in text, f"{path.name} is not in the README's examples table"
