"""A long ``saltation run`` in bounded memory: the series streamed to disk in
parts (netCDF) or chunks (Zarr), summary values gathered as it goes,
checkpoints, and a run killed with SIGKILL resumed bit for bit."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from typer.testing import CliRunner

import saltation as st
from saltation.cli import app
from saltation.model.run import RunLoop, SeriesSummary
from saltation.runio import checkpoint_file, parts_folder, write_run

CFG = {"wind": {"shear_velocity": 0.6, "levels": 60}, "trajectory": {"bins": 5},
       "run": {"duration": 8.0, "stop_at_steady": False, "profile_samples": 7}}


def _config(**run):
    return st.Config.from_dict({**CFG, "run": {**CFG["run"], **run}})


def _open(path):
    return xr.open_zarr(path, decode_times=False) if str(path).endswith(".zarr") else xr.open_dataset(path, decode_times=False)


def assert_same_run(a: xr.Dataset, b: xr.Dataset) -> None:
    """Every variable bit for bit, every attribute but the creation date and history."""
    assert set(a.variables) == set(b.variables), set(a.variables) ^ set(b.variables)
    for v in a.variables:
        np.testing.assert_array_equal(a[v].values, b[v].values, err_msg=v)
    for k, x in a.attrs.items():
        if k not in ("date_created", "history"):
            y = b.attrs[k]
            assert x == y or (isinstance(x, float) and np.isnan(x) and np.isnan(float(y))), (k, x, y)


@pytest.fixture(scope="module")
def reference():
    ds = st.run(_config())
    assert ds.attrs["steady_state"] == 1 and np.isfinite(ds.attrs["spinup_time"])  # the summary values are all exercised
    return ds


@pytest.mark.parametrize("suffix", [".nc", ".zarr"])
def test_streamed_output_is_the_in_memory_run(suffix, reference, tmp_path, monkeypatch):
    monkeypatch.setenv("SALTATION_CHECKPOINT_SECONDS", "0")  # a checkpoint after every block
    out = tmp_path / f"r{suffix}"
    cfg = _config()
    write_run(cfg, st.SaltationModel(cfg), out, part_steps=50, chunk=64)
    assert not parts_folder(out).exists()  # parts and checkpoint removed at the end
    with _open(out) as back:
        assert_same_run(reference, back)
        if suffix == ".nc":
            assert back.encoding["unlimited_dims"] == {"time"}


def test_summary_keeps_only_the_last_window():
    cfg = _config(duration=4.0)
    loop = RunLoop(cfg, block_steps=16)
    n = sum(rec.steps for rec in loop.blocks())
    assert n == loop.nsteps and loop.summary.steps == n
    assert loop.summary.tail.steps == min(n, loop.model.window)
    # the loop keeps no records: the state it carries does not depend on the length
    sizes = {k: v.size for k, v in loop.checkpoint().items() if not k.startswith("wind_")}
    loop2 = RunLoop(_config(duration=6.0), block_steps=16)
    list(loop2.blocks())
    assert {k: v.size for k, v in loop2.checkpoint().items() if not k.startswith("wind_")} == sizes
    assert isinstance(loop.summary, SeriesSummary)


def test_memory_does_not_grow_with_duration(tmp_path, monkeypatch):
    """Python-side peak allocation of a streamed run (tracemalloc) at 2x the duration stays flat."""
    monkeypatch.setenv("SALTATION_CHECKPOINT_SECONDS", "1e9")
    peaks = []
    for duration in (3.0, 6.0):
        cfg = _config(duration=duration)
        m = st.SaltationModel(cfg)
        tracemalloc.start()
        write_run(cfg, m, tmp_path / f"m{duration}.nc", part_steps=32, series_points=16)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    assert peaks[1] < 1.25 * peaks[0], peaks


def test_a_failed_run_without_a_checkpoint_leaves_no_parts(tmp_path, monkeypatch):
    from saltation.errors import InvariantError

    monkeypatch.setenv("SALTATION_CHECKPOINT_SECONDS", "1e9")
    real, calls = st.SaltationModel.advance, []

    def failing(self, *a, **kw):
        calls.append(1)
        if len(calls) == 5:
            raise InvariantError("failed (simulated)")
        return real(self, *a, **kw)

    monkeypatch.setattr(st.SaltationModel, "advance", failing)
    cfg = _config(duration=2.0)
    with pytest.raises(InvariantError):
        write_run(cfg, st.SaltationModel(cfg), tmp_path / "f.nc", part_steps=8)
    assert sorted(p.name for p in tmp_path.iterdir()) == []


# -- a run killed with SIGKILL midway, resumed ---------------------------------
KILLER = r"""
import os, signal, sys
import saltation.io as sio
import saltation.runio as r
after, which = int(sys.argv[1]), sys.argv[2]
real = r.write_atomic
count = [0]
def dying(path, data, *a, **kw):
    out = real(path, data, *a, **kw)
    if which in os.path.basename(str(path)):
        count[0] += 1
        if count[0] == after:
            os.kill(os.getpid(), signal.SIGKILL)
    return out
