"""A run written to disk as it goes: bounded memory, checkpoints, resume.

``saltation run`` writes through :func:`write_run`. The model runs in blocks
(:class:`saltation.model.run.RunLoop`); what is kept in memory is one part of
the series, the profile samples and the summary (:class:`SeriesSummary`),
so memory does not grow with the duration.

netCDF (``OUT.nc``)
    The series goes to parts ``OUT.nc.parts/series-NNNNNN.npz`` of at most
    :data:`PART_STEPS` steps. At the end the file is assembled part by part
    into a netCDF-4 file with an unlimited ``time`` dimension (through the
    atomic writer: a kill leaves the old file or none) and the parts are
    removed. A run that ends before its first part is due (every default
    run) is written at once, as :func:`saltation.io.write_netcdf` writes any
    Dataset.
Zarr (``OUT.zarr``)
    The series goes into the store chunk by chunk
    (:class:`saltation.zarrstore.SeriesStore`).

Checkpoints
    Every :data:`CHECKPOINT_SECONDS` of wall time (environment variable
    ``SALTATION_CHECKPOINT_SECONDS``), after the part or chunks written so
    far, ``OUT.parts/checkpoint.npz`` records the whole state of the run
    (:meth:`RunLoop.checkpoint`: model state, position, profile samples,
    summary; the run's only random numbers, the turbulence ensemble drawn once
    from the seed) and what of the series is on disk. Each part and each
    checkpoint is written atomically (:func:`saltation.io.write_atomic`),
    so a kill at any moment leaves the last checkpoint and every part it
    counts. A rerun with the same configuration and output continues from it
    and gives the numbers of an uninterrupted run, bit for bit; a checkpoint
    of another configuration is refused (:func:`check_resume`).

    A checkpoint stores the SHA-256 checksum of its arrays and of each netCDF
    part it counts. Before any work a rerun verifies them, and then that the
    arrays fit the run (names, shapes, position): a checkpoint or part that
    was edited, damaged, copied from another run with the same key, removed
    or truncated is refused with exit code 2, naming the file, never resumed
    and never an internal error. It is not recomputed silently: the parts it
    counts would be lost, so the user decides (remove ``OUT.parts/`` to
    start over).
"""

from __future__ import annotations

import contextlib
import hashlib
import io as _io
import math
import os
import time as _time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np

from . import __version__
from . import io as _sio
from .errors import InputError
from .io import annotate, atomic_path, cf_encoding, write_atomic
from .model.run import RunLoop, SeriesSummary  # noqa: F401  (SeriesSummary: the summary kept in memory)
from .model.stepper import StepRecord

#: steps of the series kept in memory before they are written as one part (netCDF)
PART_STEPS = 65536

#: wall time between checkpoints, s (environment variable ``SALTATION_CHECKPOINT_SECONDS``)
CHECKPOINT_SECONDS = 120.0

#: value of the checkpoint's ``format`` entry
CHECKPOINT_FORMAT = "saltation-run-checkpoint-2"

#: most time values a figure of a long run draws (every k-th step)
FIGURE_POINTS = 100_000

#: the time series of a run and the :class:`StepRecord` read-out each is, in file order
RUN_SERIES = {
    "mass_flux": "mass_flux", "airborne_mass": "airborne_mass", "bed_shear_stress": "bed_shear_stress",
    "shear_velocity": "shear_velocity", "impact_rate": "impact_rate", "launch_rate": "launch_rate",
    "aerodynamic_entrainment_rate": "aerodynamic_entrainment_rate", "rebound_fraction": "rebound_fraction",
    "launch_rate_by_bin": "launch_by_bin",
}


def series_values(rec: StepRecord) -> dict[str, np.ndarray]:
    """The output variables along ``time`` of a record, ``time`` included."""
    return {"time": rec.time, **{name: getattr(rec, attr) for name, attr in RUN_SERIES.items()}}


def parts_folder(output: str | os.PathLike) -> Path:
    """The folder of a run's parts and checkpoint: ``OUTPUT.parts/`` (the sweeps' convention)."""
    return Path(str(output) + ".parts")


