"""Experiments against the source's facts (Anderson & Haff 1990)."""

import math

import numpy as np
import pytest

from saltation import Config
from saltation.experiments.flux_law import fit_flux_law, flux_law
from saltation.experiments.hysteresis import hysteresis
from saltation.experiments.response import response_times

CFG = Config()


@pytest.fixture(scope="module")
def fluxlaw():
    return flux_law(CFG, [0.15, 0.2, 0.25, 0.3, 0.4, 0.5, 0.6], workers=2)


@pytest.fixture(scope="module")
def loop():
    return hysteresis(CFG, down=(0.9, 0.8, 0.7, 0.65, 0.6, 0.55), up=(0.8, 1.1), stage_duration=8.0)


@pytest.fixture(scope="module")
def response():
    return response_times(CFG, [0.3, 0.5], step=0.1, fit_duration=4.0)


def test_flux_rises_with_ustar_and_zero_below_impact_threshold(fluxlaw, loop):
    q = fluxlaw["steady_mass_flux"].values
    u = fluxlaw["shear_velocity"].values
    pos = q > 0
    assert np.all(np.diff(q[pos]) > 0)
    assert q[0] == 0.0  # 0.15 m/s = 0.55 u*c
    assert np.all(u[~pos] < loop.attrs["impact_threshold_shear_velocity"])
    assert np.all(fluxlaw["steady_state"].values[pos] == 1)
    # order of magnitude of the classic laws at u* = 0.4: 0.01-0.04 kg/m/s
    assert 0.01 < float(fluxlaw["steady_mass_flux"].sel(shear_velocity=0.4)) < 0.04


def test_fit_reports_exponent_with_uncertainty(fluxlaw):
    a = fluxlaw.attrs
    assert 1.0 < a["power_law_exponent"] < 3.5
    assert 0.0 < a["power_law_exponent_uncertainty"] < a["power_law_exponent"]
    assert 0.0 < a["kok_law_coefficient_uncertainty"] < a["kok_law_coefficient"]
    assert a["flux_law_fit_points"] == 6


def test_fit_recovers_synthetic_law():
    u = np.array([0.1, 0.25, 0.3, 0.4, 0.5, 0.7, 0.9])
    q = np.where(u > 0.2, 0.3 * np.clip(u - 0.2, 0, None) ** 2.5, 0.0)
    r = fit_flux_law(u, q)
    assert r["power_law_exponent"] == pytest.approx(2.5, rel=1e-4)
    assert r["power_law_threshold_shear_velocity"] == pytest.approx(0.2, rel=1e-4)
    assert r["power_law_coefficient"] == pytest.approx(0.3, rel=1e-3)
    uk = np.array([0.25, 0.3, 0.4, 0.6])
    rk = fit_flux_law(uk, 5.0 * 1.22 / 9.81 * 0.2 * (uk**2 - 0.04))
    assert rk["kok_law_coefficient"] == pytest.approx(5.0, rel=1e-4)
    assert rk["kok_law_threshold_shear_velocity"] == pytest.approx(0.2, rel=1e-4)


def test_threshold_ratio_in_range(loop):
    a = loop.attrs
    assert 0.6 <= a["threshold_ratio"] <= 0.92
    # transport restarts on the way up only above the fluid threshold
    assert a["restart_shear_velocity"] > a["fluid_threshold_shear_velocity"]
    up = loop["stage_direction"].values > 0
    below = loop["stage_shear_velocity"].values < a["fluid_threshold_shear_velocity"]
    assert np.all(loop["stage_mass_flux"].values[up & below] == 0.0)


def test_impact_threshold_against_wind_tunnel_data(loop):
    """The model's impact threshold for 250 um sand against the wind-tunnel values for
    0.2-0.3 mm sand (Bagnold 1937: 0.192 m/s at 0.24 mm; Chepil 1945: 0.198 m/s at 0.25 mm),
    within the resolution of the stages (0.05 u*c) and the transcription (tens of per cent)."""
    import pandas as pd

    from saltation.data import data_path

    lit = pd.read_csv(data_path("impact_threshold_literature.csv"), comment="#")
    near = lit[(lit["d50_mm"] >= 0.2) & (lit["d50_mm"] <= 0.3) & lit["source"].isin(["Bagnold1937", "Chepil1945"])]
    assert len(near) == 2
    measured = float(near["ust_it_ms"].mean())
    model = loop.attrs["impact_threshold_shear_velocity"]
    assert model == pytest.approx(measured, rel=0.2)


def test_response_time_measured(response):
    t = np.concatenate([response["response_time_up"].values, response["response_time_down"].values])
    assert np.all(np.isfinite(t)) and np.all((t > 0.05) & (t < 3.0))
    # 95 % of the change takes longer than the e-folding time, steps up and down
    t95 = np.concatenate([response["response_time_95_up"].values, response["response_time_95_down"].values])
    assert np.all(np.isfinite(t95)) and np.all(t95 > t) and np.all(t95 < 3.0)


