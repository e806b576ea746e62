"""Corridors on curves with a known answer (crashlab.validation.corridor)."""

from __future__ import annotations

import numpy as np
import pytest

from crashlab.validation import ValidationError
from crashlab.validation.corridor import (
    common_grid,
    compare_corridor,
    inclusion,
    mean_sd_corridor,
    read_corridor_file,
)


def _curves():
    """sin(2 pi 5 t) + c for c = -1, 0, +1, on three different samplings of 0..0.2 s.

    Mean: the sine; sample SD (ddof 1) of {-1, 0, 1}: exactly 1 at every time."""
    out = []
    for c, rate in ((-1.0, 1000.0), (0.0, 2000.0), (1.0, 4000.0)):
        t = np.arange(int(0.2 * rate) + 1) / rate
        out.append((t, np.sin(2 * np.pi * 5 * t) + c))
    return out


def test_mean_and_sd_of_known_curves():
    corridor = mean_sd_corridor(_curves(), names=["a", "b", "c"])
    t = corridor.time
    # the grid: the finest sampling (4 kHz) over the overlap 0..0.2 s
    assert t[0] == 0.0 and t[-1] == pytest.approx(0.2) and t.size == 801
    # linear interpolation of the coarser curves: error <= h^2/8 * max|f''| with h = 1 ms,
    # f'' = (2 pi 5)^2 -> 1.2e-4; 2e-4 holds it
    assert np.max(np.abs(corridor.mean - np.sin(2 * np.pi * 5 * t))) < 2e-4
    assert np.max(np.abs(corridor.sd - 1.0)) < 2e-4
    assert np.max(np.abs(corridor.upper - corridor.mean - 1.0)) < 2e-4


def test_sd_factor_widens_the_band():
    corridor = mean_sd_corridor(_curves(), sd_factor=2.0)
    assert np.max(np.abs(corridor.upper - corridor.lower - 4.0)) < 4e-4


def test_inclusion_share():
    corridor = mean_sd_corridor(_curves())
    t = corridor.time
    base = np.sin(2 * np.pi * 5 * t)
    assert inclusion(corridor, t, base + 0.5) == 1.0
    assert inclusion(corridor, t, base + 3.0) == 0.0
    # outside (offset 2) before 0.1 s only: inside are the samples 0.1..0.2 s, 401 of 801
    outside_first_half = np.where(t < 0.1 - 1e-9, base + 2.0, base)
    assert inclusion(corridor, t, outside_first_half) == pytest.approx(401 / 801)


def test_compare_corridor_peaks_and_rating():
    curves = [
        (t, 10 * np.exp(-(((t - 0.1) / 0.02) ** 2)) * s)
        for (t, _), s in zip(_curves(), (0.9, 1.0, 1.1), strict=True)
    ]
    corridor = mean_sd_corridor(curves)
    t = corridor.time
    same = compare_corridor("x", "m", corridor, [(t, corridor.mean), (t, corridor.mean)])
    assert same.iso["overall"] == pytest.approx(1.0)
    assert same.peak_error_percent == pytest.approx(0.0, abs=1e-12)
    assert same.inclusion == 1.0
    # a copy 5 ms late and 20 % higher: peak error +20 %, peak time error +5 ms
    late = 12 * np.exp(-(((t - 0.105) / 0.02) ** 2))
    c = compare_corridor("x", "m", corridor, [(t, late)])
    assert c.peak_error_percent == pytest.approx(20.0, abs=0.01)
    assert c.peak_time_error == pytest.approx(0.005, abs=1e-9)
    assert c.iso["overall"] < same.iso["overall"]


def test_refused_inputs(tmp_path):
    t, v = _curves()[0]
    with pytest.raises(ValidationError, match="at least two"):
        mean_sd_corridor([(t, v)])
    with pytest.raises(ValidationError, match="overlap"):
        common_grid([np.array([0.0, 1.0]), np.array([2.0, 3.0])])
    bad = tmp_path / "corridor.yaml"
    bad.write_text("method: arc\n")
    with pytest.raises(ValidationError, match="method 'arc'"):
        read_corridor_file(bad)
    bad.write_text("sd_factr: 1\n")
    with pytest.raises(ValidationError, match="unknown key"):
        read_corridor_file(bad)