def checkpoint_file(output: str | os.PathLike) -> Path:
    """The checkpoint of a run writing ``output``."""
    return parts_folder(output) / "checkpoint.npz"


def run_key(config: Any, output: str | os.PathLike) -> str:
    """What a checkpoint must match to be resumed: the configuration, the
    package version and the output format."""
    text = f"{__version__}\n{Path(output).suffix.lower()}\n{config.to_json()}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def checkpoint_seconds() -> float:
    """Wall time between checkpoints, s: ``SALTATION_CHECKPOINT_SECONDS`` or :data:`CHECKPOINT_SECONDS`.

    Raises
    ------
    InputError
        If the variable is not a number >= 0.
    """
    text = os.environ.get("SALTATION_CHECKPOINT_SECONDS")
    if text is None or not text.strip():
        return CHECKPOINT_SECONDS
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and value >= 0.0):
        raise InputError("SALTATION_CHECKPOINT_SECONDS", text, "a number of seconds >= 0 (0: a checkpoint after every block)")
    return value


def _arrays_checksum(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of named arrays: every name, dtype, shape and the bytes, in name order."""
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}\0{a.dtype.str}\0{a.shape}\0".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _refuse_damaged(output: str | os.PathLike, path: Path, why: str) -> InputError:
    return InputError("--output", str(output), f"an output whose checkpoint can be resumed: {path} {why}; remove "
                      f"{parts_folder(output)} to start the run over, or choose another --output")


def read_checkpoint(config: Any, output: str | os.PathLike) -> dict[str, np.ndarray] | None:
    """The checkpoint of an unfinished run of ``config`` writing ``output``, or ``None`` if there is none.

    The checkpoint's checksum is verified, and that of every netCDF part it
    counts.

    Raises
    ------
    InputError
        If there is a checkpoint of another configuration (or version, or
        format), one that cannot be read, one that does not match its
        checksum, or a part it counts that is missing or does not match its
        checksum: naming ``--output``, the file and what to do.
    """
    path = checkpoint_file(output)
    if not path.is_file():
        return None
    parts = parts_folder(output)
    try:
        with np.load(path, allow_pickle=False) as z:
            data = {k: z[k] for k in z.files}
        fmt, key = str(data["format"]), str(data["key"])
    except Exception as exc:  # noqa: BLE001 - a damaged or foreign file
        raise InputError("--output", str(output), f"an output whose checkpoint {path} can be read ({type(exc).__name__}: "
                         f"{exc}); remove {parts} to start the run over") from None
    if fmt != CHECKPOINT_FORMAT or key != run_key(config, output):
        raise InputError("--output", str(output),
                         f"an output without a checkpoint of another run: {path} holds an unfinished run of another "
                         f"configuration (or saltation version). Rerun that configuration to resume it, remove {parts} "
                         "to start this one over, or choose another --output")
    stored = str(data.pop("checksum", ""))
    if not stored or stored != _arrays_checksum(data):
        raise _refuse_damaged(output, path, "does not match its checksum (edited or damaged)")
    if "netcdf.parts" in data:
        digests = np.asarray(data.get("netcdf.sha256", np.zeros(0, dtype="<U64")))
        try:
            count = int(data["netcdf.parts"])
        except (TypeError, ValueError):
            count = -1
        if count != digests.size:
            raise _refuse_damaged(output, path, f"counts {data['netcdf.parts']} parts but holds {digests.size} checksums")
        for k, digest in enumerate(digests):
            part = parts / f"series-{k:06d}.npz"
            if not part.is_file():
                raise _refuse_damaged(output, part, "is missing (the checkpoint counts it)")
            if _file_sha256(part) != str(digest):
                raise _refuse_damaged(output, part, "does not match the checksum its checkpoint stores (edited or damaged)")
    return data


def check_resume(config: Any, output: str | os.PathLike) -> float | None:
    """Before any work: the simulated time (s) a rerun resumes from, ``None`` for a fresh run.

    Raises
    ------
    InputError
        As :func:`read_checkpoint`.
    """
    checkpoint_seconds()
    data = read_checkpoint(config, output)
    if data is None:
        return None
    try:
        t = float(data["time"])
    except (KeyError, TypeError, ValueError):
        t = float("nan")
    if not (math.isfinite(t) and t >= 0.0):
        raise _refuse_damaged(output, checkpoint_file(output), "holds no valid time")
    return t


def _remove_run_files(output: str | os.PathLike) -> None:
    """Remove this run's parts and checkpoint (only those), and the folder if it is then empty."""
    parts = parts_folder(output)
    if not parts.is_dir():
        return
    for f in parts.glob("series-*.npz"):
        f.unlink(missing_ok=True)
    checkpoint_file(output).unlink(missing_ok=True)
    try:
        parts.rmdir()
    except OSError:
        pass


def _npz_bytes(arrays: dict[str, Any]) -> bytes:
    buf = _io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


class _NetcdfSeries:
    """The series of a netCDF run: parts on disk, the file assembled at the end."""

    def __init__(self, output: Path, state: dict[str, np.ndarray] | None, part_steps: int) -> None:
        self.output = output
        self.parts = parts_folder(output)
        self.part_steps = max(1, int(part_steps))
        self.count = int(state["netcdf.parts"]) if state is not None else 0
        self.digests = [str(d) for d in state["netcdf.sha256"]] if state is not None else []
        self._buf: list[StepRecord] = []
        self._n = 0

    def _part(self, k: int) -> Path:
        return self.parts / f"series-{k:06d}.npz"

    def append(self, rec: StepRecord) -> None:
        self._buf.append(rec)
        self._n += rec.steps
        if self._n >= self.part_steps:
            self.flush()

    def flush(self) -> None:
        """Write what is buffered as the next part."""
        if not self._n:
            return
        rec = StepRecord.concatenate(self._buf, self._buf[0].launch_by_bin.shape[1])
        self.parts.mkdir(parents=True, exist_ok=True)
        data = _npz_bytes({"time": rec.time, "us": rec.shear_velocity, "diag": rec.diag, "lbb": rec.launch_by_bin})
        write_atomic(self._part(self.count), data)
        self.digests.append(hashlib.sha256(data).hexdigest())
        self.count += 1
        self._buf, self._n = [], 0

    def state(self) -> dict[str, np.ndarray]:
        return {"netcdf.parts": np.array(self.count), "netcdf.sha256": np.array(self.digests, dtype="<U64")}

    def pieces(self) -> Iterator[StepRecord]:
        for k in range(self.count):
            with np.load(self._part(k), allow_pickle=False) as z:
                yield StepRecord(z["time"], z["us"], z["diag"], z["lbb"])

    def finish(self, loop: RunLoop):
        if self.count == 0:  # a short run: all of it in memory, written at once
            ds = loop.dataset(StepRecord.concatenate(self._buf, loop.model.nb))
            _sio.write_netcdf(ds, self.output)  # through the module: one writer to replace in tests
            return ds
        self.flush()
        empty = StepRecord.concatenate([], loop.model.nb)
        ds = annotate(loop.dataset(empty, spinup_pieces=((r.time, r.mass_flux, r.launch_rate) for r in self.pieces())))
        enc = cf_encoding(ds)
        rows = min(self.part_steps, 4096)  # a partly filled last chunk wastes at most 1 MB
        for name in ("time", *RUN_SERIES):
            enc.setdefault(name, {})["chunksizes"] = (rows, *ds[name].shape[1:])
        with atomic_path(self.output) as tmp:
            ds.to_netcdf(tmp, encoding=enc, unlimited_dims=["time"], engine="netcdf4")
            with _small_chunk_cache():
                import netCDF4

                with netCDF4.Dataset(tmp, "a") as nc:
                    n = 0
                    for rec in self.pieces():
                        for name, values in series_values(rec).items():
                            nc.variables[name][n:n + rec.steps] = values
                        n += rec.steps
        return None


@contextlib.contextmanager
def _small_chunk_cache(size: int = 1 << 20) -> Iterator[None]:
    """A chunk cache of ``size`` bytes per variable for the netCDF files opened in the block.

    The library's default (16 MiB per variable) keeps written chunks in
    memory until the file is closed, so the memory of assembling or reading
    a long series would grow with its length; each chunk is written or read
    once, in order, so a small cache costs nothing.
    """
    import netCDF4

    old = netCDF4.get_chunk_cache()
    netCDF4.set_chunk_cache(size, 61, 1.0)
    try:
        yield
    finally:
        netCDF4.set_chunk_cache(*old)


def _zarr_chunk(chunk: int, loop: RunLoop) -> int:
    return max(1, min(int(chunk), loop.nsteps))


def _zarr_key(key: str, chunk: int, loop: RunLoop) -> str:
    """The store key of a run: its checkpoint key and the chunk length."""
    return f"run-{key}-{_zarr_chunk(chunk, loop)}"


class _ZarrSeries:
    """The series of a Zarr run, chunk by chunk into the store."""

    def __init__(self, output: Path, loop: RunLoop, state: dict[str, np.ndarray] | None, chunk: int, key: str) -> None:
        import xarray as xr

        from .io import provenance
        from .zarrstore import ChunkedAppender, SeriesStore

        m = loop.model
        self.chunk = _zarr_chunk(chunk, loop)
        template = xr.Dataset({v: ("time", np.zeros(0)) for v in RUN_SERIES if v != "launch_rate_by_bin"},
                              coords={"time": np.zeros(0)})
        template["launch_rate_by_bin"] = (("time", "bin"), np.zeros((0, m.nb)))
        provenance(template, "run", m.config)
        self.store = SeriesStore(output)
        names = ["time", *RUN_SERIES]
        resumed = self.store.create(length=loop.nsteps, chunk=self.chunk, series={v: template[v].attrs for v in names},
                                    attrs=template.attrs, key=_zarr_key(key, chunk, loop),
                                    extra={"launch_rate_by_bin": [("bin", m.nb)]})
        self.resumed = resumed
        self.out = ChunkedAppender(self.store, self.chunk)
        if state is not None and resumed:
            self.out.written = int(state["zarr.written"])
            self.out._buf = {n: [np.array(state[f"zarr.buf.{n}"])] for n in names}
            self.out._n = int(state["zarr.buf.time"].shape[0])

    def append(self, rec: StepRecord) -> None:
        self.out.append(series_values(rec))

    def flush(self) -> None:
        """Nothing: the unfinished chunk is kept in the checkpoint."""

    def state(self) -> dict[str, np.ndarray]:
        buf = {f"zarr.buf.{k}": (np.concatenate(v) if v else np.zeros(0)) for k, v in self.out._buf.items()}
        return {"zarr.written": np.array(self.out.written), **buf}

    def finish(self, loop: RunLoop):
        n = self.out.flush()

        def pieces():
            for a in range(0, n, self.chunk):
                b = min(n, a + self.chunk)
                yield (self.store.read("time", a, b), self.store.read("mass_flux", a, b), self.store.read("launch_rate", a, b))

        ds = loop.dataset(StepRecord.concatenate([], loop.model.nb), spinup_pieces=pieces())
        small = {str(k): (v.dims, v.values, v.attrs) for k, v in ds.variables.items() if "time" not in v.dims}
        self.store.finish(small, ds.attrs, length=n)
        return None


def write_run(config: Any, model: Any, output: str | os.PathLike, *, progress=None, part_steps: int = PART_STEPS,
              chunk: int = 20_000, series_points: int = FIGURE_POINTS):
    """Run the model writing ``output`` (``.nc`` or ``.zarr``) as it goes, in bounded memory; resume a killed run.

    Parameters
    ----------
    config : Config
        The configuration (that of ``model``).
    model : SaltationModel
        The prepared model, not yet stepped.
    output : path-like
        netCDF file (``.nc``) or Zarr store (``.zarr``).
    progress : callable, optional
        ``progress(fraction, message)``.
    part_steps : int
        Steps per netCDF part (the memory the series takes: about 0.27 kB a step).
    chunk : int
        Steps per Zarr chunk.
    series_points : int
        Most time values of the returned Dataset (0: none, only the profiles
        and the summary; for a run without figures).

    Returns
    -------
    xarray.Dataset
        The run's Dataset (in memory), with at most ``series_points`` values
        along ``time`` (every k-th step of a long run: for figures; the file
        holds every step). A short netCDF run returns its whole Dataset.

    Raises
    ------
    InputError
        If ``output`` has a checkpoint of another configuration.
    """
    output = Path(output)
    zarr = output.suffix.lower() == ".zarr"
    key = run_key(config, output)
    interval = checkpoint_seconds()
    state = read_checkpoint(config, output)
    loop = RunLoop(config, model)
    if zarr and state is not None:
        from .zarrstore import store_info

        info = store_info(output) or {}
        if info.get("saltation_complete") or info.get("saltation_store_key") != _zarr_key(key, chunk, loop):
            state = None  # the store the checkpoint counted on is gone or another: start over
    if state is not None:
        try:
            loop.restore(state)
            sink = _ZarrSeries(output, loop, state, chunk, key) if zarr else _NetcdfSeries(output, state, part_steps)
        except (KeyError, ValueError, TypeError, IndexError) as exc:  # a checkpoint that does not fit this run
            raise _refuse_damaged(output, checkpoint_file(output), f"does not fit this run ({type(exc).__name__}: {exc})") from None
    else:
        sink = _ZarrSeries(output, loop, state, chunk, key) if zarr else _NetcdfSeries(output, state, part_steps)
    last = _time.monotonic()
    resumable = state is not None
    try:
        for rec in loop.blocks(progress):
            sink.append(rec)
            if not loop.finished and _time.monotonic() - last >= interval:
                sink.flush()
                parts_folder(output).mkdir(parents=True, exist_ok=True)
                arrays = {"format": np.array(CHECKPOINT_FORMAT), "key": np.array(key), "time": np.array(loop.model.time),
                          **loop.checkpoint(), **sink.state()}
                write_atomic(checkpoint_file(output), _npz_bytes({**arrays, "checksum": np.array(_arrays_checksum(arrays))}))
                resumable = True
                last = _time.monotonic()
        ds = sink.finish(loop)
    except BaseException:
        if not resumable:  # parts that no checkpoint counts cannot be resumed: leave nothing behind
            _remove_run_files(output)
        raise
    _remove_run_files(output)
    if ds is None:
        ds = open_thinned(output, series_points)
    return ds


def open_thinned(path: str | os.PathLike, max_points: int = FIGURE_POINTS):
    """A run's file or store read into memory with every k-th step, at most ``max_points`` along ``time``
    (``0``: without the variables along ``time``).

    Read variable by variable from the lazily opened file (a strided read;
    a small chunk cache), so a long series never sits in memory whole.
    """
    import xarray as xr

    path = Path(path)
    if path.suffix.lower() == ".zarr":
        from .zarrstore import store_info

        if store_info(path) is None:
            raise InputError("file", str(path), "a Zarr store written by saltation")
        cache, opener = contextlib.nullcontext(), lambda: xr.open_zarr(str(path), decode_times=False, chunks=None)
    else:
        cache, opener = _small_chunk_cache(), lambda: xr.open_dataset(path, decode_times=False)
    with cache, opener() as ds:
        n = int(ds.sizes.get("time", 0))
        if max_points <= 0:
            return ds.drop_dims("time").load()
        step = max(1, math.ceil(n / int(max_points)))
        out = ds.isel(time=slice(None, None, step)).load() if step > 1 else ds.load()
    if step > 1:
        out.attrs["saltation_figure_every_steps"] = step
    return out


__all__ = ("write_run", "check_resume", "read_checkpoint", "open_thinned", "run_key", "checkpoint_file", "parts_folder",
           "RUN_SERIES", "series_values", "PART_STEPS", "CHECKPOINT_SECONDS", "FIGURE_POINTS")
