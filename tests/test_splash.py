"""Splash family: source values, normalisation, COMSALT, file attributes."""

from __future__ import annotations

import math

import numpy as np
import pytest

from saltation.errors import InputError
from saltation.splash import anderson_haff, expected_liftoffs, from_attrs, kok_renno_2009
from saltation.splash._kernels import ejecta_number, rebound_probability

EDGES_W = np.geomspace(0.05, 3.0, 11)


def test_source_values_for_1mm_grains():
    p = anderson_haff().to_array(9.81, 1e-3)
    assert ejecta_number(6.0, 1.0, p) == pytest.approx(10.0, rel=1e-12)  # ~10 ejecta at 6 m/s
    assert rebound_probability(3.0, p) == pytest.approx(0.95)


def test_rebounds_and_bed_account_for_the_impactor():
    sp = anderson_haff()
    reb, ej, kept = expected_liftoffs(sp, np.array([0.3, 1.0, 4.0]), EDGES_W / math.sin(math.radians(35)),
                                      EDGES_W / math.sin(math.radians(62.5)), 9.81, 2.5e-4)
    np.testing.assert_allclose(reb.sum(1) + kept, 1.0, rtol=1e-12)
    # ejecta above the lowest edge: N_e exp(-V_lo / (h V))
    s = math.sqrt(9.81 * 2.5e-4)
    for i, v in enumerate([0.3, 1.0, 4.0]):
        ne = sp.ejecta_number_coefficient * v / s
        lo = EDGES_W[0] / math.sin(math.radians(62.5))
        assert ej[i].sum() == pytest.approx(ne * math.exp(-lo / (0.1 * v)), rel=1e-12)
    # the mean rebound speed lies near b V in the bins
    centres = np.sqrt(EDGES_W[1:] * EDGES_W[:-1]) / math.sin(math.radians(35))
    mean = (reb[2] * centres).sum() / reb[2].sum()
    assert mean == pytest.approx(0.55 * 4.0, rel=0.1)


def test_comsalt_rebound_probability():
    p = kok_renno_2009(9.81, 2.5e-4).to_array(9.81, 2.5e-4)
    assert rebound_probability(1.0, p) == pytest.approx(0.96 * (1 - math.exp(-1.0)), rel=1e-12)
    assert ejecta_number(2.0, 1.0, p) == pytest.approx(0.02 * 2.0 / math.sqrt(9.81 * 2.5e-4), rel=1e-12)


def test_attribute_roundtrip_and_validation():
    sp = anderson_haff()
    back = from_attrs(sp.to_attrs())
    assert back.rebound_speed_ratio_mean == sp.rebound_speed_ratio_mean
    attrs = sp.to_attrs()
    del attrs["splash_ejection_angle"]
    with pytest.raises(InputError, match="splash_ejection_angle"):
        from_attrs(attrs)
    with pytest.raises(InputError, match="rebound_probability_max"):
        sp.with_(rebound_probability_max=1.5)


def test_thresholds_default_off_and_exact_above():
    """x_r = x_t = 0 in every preset and old file; with thresholds, P and N_e are 0 below and shifted above."""
    from saltation.splash import PRESETS

    for name, make in PRESETS.items():
        sp = make(9.81, 2.5e-4)
        if name != "dem3d-250um":
            assert sp.rebound_probability_threshold == 0.0 and sp.ejecta_number_threshold == 0.0
    attrs = kok_renno_2009(9.81, 2.5e-4).to_attrs()
    for k in ("splash_rebound_probability_threshold", "splash_ejecta_number_threshold"):
        del attrs[k]
    old = from_attrs(attrs)  # a file written before the thresholds existed
    assert old.rebound_probability_threshold == 0.0 and old.ejecta_number_threshold == 0.0
    s = math.sqrt(9.81 * 2.5e-4)
    sp = kok_renno_2009(9.81, 2.5e-4).with_(rebound_probability_threshold=3.0, ejecta_number_threshold=10.0)
    p = sp.to_array(9.81, 2.5e-4)
    assert rebound_probability(2.9 * s, p) == 0.0 and ejecta_number(9.9 * s, 1.0, p) == 0.0
    v = 1.0
    assert rebound_probability(v, p) == pytest.approx(0.96 * -math.expm1(-(v - 3 * s) / 1.0), rel=1e-12)
    assert ejecta_number(v, 1.0, p) == pytest.approx(0.02 * (v / s - 10.0), rel=1e-12)
    # below both thresholds the impactor stays in the bed and nothing leaves
    reb, ej, kept = expected_liftoffs(sp, np.array([2.0 * s]), EDGES_W, EDGES_W, 9.81, 2.5e-4)
    assert reb.sum() == 0.0 and ej.sum() == 0.0 and kept[0] == 1.0
    with pytest.raises(InputError, match="ejecta_number_threshold"):
        sp.with_(ejecta_number_threshold=-1.0)
