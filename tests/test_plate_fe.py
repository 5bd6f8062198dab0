"""The finite-plate reference of water_plate against the infinite floating plate's closed forms."""

import math

import pytest

from icepd.validation.plate_fe import free_plate_centre_load
from icepd.validation.water import kei

pytest.importorskip("scipy")  # a test dependency (pyproject [test]); CI installs it

E, H, NU, K, P = 5e9, 0.1, 0.25, 1.085e6, 2000.0
D = E * H**3 / (12 * (1 - NU**2))
ELL = (D / K) ** 0.25


def _ratios(half_ell, n):
    x, w = free_plate_centre_load(D, NU, K, P, half_ell * ELL, n)
    c = n // 2
    out = [w[c] / (P / (8 * math.sqrt(K * D)))]
    for r in (0.5, 1.0):
        i = c + round(r * ELL / (x[1] - x[0]))
        out.append(w[i] / (-P * ELL**2 * kei(x[i] / ELL) / (2 * math.pi * D)))
    return out


def test_large_free_plate_is_the_infinite_plate():
    # at ±8 ℓ the free edges are e^{-8/√2} away: Hertz's centre deflection and the kei line to 0.1%
    for ratio in _ratios(8.0, 128):
        assert ratio == pytest.approx(1.0, abs=1e-3)


def test_free_edges_at_three_lengths_soften_the_plate():
    # ±3 ℓ: several percent softer than the infinite plate, ±5 ℓ: within 0.6%, mesh-converged
    three, five = _ratios(3.0, 48), _ratios(5.0, 80)
    assert all(1.05 < r < 1.10 for r in three)
    assert all(1.0 < r < 1.006 for r in five)
    assert _ratios(3.0, 96)[0] == pytest.approx(three[0], rel=1e-3)
