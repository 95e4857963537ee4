"""``run(config) -> xarray.Dataset``: a saltation run from entrainment to steady state.

Starts from the log profile with no grains, runs the collision list until
steady state (constant u*) or for ``run.duration``, and returns the Dataset of docs/outputs.md: time series, end-of-run profiles, the lift-off distribution over
bins, and the summary attributes (steady state, steady flux, fluid
threshold, apparent roughness, ...).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
import numpy as np
import xarray as xr

from ..config import Config
from ..errors import InvariantError
from ..io import provenance
from ..splash.fitting import splash_provenance as _splash_provenance
from ..progress import ProgressCallback
from ..trajectory import cell_centres
from ..wind import apparent_roughness
from .schedule import is_constant, shear_velocity_at
from .stepper import SaltationModel, State, StepRecord


#: steps run per kernel call at most: bounds the memory of one block of the
#: series (about 0.27 kB a step with the default 24 bins, so 2.2 MB a block)
BLOCK_STEPS = 8192

#: (height levels x lift-off bins) x steps per kernel call at most: a step costs about in proportion
#: to levels x bins, and a signal (SIGTERM, Ctrl-C) is handled only between two calls, so this bounds
#: the wait to about 0.5 s (1736 steps with the default 240 levels and 24 bins; 20 steps with 5000
#: levels and 100 bins, where a step takes about 5 ms)
BLOCK_CELL_STEPS = 10_000_000


class SeriesSummary:
    """What the summary attributes need of a run's time series, gathered as it goes.

    Keeps the last ``window`` steps (rows of the kernel's diagnostics and the
    imposed u*), the number of steps, the end of the first step with a
    launch and whether every value was finite: never the whole series, so
    its memory does not grow with the duration. The steady values are the
    means over those last steps (:meth:`StepRecord.tail_mean`, the same
    numbers as over the whole series); the steady-state detection itself
    runs in the kernel on rings of three windows.

    Parameters
    ----------
    window : int
        Steps of the steady-state window (:attr:`SaltationModel.window`).
    bins : int
        Lift-off bins.
    """

    #: the arrays of :meth:`to_arrays`
    FIELDS = ("tail_time", "tail_us", "tail_diag", "tail_lbb", "counters")

    def __init__(self, window: int, bins: int) -> None:
        self.window = max(1, int(window))
        self.tail = StepRecord.concatenate([], bins)
        self.steps = 0
        self.first_launch_time = float("nan")  # s, end of the first step with launches
        self.finite = True

    def add(self, rec: StepRecord) -> None:
        """Take in the next steps."""
        if rec.steps == 0:
            return
        if not math.isfinite(self.first_launch_time):
            started = np.flatnonzero(rec.launch_rate > 0)
            if started.size:
                self.first_launch_time = float(rec.time[started[0]])
        self.finite = self.finite and bool(np.all(np.isfinite(rec.diag)))
        self.steps += rec.steps
        w = self.window
        keep = StepRecord.concatenate([self.tail, rec], self.tail.launch_by_bin.shape[1]) if self.tail.steps else rec
        if keep.steps > w or keep is rec:
            keep = StepRecord(keep.time[-w:].copy(), keep.shear_velocity[-w:].copy(), keep.diag[-w:].copy(),
                              keep.launch_by_bin[-w:].copy())
        self.tail = keep

    @property
    def last_shear_velocity(self) -> float | None:
        """u* of the last step (m s-1), ``None`` before the first."""
        return float(self.tail.shear_velocity[-1]) if self.tail.steps else None

    def to_arrays(self) -> dict[str, np.ndarray]:
        """The summary as arrays (for a checkpoint)."""
        t = self.tail
        return {"tail_time": t.time, "tail_us": t.shear_velocity, "tail_diag": t.diag, "tail_lbb": t.launch_by_bin,
                "counters": np.array([self.steps, self.first_launch_time, float(self.finite)])}

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Set the summary from :meth:`to_arrays`."""
        self.tail = StepRecord(*(np.array(arrays[k], dtype=float) for k in self.FIELDS[:4]))
        steps, first, finite = (float(x) for x in arrays["counters"])
        self.steps, self.first_launch_time, self.finite = int(steps), first, bool(finite)


