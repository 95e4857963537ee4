"""Bed preparation: settled, about ten grains deep, bit-identical for the same seed."""

from __future__ import annotations

import numpy as np
import pytest

from saltation.dem import DemParameters, prepare_bed, simulate_impact
from saltation.dem.bed import System
from saltation.dem.campaign import run_campaign


@pytest.fixture(scope="module")
def params():
    return DemParameters()


@pytest.fixture(scope="module")
def bed(params):
    return prepare_bed(params, seed=11, bed_index=0)


def test_settled_bed_energy_and_depth(params, bed):
    m, g, D = params.mass, params.gravity, params.diameter
    assert bed.kinetic_energy < params.settle_energy * m * g * D
    s = System(params, bed.state)
    assert s.kinetic_energy() / s.n < params.settle_energy * m * g * D
    # 87 grains in a box 10.25 D wide: surface ~7.5-8.5 D high, i.e. ~9-10 grain layers
    assert 7.0 < bed.depth_in_grains < 9.0
    layers = bed.depth_in_grains / (np.sqrt(3) / 2)
    assert 8.0 < layers < 10.5
    # every grain rests inside the box, above the floor, and the bed keeps still
    assert np.all(bed.state.positions[:, 1] > 0.4 * D)
    s.advance(2000)
    assert np.max(np.abs(s.pos - bed.state.positions)) < 1e-3 * D


def test_same_seed_same_bed_bit_identical(params, bed):
    again = prepare_bed(params, seed=11, bed_index=0)
    assert np.array_equal(again.state.positions, bed.state.positions)
    assert np.array_equal(again.state.velocities, bed.state.velocities)
    assert np.array_equal(again.state.pair_history, bed.state.pair_history)
    other = prepare_bed(params, seed=11, bed_index=1)
    assert not np.allclose(other.state.positions, bed.state.positions)


def test_same_impact_bit_identical(params, bed):
    a = simulate_impact(bed, 5.0, 11.0, 3.3e-3)
    b = simulate_impact(bed, 5.0, 11.0, 3.3e-3)
    assert np.array_equal(a.ejecta_velocities, b.ejecta_velocities)
    assert np.array_equal(a.rebound_velocity, b.rebound_velocity, equal_nan=True)
    assert a.steps == b.steps


def test_campaign_independent_of_workers(params):
    kw = dict(speeds=[3.0, 6.0], angles=[11.0], beds=1, impacts=3, seed=2)
    one = run_campaign(params, workers=1, **kw)
    two = run_campaign(params, workers=2, batch=1, **kw)
    for name in one.data_vars:
        assert np.array_equal(one[name].values, two[name].values, equal_nan=True), name
    assert one.sizes["impact"] == 6


def _gear_train(params, speed):
    """Two rows of ten disks (no contact within a row in a box 10.25 D wide) settled at rest, then set
    rolling along the floor as a gear train: every grain moves at ``speed`` (m s-1) and each row spins
    against the next so that neither the floor contacts nor the grain contacts slip."""
    from saltation.dem.bed import GrainState, _settle

    D, W = params.diameter, params.box_width * params.diameter
    s = W / 10
    x = np.concatenate([(np.arange(10) + 0.5) * s, np.arange(10) * s + s])
    z = np.concatenate([np.full(10, 0.5 * D), np.full(10, 0.5 * D + np.sqrt(D**2 - (s / 2) ** 2))])
    rest = GrainState(np.column_stack([x % W, z]), np.zeros((20, 2)), np.zeros(20))
    sysm, _ = _settle(params, params, rest, 0, 0.0)
    assert sysm.quenches == 0
    st = sysm.state()
    st.velocities[:, 0] = speed
    st.velocities[:, 1] = 0.0
    # rolling without slip on the floor: omega = -v / R (counter-clockwise positive), the next row +v / R
    st.spins = np.where(st.positions[:, 1] < D, -1.0, 1.0) * speed / (0.5 * D)
    st.time = 0.0
    return st


def test_gear_train_keeps_its_energy_and_settles_by_quench(monkeypatch):
    """A rolling gear train dissipates nothing (frictional disks without rolling resistance): without the
    stall rule it never meets the criterion; with it the bed is quenched once, then settles and keeps still."""
    import saltation.dem.bed as B

    p = DemParameters(grains=20, settle_max_time=0.3)
    st = _gear_train(p, 1.0e-3)
    m, g, D = p.mass, p.gravity, p.diameter
    sysm = System(p, st)
    ke0 = sysm.kinetic_energy()
    sysm.advance(int(0.1 / p.time_step))
    assert ke0 / 20 > 10 * p.settle_energy * m * g * D
    assert sysm.kinetic_energy() == pytest.approx(ke0, rel=1e-6)  # no dissipation in 0.1 s
    monkeypatch.setattr(B, "MAX_QUENCHES", 0)
    with pytest.raises(B.InvariantError, match="did not settle"):
        B._settle(p, p, st, 0, 0.0)
    monkeypatch.undo()
    sysm, ke = B._settle(p, p, st, 0, 0.0)
    assert sysm.quenches == 1 and ke < p.settle_energy * m * g * D
    x = sysm.pos.copy()
    sysm.advance(2000)
    assert np.max(np.abs(sysm.pos - x)) < 1e-6 * D


def test_advance_in_slices_is_bit_identical(params, bed, monkeypatch):
    """The compiled loop runs in slices (so that signals are handled); the slices give one call's numbers."""
    import saltation.dem.bed as B

    monkeypatch.setattr(B, "SLICE_GRAIN_STEPS", 10**15)
    one = simulate_impact(bed, 4.0, 11.0, 3.3e-3)
    monkeypatch.setattr(B, "SLICE_GRAIN_STEPS", 5000)  # 57 steps per call for 88 grains
    many = simulate_impact(bed, 4.0, 11.0, 3.3e-3)
    assert one.steps == many.steps
    assert np.array_equal(one.ejecta_velocities, many.ejecta_velocities)
    assert np.array_equal(one.rebound_velocity, many.rebound_velocity, equal_nan=True)


def test_a_signal_stops_a_long_advance_promptly(params, bed):
    """A signal handler runs between two slices of the compiled loop: a 2 s advance (~10 s of CPU in one
    call) stops within about one slice of the signal."""
    import signal
    import time

    class Stop(Exception):
        pass

    def handler(signum, frame):  # noqa: ANN001
        raise Stop

    s = System(params, bed.state)
    s.advance(10)  # compiled
    old = signal.signal(signal.SIGALRM, handler)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.3)
        t0 = time.perf_counter()
        with pytest.raises(Stop):
            s.advance(int(2.0 / params.time_step))
        late = time.perf_counter() - t0 - 0.3
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, old)
    assert late < 1.5, late
    assert 0 < s.steps < int(2.0 / params.time_step) // 2