r.write_atomic = dying
from saltation.cli import app
app(sys.argv[3:], prog_name="saltation")
"""


def _run_args(cfg_file: Path, out: Path) -> list[str]:
    return ["run", "--config", str(cfg_file), "--output", str(out), "--quiet", "--no-figures"]


@pytest.fixture(scope="module")
def cfg_file(tmp_path_factory):
    p = tmp_path_factory.mktemp("cfg") / "long.toml"
    p.write_text('[wind]\nshear_velocity = 0.6\nlevels = 60\n[trajectory]\nbins = 5\n'
                 '[run]\nduration = 8.0\nstop_at_steady = false\nprofile_samples = 7\n')
    return p


@pytest.mark.parametrize("suffix, after, which", [(".nc", 3, "checkpoint"), (".nc", 4, "series-"), (".zarr", 3, "checkpoint")])
def test_a_run_killed_midway_resumes_bit_for_bit(suffix, after, which, cfg_file, reference, tmp_path):
    out = tmp_path / f"k{suffix}"
    env = {**os.environ, "SALTATION_CHECKPOINT_SECONDS": "0", "PYTHONPATH": os.pathsep.join(sys.path)}
    res = subprocess.run([sys.executable, "-c", KILLER, str(after), which, *_run_args(cfg_file, out)], env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == -signal.SIGKILL, res.stderr
    assert checkpoint_file(out).is_file()
    if suffix == ".nc":
        assert not out.exists()
    t_checkpoint = float(np.load(checkpoint_file(out))["time"])
    assert 0.0 < t_checkpoint < 8.0
    # rerun: continues from the checkpoint
    os.environ["SALTATION_CHECKPOINT_SECONDS"] = "0"
    try:
        r = CliRunner().invoke(app, [a for a in _run_args(cfg_file, out) if a != "--quiet"])
    finally:
        del os.environ["SALTATION_CHECKPOINT_SECONDS"]
    assert r.exit_code == 0, r.output
    assert f"resuming the run from its checkpoint at t = {t_checkpoint:.6g} s" in r.output
    assert not parts_folder(out).exists()
    with _open(out) as back:
        assert_same_run(reference, back)


def test_a_checkpoint_of_another_configuration_is_refused(cfg_file, tmp_path):
    out = tmp_path / "x.nc"
    env = {**os.environ, "SALTATION_CHECKPOINT_SECONDS": "0", "PYTHONPATH": os.pathsep.join(sys.path)}
    res = subprocess.run([sys.executable, "-c", KILLER, "2", "checkpoint", *_run_args(cfg_file, out)], env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == -signal.SIGKILL
    before = checkpoint_file(out).read_bytes()
    r = CliRunner().invoke(app, [*_run_args(cfg_file, out), "--ustar", "0.5"])
    assert r.exit_code == 2, r.output
    assert "another configuration" in r.output and "checkpoint.npz" in r.output
    assert checkpoint_file(out).read_bytes() == before and not out.exists()


def test_a_bad_checkpoint_interval_is_refused_before_work(tmp_path, monkeypatch):
    monkeypatch.setenv("SALTATION_CHECKPOINT_SECONDS", "-1")
    r = CliRunner().invoke(app, ["run", "--duration", "0.1", "-o", str(tmp_path / "b.nc"), "--quiet", "--no-figures"])
    assert r.exit_code == 2 and "SALTATION_CHECKPOINT_SECONDS" in r.output
    assert not (tmp_path / "b.nc").exists()


# -- a checkpoint or part tampered with but keeping its key ------------------------
@pytest.fixture(scope="module")
def killed_run(cfg_file, tmp_path_factory):
    """The parts folder of a netCDF run killed after its fourth part (three checkpoints written)."""
    out = tmp_path_factory.mktemp("killed") / "t.nc"
    env = {**os.environ, "SALTATION_CHECKPOINT_SECONDS": "0", "PYTHONPATH": os.pathsep.join(sys.path)}
    res = subprocess.run([sys.executable, "-c", KILLER, "4", "series-", *_run_args(cfg_file, out)], env=env,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == -signal.SIGKILL, res.stderr
    assert checkpoint_file(out).is_file() and (parts_folder(out) / "series-000000.npz").is_file()
    return out


def _rewrite_checkpoint(path: Path, edit, fix_checksum: bool) -> None:
    from saltation.runio import _arrays_checksum

    with np.load(path) as z:
        data = {k: z[k] for k in z.files}
    edit(data)
    if fix_checksum:
        data["checksum"] = np.array(_arrays_checksum({k: v for k, v in data.items() if k != "checksum"}))
    np.savez(path, **data)


def _flip(data, name):
    a = data[name].copy()
    a.flat[0] = a.flat[0] + 1.0
    data[name] = a


TAMPER = {
    "an edited state value": (lambda d: _flip(d, "state.u"), False, "checkpoint.npz does not match its checksum"),
    "an entry removed": (lambda d: d.pop("noise"), False, "checkpoint.npz does not match its checksum"),
    "no checksum": (lambda d: d.pop("checksum"), False, "checkpoint.npz does not match its checksum"),
    "a forged checksum, wrong shape": (lambda d: d.update({"state.u": d["state.u"][:-1]}), True,
                                       "checkpoint.npz does not fit this run"),
    "a forged checksum, position beyond the run": (lambda d: d.update({"loop": d["loop"] + np.array([10**6, 0, 0, 0])}),
                                                   True, "checkpoint.npz does not fit this run"),
    "a forged checksum, a part uncounted": (lambda d: d.update({"netcdf.sha256": d["netcdf.sha256"][:-1]}), True,
                                            "checkpoint.npz counts"),
}


@pytest.mark.parametrize("case", [*TAMPER, "an edited part", "a part removed", "a part copied over another"])
def test_a_tampered_checkpoint_or_part_is_refused_naming_it(case, killed_run, cfg_file, tmp_path):
    """A checkpoint (or a part it counts) changed but keeping its key: exit 2 before any work, naming the file."""
    import shutil

    out = tmp_path / "t.nc"
    shutil.copytree(parts_folder(killed_run), parts_folder(out))
    parts = parts_folder(out)
    if case in TAMPER:
        edit, fix, message = TAMPER[case]
        _rewrite_checkpoint(checkpoint_file(out), edit, fix)
    elif case == "an edited part":
        with np.load(parts / "series-000000.npz") as z:
            data = {k: z[k] for k in z.files}
        data["diag"] = data["diag"] * 1.0001
        np.savez(parts / "series-000000.npz", **data)
        message = "series-000000.npz does not match the checksum"
    elif case == "a part removed":
        (parts / "series-000001.npz").unlink()
        message = "series-000001.npz is missing"
    else:
        shutil.copyfile(parts / "series-000000.npz", parts / "series-000001.npz")
        message = "series-000001.npz does not match the checksum"
    before = {p.name: p.read_bytes() for p in parts.iterdir()}
    r = CliRunner().invoke(app, _run_args(cfg_file, out))
    assert r.exit_code == 2, r.output
    text = " ".join(r.output.split())
    assert message in text and "internal error" not in text and "Traceback" not in text, text
    assert not out.exists() and {p.name: p.read_bytes() for p in parts.iterdir()} == before