class RunLoop:
    """A run in progress (what :func:`run` does), in blocks of at most ``block_steps`` steps.

    :meth:`blocks` yields the :class:`StepRecord` of each block as it is run;
    the loop keeps only what the end of the run needs (the profile samples,
    a :class:`SeriesSummary`), so a caller that writes the blocks to disk
    runs in bounded memory. :meth:`checkpoint` gives the whole state as
    arrays and :meth:`restore` continues from them: the blocks after a
    restore are those the uninterrupted loop would have run, bit for bit.

    Parameters
    ----------
    config : Config, optional
        Configuration (defaults: docs/howto-run.md).
    model : SaltationModel, optional
        A prepared model (its configuration is used).
    block_steps : int
        Steps per kernel call at most (a block never spans two profile samples,
        nor more than :data:`BLOCK_CELL_STEPS` / (levels x bins) steps).
    """

    def __init__(self, config: Config | None = None, model: SaltationModel | None = None,
                 block_steps: int = BLOCK_STEPS) -> None:
        m = model or SaltationModel(config or Config())
        self.model = m
        c = self.config = m.config
        cells = max(1, int(c.wind.levels) * int(m.nb))
        self.block_steps = max(1, min(int(block_steps), BLOCK_CELL_STEPS // cells))
        self.nsteps = max(1, int(math.ceil(c.run.duration / m.dt - 1e-9)))
        self.stop = c.run.stop_at_steady and is_constant(c)
        nchunks = min(c.run.profile_samples, self.nsteps)
        self.bounds = np.linspace(0, self.nsteps, nchunks + 1).astype(int)
        self.position = 0
        self.finished = False
        self.summary = SeriesSummary(m.window, m.nb)
        self.wind_t: list[float] = [0.0]
        self.wind_u: list[np.ndarray] = [m.state.u.copy()]

    def blocks(self, progress: ProgressCallback | None = None) -> Iterator[StepRecord]:
        """Run the remaining steps, yielding each block's record (``progress`` after each profile sample)."""
        m, c = self.model, self.config
        while not self.finished and self.position < self.nsteps:
            a = self.position
            b = int(self.bounds[np.searchsorted(self.bounds, a, side="right")])
            e = min(b, a + self.block_steps)
            ustar = shear_velocity_at(c, (np.arange(a, e) + 1) * m.dt - m.dt)
            rec = m.advance(ustar, stop_at_steady=self.stop)
            self.position += rec.steps
            self.summary.add(rec)
            stopped = rec.steps < e - a
            if self.position == b or stopped:
                self.wind_t.append(m.time)
                self.wind_u.append(m.state.u.copy())
                if progress is not None:
                    progress(b / self.nsteps, f"t = {m.time:.2f} s")
            self.finished = stopped or self.position >= self.nsteps
            yield rec
        self.finished = True

    # -- checkpoints ------------------------------------------------------------
    def checkpoint(self) -> dict[str, np.ndarray]:
        """The whole state of the run as arrays: the model's :class:`State`, the
        turbulence ensemble (the only random numbers of a run, drawn once from
        the seed), the position, the profile samples and the summary."""
        m, s = self.model, self.model.state
        out = {f"state.{f}": getattr(s, f) for f in s.__dataclass_fields__}
        out.update({f"summary.{k}": v for k, v in self.summary.to_arrays().items()})
        out.update({
            "noise": m.noise, "wind_t": np.array(self.wind_t), "wind_u": np.array(self.wind_u),
            "loop": np.array([self.position, int(self.finished), getattr(m, "_steady_origin", 0), self.nsteps]),
        })
        return out

    def restore(self, arrays: dict[str, np.ndarray]) -> None:
        """Continue from :meth:`checkpoint` arrays (of a run of the same configuration).

        Raises
        ------
        ValueError
            If the arrays do not fit this run's model.
        """
        m, s = self.model, self.model.state
        new = {}
        for f in s.__dataclass_fields__:
            a = np.asarray(arrays[f"state.{f}"])
            if a.shape != getattr(s, f).shape:
                raise ValueError(f"the checkpoint's {f} has shape {a.shape}, this run's {getattr(s, f).shape}")
            new[f] = np.ascontiguousarray(a, dtype=getattr(s, f).dtype)
        loop = [int(x) for x in np.asarray(arrays["loop"])]
        if len(loop) != 4 or loop[3] != self.nsteps or np.asarray(arrays["noise"]).shape != m.noise.shape:
            raise ValueError("the checkpoint is of a run of another length or turbulence ensemble")
        if not 0 <= loop[0] <= self.nsteps:
            raise ValueError(f"the checkpoint's position {loop[0]} is outside the run's {self.nsteps} steps")
        m.state = State(**new)
        m.noise = np.ascontiguousarray(arrays["noise"])
        m._steady_origin = loop[2]
        self.position, self.finished = loop[0], bool(loop[1])
        self.summary.restore({k: arrays[f"summary.{k}"] for k in SeriesSummary.FIELDS})
        self.wind_t = [float(x) for x in np.asarray(arrays["wind_t"])]
        self.wind_u = [np.array(u) for u in np.asarray(arrays["wind_u"])]

    def dataset(self, series: StepRecord | None, spinup_pieces: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None) -> xr.Dataset:
        """The run's Dataset (:func:`build_dataset`) with ``series`` as its time
        series (an empty record: the variables along ``time`` with no values,
        for a file whose series is written separately; then ``spinup_pieces``
        gives the series back piece by piece for the spin-up time)."""
        self.model.check_invariants()
        return build_dataset(self.model, [series] if series is not None else [], np.array(self.wind_t),
                             np.array(self.wind_u), summary=self.summary, spinup_pieces=spinup_pieces)


def run(config: Config | None = None, progress: ProgressCallback | None = None, model: SaltationModel | None = None,
        on_chunk: Callable[[StepRecord], None] | None = None) -> xr.Dataset:
    """Run the saltation model and return its Dataset.

    The whole series is kept in memory (it is returned); a long run written to
    disk as it goes, in bounded memory and resumable, is
    :func:`saltation.runio.write_run` (what ``saltation run`` uses).

    Parameters
    ----------
    config : Config, optional
        Configuration (defaults: docs/howto-run.md).
    progress : callable, optional
        ``progress(fraction_done, message)``; called after each profile
        sample. The model never prints.
    model : SaltationModel, optional
        A prepared model (its configuration is used).
    on_chunk : callable, optional
        ``on_chunk(record)`` with the :class:`StepRecord` of each block of
        steps as soon as it is run.

    Returns
    -------
    xarray.Dataset
        Variables and attributes of docs/outputs.md.

    Raises
    ------
    saltation.errors.InvariantError
        If grain conservation, momentum balance or finiteness fails.

    Examples
    --------
    >>> import saltation as st
    >>> ds = st.run(st.Config.from_dict({"wind": {"shear_velocity": 0.45}}))  # doctest: +SKIP
    >>> ds.attrs["steady_mass_flux"]  # doctest: +SKIP
    """
    loop = RunLoop(config, model)
    records: list[StepRecord] = []
    for rec in loop.blocks(progress):
        records.append(rec)
        if on_chunk is not None:
            on_chunk(rec)
    return loop.dataset(StepRecord.concatenate(records, loop.model.nb))


def _steady_values(m: SaltationModel, rec: StepRecord) -> dict[str, float]:
    w = m.window
    return {
        "steady_mass_flux": rec.tail_mean("mass_flux", w),
        "steady_airborne_mass": rec.tail_mean("airborne_mass", w),
        "steady_bed_shear_stress": rec.tail_mean("bed_shear_stress", w),
        "steady_launch_rate": rec.tail_mean("launch_rate", w),
        "steady_impact_rate": rec.tail_mean("impact_rate", w),
        "steady_aerodynamic_entrainment_rate": rec.tail_mean("aerodynamic_entrainment_rate", w),
    }


#: profile variables of a run, reported as cell averages above one grain diameter
PROFILE_NAMES = (
    "wind_speed", "initial_wind_speed", "fluid_shear_stress", "grain_shear_stress", "grain_body_force",
    "concentration", "mass_flux_density",
)


def log_linear_cell_mean(z: np.ndarray, node_values: np.ndarray) -> np.ndarray:
    """Cell averages over height of a quantity linear in ln z between the nodes ``z`` (m).

    For a cell [z_a, z_b] with ratio r = z_b / z_a the average is
    v_a + (v_b - v_a) w, w = (r ln r - r + 1) / ((r - 1) ln r) (about 1/2
    for thin cells). Cell 0 spans [0, z_1] and the quantity is zero below
    z_0 (the wind in the roughness sublayer).

    Examples
    --------
    ln z averaged over [e, e^2] is e / (e - 1) = 1.582:

    >>> z = np.array([1.0, np.e, np.e**2])
    >>> float(log_linear_cell_mean(z, np.log(z))[1])  # doctest: +ELLIPSIS
    1.58...
    """
    z = np.asarray(z, dtype=float)
    v = np.asarray(node_values, dtype=float)
    r = z[1:] / z[:-1]
    lr = np.log(r)
    w = (r * lr - r + 1.0) / ((r - 1.0) * lr)
    out = v[..., :-1] + (v[..., 1:] - v[..., :-1]) * w
    # cell 0 also holds [0, z0], where the quantity is zero
    out[..., 0] *= (z[1] - z[0]) / z[1]
    return out


def flux_decay_height(zc: np.ndarray, flux_density: np.ndarray) -> float:
    """e-folding height (m) of the mass-flux density above its peak.

    Least-squares fit of ln q(z) = a - z / h over the cells above the peak
    where q is at least 1% of the peak; NaN when there is no flux. A run
    passes its reported cells (above one grain diameter).
    """
    if not np.any(flux_density > 0):
        return float("nan")
    i = int(np.argmax(flux_density))
    qmax = flux_density[i]
    sel = np.arange(zc.size) >= i
    sel &= flux_density >= 1e-2 * qmax
    if sel.sum() < 3:
        return float("nan")
    slope = np.polyfit(zc[sel], np.log(flux_density[sel]), 1)[0]
    return float(-1.0 / slope) if slope < 0 else float("nan")


def spinup_time(time: np.ndarray, flux: np.ndarray, launches: np.ndarray, steady_flux: float, dt: float,
                band: float = 0.05) -> float:
    """Time (s) from the first launched grain until the flux stays within ``band`` of steady.

    The first grain leaves at the start of the first step with launches;
    the flux stays within ``band`` (5 %) of ``steady_flux`` from the end of
    the last step outside the band. This is the source's "response time" of
    a run started from rest. NaN without launches or without a steady flux.

    Parameters
    ----------
    time : (n,) array
        End of each step, s.
    flux, launches : (n,) arrays
        Mass flux (kg m-1 s-1) and launch rate (m-2 s-1) of each step.
    steady_flux : float
        kg m-1 s-1.
    dt : float
        Step, s.

    Examples
    --------
    >>> t = np.arange(1, 11) * 0.1
    >>> q = np.array([0, 0.2, 0.5, 0.9, 1.2, 1.04, 0.97, 1.0, 1.0, 1.0])
    >>> round(spinup_time(t, q, np.ones(10), 1.0, 0.1), 6)
    0.5
    """
    return spinup_from_pieces([(time, flux, launches)], steady_flux, dt, band)


def spinup_from_pieces(pieces: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray]], steady_flux: float, dt: float,
                       band: float = 0.05) -> float:
    """:func:`spinup_time` of a series given as consecutive pieces ``(time, flux, launches)``.

    The steady flux is known only at the end of a run, so a series written to
    disk as it went is read back piece by piece for this (bounded memory).
    """
    if not (steady_flux > 0) or not np.isfinite(steady_flux):
        return float("nan")
    t_first = t_in = None
    for time, flux, launches in pieces:
        if t_first is None:
            started = np.flatnonzero(np.asarray(launches) > 0)
            if started.size:
                t_first = float(time[started[0]])
        outside = np.flatnonzero(np.abs(np.asarray(flux) - steady_flux) > band * steady_flux)
        if outside.size:
            t_in = float(time[outside[-1]])
    if t_first is None:
        return float("nan")
    t0 = float(t_first - dt)
    return max((t_in if t_in is not None else t0) - t0, 0.0)