def test_response_estimator_on_exact_relaxations():
    """The one estimator: e-folding time and 95 % time of q2 + (q1 - q2) exp(-t/tau), up and down."""
    from saltation.experiments.response import fit_relaxation

    t = np.arange(1, 2001) * 0.005
    for q1, q2 in ((0.01, 0.03), (0.03, 0.01)):
        r = fit_relaxation(t, q2 + (q1 - q2) * np.exp(-t / 0.4), 0.0, q1)
        assert r["tau"] == pytest.approx(0.4, rel=1e-6)
        # 95 % of the way: t = tau ln 20 (the final value is the mean of the last tenth, 1e-10 off q2)
        assert r["time_95"] == pytest.approx(0.4 * np.log(20.0), rel=1e-4)


def test_response_list_on_the_engine_same_for_any_workers(tmp_path):
    from saltation.experiments.response import response_times

    cfg = CFG.updated({"run.duration": 4.0})
    one = response_times(cfg, [0.35], step=0.1, fit_duration=1.0, workers=1)
    two = response_times(cfg, [0.35], step=0.1, fit_duration=1.0, workers=2, parts_dir=tmp_path / "p")
    for v in ("response_time_up", "response_time_down", "response_time_95_up", "response_time_95_down"):
        np.testing.assert_array_equal(one[v].values, two[v].values)
    again = response_times(cfg, [0.35], step=0.1, fit_duration=1.0, workers=2, parts_dir=tmp_path / "p")
    assert again.attrs["sweep_tasks_reused"] == 2 and again.attrs["sweep_tasks_computed"] == 0


def test_hysteresis_loop_flux_sustained_below_fluid_threshold(loop):
    a = loop.attrs
    d = loop["stage_direction"].values
    u = loop["stage_shear_velocity"].values
    q = loop["stage_mass_flux"].values
    sel = (d < 0) & (u < a["fluid_threshold_shear_velocity"]) & (u >= a["impact_threshold_shear_velocity"])
    assert sel.sum() >= 2 and np.all(q[sel] > 0)
    assert math.isfinite(a["impact_threshold_lower_bound"])


def test_hysteresis_loops_on_the_engine(tmp_path):
    """Loops over grain diameters are independent tasks: same numbers for 1 and 2 workers, resumable."""
    from saltation.experiments.hysteresis import hysteresis, hysteresis_loops

    kw = dict(start=1.3, down=(0.8, 0.5), up=(1.1,), stage_duration=2.0)
    cfg = CFG.updated({"run.duration": 2.0, "trajectory.bins": 6, "wind.levels": 60})
    one = hysteresis_loops(cfg, [250e-6, 400e-6], workers=1, **kw)
    two = hysteresis_loops(cfg, [250e-6, 400e-6], workers=2, parts_dir=tmp_path / "p", **kw)
    for v in ("stage_mass_flux", "impact_threshold_shear_velocity", "fluid_threshold_shear_velocity"):
        np.testing.assert_array_equal(one[v].values, two[v].values)
    single = hysteresis(cfg.updated({"grain.diameter": 400e-6}), **kw)
    np.testing.assert_array_equal(one["stage_mass_flux"].values[1], single["stage_mass_flux"].values)
    assert one["fluid_threshold_shear_velocity"].values[1] == single.attrs["fluid_threshold_shear_velocity"]
    # each loop is two tasks (transport dies out on the way down, so the way up starts from rest)
    assert one.attrs["sweep_tasks_computed"] == 4
    again = hysteresis_loops(cfg, [250e-6, 400e-6], workers=2, parts_dir=tmp_path / "p", **kw)
    assert again.attrs["sweep_tasks_reused"] == 4 and again.attrs["sweep_tasks_computed"] == 0


def test_hysteresis_way_up_from_rest():
    """The way up started from rest is the way up after transport died out: the steady fluxes of a loop
    whose halves run on their own models agree with one model stepped through the whole loop (well
    inside run.tolerance); a way down that leaves grains in the air is continued by its own task."""
    from saltation.experiments.hysteresis import _loop_model, _run_stages, hysteresis, hysteresis_loops

    cfg = CFG.updated({"run.duration": 2.0, "trajectory.bins": 6, "wind.levels": 60, "grain.diameter": 400e-6})
    kw = dict(start=1.3, down=(0.8, 0.5), up=(1.1, 1.3), stage_duration=2.0)
    split = hysteresis(cfg, **kw)
    ustars = split["stage_shear_velocity"].values
    m = _loop_model(cfg, ustars, 1e-3)
    down = _run_stages(m, cfg, ustars[:3], 0, 2.0, 1e-3)
    assert down["at_rest"]
    on = _run_stages(m, cfg, ustars[3:], 3, 2.0, 1e-3)  # the same model, continued
    np.testing.assert_array_equal(split["stage_mass_flux"].values[:3], down["stage_mass_flux"])
    assert on["stage_mass_flux"].min() > 0
    np.testing.assert_allclose(split["stage_mass_flux"].values[3:], on["stage_mass_flux"], rtol=1e-3)
    assert np.all(np.diff(split["time"].values) > 0)
    # transport still alive at the end of the way down: its task goes on with the way up
    alive = dict(start=1.3, down=(0.95,), up=(1.1,), stage_duration=2.0)
    loops = hysteresis_loops(cfg, [400e-6], workers=2, **alive)
    assert loops.attrs["sweep_tasks_computed"] == 2
    np.testing.assert_array_equal(loops["stage_mass_flux"].values, hysteresis(cfg, **alive)["stage_mass_flux"].values)
