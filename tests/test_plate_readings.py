"""The stiffened-plate readings (icepd.validation.plate) on hand-made histories and profiles."""
import numpy as np

from icepd.validation.plate import first_peak, span_ratio


def test_first_peak_is_the_end_of_the_elastic_rise():
    # rises to 3, falls below half the running maximum at row 5; the later, higher crushing peak is not it
    force = np.array([0.0, 1.0, 2.0, 3.0, 2.0, 1.4, 4.0, 5.0])
    assert first_peak(force) == 3
    # never falls: the largest value
    assert first_peak(np.array([0.0, 1.0, 2.0, 1.8])) == 2
    # a first-contact spike (2.3, then 0.9) well below the rise's peak does not end the rise
    assert first_peak(np.array([0.0, 2.3, 0.9, 1.6, 3.0, 5.0, 6.2, 6.0, 2.0, 7.0])) == 6


def test_span_ratio_compares_mid_spans_with_stiffeners():
    pos = np.linspace(-0.5, 0.5, 51)  # 20 mm bins
    dist = np.min(np.abs(pos[:, None] - np.array([-0.3, 0.0, 0.3])[None, :]), axis=1)
    profile = 2.0 - 10.0 * dist
    # mid-span bins y = ±0.14, ±0.16 lie 0.14 m from a stiffener (0.6); stiffener bins 0 or 0.02 m (mean 1.8667)
    assert abs(span_ratio(pos, profile) - 0.6 / (2.0 - 0.4 / 3)) < 1e-12
    assert span_ratio(pos, np.ones_like(pos)) == 1.0
