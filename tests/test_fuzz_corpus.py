"""Issue 31: the quick fuzz corpus (tests/fuzz: 200 malformed cases from a fixed seed) gives no
traceback, panic, abort or hang in `icepd check`, and `icepd run` on the accepted ones exits 0, 2 or 3
with a truthful summary.json and whole history rows. The full corpus (1,000 cases) runs by hand:
`python tests/fuzz/driver.py --full`."""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent / "fuzz"))
import driver  # noqa: E402


def test_quick_fuzz_corpus(tmp_path):
    report = driver.fuzz(tmp_path / "corpus", driver.QUICK, log=lambda *a: None)
    counts = report["counts"]
    assert counts.get("checked") == driver.QUICK, counts
    assert counts.get("run", 0) > 0 and counts.get("refused", 0) > 0, counts
    assert not report["findings"], driver.summary_table(report)