def build_dataset(m: SaltationModel, records: list[StepRecord], wind_t: np.ndarray, wind_u: np.ndarray, *,
                  summary: SeriesSummary | None = None,
                  spinup_pieces: Iterable[tuple[np.ndarray, np.ndarray, np.ndarray]] | None = None) -> xr.Dataset:
    """Assemble the Dataset of docs/outputs.md from step records and profile samples.

    ``summary`` (by default gathered from ``records``) gives the summary
    attributes; with it, ``records`` may be empty (the time series written
    apart, see :class:`RunLoop`), and ``spinup_pieces`` then gives the series
    back for the spin-up time (:func:`spinup_from_pieces`).
    """
    c = m.config
    rec = StepRecord.concatenate(records, m.nb)
    if summary is None:
        summary = SeriesSummary(m.window, m.nb)
        summary.add(rec)
    if spinup_pieces is None:
        spinup_pieces = [(rec.time, rec.mass_flux, rec.launch_rate)]
    time, us, diag, lbb = rec.time, rec.shear_velocity, rec.diag, rec.launch_by_bin
    zc = cell_centres(m.z)
    prof = m.profiles()

    # cell averages on the height grid (the stress is linear in z inside a
    # cell, whose force is uniform; the wind is linear in ln z between nodes,
    # as the trajectories see it); cells below one grain diameter are not
    # reported: the continuum description of the layer starts there
    first = m.first_reported_cell

    def stress_mean(node_values: np.ndarray) -> np.ndarray:
        return (0.5 * (node_values[..., :-1] + node_values[..., 1:]))[..., first:]

    def wind_mean(node_values: np.ndarray) -> np.ndarray:
        return log_linear_cell_mean(m.z, node_values)[..., first:]

    def cells(values: np.ndarray) -> np.ndarray:
        return values[..., first:]

    zb = np.stack([np.concatenate([[0.0], m.z[1:-1]]), m.z[1:]], axis=1)[first:]
    zc = zc[first:]
    s = m.state
    u_last = summary.last_shear_velocity
    u_end = c.wind.shear_velocity if u_last is None else u_last
    tau_b_end = m.rho_a * u_end**2
    grain_stress = tau_b_end - stress_mean(prof["fluid_shear_stress"])
    ds = xr.Dataset(
        data_vars={
            "mass_flux": ("time", rec.mass_flux),
            "airborne_mass": ("time", rec.airborne_mass),
            "bed_shear_stress": ("time", rec.bed_shear_stress),
            "shear_velocity": ("time", us),
            "impact_rate": ("time", rec.impact_rate),
            "launch_rate": ("time", rec.launch_rate),
            "aerodynamic_entrainment_rate": ("time", rec.aerodynamic_entrainment_rate),
            "rebound_fraction": ("time", rec.rebound_fraction),
            "launch_rate_by_bin": (("time", "bin"), lbb),
            "wind_speed": (("wind_time", "z"), wind_mean(wind_u)),
            "initial_wind_speed": ("z", wind_mean(m.u_init)),
            "fluid_shear_stress": ("z", stress_mean(prof["fluid_shear_stress"])),
            "grain_shear_stress": ("z", grain_stress),
            "grain_body_force": ("z", cells(prof["grain_body_force"])),
            "concentration": ("z", cells(prof["concentration"])),
            "mass_flux_density": ("z", cells(prof["mass_flux_density"])),
            "z_bnds": (("z", "nv"), zb),
            "bin_vertical_speed": ("bin", m.w_centres),
        },
        coords={"time": time, "z": zc, "bin": np.arange(m.nb), "wind_time": wind_t},
    )
    for name in PROFILE_NAMES:
        ds[name].attrs["cell_methods"] = "z: mean"
    ds["z"].attrs["bounds"] = "z_bnds"
    ds["z"].attrs["positive"] = "up"
    ds["z_bnds"].attrs.update({"units": "m", "long_name": "cell bounds of z"})
    launched, landed, air = m.grain_balance()
    steps = summary.steps
    steady_flag = s.steady_flag or (steps >= 3 * m.window and m.steady)
    steady_step = s.steady_step
    sv = _steady_values(m, summary.tail)
    z0p = apparent_roughness(float(m.z[-1]), float(s.u[-1]), float(u_end), m.kappa)
    lr = sv["steady_launch_rate"]
    ds.attrs.update(
        {
            "title": "saltation run (Anderson & Haff collision-list model)",
            "steady_state": int(steady_flag),
            # the steady state holds from the start of the two agreeing windows
            "steady_state_time": float(max(steady_step + 1 - 2 * m.window, 0) * m.dt) if steady_step >= 0
            else (float(max(steps - 2 * m.window, 0) * m.dt) if steady_flag else float("nan")),
            "spinup_time": spinup_from_pieces(spinup_pieces, sv["steady_mass_flux"], m.dt)
            if steady_flag else float("nan"),
            "steady_state_detected_time": float((steady_step + 1) * m.dt) if steady_step >= 0 else float("nan"),
            **sv,
            "fluid_threshold_shear_velocity": float(m.ustar_c),
            "fluid_threshold_stress": float(m.tau_c),
            "apparent_roughness_length": z0p,
            "roughness_length": float(m.z0),
            "mass_flux_decay_height": flux_decay_height(zc, cells(prof["mass_flux_density"])),
            "aerodynamic_launch_fraction": float(sv["steady_aerodynamic_entrainment_rate"] / lr) if lr > 0 else float("nan"),
            "collision_time_step": float(m.dt),
            "steady_window_steps": int(m.window),
            "grains_launched": launched,
            "grains_landed": landed,
            "grains_airborne": air,
            "grains_kept_by_bed": s.grains_kept_by_bed,
            "grains_aerodynamically_entrained": s.grains_aerodynamically_entrained,
            "max_capped_force_cells": s.max_capped_force_cells,
            "splash_model": m.splash.name,
            **_splash_provenance(c.splash.model, float(m.D)),
            "grain_diameter": float(m.D),
            "grain_density": float(m.rho_p),
            "air_density": float(m.rho_a),
            "kinematic_viscosity": float(m.nu),
            "gravity": float(m.g),
        }
    )
    if not (summary.finite and np.all(np.isfinite(diag))):
        raise InvariantError("non-finite values in the run's time series")
    from .plausibility import flux_warnings

    ds.attrs["run_warnings"] = "\n".join(flux_warnings(
        sv["steady_mass_flux"], float(u_end), float(m.rho_a), float(m.g),
        "steady mass flux" if steady_flag else "mass flux at the end"))
    return provenance(ds, "run", c)
